#include <omp.h>

#include <algorithm>
#include <cmath>

#include "core/narrow_phase.hpp"
#include "core/rigid_body.hpp"
#include "core/sphere_contacts.hpp"

namespace jamlab::core {

using namespace kernel;

bool ForceKernel::open_pair_proven_apart(const GrainState& s, std::size_t p, const Vec3& d, double dt,
                                         NarrowPhaseCounters& counters) {
  const std::uint32_t a = pairs.i[p], b = pairs.j[p];
  // Since the last proof the gap along the separating axis can have shrunk by
  // at most the relative drift plus each body's support change under
  // rotation (bounding radius × angle turned; the spin rate of a free body
  // stays within I_max/I_min of its value at the step's end). The 1.25
  // margin covers rounding. While the bound stays positive: a few flops.
  double& gap = pairs.gap[p];
  gap -= 1.25 * dt *
         (norm(s.velocity[a]) + norm(s.velocity[b]) + s.radius[a] * spin_bound_[a] * norm(s.angular_velocity[a]) +
          s.radius[b] * spin_bound_[b] * norm(s.angular_velocity[b]));
  if (gap > 0.0) {
    ++counters.separated;
    return true;
  }
  gap = 0.0;
  // Else: does last step's separating axis still separate them (one
  // support-function evaluation per body)?
  ContactWarmStart& warm = pairs.warm[p];
  const Vec3 axis = warm.normal;
  warm = ContactWarmStart{};
  if (!(norm2(axis) > 0.5)) return false;
  auto h = [&](std::uint32_t k, const Vec3& n) {
    if (!shaped_[k]) return s.radius[k];
    const Vec3& ax = s.semi_axes[k];
    return support(Superellipsoid{ax.x, ax.y, ax.z, s.exponent[k]}, rotate_inverse(s.orientation[k], n)).h;
  };
  const double phi = h(a, axis) + h(b, -axis) - dot(axis, d);
  if (!(phi < 0.0)) return false;
  ++counters.separated;
  gap = -phi * (1.0 - 1e-9);  // a hair less, for rounding in h and d
  warm.normal = axis;         // keep proving it (valid stays 0: not a contact warm start)
  return true;
}

ForceKernel::PairResult ForceKernel::evaluate_shaped_pair(const GrainState& s, const VelocityPredictor& pred,
                                                         double dt, bool update, std::size_t p,
                                                         NarrowPhaseCounters& counters) {
  PairResult r;
  const std::uint32_t a = pairs.i[p], b = pairs.j[p];
  const Vec3 d = min_image(s.position[b] - s.position[a]);
  const Vec3 xa = s.position[a];
  const Vec3 xb = xa + d;  // b's image next to a
  const double sum = s.radius[a] + s.radius[b];
  ContactGeometry g;
  g.status = ContactStatus::Separated;  // unless the narrow phase says otherwise
  if (!(norm2(d) < sum * sum)) {
    pairs.gap[p] = 0.0;  // bounding spheres apart: open, and no gap bound is tracked
  } else if (!(pairs.flags[p] & kTouching) && open_pair_proven_apart(s, p, d, dt, counters)) {
    // An open pair shown to be still apart. Both proofs only ever conclude
    // "apart", which is exact whichever axis or bound proves it: scratch, not state.
  } else {
    // The narrow phase. A warm start only for a contact that touched in the
    // last evaluation: a new contact gets the cold start (open_pair_proven_apart
    // cleared its warm start), so its answer never depends on whether the pair
    // was listed (and searched) while it was still open.
    pairs.gap[p] = 0.0;  // a gap bound only lives from one proof to the next step
    ContactWarmStart& warm = pairs.warm[p];
    ContactWarmStart trial = warm;
    // oriented_: the grains' shapes at this step's orientations (shaped_pairs fills them).
    if (shaped_[a] && shaped_[b]) {
      g = collide(oriented_[a], xa, oriented_[b], xb, trial, counters);
    } else if (shaped_[a]) {
      g = collide_sphere(oriented_[a], xa, xb, s.radius[b], trial, counters);
    } else {
      // b is the shaped one: its normal points from b to a.
      g = collide_sphere(oriented_[b], xb, xa, s.radius[a], trial, counters);
      g.normal = -g.normal;
      trial.normal = -trial.normal;
    }
    if (g.status == ContactStatus::Failed) {
      note_failure({a, static_cast<std::int64_t>(b), 0});
      g.touching = false;
      r.failed = true;
    }
    // A touching contact keeps its warm start; an open one its separating
    // axis (flagged invalid). In a pure evaluation nothing is kept.
    if (update) {
      if (g.touching) {
        warm = trial;
      } else {
        warm = ContactWarmStart{};
        if (g.status == ContactStatus::Separated) warm.normal = trial.normal;
      }
    }
  }
  if (!g.touching) {
    if (pairs.flags[p]) {
      pairs.spring[p] = Vec3{};
      pairs.force[p] = Vec3{};
      pairs.moment[p] = Vec3{};
      pairs.torque_i[p] = Vec3{};
      pairs.torque_j[p] = Vec3{};
      pairs.flags[p] = 0;
      pairs.overlap[p] = 0.0;
      pairs.warm[p] = ContactWarmStart{};
    }
    return r;
  }
  const Vec3 nrm = g.normal;
  const double delta = g.depth;
  const Vec3 ra = g.point - xa, rb = g.point - xb;  // lever arms to the contact point
  const Vec3 vrel_mid = (s.velocity[b] + cross(s.angular_velocity[b], rb)) -
                        (s.velocity[a] + cross(s.angular_velocity[a], ra));
  const Vec3 vrel = (pred.v(b) + cross(pred.w(b), rb)) - (pred.v(a) + cross(pred.w(a), ra));
  const ContactForce cf = evaluate_contact(law_, nrm, delta, vrel_mid, vrel, pairs.damping[p], dt,
                                           pairs.spring[p], update);
  r.touching = true;
  r.force = cf.force;
  r.overlap = delta;
  pairs.force[p] = cf.force;
  pairs.torque_i[p] = cross(ra, cf.force);
  pairs.torque_j[p] = cross(rb, -cf.force);
  pairs.normal[p] = nrm;
  pairs.overlap[p] = delta;
  pairs.flags[p] = static_cast<std::uint8_t>(kTouching | (cf.sliding ? kSliding : 0));
  return r;
}

void ForceKernel::note_failure(const NarrowPhaseFailure& f) {
  // Rare by contract; a critical section keeps the list well formed. Its
  // order may vary with threads, so callers sort it before storing it.
#pragma omp critical(jamlab_narrow_failures)
  {
    if (failures_.size() < 64) failures_.push_back(f);
  }
}

double ForceKernel::shaped_wall_forces(const GrainState& s, const Vec3& v_eval, const Vec3& w_eval, double dt,
                                       bool update, std::size_t k, Vec3& f, Vec3& tq,
                                       NarrowPhaseCounters& counters) {
  const std::size_t n = s.size();
  const std::size_t nw = scene_.walls.size();
  const Vec3 x = s.position[k];
  const Vec3& ax = s.semi_axes[k];
  const PlacedSuperellipsoid body{Superellipsoid{ax.x, ax.y, ax.z, s.exponent[k]}, x, s.orientation[k]};
  const double rb = s.radius[k];
  double worst = 0.0;
  for (std::size_t w = 0; w < nw; ++w) {
    const Wall& wall = scene_.walls[w];
    const std::size_t slot = w * n + k;
    ContactGeometry g;
    g.status = ContactStatus::Separated;  // unless the narrow phase says otherwise
    if (wall.kind == Wall::Kind::Plane) {
      if (dot(x - wall.point, wall.normal) < rb) g = collide_plane(body, wall.point, wall.normal, counters);
    } else {
      const double dx = x.x - wall.point.x, dy = x.y - wall.point.y;
      const double inner = wall.radius - rb;
      if (!(inner > 0.0 && dx * dx + dy * dy <= inner * inner)) {
        ContactWarmStart& warm = walls.warm[slot];
        if (!(walls.flags[slot] & kTouching)) warm = ContactWarmStart{};
        ContactWarmStart trial = warm;
        g = collide_cylinder_inside(body, wall.point.x, wall.point.y, wall.radius, trial, counters);
        if (update) warm = g.touching ? trial : ContactWarmStart{};
      }
    }
    if (g.status == ContactStatus::Failed) {
      note_failure({k, -1, w});
      g.touching = false;
    }
    if (!g.touching) {
      if (walls.flags[slot]) walls.open(slot);
      continue;
    }
    const double delta = g.depth;
    worst = std::max(worst, delta);
    const Vec3 nrm = g.normal;  // grain to wall
    const Vec3 r = g.point - x;
    // Wall at rest: velocity of the wall relative to the grain's contact point.
    const Vec3 vrel_mid = -(s.velocity[k] + cross(s.angular_velocity[k], r));
    const Vec3 vrel = -(v_eval + cross(w_eval, r));
    const ContactForce cf = evaluate_contact(wall_law_, nrm, delta, vrel_mid, vrel, wall_damping_[k], dt,
                                             walls.spring[slot], update);
    f += cf.force;
    tq += cross(r, cf.force);
    walls.force[slot] = cf.force;
    walls.overlap[slot] = delta;
    walls.normal[slot] = nrm;
    walls.flags[slot] = static_cast<std::uint8_t>(kTouching | (cf.sliding ? kSliding : 0));
  }
  return worst;
}

double ForceKernel::shaped_pairs(GrainState& s, const VelocityPredictor& pred, double dt, bool update, bool par,
                                 std::int64_t& touching_out) {
  // Pairs with a shaped member go through the narrow phase; sphere pairs keep
  // the analytic kernel and write their torques per member like the shaped pairs do.
  // With the active set (a step's evaluation only) the pass visits the live
  // pairs, and a pair of two frozen grains is evaluated at rest, as
  // sphere_passes_active does: no spring or warm-start update, so it repeats
  // bit for bit and is marked kSettled.
  const bool active = active_set() && update;
  const std::size_t np = active ? live_pairs_.size() : pairs.size();
  const std::uint32_t* const live = active ? live_pairs_.data() : nullptr;
  const std::size_t n = s.size();
  // The grains a pass reads oriented: all, or (active) the gathered ones,
  // which include both members of every live pair.
  const std::size_t no = active ? gathered_.size() : n;
  const std::uint32_t* const olist = active ? gathered_.data() : nullptr;
  const std::uint8_t* const fz = active ? frozen.data() : nullptr;
  const int nt = par ? omp_get_max_threads() : 1;
  thread_counters_.assign(static_cast<std::size_t>(nt), NarrowPhaseCounters{});
  oriented_.resize(n);  // allocates only when the grain count grows
  double worst = 0.0;
  std::int64_t touching = 0;
  bool settled = false;
#pragma omp parallel if (par)
  {
    // Each grain's rotation (and m = 2 quadratic form) once per step, not
    // once per contact: a grain has about five.
#pragma omp for schedule(static)
    for (std::size_t e = 0; e < no; ++e) {
      const std::size_t k = olist != nullptr ? olist[e] : e;
      if (!shaped_[k]) continue;
      const Vec3& ax = s.semi_axes[k];
      oriented_[k] = orient(Superellipsoid{ax.x, ax.y, ax.z, s.exponent[k]}, s.orientation[k]);
    }
    const SpherePairView v = sphere_pair_view(s, pred.v_eval, pred.w_eval, pred.im, dt, update);
    SpherePairView at_rest = v;
    at_rest.update = false;
    at_rest.corrections = false;
    NarrowPhaseCounters& counters = thread_counters_[static_cast<std::size_t>(omp_get_thread_num())];
#pragma omp for schedule(static) reduction(max : worst) reduction(+ : touching) reduction(|| : settled)
    for (std::size_t e = 0; e < np; ++e) {
      const std::size_t p = live != nullptr ? live[e] : e;
      const std::uint32_t a = pairs.i[p], b = pairs.j[p];
      bool rest = fz != nullptr && fz[a] && fz[b];
      double delta = 0.0;
      bool touches = false;
      if (shaped_[a] | shaped_[b]) {
        const PairResult r = evaluate_shaped_pair(s, pred, dt, update && !rest, p, counters);
        touches = r.touching;
        delta = r.overlap;
        // A failed answer opened the pair (as in full dynamics) but is no
        // state to repeat: it stays live and is evaluated again next step.
        if (r.failed) rest = false;
      } else if (sphere_pair<false>(rest ? at_rest : v, p, delta)) {
        touches = true;
        pairs.torque_i[p] = (s.radius[a] - 0.5 * delta) * pairs.moment[p];
        pairs.torque_j[p] = (s.radius[b] - 0.5 * delta) * pairs.moment[p];
      } else if (!(pairs.torque_i[p] == Vec3{}) || !(pairs.torque_j[p] == Vec3{})) {
        pairs.torque_i[p] = Vec3{};
        pairs.torque_j[p] = Vec3{};
      }
      if (rest) {
        pairs.flags[p] |= kSettled;
        settled = true;
      }
      if (!touches) continue;
      ++touching;
      worst = std::max(worst, delta);
    }
  }
  if (settled) active_stale_ = true;  // the settled pairs leave the lists
  touching_out = touching;
  return worst;
}

double ForceKernel::shaped_gather(GrainState& s, const VelocityPredictor& pred, double dt, bool update, bool par) {
  // With the active set (a step's evaluation): the gathered grains only, a
  // frozen one's walls at rest (as its pairs).
  const bool active = active_set() && update;
  const std::size_t n = active ? gathered_.size() : s.size();
  const std::uint32_t* const list = active ? gathered_.data() : nullptr;
  const std::uint8_t* const fz = active ? frozen.data() : nullptr;
  const Vec3* const ve = pred.v_eval;
  const Vec3* const we = pred.w_eval;
  Vec3* const force = s.force.data();
  Vec3* const torque = s.torque.data();
  double worst = 0.0;
#pragma omp parallel if (par)
  {
    const SphereGrainView v = sphere_grain_view(s, ve, we, corrections_ ? pred.im : nullptr, dt, update);
    SphereGrainView at_rest = v;
    at_rest.update = false;
    at_rest.corrections = false;
    const Vec3* const pf = pairs.force.data();
    const std::uint8_t* const pfl = pairs.flags.data();
    const Vec3* const ti = pairs.torque_i.data();
    const Vec3* const tj = pairs.torque_j.data();
    NarrowPhaseCounters& c = thread_counters_[static_cast<std::size_t>(omp_get_thread_num())];
#pragma omp for schedule(static) reduction(max : worst)
    for (std::size_t e = 0; e < n; ++e) {
      const std::size_t k = list != nullptr ? list[e] : e;
      const bool rest = fz != nullptr && fz[k];
      const Vec3 vk = ve[k], wk = we[k];
      GrainSum g;
      if (shaped_[k]) {
        g.f = grain_weight(v, k);
        if (v.eta > 0.0) {
          g.f += drag_force(s.orientation[k], drag_[k], vk);
          g.tq += drag_torque(s.orientation[k], drag_[k], wk);
        }
      } else {
        g = sphere_body_forces(rest ? at_rest : v, k, vk, wk);
      }
      // Ascending pair index, open pairs skipped (see sphere_pair_sums).
      for (std::uint32_t e2 = pairs.j_start[k]; e2 < pairs.j_start[k + 1]; ++e2) {
        const std::uint32_t p = pairs.j_pair[e2];
        if (!(pfl[p] & kTouching)) continue;
        g.f -= pf[p];
        g.tq += tj[p];
      }
      for (std::uint32_t p = pairs.i_start[k]; p < pairs.i_start[k + 1]; ++p) {
        if (!(pfl[p] & kTouching)) continue;
        g.f += pf[p];
        g.tq += ti[p];
      }
      if (shaped_[k]) {
        Vec3 f = g.f, tq = g.tq;
        worst = std::max(worst, shaped_wall_forces(s, vk, wk, dt, update && !rest, k, f, tq, c));
        force[k] = f;
        torque[k] = tq;
      } else {
        force[k] = g.f;
        torque[k] = g.tq;
        worst = std::max(worst, sphere_wall_forces(rest ? at_rest : v, k));
      }
    }
  }
  return worst;
}

}  // namespace jamlab::core
