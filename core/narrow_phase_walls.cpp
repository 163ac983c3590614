// Contacts of a superellipsoid with the container: the floor plane (closed
// form) and the inside of a vertical cylinder (a safeguarded 1-D Newton).
#include <algorithm>
#include <cmath>

#include "core/narrow_phase.hpp"
#include "core/narrow_phase_outcome.hpp"

namespace jamlab::core {

namespace {
using Tol = NarrowPhaseTolerances;
}  // namespace

ContactGeometry collide_plane(const PlacedSuperellipsoid& A, const Vec3& point, const Vec3& normal,
                              NarrowPhaseCounters& counters) {
  ++counters.calls;
  // Deepest point: the support point along -N; depth h(-N) - (c - p)·N, exact.
  const Mat3 R = to_matrix(A.orientation);
  const Support s = support(A.shape, R.transpose_times(-normal));
  const double depth = s.h - dot(A.centre - point, normal);
  ContactGeometry g;
  g.normal = -normal;
  if (!std::isfinite(depth)) return failed_contact(counters, 0);
  if (!(depth > 0.0)) {
    ++counters.separated;
    g.status = ContactStatus::Separated;
    return g;
  }
  ++counters.converged_cold;
  g.touching = true;
  g.depth = depth;
  g.point = A.centre + R * s.point + (0.5 * depth) * normal;
  g.status = ContactStatus::ConvergedCold;
  return g;
}

ContactGeometry collide_cylinder_inside(const PlacedSuperellipsoid& A, double cx, double cy, double radius,
                                        ContactWarmStart& warm, NarrowPhaseCounters& counters) {
  ++counters.calls;
  const Mat3 R = to_matrix(A.orientation);
  const Vec3 r{A.centre.x - cx, A.centre.y - cy, 0.0};
  const double rho_c = std::sqrt(r.x * r.x + r.y * r.y);
  ContactGeometry g;
  if (rho_c + bounding_radius(A.shape) <= radius) {
    ++counters.separated;
    g.status = ContactStatus::Separated;
    return g;
  }
  // The farthest point from the axis: max over horizontal unit e(θ) of
  // f(θ) = e·r + h(e). f'(θ) = e⊥·(r + x(e)), x the support point; its root
  // is found by Newton safeguarded by a bracket (Numerical Recipes' rtsafe
  // idea), which converges even across the kinks of high-m faces.
  auto f_and_derivs = [&](double th, double& f, double& fp, double& fpp, Vec3& x) {
    const Vec3 e{std::cos(th), std::sin(th), 0.0}, ep{-std::sin(th), std::cos(th), 0.0};
    Sym3 H;
    const Support s = support_with_hessian(A.shape, R.transpose_times(e), H);
    x = R * s.point;
    const Vec3 bp = R.transpose_times(ep);
    f = dot(e, r) + s.h;
    fp = dot(ep, r + x);
    fpp = dot(bp, H * bp) - dot(e, r + x);
  };
  // Start: the warm normal's angle if any, else the best of 16 angles (and the
  // centre's own radial direction).
  double th0;
  int evals = 0;
  const bool from_warm = warm.valid && is_finite(warm.normal) && (warm.normal.x != 0.0 || warm.normal.y != 0.0);
  double f, fp, fpp;
  Vec3 x;
  if (from_warm) {
    th0 = std::atan2(warm.normal.y, warm.normal.x);
  } else {
    double best = -1e300;
    th0 = rho_c > 0.0 ? std::atan2(r.y, r.x) : 0.0;
    for (int k = -1; k < 16; ++k) {
      const double th = k < 0 ? th0 : (2.0 * M_PI * k) / 16.0;
      f_and_derivs(th, f, fp, fpp, x);
      ++evals;
      if (f > best) {
        best = f;
        th0 = th;
      }
    }
  }
  // Bracket the maximum: walk away from th0 in the uphill direction in steps of
  // π/16 until f' changes sign (at most a full turn). Where f' = 0 at th0 (a
  // symmetric start, e.g. a face looking straight at the wall, which is a
  // kinked local minimum) the uphill side is found by comparing neighbours.
  f_and_derivs(th0, f, fp, fpp, x);
  ++evals;
  double lo = th0, hi = th0;
  const double h = M_PI / 16.0;
  bool bracketed = false;
  double dir = fp > 0.0 ? 1.0 : -1.0;
  if (fp == 0.0) {
    double fl, fr, dd;
    Vec3 xx;
    f_and_derivs(th0 - 1e-3, fl, dd, dd, xx);
    f_and_derivs(th0 + 1e-3, fr, dd, dd, xx);
    evals += 2;
    if (fl <= f && fr <= f) bracketed = true;  // a maximum already
    dir = fr > fl ? 1.0 : -1.0;
  }
  for (int k = 1; k <= 32 && !bracketed; ++k) {
    double ff, fpk, fppk;
    Vec3 xk;
    const double th = th0 + dir * h * k;
    f_and_derivs(th, ff, fpk, fppk, xk);
    ++evals;
    if (fpk * dir <= 0.0) {
      lo = th - dir * h;
      hi = th;
      if (lo > hi) std::swap(lo, hi);
      bracketed = true;
    }
  }
  if (!bracketed) return failed_contact(counters, evals);
  // rtsafe on f' = 0 with f' > 0 at lo, < 0 at hi (a maximum).
  double th = 0.5 * (lo + hi);
  if (lo == hi) th = lo;
  bool converged = (lo == hi);
  for (int it = 0; it < 100 && !converged; ++it) {
    f_and_derivs(th, f, fp, fpp, x);
    ++evals;
    if (fp > 0.0) lo = th; else hi = th;
    double next = (fpp < 0.0) ? th - fp / fpp : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::fabs(next - th) < Tol::angle || hi - lo < Tol::angle) converged = true;
    th = next;
  }
  f_and_derivs(th, f, fp, fpp, x);
  ++evals;
  if (!converged || !std::isfinite(f)) {
    warm.valid = 0;
    return failed_contact(counters, evals);
  }
  const Vec3 e{std::cos(th), std::sin(th), 0.0};
  warm.normal = e;
  warm.valid = 1;
  g.normal = e;
  g.iterations = static_cast<std::uint16_t>(std::min(evals, 65535));
  const double depth = f - radius;
  if (!(depth > 0.0)) {
    ++counters.separated;
    g.status = ContactStatus::Separated;
    return g;
  }
  if (from_warm) ++counters.converged_warm; else ++counters.converged_cold;
  g.touching = true;
  g.depth = depth;
  g.point = A.centre + x - (0.5 * depth) * e;
  g.status = from_warm ? ContactStatus::ConvergedWarm : ContactStatus::ConvergedCold;
  return g;
}

}  // namespace jamlab::core
