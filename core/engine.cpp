// Engine time stepping: the time step and its limits, the velocity-Verlet
// step with its passes over grains, the blow-up checks.
#include "core/engine.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/closing_speed.hpp"
#include "core/contact_law.hpp"
#include "core/engine_detail.hpp"
#include "core/force_kernel.hpp"
#include "core/quat.hpp"
#include "core/rigid_body.hpp"
#include "core/superellipsoid.hpp"

namespace jamlab::core {

using detail::number_text;
using detail::ThreadScope;

ContactTimes Engine::limits() const {
  // Most restrictive reduced mass: two of the lightest grains, m* = m_min / 2.
  double mmin = 1e300, rmin = 1e300;
  for (std::size_t k = 0; k < state_.size(); ++k) {
    mmin = std::min(mmin, state_.mass[k]);
    rmin = std::min(rmin, state_.radius[k]);
  }
  if (state_.size() == 0) { mmin = 1.0; rmin = 1.0; }
  return contact_times(scene_.law, 0.5 * mmin, rmin, scene_.integration.contact_corrections);
}

void Engine::choose_dt() {
  const ContactTimes t = limits();
  const Integration& in = scene_.integration;
  dt_ = in.dt > 0.0 ? in.dt : in.dt_fraction * t.contact_time;
  if (dt_ > t.stability_limit && !in.force_dt) {
    throw Error(ErrorKind::TimeStepTooLarge,
                "time step " + number_text(dt_) + " s exceeds the stability limit " + number_text(t.stability_limit) +
                    " s (contact time t_c = " + number_text(t.contact_time) +
                    " s for the lightest pair); lower dt or set integration.force_dt");
  }
}

double Engine::adaptive_limit() const {
  const std::size_t n = state_.size();
  if (n == 0) return limits().stability_limit;
  double mmin = 1e300, f = 1.0;
  for (std::size_t k = 0; k < n; ++k) {
    mmin = std::min(mmin, state_.mass[k]);
    if (!state_.has_shapes() || state_.spherical(k)) continue;
    // A contact point up to r_b from the centre, on a lever about the softest axis.
    const Vec3& I = state_.principal_inertia[k];
    const double r = state_.radius[k];
    f = std::max(f, 1.0 + state_.mass[k] * r * r / std::min({I.x, I.y, I.z}));
  }
  auto& z = touching_;
  z.assign(n, 0);
  const auto& pl = kernel_->pairs;
  for (std::size_t p = 0; p < pl.size(); ++p)
    if (pl.flags[p] & kTouching) { ++z[pl.i[p]]; ++z[pl.j[p]]; }
  const auto& wc = kernel_->walls;
  for (std::size_t q = 0; q < wc.flags.size(); ++q)
    if (wc.flags[q] & kTouching) ++z[q % n];
  // Anderson and Morley's bound on a graph Laplacian, λ_max <= max over
  // edges of (d_i + d_j), with each wall contact a leaf of degree 1 (the
  // grounded Laplacian is a principal submatrix of that graph's): the
  // stiffening is half of it, at most the most contacts on one grain.
  std::int32_t edge = 2;
  for (std::size_t p = 0; p < pl.size(); ++p)
    if (pl.flags[p] & kTouching) edge = std::max(edge, z[pl.i[p]] + z[pl.j[p]]);
  for (std::size_t q = 0; q < wc.flags.size(); ++q)
    if (wc.flags[q] & kTouching) edge = std::max(edge, z[q % n] + 1);
  return stiffened_stability_limit(scene_.law, 0.5 * mmin, 0.5 * static_cast<double>(edge) * f,
                                   scene_.integration.contact_corrections);
}

double Engine::fastest_closing() const {
  const std::size_t n = state_.size();
  const Vec3* x = state_.position.data();
  const Vec3* v = state_.velocity.data();
  const Vec3* w = state_.angular_velocity.data();
  const double* r = state_.radius.data();
  const std::uint8_t* shaped = kernel_->shaped_flags();
  // A rotating non-sphere's surface can close a gap too: bound it by r_b |ω|.
  auto spin = [&](std::size_t k) { return shaped != nullptr && shaped[k] ? r[k] * norm(w[k]) : 0.0; };
  const bool par = n >= scene_.parallel_min_grains;
  const auto& pl = kernel_->pairs;
  const std::uint32_t* pi = pl.i.data();
  const std::uint32_t* pj = pl.j.data();
  // A frozen grain is at rest exactly (active set): a pair of two frozen
  // grains and a frozen grain's walls close at zero speed, so visiting only
  // the evaluated pairs and the moving grains leaves the maximum's bits as
  // they are, at a cost that follows the active region.
  const bool active = kernel_->active_set();
  if (active) kernel_->refresh_active_lists(n);
  const std::uint8_t* fz = active ? kernel_->frozen.data() : nullptr;
  const std::uint32_t* live = active ? kernel_->live_pairs().data() : nullptr;
  const std::uint32_t* moving = active ? kernel_->moving().data() : nullptr;
  const std::size_t np = active ? kernel_->live_pairs().size() : pl.size();
  const std::size_t nm = active ? kernel_->moving().size() : n;
  // Maxima are exact in any order: the same bits for any thread count. One
  // parallel region for all the loops (each region start costs a wake-up).
  double fastest = 0.0;
#pragma omp parallel if (par) reduction(max : fastest)
  {
#pragma omp for schedule(static) nowait
    for (std::size_t e = 0; e < np; ++e) {
      const std::size_t p = live != nullptr ? live[e] : e;
      const std::size_t i = pi[p], j = pj[p];
      if (fz != nullptr && fz[i] && fz[j]) continue;
      const Vec3 d = kernel_->min_image(x[j] - x[i]);
      const double dist = norm(d);
      // Only pairs whose bounding spheres touch: every list holds those, so the
      // verdict does not depend on when the list was built (a restored engine
      // builds its own).
      if (!(dist < r[i] + r[j])) continue;
      fastest = std::max(fastest, pair_closing_speed(d, dist, v[j] - v[i]) + spin(i) + spin(j));
    }
    // Walls: the normal speed towards the wall of each grain whose bounding sphere touches it.
    for (const Wall& wall : scene_.walls) {
#pragma omp for schedule(static) nowait
      for (std::size_t e = 0; e < nm; ++e) {
        const std::size_t k = moving != nullptr ? moving[e] : e;
        double towards = 0;
        if (wall_closing_speed(wall, x[k], v[k], r[k], towards)) fastest = std::max(fastest, towards + spin(k));
      }
    }
  }
  return fastest;
}

double Engine::next_dt(double dt) {
  const AdaptiveStep& a = scene_.integration.adaptive;
  // The force passes record the fastest closing speed on the way (sphere
  // scenes, no contact event this step): the same maximum as the scan.
  double fastest = 0.0;
  if (audit_closing_) {
    fastest = fastest_closing();
    if (kernel_->closing_known()) {
      ++closing_audit_.recorded;
      closing_audit_.largest = std::max(closing_audit_.largest, fastest);
      if (!(kernel_->fastest_closing() == fastest)) ++closing_audit_.differed;
    }
  } else {
    fastest = kernel_->closing_known() ? kernel_->fastest_closing() : fastest_closing();
  }
  if (!(fastest <= a.quiet_speed)) return dt_base_;
  if (step_ % a.level_steps != 0) return dt;
  return std::max(dt_base_, std::min(dt * a.growth, a.limit_fraction * adaptive_limit()));
}

void Engine::set_dt(double dt) {
  if (dt == dt_) return;
  dt_ = dt;
  kernel_->set_dt(dt, state_);
}

bool Engine::shaped() const { return kernel_->shaped(); }

NarrowPhaseCounters Engine::narrow_phase_counters() const { return kernel_->narrow_phase_counters(); }

std::vector<ContactFailure> Engine::take_narrow_phase_failures() {
  std::vector<ContactFailure> out;
  for (const auto& f : kernel_->narrow_phase_failures()) {
    ContactFailure c;
    c.a = state_.id[f.a];
    if (f.b >= 0) {
      c.b = state_.id[static_cast<std::size_t>(f.b)];
    } else {
      c.with_wall = true;
      c.wall = static_cast<std::uint32_t>(f.wall);
    }
    out.push_back(c);
  }
  kernel_->clear_narrow_phase_failures();
  // Threads find failures in any order.
  canonicalise(out);
  return out;
}

Vec3 Engine::effective_gravity(double rho) const {
  const double f = scene_.fluid.density > 0.0 ? 1.0 - scene_.fluid.density / rho : 1.0;
  return f * scene_.gravity;
}

VelocityPredictor Engine::current_velocities() const {
  VelocityPredictor p;
  p.vel = state_.velocity.data();
  p.omg = state_.angular_velocity.data();
  p.predict = false;
  return p;
}

void Engine::refresh_derived() {
  const std::size_t n = state_.size();
  inv_mass_.resize(n);
  inv_inertia_.resize(n);
  kernel_->v_eval.resize(n);
  kernel_->w_eval.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    inv_mass_[k] = 1.0 / state_.mass[k];
    inv_inertia_[k] = 1.0 / state_.inertia[k];
  }
}

namespace {

/// Raw pointers and constants of the integration passes of Engine::step,
/// copied into a local by each thread: read through references captured by
/// a lambda, every pointer and constant was reloaded after each store.
struct StepView {
  Vec3* pos = nullptr;                  ///< positions
  Vec3* vel = nullptr;                  ///< velocities
  Vec3* omg = nullptr;                  ///< angular velocities
  Vec3* ve = nullptr;                   ///< velocities at the next evaluation (out)
  Vec3* we = nullptr;                   ///< angular velocities at the next evaluation (out)
  Quat* ori = nullptr;                  ///< orientations
  std::int32_t* image_x = nullptr;      ///< periodic image counts
  std::int32_t* image_y = nullptr;      ///< periodic image counts
  const Vec3* frc = nullptr;            ///< forces
  const Vec3* trq = nullptr;            ///< torques
  const double* im = nullptr;           ///< 1/m
  const double* ii = nullptr;           ///< 1/I (spheres)
  const std::uint8_t* shaped = nullptr; ///< non-sphere flags, null in sphere scenes
  const Vec3* pin = nullptr;            ///< principal moments (with `shaped`)
  const Vec3* reference = nullptr;      ///< positions at the last list build
  double h = 0, dt = 0;                 ///< dt/2, dt of the step the drift opens
  double hc = 0;                        ///< dt/2 of the step the kick closes
  Periodicity pb;                       ///< periodicity
  double lx = 0, ly = 0;                ///< periodic lengths (0 where not periodic)

  /// Half kick, drift, wrap for grain k, and its velocities at the next
  /// evaluation time; returns its squared displacement since the last list
  /// build (0 when the list is to be rebuilt anyway).
  [[gnu::always_inline]] double kick_drift(std::size_t k, bool list_ok) const {
    const Vec3 a = frc[k] * im[k];
    vel[k] += h * a;              // v(t + dt/2)
    ve[k] = vel[k] + h * a;       // = VelocityPredictor::v(k)
    if (shaped != nullptr && shaped[k]) {
      // Non-sphere: kick the lab angular momentum, rotate freely by dt
      // (core/rigid_body.hpp), and keep ω(t + dt/2) at the new orientation.
      Vec3 L = angular_momentum_lab(ori[k], omg[k], pin[k]) + h * trq[k];
      free_rotation(ori[k], L, pin[k], dt);
      omg[k] = angular_velocity_lab(ori[k], L, pin[k]);
      we[k] = omg[k] + angular_velocity_lab(ori[k], h * trq[k], pin[k]);  // = VelocityPredictor::w(k)
    } else {
      const Vec3 al = trq[k] * ii[k];
      omg[k] += h * al;           // ω(t + dt/2)
      we[k] = omg[k] + h * al;    // = VelocityPredictor::w(k)
    }
    Vec3& p = pos[k];
    p += dt * vel[k];
    if (pb.x) {
      if (p.x < pb.x_lo) { p.x += lx; --image_x[k]; }
      else if (p.x >= pb.x_hi) { p.x -= lx; ++image_x[k]; }
    }
    if (pb.y) {
      if (p.y < pb.y_lo) { p.y += ly; --image_y[k]; }
      else if (p.y >= pb.y_hi) { p.y -= ly; ++image_y[k]; }
    }
    // Squared displacement since the list build, minimum image.
    return list_ok ? norm2(minimum_image(p - reference[k], lx, ly)) : 0.0;
  }
  /// Closing half kick for grain k; false if anything is non-finite.
  [[gnu::always_inline]] bool kick(std::size_t k) const {
    vel[k] += (hc * im[k]) * frc[k];
    if (shaped != nullptr && shaped[k]) omg[k] += angular_velocity_lab(ori[k], hc * trq[k], pin[k]);
    else omg[k] += (hc * ii[k]) * trq[k];
    return is_finite(vel[k]) && is_finite(omg[k]) && is_finite(pos[k]);
  }
};

}  // namespace

void Engine::step(std::int64_t nsteps) {
  if (nsteps <= 0) return;
  ThreadScope ts(scene_.threads);
  const std::size_t n = state_.size();
  if (inv_mass_.size() != n) refresh_derived();
  double h = 0.5 * dt_;
  double dt = dt_;
  const bool adaptive = scene_.integration.adaptive.enabled;
  // The active set: the passes over grains visit the moving ones only.
  const bool active = !activity_.empty();
  const std::int64_t rest_every = scene_.integration.active_set.check_steps;
  GrainState& s = state_;
  ForceKernel& kern = *kernel_;
  const std::int64_t check = scene_.integration.blowup_check_interval;
  const bool corrections = scene_.integration.contact_corrections;
  const bool par = n >= scene_.parallel_min_grains;
  const std::uint8_t* const shaped = kern.shaped_flags();
  StepView view;
  view.pos = s.position.data();
  view.vel = s.velocity.data();
  view.omg = s.angular_velocity.data();
  view.ve = kern.v_eval.data();
  view.we = kern.w_eval.data();
  view.ori = s.orientation.data();
  view.image_x = s.image_x.data();
  view.image_y = s.image_y.data();
  view.frc = s.force.data();
  view.trq = s.torque.data();
  view.im = inv_mass_.data();
  view.ii = inv_inertia_.data();
  view.shaped = shaped;
  view.pin = s.has_shapes() ? s.principal_inertia.data() : nullptr;
  view.h = h;
  view.hc = h;
  view.dt = dt;
  view.pb = scene_.periodic;
  view.lx = view.pb.x ? view.pb.x_hi - view.pb.x_lo : 0.0;
  view.ly = view.pb.y ? view.pb.y_hi - view.pb.y_lo : 0.0;
  // The dashpots see v(t + dt/2) + (dt/2) a(t) from the forces of the last
  // evaluation; the drift pass writes them (the predictor's formula, same bits).
  VelocityPredictor predictor{view.vel, view.omg, view.frc, view.trq, view.im, view.ii, h, true};
  predictor.v_eval = view.ve;
  predictor.w_eval = view.we;
  predictor.shaped = shaped;
  predictor.q = view.ori;
  predictor.principal = view.pin;
  // The list's reference positions (valid while the list is; a rebuild
  // replaces the vector, so this is refreshed before each drift pass).
  auto with_reference = [&]() {
    StepView v = view;
    v.reference = kern.list_valid(n) ? kern.pairs.reference.data() : nullptr;
    return v;
  };
  // The opening kick and drift of every grain; the largest squared
  // displacement since the list build.
  auto drift_pass = [&]() {
    const StepView base = with_reference();
    const bool list_ok = base.reference != nullptr;
    double d2 = 0.0;
    if (active) {
      // A frozen grain has not moved since it froze, when its displacement
      // was below the rebuild bound: the moving grains' maximum is enough.
      kern.refresh_active_lists(n);
      const std::uint32_t* const mv = kern.moving().data();
      const std::size_t nm = kern.moving().size();
#pragma omp parallel if (par)
      {
        const StepView v = base;
#pragma omp for schedule(static) reduction(max : d2)
        for (std::size_t e = 0; e < nm; ++e) d2 = std::max(d2, v.kick_drift(mv[e], list_ok));
      }
      return d2;
    }
#pragma omp parallel if (par)
    {
      const StepView v = base;
#pragma omp for schedule(static) reduction(max : d2)
      for (std::size_t k = 0; k < n; ++k) d2 = std::max(d2, v.kick_drift(k, list_ok));
    }
    return d2;
  };

  kern.track_closing(adaptive);
  double disp2 = drift_pass();
  for (std::int64_t it = 0; it < nsteps; ++it) {
    kern.update_neighbours(s, false, disp2);
    kern.compute(s, predictor, dt, true);
    // Contact-event impulses into the half-step velocities, before the closing kick.
    if (corrections) kern.apply_impulses(s, view.im);
    ++step_;
    // A fixed step: no drift from repeated addition. An adaptive one sums its
    // steps; the sum is in the checkpoint, so a restart continues it exactly.
    if (adaptive) time_ += dt;
    else time_ = static_cast<double>(step_) * dt_;
    if (kern.max_overlap_fraction() > scene_.integration.max_overlap_fraction) {
      const auto w = kern.worst_contact(n);
      const std::string who =
          w.b >= 0 ? "grains " + std::to_string(s.id[w.a]) + " and " + std::to_string(s.id[static_cast<std::size_t>(w.b)])
                   : "grain " + std::to_string(s.id[w.a]) + " and wall \"" + scene_.walls[w.wall].name + "\"";
      throw Error(ErrorKind::BlowUp,
                  "blow-up at step " + std::to_string(step_) + ": " + who + " overlap by " +
                      number_text(kern.max_overlap_fraction()) + " of the smallest radius (limit " +
                      number_text(scene_.integration.max_overlap_fraction) + "); dt " + number_text(dt_) +
                      " s, stability limit " + number_text(limits().stability_limit) + " s");
    }
    // The closing kick of this step and the opening kick and drift of the
    // next share one pass over the grains (same arithmetic as two passes),
    // except after the last step and where the energy check needs the
    // full-step velocities.
    // With the active set, loads and contact events wake frozen grains
    // before the closing kick; the rest check wants full-step velocities.
    const bool rest_step = active && step_ % rest_every == 0;
    if (active && wake_pass(rest_step)) kern.refresh_active_lists(n);
    const bool fuse = it + 1 < nsteps && step_ % check != 0 && !rest_step;
    // The next step's dt, from the half-step velocities (the closing kick
    // still uses this step's dt/2).
    view.hc = h;
    if (adaptive) {
      set_dt(next_dt(dt));
      dt = dt_;
      h = 0.5 * dt;
      view.h = h;
      view.dt = dt;
      predictor.h = h;
    }
    bool finite = true;
    disp2 = 0.0;
    const StepView base = with_reference();
    const bool list_ok = base.reference != nullptr;
    if (active) {
      const std::uint32_t* const mv = kern.moving().data();
      const std::size_t nm = kern.moving().size();
#pragma omp parallel if (par)
      {
        const StepView v = base;
#pragma omp for schedule(static) reduction(&& : finite) reduction(max : disp2)
        for (std::size_t e = 0; e < nm; ++e) {
          finite = v.kick(mv[e]) && finite;
          if (fuse) disp2 = std::max(disp2, v.kick_drift(mv[e], list_ok));
        }
      }
    } else if (fuse) {
#pragma omp parallel if (par)
      {
        const StepView v = base;
#pragma omp for schedule(static) reduction(&& : finite) reduction(max : disp2)
        for (std::size_t k = 0; k < n; ++k) {
          finite = v.kick(k) && finite;
          disp2 = std::max(disp2, v.kick_drift(k, list_ok));
        }
      }
    } else {
#pragma omp parallel if (par)
      {
        const StepView v = base;
#pragma omp for schedule(static) reduction(&& : finite)
        for (std::size_t k = 0; k < n; ++k) finite = v.kick(k) && finite;
      }
    }
    if (!finite) {
      for (std::size_t k = 0; k < n; ++k) {
        if (!is_finite(view.vel[k]) || !is_finite(view.omg[k]) || !is_finite(view.pos[k]))
          throw Error(ErrorKind::BlowUp, "blow-up at step " + std::to_string(step_) + ": grain " +
                                             std::to_string(s.id[k]) +
                                             " has a non-finite position or velocity (dt " + number_text(dt_) +
                                             " s, stability limit " + number_text(limits().stability_limit) + " s)");
      }
    }
    if (!fuse) {
      if (step_ % check == 0) check_blowup();
      if (rest_step) rest_check();
      if (it + 1 < nsteps) disp2 = drift_pass();
    }
  }
}

void Engine::reset_energy_baseline() {
  const EngineDiagnostics d = diagnostics();
  last_energy_ = d.kinetic_energy + d.elastic_energy + d.potential_energy;
  last_active_ = d.kinetic_energy + d.elastic_energy;
  have_last_energy_ = true;
}

void Engine::check_blowup() {
  const EngineDiagnostics d = diagnostics();
  const double e = d.kinetic_energy + d.elastic_energy + d.potential_energy;
  if (have_last_energy_) {
    // A dissipative system with fixed walls cannot gain mechanical energy; allow
    // 25% of the active (kinetic + elastic) energy for Verlet's bounded
    // oscillation, the sampling of contacts squeezed and released between two
    // checks (a grain rolling on a small pile measured up to 14%), plus
    // round-off of the potential. A blow-up grows far faster (the forced
    // tests: 6 to 10^6 times in one interval). No state beyond the last
    // check's energies, so a restore at a check reproduces the verdicts.
    const double tol = 0.25 * last_active_ + 1e-12 * std::abs(d.potential_energy) + 1e-300;
    if (e > last_energy_ + tol) {
      std::size_t worst = 0;
      double vmax = -1;
      for (std::size_t k = 0; k < state_.size(); ++k) {
        const double v2 = norm2(state_.velocity[k]);
        if (v2 > vmax) { vmax = v2; worst = k; }
      }
      throw Error(ErrorKind::BlowUp,
                  "blow-up at step " + std::to_string(step_) + ": mechanical energy grew from " +
                      number_text(last_energy_) + " J to " + number_text(e) + " J; fastest grain " +
                      std::to_string(state_.size() ? state_.id[worst] : 0) + " at " +
                      number_text(std::sqrt(std::max(vmax, 0.0))) + " m/s (dt " + number_text(dt_) +
                      " s, stability limit " + number_text(limits().stability_limit) + " s)");
    }
  }
  last_energy_ = e;
  last_active_ = d.kinetic_energy + d.elastic_energy;
  have_last_energy_ = true;
}

}  // namespace jamlab::core
