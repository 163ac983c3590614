#include "core/contact_law.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

namespace jamlab::core {

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

double damping_ratio(double e) {
  if (e >= 1.0) return 0.0;
  const double l = std::log(e);
  return -l / std::sqrt(kPi * kPi + l * l);
}

double critical_step(double omega, double zeta) {
  // The engine's update for one linear spring-dashpot mode x'' = -ω² x - 2ζω x',
  // with a the acceleration from the last force evaluation and the dashpot fed
  // the predicted velocity v + a dt:
  //   x' = x + dt v + dt²/2 a,   a' = -ω² x' - 2ζω (v + dt a),   v' = v + dt/2 (a + a').
  // It is stable while the spectral radius of this 3×3 map is <= 1. (The
  // textbook central-difference bound (2/ω)(sqrt(1+ζ²) - ζ) overstates it:
  // the predicted velocity is less stable than the half-step one.)
  if (!(omega > 0.0)) return std::numeric_limits<double>::infinity();
  // In units where ω = 1 (dt scales as 1/ω): keeps the matrix well scaled.
  auto radius = [&](double dt) {
    constexpr double omega = 1.0;
    const double h = 0.5 * dt;
    Eigen::Matrix3d m;
    const Eigen::RowVector3d xr(1.0, dt, dt * h);
    const Eigen::RowVector3d ar = -omega * omega * xr - 2.0 * zeta * omega * Eigen::RowVector3d(0.0, 1.0, dt);
    m.row(0) = xr;
    m.row(2) = ar;
    m.row(1) = Eigen::RowVector3d(0.0, 1.0, h) + h * ar;
    return m.eigenvalues().cwiseAbs().maxCoeff();
  };
  // Scan up from zero in steps of 1% of 2/ω (the undamped bound), then bisect
  // the first unstable interval; 1e-9 absorbs the eigen-solver's round-off
  // (undamped modes sit exactly on the unit circle).
  const double top = 2.0;
  double lo = 0.0, hi = top;
  for (int k = 1; k <= 100; ++k) {
    const double dt = top * k / 100.0;
    if (radius(dt) > 1.0 + 1e-9) { hi = dt; break; }
    lo = dt;
  }
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (radius(mid) > 1.0 + 1e-9 ? hi : lo) = mid;
  }
  return lo / omega;
}

namespace {
/// The normal and tangential modes' stability limit, each with ω and ζ
/// scaled by sqrt(stiffening); 1% below the spectral boundary (right at it
/// the step map is neutrally stable and Verlet's energy oscillation is large
/// enough to trip the blow-up detector's energy check).
double modes_limit(const ContactLaw& law, double mstar, double zeta, double stiffening) {
  // Tangential mode of two spheres (or a sphere and a wall): the spring k_t
  // acts on the effective mass 1/m_t = 1/m* + Σ R²/I, which for solid spheres
  // is m* / 3.5, and its dashpot C_t = (C_t/C_n) C_n gives the damping ratio
  // ζ_t = (C_t/C_n) ζ / sqrt((k_t/k_n) / 3.5) (1.75 ζ with the defaults).
  constexpr double inertia_factor = 3.5;  // m* / m_t for solid spheres
  const double s = std::sqrt(stiffening);
  const double w0 = std::sqrt(law.kn / mstar);
  double limit = critical_step(s * w0, s * zeta);
  if (law.kt_over_kn > 0.0) {
    const double wt = std::sqrt(law.kt_over_kn * law.kn * inertia_factor / mstar);
    const double zeta_t = law.ct_over_cn * zeta / std::sqrt(law.kt_over_kn / inertia_factor);
    limit = std::min(limit, critical_step(s * wt, s * zeta_t));
  }
  return 0.99 * limit;
}

/// ζ the limit is judged at: the contact corrections' calibration lowers
/// C_n for e above ~0.03 (the plain limit is then conservative) and raises
/// it below; its largest factor for τ <= kCorrectionMaxTau is at that τ.
double limit_zeta(double zeta, bool contact_corrections) {
  return contact_corrections ? zeta * std::max(1.0, damping_calibration(zeta, kCorrectionMaxTau)) : zeta;
}
}  // namespace

ContactTimes contact_times(const ContactLaw& law, double mstar, double radius, bool contact_corrections) {
  (void)radius;
  ContactTimes t;
  t.damping_ratio = damping_ratio(law.restitution);
  t.normal_damping = 2.0 * t.damping_ratio * std::sqrt(mstar * law.kn);
  const double w0 = std::sqrt(law.kn / mstar);
  const double h = t.normal_damping / (2.0 * mstar);
  t.contact_time = kPi / std::sqrt(w0 * w0 - h * h);
  // Only a contact's own modes are counted; several contacts on one grain
  // stiffen it further, hence the default dt = t_c / 50, far below the limit.
  t.stability_limit = modes_limit(law, mstar, limit_zeta(t.damping_ratio, contact_corrections), 1.0);
  return t;
}

double stiffened_stability_limit(const ContactLaw& law, double mstar, double stiffening, bool contact_corrections) {
  return modes_limit(law, mstar, limit_zeta(damping_ratio(law.restitution), contact_corrections),
                     std::max(1.0, stiffening));
}

LawConstants make_law_constants(const ContactLaw& law) {
  LawConstants c;
  c.kn = law.kn;
  c.kt = law.kt_over_kn * law.kn;
  c.two_zeta_sqrt_kn = 2.0 * damping_ratio(law.restitution) * std::sqrt(law.kn);
  c.ct_over_cn = law.ct_over_cn;
  c.mu = law.friction;
  c.clip_tensile = law.clip_tensile;
  return c;
}

}  // namespace jamlab::core
