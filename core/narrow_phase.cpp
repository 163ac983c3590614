#include "core/narrow_phase.hpp"
#include "core/narrow_phase_outcome.hpp"

#include <algorithm>
#include <cmath>

namespace jamlab::core {

namespace {

using Tol = NarrowPhaseTolerances;

/// Unit tangent pair (t1, t2) at unit n with t1 × t2 = n. The helper axis is the
/// coordinate axis least aligned with n (lowest index on ties), so the basis is
/// a pure function of n.
inline void tangent_basis(const Vec3& n, Vec3& t1, Vec3& t2) {
  const double ax = std::fabs(n.x), ay = std::fabs(n.y), az = std::fabs(n.z);
  const Vec3 e = (ax <= ay && ax <= az) ? Vec3{1, 0, 0} : (ay <= az ? Vec3{0, 1, 0} : Vec3{0, 0, 1});
  t1 = e - dot(e, n) * n;
  t1 = t1 / norm(t1);
  t2 = cross(n, t1);
}

inline Vec3 unit(const Vec3& v) { return v / norm(v); }

/// Support of a placed superellipsoid in lab direction n (lab point relative to the centre).
struct SuperBody {
  const Superellipsoid& s;
  Vec3 c;
  Mat3 R;
  double r_bound;
  double r_inner;  ///< smallest semi-axis: the inscribed sphere's radius
  double m;        ///< exponent, for the line search's damped trial step

  Support sup(const Vec3& n) const {
    Support b = support(s, R.transpose_times(n));
    b.point = R * b.point;
    return b;
  }
  /// Quadratic forms t_i^T (d^2 h / dn^2) t_j at lab direction n for the tangent
  /// pair, given sup = sup(n) (lab frame) from the evaluation at n.
  void hess2(const Vec3& n, const Support& sup_lab, const Vec3& t1, const Vec3& t2, double& h11, double& h12,
             double& h22) const {
    Sym3 H;
    support_hessian(s, R.transpose_times(n), Support{sup_lab.h, R.transpose_times(sup_lab.point)}, H);
    const Vec3 b1 = R.transpose_times(t1), b2 = R.transpose_times(t2);
    const Vec3 Hb1 = H * b1, Hb2 = H * b2;
    h11 = dot(b1, Hb1);
    h12 = dot(b2, Hb1);
    h22 = dot(b2, Hb2);
  }
};

/// Support of a placed ellipsoid (m = 2) through its lab-frame quadratic form
/// M = R diag(a², b², c²) Rᵀ: h(n) = sqrt(nᵀMn), point Mn/h, Hessian
/// (M - p pᵀ)/h. No powers, no frame changes: one 3x3 product per evaluation.
struct EllipsoidBody {
  Vec3 c;
  Mat3 R;          ///< body to lab (its columns are the cold start's box axes)
  Sym3 M;          ///< R diag(a², b², c²) Rᵀ
  double r_bound;
  double r_inner;
  double m = 2.0;

  EllipsoidBody(const OrientedShape& o, const Vec3& centre)
      : c(centre), R(o.R), M(o.M), r_bound(o.r_bound), r_inner(o.r_inner) {}
  [[gnu::always_inline]] Support sup(const Vec3& n) const {
    const Vec3 Mn = M * n;
    const double h = std::sqrt(dot(n, Mn));
    return {h, Mn / h};
  }
  [[gnu::always_inline]] void hess2(const Vec3&, const Support& sup_lab, const Vec3& t1, const Vec3& t2,
                                    double& h11, double& h12, double& h22) const {
    const Vec3 Mt1 = M * t1, Mt2 = M * t2;
    const double p1 = dot(t1, sup_lab.point), p2 = dot(t2, sup_lab.point), ih = 1.0 / sup_lab.h;
    h11 = (dot(t1, Mt1) - p1 * p1) * ih;
    h12 = (dot(t2, Mt1) - p1 * p2) * ih;
    h22 = (dot(t2, Mt2) - p2 * p2) * ih;
  }
};

/// Support of a sphere: h = r, point r n, Hessian r (I - n n^T).
struct SphereBody {
  Vec3 c;
  double r;
  double r_bound;
  double r_inner;
  double m = 2.0;

  Support sup(const Vec3& n) const { return {r, r * n}; }
  void hess2(const Vec3&, const Support&, const Vec3&, const Vec3&, double& h11, double& h12, double& h22) const {
    h11 = r;
    h12 = 0.0;
    h22 = r;
  }
};

/// Φ(n) with the support points (absolute, lab) it came from.
struct Eval {
  double phi = 0.0;
  Vec3 pa, pb;
  Support sa, sb;  ///< the supports (lab frame, relative to the centres), reused by the Hessian
};

template <class BA, class BB>
[[gnu::always_inline]] inline Eval evaluate(const BA& A, const BB& B, const Vec3& d, const Vec3& n) {
  const Support sa = A.sup(n);
  const Support sb = B.sup(-n);
  return {sa.h + sb.h - dot(n, d), A.c + sa.point, B.c + sb.point, sa, sb};
}

enum class Outcome { Converged, Separated, NotConverged };

/// Newton on the unit sphere for min Φ. Riemannian gradient: the tangential part
/// of ∇Φ = p_A - p_B; Riemannian Hessian: the tangential block of
/// ∇²h_A(n) + ∇²h_B(-n), minus Φ (the sphere's curvature term, since Φ is
/// homogeneous of degree 1). Steps are capped at 0.3 rad and accepted by an
/// Armijo line search; after a rejected full step the first trials are
/// 1/(m-1) of it, the step that lands exactly on the minimum of |t|^(m/(m-1)),
/// the shape Φ takes across a flat face of a high-m body (there the full Newton
/// step overshoots by a factor (m-1)).
template <class BA, class BB>
Outcome newton(const BA& A, const BB& B, const Vec3& d, Vec3& n, Eval& e, int& iterations, double& last_step) {
  last_step = 0.25;
  e = evaluate(A, B, d, n);
  if (!std::isfinite(e.phi)) return Outcome::NotConverged;
  if (e.phi < 0.0) return Outcome::Separated;
  double trials[2];
  int ntrials = 0;
  for (double mm : {A.m, B.m})
    if (mm > 2.0) trials[ntrials++] = 1.0 / (mm - 1.0);
  if (ntrials == 2 && trials[1] > trials[0]) std::swap(trials[0], trials[1]);
  Vec3 prev_gt;
  for (int it = 0; it < Tol::max_newton; ++it) {
    ++iterations;
    Vec3 t1, t2;
    tangent_basis(n, t1, t2);
    const Vec3 grad = e.pa - e.pb;
    const double g1 = dot(t1, grad), g2 = dot(t2, grad);
    // Oscillation test: the tangential gradient turned against the previous
    // one, the sign of steps hopping across a face's kink (where full Newton
    // steps are accepted but shrink only slowly).
    const Vec3 gt = g1 * t1 + g2 * t2;
    const bool oscillating = it > 0 && dot(gt, prev_gt) < -0.5 * norm(gt) * norm(prev_gt);
    prev_gt = gt;
    double a11, a12, a22, b11, b12, b22;
    A.hess2(n, e.sa, t1, t2, a11, a12, a22);
    B.hess2(-n, e.sb, t1, t2, b11, b12, b22);
    double h11 = a11 + b11 - e.phi, h12 = a12 + b12, h22 = a22 + b22 - e.phi;
    // Keep the model convex: shift the 2x2 Hessian so its smaller eigenvalue is
    // at least 1e-6 of the curvature scale (a deep overlap can make the -Φ term win).
    const double tr = h11 + h22, disc = std::sqrt((h11 - h22) * (h11 - h22) + 4.0 * h12 * h12);
    const double lmin = 0.5 * (tr - disc);
    const double floor_ = 1e-6 * std::max(a11 + a22 + b11 + b22, 1e-300);
    if (!(lmin >= floor_)) {
      const double shift = floor_ - (std::isfinite(lmin) ? lmin : 0.0);
      h11 += shift;
      h22 += shift;
    }
    // Smallest eigenvalue of the (shifted) model: |H⁻¹g| <= |g| / lmin.
    const double lmin_model = std::max(lmin, floor_);
    const double det = h11 * h22 - h12 * h12;
    double d1 = -(h22 * g1 - h12 * g2) / det, d2 = -(h11 * g2 - h12 * g1) / det;
    double len = std::sqrt(d1 * d1 + d2 * d2);
    if (!std::isfinite(len)) return Outcome::NotConverged;
    if (len < Tol::angle) return Outcome::Converged;
    if (len > 0.3) {
      d1 *= 0.3 / len;
      d2 *= 0.3 / len;
      len = 0.3;
    }
    const double slope = g1 * d1 + g2 * d2;  // < 0: the shifted Hessian is positive definite
    const Vec3 step = d1 * t1 + d2 * t2;
    double alpha = 1.0;
    bool accepted = false;
    const Vec3 n0 = n;
    for (int k = 0; k < 40; ++k) {
      if (k == 0) alpha = 1.0;
      else if (k <= ntrials) alpha = trials[k - 1];
      else alpha *= 0.5;
      const Vec3 nn = unit(n0 + alpha * step);
      const Eval en = evaluate(A, B, d, nn);
      if (en.phi < 0.0) {
        n = nn;
        e = en;
        return Outcome::Separated;
      }
      if (en.phi <= e.phi + 1e-4 * alpha * slope) {
        n = nn;
        e = en;
        accepted = true;
        // Oscillating: also try the kink-damped steps and keep the best.
        for (int j = 0; k == 0 && oscillating && j < ntrials; ++j) {
          const Vec3 nd = unit(n0 + trials[j] * step);
          const Eval ed = evaluate(A, B, d, nd);
          if (ed.phi < 0.0) {
            n = nd;
            e = ed;
            return Outcome::Separated;
          }
          if (ed.phi < e.phi) {
            n = nd;
            e = ed;
            alpha = trials[j];
          }
        }
        break;
      }
      if (alpha * len < 1e-3 * Tol::angle) break;
    }
    if (!accepted) {
      // No decrease left to find: a minimum to rounding if the step was small.
      return len < 1e-6 ? Outcome::Converged : Outcome::NotConverged;
    }
    last_step = alpha * len;
    if (last_step < Tol::angle) return Outcome::Converged;
    // The next Newton step would be |H⁻¹ g| at the new n, at most |g| / lmin
    // with this iteration's curvature. Where that bound is far below the
    // tolerance the step need not be computed: the iteration that only
    // confirms convergence (a persisting contact's second) saves its two
    // Hessians. The factor 1/4 allows for the curvature changing between the
    // two points.
    if (alpha == 1.0) {
      const Vec3 gn = e.pa - e.pb;
      const Vec3 gtan = gn - dot(gn, n) * n;
      if (norm(gtan) < 0.25 * Tol::angle * lmin_model) return Outcome::Converged;
    }
  }
  return Outcome::NotConverged;
}

/// Derivative-free compass search on the sphere: poll 8 directions at angle r
/// around the best n, move on improvement, halve r otherwise. Needs only that Φ
/// be continuous, so it converges where Newton's model is wrong (kinks, very
/// flat faces); started from the best of the Newton end point and a Fibonacci
/// sphere of 64 directions, with the first radius `rad0` (a few times Newton's
/// last step: where Newton stalled, it stalled close to the minimum).
template <class BA, class BB>
Outcome compass(const BA& A, const BB& B, const Vec3& d, Vec3& n, Eval& e, int& evaluations, double rad0) {
  Eval best = evaluate(A, B, d, n);
  ++evaluations;
  Vec3 bn = n;
  if (!std::isfinite(best.phi)) best.phi = 1e300;
  constexpr int kFib = 64;
  const double golden = 3.0 - std::sqrt(5.0);
  for (int k = 0; k < kFib; ++k) {
    const double z = 1.0 - (2.0 * k + 1.0) / kFib, r = std::sqrt(1.0 - z * z), ph = M_PI * golden * k;
    const Vec3 c{r * std::cos(ph), r * std::sin(ph), z};
    const Eval ec = evaluate(A, B, d, c);
    ++evaluations;
    if (ec.phi < best.phi) {
      best = ec;
      bn = c;
    }
  }
  if (best.phi < 0.0) {
    n = bn;
    e = best;
    return Outcome::Separated;
  }
  // A Fibonacci direction that beat the Newton end point restarts the search wide.
  double rad = (bn == n) ? std::clamp(rad0, 1e-7, 0.25) : 0.25;
  while (rad > Tol::angle) {
    if (evaluations > Tol::max_compass_evals) return Outcome::NotConverged;
    Vec3 t1, t2;
    tangent_basis(bn, t1, t2);
    bool moved = false;
    Vec3 cand_n = bn;
    Eval cand = best;
    for (int k = 0; k < 8; ++k) {
      const double ang = 0.25 * M_PI * k;
      const Vec3 c = unit(bn + rad * (std::cos(ang) * t1 + std::sin(ang) * t2));
      const Eval ec = evaluate(A, B, d, c);
      ++evaluations;
      if (ec.phi < cand.phi) {
        cand = ec;
        cand_n = c;
        moved = true;
      }
    }
    if (moved) {
      best = cand;
      bn = cand_n;
      if (best.phi < 0.0) break;
    } else {
      rad *= 0.5;
    }
  }
  n = bn;
  e = best;
  if (!std::isfinite(e.phi)) return Outcome::NotConverged;
  return e.phi < 0.0 ? Outcome::Separated : Outcome::Converged;
}

inline ContactGeometry separated(NarrowPhaseCounters& counters, ContactWarmStart& warm, const Vec3& axis,
                                 int iterations) {
  ++counters.separated;
  ContactGeometry g;
  g.status = ContactStatus::Separated;
  g.iterations = static_cast<std::uint16_t>(std::min(iterations, 65535));
  if (is_finite(axis) && norm2(axis) > 0.0) {
    g.normal = axis;
    warm.normal = axis;
    warm.valid = 1;
  }
  return g;
}

inline ContactGeometry touching(const Eval& e, const Vec3& n, ContactStatus status, int iterations,
                                ContactWarmStart& warm) {
  ContactGeometry g;
  g.touching = true;
  g.depth = e.phi;
  g.normal = n;
  g.point = 0.5 * (e.pa + e.pb);
  g.status = status;
  g.iterations = static_cast<std::uint16_t>(std::min(iterations, 65535));
  warm.normal = n;
  warm.valid = 1;
  return g;
}

/// Cold-start directions: the centre line and the 15 separating axes of the two
/// boxes (faces of A, faces of B, edge crosses), each signed towards B. For
/// high m the best of these is the face or edge the contact is on; for m = 2
/// the centre line usually wins.
template <class BA, class BB>
int cold_candidates(const BA& A, const BB& B, const Vec3& d, Vec3* out) {
  int k = 0;
  auto push = [&](const Vec3& v) {
    const double l2 = norm2(v);
    if (!(l2 > 1e-24)) return;
    Vec3 u = v / std::sqrt(l2);
    if (dot(u, d) < 0.0) u = -u;
    out[k++] = u;
  };
  push(d);
  Vec3 ax[3], bx[3];
  int na = 0, nb = 0;
  if constexpr (requires { A.R; }) {
    for (int i = 0; i < 3; ++i) ax[na++] = A.R.column(i);
  }
  if constexpr (requires { B.R; }) {
    for (int i = 0; i < 3; ++i) bx[nb++] = B.R.column(i);
  }
  for (int i = 0; i < na; ++i) push(ax[i]);
  for (int i = 0; i < nb; ++i) push(bx[i]);
  for (int i = 0; i < na; ++i)
    for (int j = 0; j < nb; ++j) push(cross(ax[i], bx[j]));
  if (k == 0) out[k++] = Vec3{0, 0, 1};  // coincident centres and no axes: any start
  return k;
}

template <class BA, class BB>
ContactGeometry solve(const BA& A, const BB& B, ContactWarmStart& warm, NarrowPhaseCounters& counters) {
  ++counters.calls;
  const Vec3 d = B.c - A.c;
  if (!is_finite(d)) return failed_contact(counters, 0);
  const double dist2 = norm2(d);
  const double rsum = A.r_bound + B.r_bound;
  if (dist2 > rsum * rsum) return separated(counters, warm, d / std::sqrt(dist2), 0);
  int iterations = 0;
  Vec3 n;
  Eval e;
  // A Newton answer deeper than half the sum of the inscribed radii is not
  // trusted: Φ can have local minima far from the contact (thin grains, where
  // the centre line crosses the other grain), and one of them may even sit
  // above a separating direction. Such an answer goes on to the next stage,
  // whose scan looks at the whole sphere.
  const double deep_limit = 0.5 * (A.r_inner + B.r_inner);
  // 1. Warm start.
  if (warm.valid && is_finite(warm.normal) && norm2(warm.normal) > 0.5) {
    n = unit(warm.normal);
    double last_step;
    const Outcome o = newton(A, B, d, n, e, iterations, last_step);
    counters.newton_iterations += static_cast<std::uint64_t>(iterations);
    if (o == Outcome::Separated) return separated(counters, warm, n, iterations);
    if (o == Outcome::Converged && !(e.phi > 0.0)) return separated(counters, warm, n, iterations);
    if (o == Outcome::Converged && e.phi <= deep_limit) {
      ++counters.converged_warm;
      return touching(e, n, ContactStatus::ConvergedWarm, iterations, warm);
    }
    ++counters.warm_rejected;
  }
  // 2. Cold start from the best candidate axis.
  Vec3 cand[16];
  const int nc = cold_candidates(A, B, d, cand);
  double best = 1e300;
  n = cand[0];
  for (int k = 0; k < nc; ++k) {
    const Eval ek = evaluate(A, B, d, cand[k]);
    if (ek.phi < 0.0) return separated(counters, warm, cand[k], iterations);
    if (ek.phi < best) {
      best = ek.phi;
      n = cand[k];
    }
  }
  double last_step = 0.25;
  {
    const int before = iterations;
    const Outcome o = newton(A, B, d, n, e, iterations, last_step);
    counters.newton_iterations += static_cast<std::uint64_t>(iterations - before);
    if (o == Outcome::Separated) return separated(counters, warm, n, iterations);
    if (o == Outcome::Converged && !(e.phi > 0.0)) return separated(counters, warm, n, iterations);
    if (o == Outcome::Converged && e.phi <= deep_limit) {
      ++counters.converged_cold;
      return touching(e, n, ContactStatus::ConvergedCold, iterations, warm);
    }
  }
  // 3. Fallback: compass search from the best point seen.
  if (!is_finite(n)) n = cand[0];
  int evals = 0;
  const Outcome o = compass(A, B, d, n, e, evals, 4.0 * last_step);
  iterations += evals;
  if (o == Outcome::Separated) return separated(counters, warm, n, iterations);
  if (o == Outcome::Converged && e.phi == 0.0) return separated(counters, warm, n, iterations);
  if (o == Outcome::Converged && std::isfinite(e.phi) && is_finite(e.pa) && is_finite(e.pb)) {
    ++counters.converged_fallback;
    return touching(e, n, ContactStatus::ConvergedFallback, iterations, warm);
  }
  warm.valid = 0;
  return failed_contact(counters, iterations);
}

}  // namespace

namespace {

inline SuperBody super_body(const OrientedShape& o, const Vec3& centre) {
  return SuperBody{o.shape, centre, o.R, o.r_bound, o.r_inner, o.shape.m};
}

}  // namespace

OrientedShape orient(const Superellipsoid& s, const Quat& q) {
  OrientedShape o;
  o.shape = s;
  o.R = to_matrix(q);
  o.r_inner = min_semi_axis(s);
  if (s.m == 2.0) {
    o.r_bound = bounding_radius(s);
    const double d[3] = {s.a * s.a, s.b * s.b, s.c * s.c};
    const Mat3& R = o.R;
    auto e = [&](int i, int j) {
      return R.m[i][0] * d[0] * R.m[j][0] + R.m[i][1] * d[1] * R.m[j][1] + R.m[i][2] * d[2] * R.m[j][2];
    };
    o.M = Sym3{e(0, 0), e(0, 1), e(0, 2), e(1, 1), e(1, 2), e(2, 2)};
  } else {
    // |(a, b, c)|, an upper bound of the exact radius ||(a, b, c)||_p (p >= 2)
    // that takes no powers: a pair it lets through is still answered exactly
    // (Separated by the solver), and the engine has already culled with the
    // exact radius before it calls.
    o.r_bound = std::sqrt(s.a * s.a + s.b * s.b + s.c * s.c);
  }
  return o;
}

ContactGeometry collide(const OrientedShape& A, const Vec3& ca, const OrientedShape& B, const Vec3& cb,
                        ContactWarmStart& warm, NarrowPhaseCounters& counters) {
  // Ellipsoids take the quadratic-form support (the body type is a template
  // parameter, so each combination is its own solver).
  const bool ea = A.shape.m == 2.0, eb = B.shape.m == 2.0;
  if (ea && eb) return solve(EllipsoidBody(A, ca), EllipsoidBody(B, cb), warm, counters);
  if (ea) return solve(EllipsoidBody(A, ca), super_body(B, cb), warm, counters);
  if (eb) return solve(super_body(A, ca), EllipsoidBody(B, cb), warm, counters);
  return solve(super_body(A, ca), super_body(B, cb), warm, counters);
}

ContactGeometry collide_sphere(const OrientedShape& A, const Vec3& ca, const Vec3& centre, double radius,
                               ContactWarmStart& warm, NarrowPhaseCounters& counters) {
  const SphereBody b{centre, radius, radius, radius};
  if (A.shape.m == 2.0) return solve(EllipsoidBody(A, ca), b, warm, counters);
  return solve(super_body(A, ca), b, warm, counters);
}

ContactGeometry collide(const PlacedSuperellipsoid& A, const PlacedSuperellipsoid& B, ContactWarmStart& warm,
                        NarrowPhaseCounters& counters) {
  return collide(orient(A.shape, A.orientation), A.centre, orient(B.shape, B.orientation), B.centre, warm, counters);
}

ContactGeometry collide_sphere(const PlacedSuperellipsoid& A, const Vec3& centre, double radius,
                               ContactWarmStart& warm, NarrowPhaseCounters& counters) {
  return collide_sphere(orient(A.shape, A.orientation), A.centre, centre, radius, warm, counters);
}

}  // namespace jamlab::core
