#include "core/superellipsoid.hpp"

#include <algorithm>
#include <cmath>

namespace jamlab::core {

namespace {

/// |x|^p for x of any sign, 0 at 0 (std::pow(0, p) is 0 for p > 0).
inline double pow_abs(double x, double p) { return std::pow(std::fabs(x), p); }

inline double sign_of(double x) { return x < 0.0 ? -1.0 : 1.0; }

inline double component(const Vec3& v, int i) { return i == 0 ? v.x : (i == 1 ? v.y : v.z); }

}  // namespace

std::string validate(const Superellipsoid& s) {
  // Written as !(x > 0) so NaN fails too.
  if (!(s.a > 0.0) || !(s.b > 0.0) || !(s.c > 0.0) || !std::isfinite(s.a) || !std::isfinite(s.b) ||
      !std::isfinite(s.c))
    return "superellipsoid semi-axes must be finite and > 0";
  if (!(s.m >= 2.0) || !(s.m <= kMaxSuperellipsoidExponent))
    return "superellipsoid exponent m must lie in [2, " + std::to_string(static_cast<int>(kMaxSuperellipsoidExponent)) +
           "] (m < 2 is not convex)";
  return {};
}

double min_semi_axis(const Superellipsoid& s) { return std::min({s.a, s.b, s.c}); }

double volume(const Superellipsoid& s) {
  const double g1 = std::tgamma(1.0 + 1.0 / s.m);
  return 8.0 * s.a * s.b * s.c * g1 * g1 * g1 / std::tgamma(1.0 + 3.0 / s.m);
}

Vec3 inertia_unit_density(const Superellipsoid& s) {
  // Dirichlet: the integral of x^2 over |x|^m+|y|^m+|z|^m <= 1 is
  // 8 Γ(1+3/m) Γ(1+1/m)^2 / (3 Γ(1+5/m)); scaling x -> a x gives a^3 b c times it.
  const double g1 = std::tgamma(1.0 + 1.0 / s.m);
  const double k = 8.0 * std::tgamma(1.0 + 3.0 / s.m) * g1 * g1 / (3.0 * std::tgamma(1.0 + 5.0 / s.m));
  const double abc = s.a * s.b * s.c;
  const double xx = k * abc * s.a * s.a, yy = k * abc * s.b * s.b, zz = k * abc * s.c * s.c;
  return {yy + zz, xx + zz, xx + yy};
}

double bounding_radius(const Superellipsoid& s) {
  const double amax = std::max({s.a, s.b, s.c});
  // m = 2 (p = infinity) and m barely above 2 (p huge: every ratio below 1
  // underflows to 0) both give the largest semi-axis.
  if (s.m <= 2.0 + 1e-9) return amax;
  const double p = 2.0 * s.m / (s.m - 2.0);
  const double sum = pow_abs(s.a / amax, p) + pow_abs(s.b / amax, p) + pow_abs(s.c / amax, p);
  return amax * std::pow(sum, 1.0 / p);
}

double inside_function(const Superellipsoid& s, const Vec3& x) {
  return pow_abs(x.x / s.a, s.m) + pow_abs(x.y / s.b, s.m) + pow_abs(x.z / s.c, s.m) - 1.0;
}

Vec3 inside_gradient(const Superellipsoid& s, const Vec3& x) {
  const double m1 = s.m - 1.0;
  return {s.m * sign_of(x.x) * pow_abs(x.x / s.a, m1) / s.a, s.m * sign_of(x.y) * pow_abs(x.y / s.b, m1) / s.b,
          s.m * sign_of(x.z) * pow_abs(x.z / s.c, m1) / s.c};
}

Vec3 inside_hessian_diagonal(const Superellipsoid& s, const Vec3& x) {
  const double k = s.m * (s.m - 1.0), m2 = s.m - 2.0;
  return {k * pow_abs(x.x / s.a, m2) / (s.a * s.a), k * pow_abs(x.y / s.b, m2) / (s.b * s.b),
          k * pow_abs(x.z / s.c, m2) / (s.c * s.c)};
}

double radial_function(const Superellipsoid& s, const Vec3& x) {
  return std::pow(inside_function(s, x) + 1.0, 1.0 / s.m) - 1.0;
}

Vec3 radial_gradient(const Superellipsoid& s, const Vec3& x) {
  // G = S^(1/m) with S = F + 1: ∇G = S^(1/m - 1) ∇F / m.
  const double S = inside_function(s, x) + 1.0;
  if (!(S > 0.0)) return {};
  return inside_gradient(s, x) * (std::pow(S, 1.0 / s.m - 1.0) / s.m);
}

Vec3 surface_normal(const Superellipsoid& s, const Vec3& x) {
  // Scale x first so the largest term |x_i/a_i| is 1: |x/a|^(m-1) cannot under- or overflow.
  const double r = std::max({std::fabs(x.x / s.a), std::fabs(x.y / s.b), std::fabs(x.z / s.c)});
  const Vec3 g = inside_gradient(s, x / r);
  return g / norm(g);
}

Support support(const Superellipsoid& s, const Vec3& n) {
  Support out;
  // w = diag(a, b, c) n; h = ||w||_q. Scaled by its largest component so the
  // powers stay in range for any |n| and any m <= kMaxSuperellipsoidExponent.
  const Vec3 w{s.a * n.x, s.b * n.y, s.c * n.z};
  const double wmax = std::max({std::fabs(w.x), std::fabs(w.y), std::fabs(w.z)});
  if (!(wmax > 0.0)) return out;
  const Vec3 u = w / wmax;
  if (s.m == 2.0) {
    // Ellipsoid: q = 2, no powers needed.
    const double N = norm(u);
    out.h = wmax * N;
    out.point = Vec3{s.a * u.x, s.b * u.y, s.c * u.z} / N;
    return out;
  }
  const double q1 = 1.0 / (s.m - 1.0);  // q - 1 with q = m/(m-1)
  const double px = pow_abs(u.x, q1), py = pow_abs(u.y, q1), pz = pow_abs(u.z, q1);
  const double S = px * std::fabs(u.x) + py * std::fabs(u.y) + pz * std::fabs(u.z);  // sum |u_i|^q, in [1, 3]
  // x_i = a_i sign(w_i) |u_i|^(q-1) / S^(1/m): on the surface since (q-1) m = q.
  // m = 4 (a common exponent) takes S^(1/4) as two square roots, a quarter of a pow's cost.
  const double inv = 1.0 / (s.m == 4.0 ? std::sqrt(std::sqrt(S)) : std::pow(S, 1.0 / s.m));
  out.point = {s.a * sign_of(u.x) * px * inv, s.b * sign_of(u.y) * py * inv, s.c * sign_of(u.z) * pz * inv};
  out.h = wmax * S * inv;  // ||u||_q = S^(1/q) = S^(1 - 1/m)
  return out;
}

Support support_with_hessian(const Superellipsoid& s, const Vec3& n, Sym3& H) {
  const Support out = support(s, n);
  support_hessian(s, n, out, H);
  return out;
}

void support_hessian(const Superellipsoid& s, const Vec3& n, const Support& sup, Sym3& H) {
  H = Sym3{};
  const Vec3 w{s.a * n.x, s.b * n.y, s.c * n.z};
  const double N = sup.h;  // ||w||_q
  if (!(N > 0.0)) return;
  const double q = s.m / (s.m - 1.0);
  // With v = w/N on the unit q-sphere and g_i = sign(v_i)|v_i|^(q-1) (the point
  // divided by the semi-axes), the Hessian of ||w||_q is
  // (q-1)/N (diag |v_i|^(q-2) - g g^T), and d^2 h/dn^2 = A H_w A with A = diag(a, b, c).
  // |v_i|^(q-2) = |g_i| / |v_i|; below 1e-8 it is held at (1e-8)^(q-2).
  const double a[3] = {s.a, s.b, s.c};
  double g[3] = {0, 0, 0}, d[3] = {0, 0, 0};
  for (int i = 0; i < 3; ++i) {
    g[i] = component(sup.point, i) / a[i];
    const double v = std::fabs(component(w, i) / N);
    if (s.m == 2.0) d[i] = 1.0;
    else if (v >= 1e-8) d[i] = std::fabs(g[i]) / v;
    else d[i] = std::pow(1e-8, q - 2.0);
  }
  const double k = (q - 1.0) / N;
  H.xx = k * a[0] * a[0] * (d[0] - g[0] * g[0]);
  H.yy = k * a[1] * a[1] * (d[1] - g[1] * g[1]);
  H.zz = k * a[2] * a[2] * (d[2] - g[2] * g[2]);
  H.xy = -k * a[0] * a[1] * g[0] * g[1];
  H.xz = -k * a[0] * a[2] * g[0] * g[2];
  H.yz = -k * a[1] * a[2] * g[1] * g[2];
}

bool obb_overlap(const Vec3& ha, const Vec3& ca, const Mat3& ra, const Vec3& hb, const Vec3& cb,
                 const Mat3& rb) {
  // All work in A's frame: R = Ra^T Rb (B's axes in A's frame), t = Ra^T (cb - ca).
  double R[3][3], AbsR[3][3];
  const Vec3 bcol[3] = {rb.column(0), rb.column(1), rb.column(2)};
  const Vec3 acol[3] = {ra.column(0), ra.column(1), ra.column(2)};
  // A small epsilon on |R| keeps the edge-edge axes from producing false
  // separations when two edges are parallel (their cross product vanishes).
  constexpr double eps = 1e-12;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      R[i][j] = dot(acol[i], bcol[j]);
      AbsR[i][j] = std::fabs(R[i][j]) + eps;
    }
  const Vec3 dl = cb - ca;
  const double t[3] = {dot(dl, acol[0]), dot(dl, acol[1]), dot(dl, acol[2])};
  const double A[3] = {ha.x, ha.y, ha.z}, B[3] = {hb.x, hb.y, hb.z};
  for (int i = 0; i < 3; ++i) {  // A's face axes
    const double rb_ = B[0] * AbsR[i][0] + B[1] * AbsR[i][1] + B[2] * AbsR[i][2];
    if (std::fabs(t[i]) > A[i] + rb_) return false;
  }
  for (int j = 0; j < 3; ++j) {  // B's face axes
    const double ra_ = A[0] * AbsR[0][j] + A[1] * AbsR[1][j] + A[2] * AbsR[2][j];
    if (std::fabs(t[0] * R[0][j] + t[1] * R[1][j] + t[2] * R[2][j]) > ra_ + B[j]) return false;
  }
  for (int i = 0; i < 3; ++i) {  // edge-edge axes a_i x b_j
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    for (int j = 0; j < 3; ++j) {
      const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      const double ra_ = A[i1] * AbsR[i2][j] + A[i2] * AbsR[i1][j];
      const double rb_ = B[j1] * AbsR[i][j2] + B[j2] * AbsR[i][j1];
      if (std::fabs(t[i2] * R[i1][j] - t[i1] * R[i2][j]) > ra_ + rb_) return false;
    }
  }
  return true;
}

}  // namespace jamlab::core
