#include "core/sphere_contacts.hpp"

namespace jamlab::core {

namespace kernel {

void sphere_wall_contact(const SphereGrainView& v, std::size_t k, std::size_t slot, double delta, double nx,
                         double ny, double nz) {
  const Vec3 nrm{nx, ny, nz};
  const Vec3 vk = v.ve[k], wk = v.we[k];
  const bool was_touching = v.wflags[slot] & kTouching;
  if (delta <= 0.0) {
    if (v.corrections && was_touching && !v.law.clip_tensile) {
      const EventConstants ev = EventConstants::make(v.law, v.im[k], v.wall_damping[k], v.dt);
      const double j = contact_end_impulse(v.law, ev, v.woverlap[slot], -dot(v.vel[k], nrm), -dot(vk, nrm), v.h);
      if (j != 0.0) push_impulse(*v.impulses, k, -1, -j * nrm);
    }
    // The contact has opened: drop its history (WallContacts::open).
    v.wspring[slot] = Vec3{};
    v.wflags[slot] = 0;
    v.woverlap[slot] = 0.0;
    if (v.wwarm != nullptr) v.wwarm[slot] = ContactWarmStart{};
    return;
  }
  const double lever = v.radius[k] - 0.5 * delta;
  // Wall at rest: velocity of the wall relative to the grain's contact point.
  const Vec3 vrel_mid = -(v.vel[k] + lever * cross(v.omg[k], nrm));
  const Vec3 vrel = -(vk + lever * cross(wk, nrm));
  double vn_start = 0.0, p_start = 0.0;
  const bool start = v.corrections && !was_touching &&
                     contact_start(EventConstants::make(v.law, v.im[k], v.wall_damping[k], v.dt), delta,
                                   dot(vrel_mid, nrm), dot(vrel, nrm), vn_start, p_start);
  const ContactForce cf = evaluate_contact(v.law, nrm, delta, vrel_mid, vrel, v.wall_damping[k], v.dt,
                                           v.wspring[slot], v.update, start, vn_start);
  if (start) push_impulse(*v.impulses, k, -1, -contact_start_impulse(p_start, cf.normal, v.h) * nrm);
  v.gforce[k] += cf.force;
  v.gtorque[k] += lever * cross(nrm, cf.tangential);
  v.wforce[slot] = cf.force;
  v.woverlap[slot] = delta;
  v.wnormal[slot] = nrm;
  v.wflags[slot] = static_cast<std::uint8_t>(kTouching | (cf.sliding ? kSliding : 0));
}

}  // namespace kernel

using namespace kernel;

SpherePairView ForceKernel::sphere_pair_view(GrainState& s, const Vec3* ve, const Vec3* we, const double* im,
                                             double dt, bool update) {
  SpherePairView v;
  v.i = pairs.i.data();
  v.j = pairs.j.data();
  v.pos = s.position.data();
  v.radius = s.radius.data();
  v.vel = s.velocity.data();
  v.omg = s.angular_velocity.data();
  v.ve = ve;
  v.we = we;
  v.im = im;
  v.spring = pairs.spring.data();
  v.damping = pairs.damping.data();
  v.force = pairs.force.data();
  v.moment = pairs.moment.data();
  v.overlap = pairs.overlap.data();
  v.flags = pairs.flags.data();
  v.law = law_;
  v.lx = lx_;
  v.ly = ly_;
  v.dt = dt;
  v.h = 0.5 * dt;
  v.update = update;
  v.corrections = corrections_;
  v.impulses = &pair_impulses_;
  v.gforce = s.force.data();
  v.gtorque = s.torque.data();
  return v;
}

SphereGrainView ForceKernel::sphere_grain_view(GrainState& s, const Vec3* ve, const Vec3* we, const double* im,
                                               double dt, bool update) {
  SphereGrainView v;
  v.pos = s.position.data();
  v.vel = s.velocity.data();
  v.omg = s.angular_velocity.data();
  v.ve = ve;
  v.we = we;
  v.gforce = s.force.data();
  v.gtorque = s.torque.data();
  v.radius = s.radius.data();
  v.mass = s.mass.data();
  v.density = s.density.data();
  v.im = im;
  v.wall_damping = wall_damping_.data();
  v.wall = scene_.walls.data();
  v.nw = scene_.walls.size();
  v.n = walls.n;
  v.wspring = walls.spring.data();
  v.wforce = walls.force.data();
  v.wnormal = walls.normal.data();
  v.woverlap = walls.overlap.data();
  v.wflags = walls.flags.data();
  v.wwarm = walls.warm.empty() ? nullptr : walls.warm.data();
  v.law = wall_law_;
  v.gravity = scene_.gravity;
  v.rho_f = scene_.fluid.density;
  v.eta = scene_.fluid.viscosity;
  v.dt = dt;
  v.h = 0.5 * dt;
  v.update = update;
  v.corrections = corrections_;
  v.impulses = &wall_impulses_;
  return v;
}

void ForceKernel::apply_impulses(GrainState& s, const double* im) const {
  Vec3* const vel = s.velocity.data();
  for (const auto* lists : {&pair_impulses_, &wall_impulses_})
    for (const auto& list : *lists)
      for (const ContactImpulse& c : list) {
        vel[c.a] += im[c.a] * c.on_a;
        if (c.b >= 0) vel[static_cast<std::size_t>(c.b)] -= im[static_cast<std::size_t>(c.b)] * c.on_a;
      }
}

double ForceKernel::sphere_scatter(GrainState& s, const VelocityPredictor& pred, double dt, bool update,
                                   bool track) {
  const std::size_t n = s.size(), np = pairs.size();
  const Vec3* const ve = pred.v_eval;
  const Vec3* const we = pred.w_eval;
  Vec3* const force = s.force.data();
  Vec3* const torque = s.torque.data();
  double worst = 0.0;
  const SphereGrainView gv = sphere_grain_view(s, ve, we, corrections_ ? pred.im : nullptr, dt, update);
  for (std::size_t k = 0; k < n; ++k) {
    const GrainSum g = sphere_body_forces(gv, k, ve[k], we[k]);
    force[k] = g.f;
    torque[k] = g.tq;
  }
  const SpherePairView v = sphere_pair_view(s, ve, we, pred.im, dt, update);
  double closing = 0.0;
  auto pair_pass = [&](auto with_closing) {
    for (std::size_t p = 0; p < np; ++p) {
      double delta = 0.0;
      if (!sphere_pair<true, decltype(with_closing)::value>(v, p, delta, closing)) continue;
      worst = std::max(worst, delta);
    }
  };
  if (track) pair_pass(std::true_type{});
  else pair_pass(std::false_type{});
  for (std::size_t k = 0; k < n; ++k) worst = std::max(worst, sphere_wall_forces(gv, k));
  if (track)
    for (std::size_t k = 0; k < n; ++k) walls_closing_speed(gv.wall, gv.nw, gv.pos[k], gv.vel[k], gv.radius[k], closing);
  closing_ = closing;
  return worst;
}

double ForceKernel::sphere_passes(GrainState& s, const VelocityPredictor& pred, double dt, bool update, bool par,
                                  bool track) {
  const std::size_t np = pairs.size(), n = s.size();
  const Vec3* const ve = pred.v_eval;
  const Vec3* const we = pred.w_eval;
  Vec3* const force = s.force.data();
  Vec3* const torque = s.torque.data();
  ThreadPartial* const part = partials(par);
  int team = 1;
  // One parallel region for both passes (each region start wakes the
  // threads). Each thread keeps its own maximum and count; maxima and
  // integer sums are exact in any order, so the combined values, and the
  // sparse choice every thread makes from them, are the same for any
  // thread count.
#pragma omp parallel if (par)
  {
    const int t = omp_get_thread_num();
    if (t == 0) team = omp_get_num_threads();
    const SpherePairView v = sphere_pair_view(s, ve, we, pred.im, dt, update);
    double worst = 0.0, closing = 0.0;
    std::int64_t touching = 0;
    if (track) {
#pragma omp for schedule(static) nowait
      for (std::size_t p = 0; p < np; ++p) {
        double delta = 0.0;
        if (!sphere_pair<false, true>(v, p, delta, closing)) continue;
        ++touching;
        worst = std::max(worst, delta);
      }
    } else {
#pragma omp for schedule(static) nowait
      for (std::size_t p = 0; p < np; ++p) {
        double delta = 0.0;
        if (!sphere_pair<false>(v, p, delta)) continue;
        ++touching;
        worst = std::max(worst, delta);
      }
    }
    part[t].pair_worst = worst;
    part[t].touching = touching;
    // Every pair's slots are written before any grain sums them.
#pragma omp barrier
    const bool sparse = sparse_gather(part, np);
    const SphereGrainView g = sphere_grain_view(s, ve, we, corrections_ ? pred.im : nullptr, dt, update);
    double grain_worst = 0.0;
#pragma omp for schedule(static) nowait
    for (std::size_t k = 0; k < n; ++k) {
      const Vec3 vk = ve[k], wk = we[k];
      GrainSum sum = sphere_body_forces(g, k, vk, wk);
      sum = sparse ? sphere_pair_sums<true>(pairs, k, g.radius[k], sum)
                   : sphere_pair_sums<false>(pairs, k, g.radius[k], sum);
      force[k] = sum.f;
      torque[k] = sum.tq;
      grain_worst = std::max(grain_worst, sphere_wall_forces(g, k));
      if (track) walls_closing_speed(g.wall, g.nw, g.pos[k], g.vel[k], g.radius[k], closing);
    }
    part[t].grain_worst = grain_worst;
    part[t].closing = closing;
  }
  double worst = 0.0, closing = 0.0;
  for (int u = 0; u < team; ++u) {
    worst = std::max({worst, part[u].pair_worst, part[u].grain_worst});
    closing = std::max(closing, part[u].closing);  // maxima: exact in any order
  }
  closing_ = closing;
  return worst;
}

}  // namespace jamlab::core
