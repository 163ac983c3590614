#pragma once
/// \file contact_law.hpp
/// The contact law of eq. 1 and 2 for one contact, shared by grain–grain and
/// grain–wall contacts. Inline, branch-light, no allocation: this is the hot loop.
#include <algorithm>
#include <cmath>

#include "core/vec3.hpp"

namespace jamlab::core {

/// Law constants derived once from `ContactLaw` (so the loop does no logs or exps).
struct LawConstants {
  double kn = 0;          ///< k_n [N/m]
  double kt = 0;          ///< k_t [N/m]
  double two_zeta_sqrt_kn = 0; ///< 2 ζ sqrt(k_n): C_n = this · sqrt(m*)
  double ct_over_cn = 0;  ///< C_t / C_n
  double mu = 0;          ///< Coulomb coefficient
  bool clip_tensile = false; ///< clip F_n at zero
};

/// Output of one contact evaluation.
struct ContactForce {
  Vec3 force;          ///< force on the first body (i) [N]
  Vec3 tangential;     ///< tangential part of `force` [N] (for torques)
  double normal = 0;   ///< normal force magnitude f_n (repulsive > 0) [N]
  bool sliding = false;///< at the Coulomb limit this step
};

/// Evaluate one contact.
///  n        unit normal from body i towards body j;
///  overlap  δ > 0 [m];
///  vrel_mid velocity of j relative to i at the contact point, half step (spring increment);
///  vrel     the same at the evaluation time (damping);
///  cn       normal damping C_n = 2 ζ sqrt(m* k_n) of this contact [kg/s] (precomputed
///           per pair, so the loop does no sqrt of the mass);
///  spring   the tangential history ξ_t, updated in place when `update_spring`.
/// Sign convention: f_n = k_n δ - C_n (v_rel·n) pushes i along -n; the tangential
/// force on i is +(k_t ξ_t + C_t v_t), dragging i along with j's relative motion.
[[gnu::always_inline]] inline ContactForce evaluate_contact(const LawConstants& c, const Vec3& n,
                                                            double overlap, const Vec3& vrel_mid,
                                                            const Vec3& vrel, double cn, double dt,
                                                            Vec3& spring, bool update_spring) {
  ContactForce out;
  const double vn = dot(vrel, n);
  double fn = c.kn * overlap - cn * vn;
  if (c.clip_tensile) fn = std::max(fn, 0.0);

  // Cundall–Strack spring: rotate the old spring into the current tangent plane
  // keeping its length, then add this step's tangential displacement.
  Vec3 xi = spring;
  const double old2 = norm2(xi);
  if (old2 > 0.0) {
    xi -= dot(xi, n) * n;
    const double new2 = norm2(xi);
    if (new2 > 0.0) xi *= std::sqrt(old2 / new2);
  }
  const Vec3 vt_mid = vrel_mid - dot(vrel_mid, n) * n;
  const Vec3 vt = vrel - vn * n;
  xi += vt_mid * dt;

  const double ct = c.ct_over_cn * cn;
  Vec3 ft = c.kt * xi + ct * vt;
  // No friction without a compressive load: the Coulomb bound uses max(f_n, 0).
  const double fmax = c.mu * std::max(fn, 0.0);
  const double ft2 = norm2(ft);
  if (ft2 > fmax * fmax) {
    const double ftn = std::sqrt(ft2);
    ft *= (ftn > 0.0 ? fmax / ftn : 0.0);
    // Truncate the spring so spring plus dashpot sit exactly at the limit.
    xi = (c.kt > 0.0) ? (ft - ct * vt) / c.kt : Vec3{};
    out.sliding = true;
  }
  if (update_spring) spring = xi;
  out.tangential = ft;
  out.normal = fn;
  out.force = ft - fn * n;
  return out;
}

}  // namespace jamlab::core
