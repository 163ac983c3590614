#include "core/force_kernel.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/narrow_phase.hpp"
#include "core/rigid_body.hpp"

namespace jamlab::core {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

Vec3 VelocityPredictor::tensor_step(std::size_t k) const {
  return angular_velocity_lab(q[k], h * trq[k], principal[k]);
}

ForceKernel::ForceKernel(const Scene& scene, double skin, double dt)
    : scene_(scene), law_(make_law_constants(scene.law)), skin_(skin), dt_(dt),
      zeta_(damping_ratio(scene.law.restitution)) {
  wall_law_ = law_;
  if (scene.law.wall_friction >= 0.0) wall_law_.mu = scene.law.wall_friction;
  if (scene.periodic.x) lx_ = scene.periodic.x_hi - scene.periodic.x_lo;
  if (scene.periodic.y) ly_ = scene.periodic.y_hi - scene.periodic.y_lo;
}

void ForceKernel::refresh_grain_constants(const GrainState& s) {
  const std::size_t n = s.size();
  wall_damping_.resize(n);
  rmin_ = n ? 1e300 : 1.0;
  for (std::size_t k = 0; k < n; ++k) {
    wall_damping_[k] = contact_damping(law_, zeta_, s.mass[k], dt_, scene_.integration.contact_corrections);
    rmin_ = std::min(rmin_, s.radius[k]);
  }
  shaped_.assign(n, 0);
  any_shaped_ = false;
  for (std::size_t k = 0; k < n; ++k) {
    if (s.spherical(k)) continue;
    shaped_[k] = 1;
    any_shaped_ = true;
    const Vec3& ax = s.semi_axes[k];
    rmin_ = std::min(rmin_, std::min(ax.x, std::min(ax.y, ax.z)));
  }
  spin_bound_.assign(n, 1.0);
  for (std::size_t k = 0; k < n; ++k) {
    if (!shaped_[k]) continue;
    const Vec3& I = s.principal_inertia[k];
    spin_bound_[k] = std::max({I.x, I.y, I.z}) / std::min({I.x, I.y, I.z});
  }
  drag_.clear();
  if (any_shaped_ && scene_.fluid.viscosity > 0.0) {
    // Spheroids (a = b, m = 2) get the exact Oberbeck/Perrin resistance; other
    // shapes the sphere of equal volume (docs/physics.md).
    drag_.resize(n);
    const double eta = scene_.fluid.viscosity;
    for (std::size_t k = 0; k < n; ++k) {
      if (!shaped_[k]) continue;
      const Vec3& ax = s.semi_axes[k];
      if (s.exponent[k] == 2.0 && ax.x == ax.y) {
        drag_[k] = spheroid_resistance(ax.x, ax.z, eta);
      } else {
        const double req = std::cbrt(volume(Superellipsoid{ax.x, ax.y, ax.z, s.exponent[k]}) * 3.0 / (4.0 * kPi));
        drag_[k] = equal_volume_sphere_resistance(req, req, eta);
      }
    }
  }
  if (any_shaped_) {
    const std::size_t w = scene_.walls.size();
    if (walls.warm.size() != w * walls.n) walls.warm.assign(w * walls.n, ContactWarmStart{});
  }
}

void ForceKernel::set_dt(double dt, const GrainState& s) {
  dt_ = dt;
  const bool cal = scene_.integration.contact_corrections;
  if (!cal) return;  // C_n does not depend on dt
  for (std::size_t k = 0; k < wall_damping_.size() && k < s.size(); ++k)
    wall_damping_[k] = contact_damping(law_, zeta_, s.mass[k], dt_, cal);
  for (std::size_t p = 0; p < pairs.size() && p < pairs.damping.size(); ++p) {
    if (pairs.i[p] >= s.size() || pairs.j[p] >= s.size()) continue;  // a list awaiting its rebuild
    const double ma = s.mass[pairs.i[p]], mb = s.mass[pairs.j[p]];
    pairs.damping[p] = contact_damping(law_, zeta_, ma * mb / (ma + mb), dt_, cal);
  }
}

VelocityPredictor ForceKernel::evaluation_velocities(const VelocityPredictor& pred_in, std::size_t n, bool par) {
  // The caller's arrays, the state's (a pure evaluation), or computed here
  // once per grain (the same values pred.v(k) and pred.w(k) give).
  VelocityPredictor pred = pred_in;
  if (!pred.predict) {
    pred.v_eval = pred.vel;
    pred.w_eval = pred.omg;
  } else if (pred.v_eval == nullptr || pred.w_eval == nullptr) {
    v_eval.resize(n);
    w_eval.resize(n);
#pragma omp parallel for schedule(static) if (par)
    for (std::size_t k = 0; k < n; ++k) {
      v_eval[k] = pred_in.v(k);
      w_eval[k] = pred_in.w(k);
    }
    pred.v_eval = v_eval.data();
    pred.w_eval = w_eval.data();
  }
  return pred;
}

bool ForceKernel::sparse_gather(const ThreadPartial* part, std::size_t listed) {
  std::int64_t touching = 0;
  for (int u = 0; u < omp_get_num_threads(); ++u) touching += part[u].touching;
  return 10 * touching < 4 * static_cast<std::int64_t>(listed);
}

ForceKernel::ThreadPartial* ForceKernel::partials(bool par) {
  const auto nt = static_cast<std::size_t>(par ? omp_get_max_threads() : 1);
  if (thread_partials_.size() < nt) thread_partials_.resize(nt);
  return thread_partials_.data();
}

void ForceKernel::clear_impulses(bool par) {
  const std::size_t nt = static_cast<std::size_t>(par ? omp_get_max_threads() : 1);
  if (pair_impulses_.size() < nt) {
    // Room for a layer of grains landing at once; beyond it a list grows
    // (amortised, and kept for later steps).
    pair_impulses_.resize(nt);
    wall_impulses_.resize(nt);
    for (std::size_t t = 0; t < nt; ++t) {
      pair_impulses_[t].reserve(1024);
      wall_impulses_[t].reserve(1024);
    }
  }
  for (auto& l : pair_impulses_) l.clear();
  for (auto& l : wall_impulses_) l.clear();
}

void ForceKernel::compute(GrainState& s, const VelocityPredictor& pred_in, double dt, bool update) {
  const std::size_t n = s.size();
  const bool par = n >= scene_.parallel_min_grains;
  const VelocityPredictor pred = evaluation_velocities(pred_in, n, par);
  corrections_ = scene_.integration.contact_corrections && update && pred.predict && pred.im != nullptr;
  clear_impulses(par);
  // Pass 1 evaluates every pair into its own slot; pass 2 lets each grain
  // gather its sum in a fixed order: body force and drag, its pairs in
  // ascending pair index, then its walls in scene order. No reductions over
  // forces, no atomics: identical bits for any thread count. On one thread
  // the sphere path scatters instead: the same sums in the same order,
  // without storing and re-reading a moment per pair;
  // tests/validation/determinism_test.cpp compares the two paths bit for bit.
  double worst = 0.0;
  const bool active = active_set() && update;
  const bool track = track_closing_ && !any_shaped_;
  closing_known_ = false;
  closing_ = 0.0;
  if (any_shaped_) {
    // The shaped passes; with the active set they walk the lists of what
    // moves (they read the lists themselves).
    if (active) refresh_active_lists(n);
    std::int64_t touching = 0;  // an integer sum: exact in any order
    const double pair_worst = shaped_pairs(s, pred, dt, update, par, touching);
    worst = std::max(pair_worst, shaped_gather(s, pred, dt, update, par));
    if (active) note_rest_sums();
  } else if (active) {
    // A step with the active set: the gather path on any thread count (the
    // scatter's sums, bit for bit), over the lists of what moves.
    refresh_active_lists(n);
    worst = sphere_passes_active(s, pred, dt, par, track);
    note_rest_sums();
  } else if (!par || omp_get_max_threads() == 1) {
    worst = sphere_scatter(s, pred, dt, update, track);
  } else {
    worst = sphere_passes(s, pred, dt, update, par, track);
  }
  if (track) {
    // A contact event changes velocities after the evaluation: the speed
    // recorded is then not the state's, and the engine scans instead.
    bool events = false;
    for (const auto* lists : {&pair_impulses_, &wall_impulses_})
      for (const auto& list : *lists) events = events || !list.empty();
    closing_known_ = !events;
  }
  // A pure evaluation rewrites the flags of settled pairs: they settle again.
  if (active_set() && !update) active_stale_ = true;
  max_overlap_fraction_ = worst / rmin_;
  if (any_shaped_)
    for (const auto& c : thread_counters_) counters_.add(c);  // thread order: a fixed order
}

ForceKernel::WorstContact ForceKernel::worst_contact(std::size_t n) const {
  WorstContact w;
  for (std::size_t p = 0; p < pairs.size(); ++p)
    if ((pairs.flags[p] & kTouching) && pairs.overlap[p] > w.overlap) {
      w.overlap = pairs.overlap[p];
      w.a = pairs.i[p];
      w.b = pairs.j[p];
    }
  for (std::size_t q = 0; q < walls.flags.size() && n > 0; ++q)
    if ((walls.flags[q] & kTouching) && walls.overlap[q] > w.overlap) {
      w.overlap = walls.overlap[q];
      w.a = q % n;
      w.b = -1;
      w.wall = q / n;
    }
  return w;
}

}  // namespace jamlab::core
