#pragma once
/// \file contact_law.hpp
/// The contact law of eq. 1 and 2: its parameters, the constants and time
/// scales derived from them, and the evaluation of one contact, shared by
/// grain–grain and grain–wall contacts (inline, branch-light, no allocation:
/// this is the hot loop).
#include <algorithm>
#include <cmath>

#include "core/vec3.hpp"

namespace jamlab::core {

/// The paper's contact law (eq. 1 and 2), linear spring-dashpot with a
/// Cundall–Strack tangential history spring.
struct ContactLaw {
  double kn = 1.0e5;                 ///< normal stiffness k_n [N/m] (paper: 1e5)
  double kt_over_kn = 2.0 / 7.0;     ///< k_t / k_n; 2/7 makes tangential and normal periods equal for spheres
  double restitution = 0.5;          ///< normal restitution e in (0, 1] (paper: 0.5)
  double ct_over_cn = 0.5;           ///< C_t / C_n (LAMMPS' default gamma_t = gamma_n / 2)
  double friction = 0.5;             ///< Coulomb coefficient μ >= 0 (paper: 0 to 1000)
  /// Coulomb coefficient of grain–wall contacts; negative: the grains'
  /// `friction`. The paper does not give its walls' friction (docs/physics.md).
  double wall_friction = -1.0;
  /// Clip the normal force at zero (no tensile damping force at the end of a
  /// contact). Off by default: eq. 1 with C_n from e gives e exactly only
  /// when the small tensile tail is kept.
  bool clip_tensile = false;
};

/// Time scales of a contact law for a given reduced mass.
struct ContactTimes {
  double contact_time = 0;    ///< t_c = π / sqrt(k_n/m* - (C_n/2m*)²) [s]
  double stability_limit = 0; ///< largest stable explicit dt [s]
  double normal_damping = 0;  ///< C_n [kg/s]
  double damping_ratio = 0;   ///< ζ = -ln e / sqrt(π² + ln² e)
};

/// ζ from the restitution coefficient e (e = 1 gives 0).
double damping_ratio(double restitution);
/// Largest stable time step of the engine's scheme for one spring-dashpot
/// mode of angular frequency ω and damping ratio ζ (spectral radius of the
/// one-step map, see docs/physics.md).
double critical_step(double omega, double zeta);
/// C_n, t_c and the stability limit for reduced mass m* (see docs/physics.md);
/// `contact_corrections`: the limit of the scheme with the calibrated C_n.
ContactTimes contact_times(const ContactLaw& law, double reduced_mass, double radius,
                           bool contact_corrections = false);

/// Largest stable step when each contact mode of `contact_times` is
/// stiffened by `stiffening` >= 1 (stiffness and damping over mass both
/// scaled by it: ω and ζ grow by its square root). With stiffening = z f,
/// z the most contacts on one grain and f the largest (1 + m r_b² / I_min)
/// of a grain, this bounds every mode of a packing (Gershgorin's theorem on
/// M⁻¹K; docs/physics.md, "The adaptive time step").
double stiffened_stability_limit(const ContactLaw& law, double reduced_mass, double stiffening,
                                 bool contact_corrections = false);

/// Law constants derived once from `ContactLaw` (so the loop does no logs or exps).
struct LawConstants {
  double kn = 0;          ///< k_n [N/m]
  double kt = 0;          ///< k_t [N/m]
  double two_zeta_sqrt_kn = 0; ///< 2 ζ sqrt(k_n): C_n = this · sqrt(m*)
  double ct_over_cn = 0;  ///< C_t / C_n
  double mu = 0;          ///< Coulomb coefficient
  bool clip_tensile = false; ///< clip F_n at zero
};

/// Law constants from a ContactLaw.
LawConstants make_law_constants(const ContactLaw& law);

/// Output of one contact evaluation.
struct ContactForce {
  Vec3 force;          ///< force on the first body (i) [N]
  Vec3 tangential;     ///< tangential part of `force` [N] (for torques)
  double normal = 0;   ///< normal force magnitude f_n (repulsive > 0) [N]
  bool sliding = false;///< at the Coulomb limit this step
};

/// Largest q = (ξ·n)²/|ξ|² for which evaluate_contact restores the rotated
/// spring's length by its series (truncation 35/128 q⁴ < 3e-17 below it).
constexpr double kSpringSeriesMax = 1e-4;

/// Evaluate one contact.
///  n        unit normal from body i towards body j;
///  overlap  δ > 0 [m];
///  vrel_mid velocity of j relative to i at the contact point, half step (spring increment);
///  vrel     the same at the evaluation time (damping);
///  cn       normal damping C_n = 2 ζ sqrt(m* k_n) of this contact [kg/s] (precomputed
///           per pair, so the loop does no sqrt of the mass);
///  spring   the tangential history ξ_t, updated in place when `update_spring`;
///  start    a contact's first step with the start event (contact_start):
///           the normal dashpot is fed `vn_start` instead of vrel·n.
/// (Both by value, not as a pointer: an address taken would keep the
/// caller's locals, and this function's result, on the stack.)
/// Sign convention: f_n = k_n δ - C_n (v_rel·n) pushes i along -n; the tangential
/// force on i is +(k_t ξ_t + C_t v_t), dragging i along with j's relative motion.
[[gnu::always_inline]] inline ContactForce evaluate_contact(const LawConstants& c, const Vec3& n,
                                                            double overlap, const Vec3& vrel_mid,
                                                            const Vec3& vrel, double cn, double dt,
                                                            Vec3& spring, bool update_spring,
                                                            bool start = false, double vn_start = 0.0) {
  const double vn = dot(vrel, n);
  double fn = c.kn * overlap - cn * (start ? vn_start : vn);
  if (c.clip_tensile) fn = std::max(fn, 0.0);

  // Cundall–Strack spring: rotate the old spring into the current tangent plane
  // keeping its length, then add this step's tangential displacement.
  Vec3 xi = spring;
  const double old2 = norm2(xi);
  if (old2 > 0.0) {
    // Projected, the spring loses t² of its squared length (t = ξ·n), so its
    // length is restored by the factor (1 - q)^(-1/2), q = t²/|ξ|². While q
    // is below kSpringSeriesMax (the normal turned by under 0.6° since the
    // spring was last in its tangent plane, every step of a resting or
    // colliding contact at a stable dt), the series 1 + q/2 + 3q²/8 + 5q³/16
    // gives it to 3e-17 relative: the division and square root of the exact
    // factor, the longest latency of the whole contact, leave the critical
    // path (1/|ξ|² does not depend on n and runs in parallel with it).
    const double inv_old2 = 1.0 / old2;
    const double t = dot(xi, n);
    xi -= t * n;
    const double q = t * t * inv_old2;
    if (q < kSpringSeriesMax) {
      xi *= 1.0 + q * (0.5 + q * (0.375 + q * 0.3125));
    } else {
      const double new2 = norm2(xi);
      if (new2 > 0.0) xi *= std::sqrt(old2 / new2);
    }
  }
  const Vec3 vt_mid = vrel_mid - dot(vrel_mid, n) * n;
  const Vec3 vt = vrel - vn * n;
  xi += vt_mid * dt;

  const double ct = c.ct_over_cn * cn;
  Vec3 ft = c.kt * xi + ct * vt;
  // No friction without a compressive load: the Coulomb bound uses max(f_n, 0).
  const double fmax = c.mu * std::max(fn, 0.0);
  const double ft2 = norm2(ft);
  bool sliding = false;
  if (ft2 > fmax * fmax) {
    const double ftn = std::sqrt(ft2);
    ft *= (ftn > 0.0 ? fmax / ftn : 0.0);
    // Truncate the spring so spring plus dashpot sit exactly at the limit.
    xi = (c.kt > 0.0) ? (ft - ct * vt) / c.kt : Vec3{};
    sliding = true;
  }
  if (update_spring) spring = xi;
  return ContactForce{ft - fn * n, ft, fn, sliding};
}

/// The series behind the contact corrections (damping_calibration and the
/// events) are expansions in τ = sqrt(k_n/m*) dt; beyond this τ (dt above
/// about t_c/6, against t_c/50 by default) they are not used and the contact
/// runs the plain scheme.
constexpr double kCorrectionMaxTau = 0.5;

/// C_n scaled so that velocity Verlet with the predicted-velocity dashpot
/// gives the restitution e itself: the step map of a persistent contact has a
/// complex eigenvalue λ = exp(s dt), and matching arg(s) to that of the exact
/// -ζ + i sqrt(1 - ζ²) gives, to O(τ⁴) with τ = sqrt(k_n/m*) dt,
///   C_num / C_n = exp(τ² (k2 + k3 τ)),  k2 = (20ζ² - 11)/24,  k3 = ζ(4ζ² - 3)/4
/// (series of the 3×3 map of docs/physics.md; the exponential stays positive
/// at any dt, where the polynomial 1 + k2 τ² + k3 τ³ does not). -0.11% at
/// e = 0.1 and -0.18% at e = 0.5 for dt = t_c/50; 1 above kCorrectionMaxTau.
inline double damping_calibration(double zeta, double tau) {
  if (!(tau <= kCorrectionMaxTau)) return 1.0;
  const double k2 = (20.0 * zeta * zeta - 11.0) / 24.0;
  const double k3 = zeta * (4.0 * zeta * zeta - 3.0) / 4.0;
  return std::exp(tau * tau * (k2 + k3 * tau));
}

/// C_n [kg/s] of a contact of reduced mass m*: 2 ζ sqrt(k_n m*), times the
/// calibration at step dt when `calibrated` (the contact corrections), so the
/// discrete scheme keeps the restitution e.
inline double contact_damping(const LawConstants& c, double zeta, double mstar, double dt, bool calibrated) {
  const double cn = c.two_zeta_sqrt_kn * std::sqrt(mstar);
  if (!calibrated || !(dt > 0.0)) return cn;
  return cn * damping_calibration(zeta, std::sqrt(c.kn / mstar) * dt);
}

/// Per-contact constants of the contact events, from the contact's reduced
/// mass (computed only when an event happens).
struct EventConstants {
  double mstar = 0;  ///< reduced mass m* [kg]
  double omega = 0;  ///< sqrt(k_n/m*) [1/s]
  double tau = 0;    ///< ω dt
  double cn = 0;     ///< the contact's calibrated C_num [kg/s]
  double zeta = 0;   ///< damping ratio of the calibrated C_n: C_num / (2 sqrt(m* k_n))
  /// From 1/m* (im_i + im_j, or 1/m for a wall), the contact's C_num and dt.
  static EventConstants make(const LawConstants& c, double inv_mstar, double cn, double dt) {
    EventConstants e;
    e.cn = cn;
    e.mstar = 1.0 / inv_mstar;
    e.omega = std::sqrt(c.kn * inv_mstar);
    e.tau = e.omega * dt;
    e.zeta = cn / (2.0 * std::sqrt(e.mstar * c.kn));
    return e;
  }
};

/// The first step of a sphere contact (open at the last evaluation, δ > 0
/// now). Velocity Verlet misses the dashpot's jump at the touch and puts the
/// contact's impulse at the step's end; instead, the normal velocity is set to
/// that of the exact isolated contact at the overlap just sampled. From a touch
/// at approach speed u, to third order in p = ω δ / u (Taylor series of the
/// linear spring-dashpot trajectory, inverted for time; undamped it is
/// sqrt(1 - p²)):  u_n(δ) = -u g,  g = 1 - 2ζp - p²/2 - (2ζ/3)p³.
/// Setting the velocity at the sampled overlap rather than the sampled time
/// puts the state on the exact trajectory (a shift in time does not change e).
/// Guard: only while the drift closes the contact and the other forces'
/// change of the normal velocity over half a step, |u_pred - u_half|, is at
/// most half of it; otherwise the ordinary step is kept. Returns false when
/// the guard fails; else sets `vn_dashpot`, the velocity the dashpot is fed
/// this step, and `momentum`, the contact's impulse over the step
/// P_on = m* u (1 - g) (the closing kick then adds P_on - h f_n, see
/// contact_start_impulse).
[[gnu::always_inline]] inline bool contact_start(const EventConstants& ev, double overlap, double vn_half,
                                                 double vn_pred, double& vn_dashpot, double& momentum) {
  if (!(ev.tau <= kCorrectionMaxTau)) return false;
  if (!(vn_half < 0.0) || std::abs(vn_pred - vn_half) > 0.5 * std::abs(vn_half)) return false;
  const double u = -vn_half;
  const double p = std::min(ev.omega * overlap / u, ev.tau);
  const double g = 1.0 - p * (2.0 * ev.zeta + p * (0.5 + p * (2.0 / 3.0) * ev.zeta));
  if (!(g >= 0.0)) return false;  // beyond the series (e below ~0.01 at τ near 0.5)
  momentum = ev.mstar * u * (1.0 - g);
  vn_dashpot = vn_pred + momentum / ev.mstar;
  return true;
}

/// Event impulse (repulsive > 0, along the normal) of a contact's first step:
/// the closing kick applies h f_n; the contact's impulse is P_on.
[[gnu::always_inline]] inline double contact_start_impulse(double momentum, double fn_new, double h) {
  return momentum - h * fn_new;
}

/// Event impulse (repulsive > 0) of the step in which a sphere contact ends
/// (touching at the last evaluation, δ <= 0 now). This step's opening kick
/// applied h f_old of the contact as if it lasted all of the step; instead the
/// contact gives the exact isolated contact's impulse from the last sample to
/// the crossing, m* (w - s), with s the full-step separation speed at the last
/// sample and w the crossing speed, to third order in q = ω δ_old / s (the
/// start's series run backwards; undamped sqrt(1 + q²)):
///   w = s G,  G = 1 - 2ζq + q²/2 + (ζ/3)q³.
/// s = 2 u(t+dt/2) - u_pred, and f_old = k_n δ_old - C_num s is rebuilt from
/// the state (a function of the checkpoint alone, so a restart rebuilds it
/// bit for bit). Guard: s > 0 and the other forces change the normal
/// velocity by at most s/2 over half a step; else 0 (the ordinary step).
///   overlap_old  δ at the last evaluation (> 0); vn_half, vn_pred  normal
///   components of the half-step and predicted relative velocities (> 0
///   separating); h = dt/2.
[[gnu::always_inline]] inline double contact_end_impulse(const LawConstants& c, const EventConstants& ev,
                                                         double overlap_old, double vn_half, double vn_pred,
                                                         double h) {
  const double s = 2.0 * vn_half - vn_pred;
  if (!(ev.tau <= kCorrectionMaxTau) || !(s > 0.0)) return 0.0;
  const double f_old = c.kn * overlap_old - ev.cn * s;
  const double a_ext = (vn_pred - vn_half) / h - f_old / ev.mstar;
  if (h * std::abs(a_ext) > 0.5 * s) return 0.0;
  const double q = std::min(ev.omega * overlap_old / s, ev.tau);
  const double w = s * (1.0 + q * (-2.0 * ev.zeta + q * (0.5 + q * ev.zeta / 3.0)));
  return ev.mstar * (w - s) - h * f_old;
}

}  // namespace jamlab::core
