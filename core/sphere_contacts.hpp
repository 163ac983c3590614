#pragma once
/// \file sphere_contacts.hpp
/// The sphere contact kernels of ForceKernel, inline (internal to core):
/// one sphere pair, a sphere's body forces, its wall contacts and its pair
/// sums. Shared by the sphere passes (sphere_contacts.cpp) and the sphere
/// members of scenes with non-spherical grains (shaped_contacts.cpp).
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/closing_speed.hpp"
#include "core/contact_law.hpp"
#include "core/force_kernel.hpp"

namespace jamlab::core::kernel {

inline constexpr double kPi = 3.14159265358979323846;

/// Record a contact-event impulse in the calling thread's list.
inline void push_impulse(std::vector<std::vector<ContactImpulse>>& lists, std::size_t a, std::int64_t b, const Vec3& on_a) {
  lists[static_cast<std::size_t>(omp_get_thread_num())].push_back(
      ContactImpulse{static_cast<std::uint32_t>(a), b, on_a});
}

/// One sphere–sphere pair of the list: its force, moment, overlap and flags
/// into its own slots (an open pair's slots to exact +0.0 once). Returns true
/// when the pair touches, with its overlap in `delta_out`. With kScatter (one
/// thread, pairs in ascending order), the pair's force and torques are added
/// to its grains' running sums right away instead of its moment being
/// stored for the per-grain gather: each grain then receives its pairs in
/// ascending pair index, the gather's order, with the gather's arithmetic.
/// With kClosing, the pair's closing speed at the half-step velocities
/// (pair_closing_speed, when |d| < r_a + r_b as the engine's scan decides
/// it) raises `closing`.
template <bool kScatter, bool kClosing>
[[gnu::always_inline]] inline bool sphere_pair(const SpherePairView& v, std::size_t p, double& delta_out,
                                               double& closing) {
  const std::uint32_t a = v.i[p], b = v.j[p];
  const Vec3 d = minimum_image(v.pos[b] - v.pos[a], v.lx, v.ly);
  const double ra = v.radius[a], rb = v.radius[b];
  const double dist2 = norm2(d);
  const double sum = ra + rb;
  const std::uint8_t flags = v.flags[p];
  const bool was_touching = flags & kTouching;
  if (dist2 >= sum * sum) {
    // The scan's test is sqrt(dist2) < sum, which can hold within a few
    // rounding errors of dist2 = sum²: decide those pairs its way.
    if (kClosing && dist2 < (1.0 + 1e-12) * (sum * sum)) {
      const double dist = std::sqrt(dist2);
      if (dist < sum) closing = std::max(closing, pair_closing_speed(d, dist, v.vel[b] - v.vel[a]));
    }
    // Open contact: reset its history once, then leave the slot untouched.
    // (An open contact has no history even in a pure evaluation.)
    if (flags) {
      if (v.corrections && was_touching && !v.law.clip_tensile) {
        const Vec3 nrm = d * (1.0 / std::sqrt(dist2));
        // Normal velocities only: for spheres ω × n has no normal part.
        const double vn_half = dot(v.vel[b] - v.vel[a], nrm);
        const double vn_pred = dot(v.ve[b] - v.ve[a], nrm);
        const EventConstants ev = EventConstants::make(v.law, v.im[a] + v.im[b], v.damping[p], v.dt);
        const double j = contact_end_impulse(v.law, ev, v.overlap[p], vn_half, vn_pred, v.h);
        if (j != 0.0) push_impulse(*v.impulses, a, b, -j * nrm);
      }
      v.spring[p] = Vec3{};
      v.force[p] = Vec3{};
      v.moment[p] = Vec3{};
      v.flags[p] = 0;
      v.overlap[p] = 0.0;
    }
    return false;
  }
  const double dist = std::sqrt(dist2);
  if (kClosing && dist < sum) closing = std::max(closing, pair_closing_speed(d, dist, v.vel[b] - v.vel[a]));
  const Vec3 nrm = d * (1.0 / dist);
  const double delta = sum - dist;
  // Lever arms from each centre to the contact point, half the overlap in.
  const double la = ra - 0.5 * delta, lb = rb - 0.5 * delta;
  const Vec3 vrel_mid = (v.vel[b] - v.vel[a]) - cross(lb * v.omg[b] + la * v.omg[a], nrm);
  const Vec3 vrel = (v.ve[b] - v.ve[a]) - cross(lb * v.we[b] + la * v.we[a], nrm);
  // A contact's first step: the dashpot is fed the exact isolated contact's
  // velocity at this overlap, and an impulse completes the step's momentum.
  double vn_start = 0.0, p_start = 0.0;
  const bool start = v.corrections && !was_touching &&
                     contact_start(EventConstants::make(v.law, v.im[a] + v.im[b], v.damping[p], v.dt), delta,
                                   dot(vrel_mid, nrm), dot(vrel, nrm), vn_start, p_start);
  const ContactForce cf = evaluate_contact(v.law, nrm, delta, vrel_mid, vrel, v.damping[p], v.dt, v.spring[p],
                                           v.update, start, vn_start);
  if (start) push_impulse(*v.impulses, a, b, -contact_start_impulse(p_start, cf.normal, v.h) * nrm);
  v.force[p] = cf.force;
  const Vec3 moment = cross(nrm, cf.tangential);
  if (kScatter) {
    // The gather's lever R - δ/2 from the stored overlap is this la / lb.
    v.gforce[a] += cf.force;
    v.gtorque[a] += la * moment;
    v.gforce[b] -= cf.force;
    v.gtorque[b] += lb * moment;
  } else {
    v.moment[p] = moment;
  }
  v.overlap[p] = delta;
  v.flags[p] = static_cast<std::uint8_t>(kTouching | (cf.sliding ? kSliding : 0));
  delta_out = delta;
  return true;
}

/// sphere_pair without the closing speed.
template <bool kScatter>
[[gnu::always_inline]] inline bool sphere_pair(const SpherePairView& v, std::size_t p, double& delta_out) {
  double unused = 0.0;
  return sphere_pair<kScatter, false>(v, p, delta_out, unused);
}

/// Gravity less buoyancy on grain k (any shape).
[[gnu::always_inline]] inline Vec3 grain_weight(const SphereGrainView& v, std::size_t k) {
  const double m = v.mass[k];
  return (v.rho_f > 0.0 ? m * (1.0 - v.rho_f / v.density[k]) : m) * v.gravity;
}

/// Gravity (less buoyancy) and, in a fluid, Stokes drag and torque of sphere
/// k at velocities vk, wk: the start of its sums.
[[gnu::always_inline]] inline GrainSum sphere_body_forces(const SphereGrainView& v, std::size_t k, const Vec3& vk,
                                                          const Vec3& wk) {
  GrainSum g;
  g.f = grain_weight(v, k);
  if (v.eta > 0.0) {
    const double r = v.radius[k];
    g.f -= (6.0 * kPi * v.eta * r) * vk;
    g.tq -= (8.0 * kPi * v.eta * r * r * r) * wk;
  }
  return g;
}

/// A wall contact of sphere k that touches (delta > 0) or has just opened
/// (delta <= 0, flags set), with unit normal (nx, ny, nz) from the grain
/// towards the wall: its force and torque added to the grain's running sums
/// in v.gforce / v.gtorque, or its history dropped. Out of line, and fed
/// scalars only: few grains touch a wall, and the per-grain loop stays in
/// registers (a Vec3 passed by reference or a sum passed by value would go
/// through the stack for every grain).
[[gnu::noinline]] void sphere_wall_contact(const SphereGrainView& v, std::size_t k, std::size_t slot, double delta,
                                           double nx, double ny, double nz);

/// The wall contacts of sphere k, added in scene order to its running sums
/// (v.gforce[k], v.gtorque[k]: body force and pairs so far). Returns the
/// largest wall overlap.
[[gnu::always_inline]] inline double sphere_wall_forces(const SphereGrainView& v, std::size_t k) {
  const double r = v.radius[k];
  const Vec3 x = v.pos[k];
  double worst = 0.0;
  for (std::size_t w = 0; w < v.nw; ++w) {
    const Wall& wall = v.wall[w];
    const std::size_t slot = w * v.n + k;
    const std::uint8_t flags = v.wflags[slot];
    if (wall.kind == Wall::Kind::Plane) {
      const double delta = r - dot(x - wall.point, wall.normal);
      if (delta <= 0.0 && !flags) continue;
      worst = std::max(worst, delta);
      sphere_wall_contact(v, k, slot, delta, -wall.normal.x, -wall.normal.y, -wall.normal.z);
      continue;
    }
    const double dx = x.x - wall.point.x, dy = x.y - wall.point.y;
    const double rho2 = dx * dx + dy * dy;
    const double inner = wall.radius - r;
    // Square-root-free rejection of grains clear of the cylinder. The same
    // test decides in every evaluation (a pure one after a restore too), so
    // the touching state never depends on which path ran; a contact that
    // has just ended only needs its normal for the end event.
    if (inner > 0.0 && rho2 <= inner * inner) {
      if (!flags) continue;
      Vec3 nrm;  // read only by the end event
      if (v.corrections && (flags & kTouching)) {
        const double rho = std::sqrt(rho2);
        nrm = rho > 0.0 ? Vec3{dx, dy, 0.0} * (1.0 / rho) : Vec3{1, 0, 0};
      }
      sphere_wall_contact(v, k, slot, 0.0, nrm.x, nrm.y, nrm.z);
      continue;
    }
    const double rho = std::sqrt(rho2);
    const double delta = rho + r - wall.radius;
    if (delta <= 0.0 && !flags) continue;
    worst = std::max(worst, delta);
    const Vec3 nrm = rho > 0.0 ? Vec3{dx, dy, 0.0} * (1.0 / rho) : Vec3{1, 0, 0};
    sphere_wall_contact(v, k, slot, delta, nrm.x, nrm.y, nrm.z);
  }
  return worst;
}

/// Add sphere k's pair contributions to its sums in ascending pair index:
/// the pairs where it is j (all with i < k), then its own run as i. With
/// kSkipOpen, pairs not touching are skipped; without, added as they are. An
/// open pair's slots hold exact +0.0 (force, moment, overlap), and a running
/// sum that starts from +0.0 (the body force; gravity's zero components are
/// normalised to +0.0) is unchanged bit for bit by adding ±0.0: both give
/// the same bits, which do not depend on which open pairs the Verlet list
/// holds. Skipping wins while few listed pairs touch (falling grains: the
/// branch predicts well), adding everything branch-free wins in a packing.
template <bool kSkipOpen>
[[gnu::always_inline]] inline GrainSum sphere_pair_sums(const PairList& pl, std::size_t k, double rk, GrainSum g) {
  const std::uint32_t* const j_pair = pl.j_pair.data();
  const Vec3* const pf = pl.force.data();
  const Vec3* const pm = pl.moment.data();
  const double* const pov = pl.overlap.data();
  const std::uint8_t* const pfl = pl.flags.data();
  Vec3 f = g.f, tq = g.tq;
  for (std::uint32_t e = pl.j_start[k], end = pl.j_start[k + 1]; e < end; ++e) {
    const std::uint32_t p = j_pair[e];
    if (kSkipOpen && !(pfl[p] & kTouching)) continue;
    // Lever arm R - δ/2, recomputed exactly as the pair kernel computes it.
    const double lever = rk - 0.5 * pov[p];
    f -= pf[p];
    tq += lever * pm[p];
  }
  for (std::uint32_t p = pl.i_start[k], end = pl.i_start[k + 1]; p < end; ++p) {
    if (kSkipOpen && !(pfl[p] & kTouching)) continue;
    const double lever = rk - 0.5 * pov[p];
    f += pf[p];
    tq += lever * pm[p];
  }
  g.f = f;
  g.tq = tq;
  return g;
}

}  // namespace jamlab::core::kernel
