// Engine set-up and edits of the grain set: walls, validation of the scene
// and of grains, construction (from grain specs or a checkpoint), adding and
// removing a grain, and the checkpoint of the current state.
#include <algorithm>
#include <cmath>

#include "core/engine.hpp"
#include "core/engine_detail.hpp"
#include "core/force_kernel.hpp"
#include "core/quat.hpp"
#include "core/rigid_body.hpp"
#include "core/superellipsoid.hpp"

namespace jamlab::core {

using detail::number_text;
using detail::ThreadScope;

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

Wall Wall::plane(Vec3 p, Vec3 n, std::string name) {
  Wall w;
  w.kind = Kind::Plane;
  w.point = p;
  const double l = norm(n);
  w.normal = l > 0 ? n / l : Vec3{0, 0, 1};
  w.name = std::move(name);
  return w;
}

Wall Wall::cylinder(double r, double cx, double cy) {
  Wall w;
  w.kind = Kind::Cylinder;
  w.point = {cx, cy, 0};
  w.radius = r;
  w.name = "cylinder";
  return w;
}

namespace {
void validate_grain(const GrainSpec& g, const Scene& sc, std::size_t index) {
  const std::string where = "grain " + std::to_string(index) + ": ";
  if (!(g.radius > 0.0) || !std::isfinite(g.radius))
    throw Error(ErrorKind::InvalidScene, where + "radius must be > 0, got " + number_text(g.radius));
  if (!(g.density > 0.0) || !std::isfinite(g.density))
    throw Error(ErrorKind::InvalidScene, where + "density must be > 0, got " + number_text(g.density));
  if (!is_finite(g.position) || !is_finite(g.velocity) || !is_finite(g.angular_velocity))
    throw Error(ErrorKind::InvalidScene, where + "position and velocities must be finite");
  if (g.shaped()) {
    const std::string why = validate(Superellipsoid{g.semi_axes.x, g.semi_axes.y, g.semi_axes.z, g.exponent});
    if (!why.empty()) throw Error(ErrorKind::InvalidScene, where + why);
    const double qn = norm2(g.orientation);
    if (!(std::abs(qn - 1.0) < 1e-6))
      throw Error(ErrorKind::InvalidScene, where + "orientation must be a unit quaternion, |q|^2 = " + number_text(qn));
  }
  if (sc.fluid.density >= g.density)
    throw Error(ErrorKind::InvalidScene, where + "fluid density " + number_text(sc.fluid.density) +
                                             " >= grain density " + number_text(g.density) +
                                             ": grains would not settle");
}

void push_grain(GrainState& s, const GrainSpec& g, GrainId id) {
  // What differs between a sphere and a superellipsoid: size, mass, moments, orientation.
  double radius, m, inertia_scalar;
  Vec3 axes, moments;
  double exponent = 2.0;
  Quat q{};
  if (g.shaped()) {
    if (!s.has_shapes()) s.fill_sphere_shapes();
    const Superellipsoid sh{g.semi_axes.x, g.semi_axes.y, g.semi_axes.z, g.exponent};
    radius = bounding_radius(sh);
    m = mass(sh, g.density);
    moments = inertia(sh, g.density);
    // Scalar inertia of a shaped grain: the mean principal moment (only
    // used for scales, e.g. the time-step limit; the dynamics use all three).
    inertia_scalar = (moments.x + moments.y + moments.z) / 3.0;
    axes = g.semi_axes;
    exponent = g.exponent;
    q = normalised(g.orientation);
  } else {
    radius = g.radius;
    m = g.density * (4.0 / 3.0 * kPi * g.radius * g.radius * g.radius);
    inertia_scalar = 0.4 * m * g.radius * g.radius;
    axes = {radius, radius, radius};
    moments = {inertia_scalar, inertia_scalar, inertia_scalar};
  }
  // Every array grows by one (zero-initialised: forces, torques, image counts), then the new slot is filled.
  const bool shapes = g.shaped() || s.has_shapes();
  for_each_grain_array(s, [&](const GrainField& f, auto& v) {
    if (f.presence == Presence::Always || shapes) v.emplace_back();
  });
  const std::size_t k = s.size() - 1;
  s.id[k] = id;
  s.position[k] = g.position;
  s.velocity[k] = g.velocity;
  s.angular_velocity[k] = g.angular_velocity;
  s.orientation[k] = q;
  s.radius[k] = radius;
  s.mass[k] = m;
  s.inertia[k] = inertia_scalar;
  s.density[k] = g.density;
  if (shapes) {
    s.semi_axes[k] = axes;
    s.exponent[k] = exponent;
    s.principal_inertia[k] = moments;
  }
}
}  // namespace

namespace {
/// Gravity with its zero components as +0.0 (a -0.0 would start force sums
/// at -0.0, which the branch-free gather of sphere_contacts.hpp relies on not happening).
Scene normalised(Scene sc) {
  sc.gravity = sc.gravity + Vec3{0.0, 0.0, 0.0};
  return sc;
}
}  // namespace

Engine::Engine(const Scene& scene, const std::vector<GrainSpec>& grains) : scene_(normalised(scene)) {
  validate_scene();
  state_.reserve(grains.size());
  for (std::size_t k = 0; k < grains.size(); ++k) {
    validate_grain(grains[k], scene_, k);
    push_grain(state_, grains[k], next_id_++);
  }
  choose_dt();
  dt_base_ = dt_;
  const double rmax = state_.size() ? *std::max_element(state_.radius.begin(), state_.radius.end()) : 0.0;
  kernel_ = std::make_unique<ForceKernel>(scene_, scene_.integration.skin_fraction * 2.0 * rmax, dt_);
  ThreadScope ts(scene_.threads);
  // Wrap into the periodic box, then the initial forces F(0) at x(0), v(0).
  for (std::size_t k = 0; k < state_.size(); ++k) {
    Vec3& p = state_.position[k];
    const Periodicity& pb = scene_.periodic;
    if (pb.x) { const double L = pb.x_hi - pb.x_lo; while (p.x < pb.x_lo) { p.x += L; --state_.image_x[k]; } while (p.x >= pb.x_hi) { p.x -= L; ++state_.image_x[k]; } }
    if (pb.y) { const double L = pb.y_hi - pb.y_lo; while (p.y < pb.y_lo) { p.y += L; --state_.image_y[k]; } while (p.y >= pb.y_hi) { p.y -= L; ++state_.image_y[k]; } }
  }
  kernel_->rebuild(state_);
  kernel_->compute(state_, current_velocities(), dt_, false);
  start_active_set({}, {}, {}, false);
  reset_energy_baseline();
}

Engine::Engine(const Scene& scene, const Checkpoint& cp) : scene_(normalised(scene)) {
  validate_scene();
  state_ = cp.grains;
  step_ = cp.step;
  time_ = cp.time;
  next_id_ = cp.next_id;
  choose_dt();
  // The time step is part of the state: a packing keeps the dt it was made
  // with (dt_fraction is resolved once, when the first engine is built, and a
  // later removal of the lightest grain must not change it on resume). An
  // explicit integration.dt in the scene overrides it (a branch that sets dt).
  const double cp_base = cp.base_dt > 0.0 ? cp.base_dt : cp.dt;
  if (scene_.integration.dt <= 0.0 && cp_base > 0.0) dt_ = cp_base;
  dt_base_ = dt_;
  // An adaptive step grown above the same base goes on where it was; a
  // fixed-step run (full dynamics) restarts at the base step.
  if (scene_.integration.adaptive.enabled && cp.base_dt > 0.0 && cp.base_dt == dt_base_) dt_ = cp.dt;
  const double rmax = state_.size() ? *std::max_element(state_.radius.begin(), state_.radius.end()) : 0.0;
  kernel_ = std::make_unique<ForceKernel>(scene_, scene_.integration.skin_fraction * 2.0 * rmax, dt_);
  ThreadScope ts(scene_.threads);
  kernel_->rebuild(state_);
  // Springs back into their slots (both lists sorted by ids = storage order).
  auto& pl = kernel_->pairs;
  std::size_t q = 0;
  for (const PairSpring& ps : cp.pair_springs) {
    const auto ia = index_of(ps.id_a), ib = index_of(ps.id_b);
    if (!ia || !ib) throw Error(ErrorKind::UnknownGrain, "checkpoint spring names an absent grain");
    while (q < pl.size() && (pl.i[q] < *ia || (pl.i[q] == *ia && pl.j[q] < *ib))) ++q;
    if (q >= pl.size() || pl.i[q] != *ia || pl.j[q] != *ib)
      throw Error(ErrorKind::InvalidScene, "checkpoint spring for a pair that is not in contact range");
    pl.spring[q] = ps.spring;
  }
  const std::size_t n = state_.size();
  for (const WallSpring& ws : cp.wall_springs) {
    const auto i = index_of(ws.id);
    if (!i || ws.wall >= scene_.walls.size())
      throw Error(ErrorKind::UnknownGrain, "checkpoint wall spring names an absent grain or wall");
    kernel_->walls.spring[ws.wall * n + *i] = ws.spring;
  }
  // Warm starts back (a warm start marks a live contact, as in the running engine).
  q = 0;
  for (const PairWarmStart& pw : cp.pair_warm) {
    const auto ia = index_of(pw.id_a), ib = index_of(pw.id_b);
    if (!ia || !ib) throw Error(ErrorKind::UnknownGrain, "checkpoint warm start names an absent grain");
    while (q < pl.size() && (pl.i[q] < *ia || (pl.i[q] == *ia && pl.j[q] < *ib))) ++q;
    if (q >= pl.size() || pl.i[q] != *ia || pl.j[q] != *ib || pl.warm.size() != pl.size())
      throw Error(ErrorKind::InvalidScene, "checkpoint warm start for a pair that is not in contact range");
    pl.warm[q] = ContactWarmStart{pw.normal, 1};
    pl.flags[q] |= kTouching;
  }
  for (const WallWarmStart& ww : cp.wall_warm) {
    const auto i = index_of(ww.id);
    if (!i || ww.wall >= scene_.walls.size() || kernel_->walls.warm.size() != scene_.walls.size() * n)
      throw Error(ErrorKind::UnknownGrain, "checkpoint wall warm start names an absent grain or wall");
    kernel_->walls.warm[ww.wall * n + *i] = ContactWarmStart{ww.normal, 1};
    kernel_->walls.flags[ww.wall * n + *i] |= kTouching;
  }
  // Saved forces are the integrator's; evaluate contact outputs for diagnostics
  // without touching springs, then put the saved forces back.
  std::vector<Vec3> f = state_.force, t = state_.torque;
  kernel_->compute(state_, current_velocities(), dt_, false);
  state_.force = std::move(f);
  state_.torque = std::move(t);
  if ((!cp.activity.empty() && cp.activity.size() != n) || cp.rest_anchor.size() != cp.activity.size() ||
      (!cp.rest_orientation.empty() && cp.rest_orientation.size() != cp.activity.size()))
    throw Error(ErrorKind::InvalidScene, "checkpoint activity, rest_anchor and rest_orientation have " +
                                             std::to_string(cp.activity.size()) + ", " +
                                             std::to_string(cp.rest_anchor.size()) + " and " +
                                             std::to_string(cp.rest_orientation.size()) + " entries for " +
                                             std::to_string(n) + " grains");
  // A stored state without the active set's history (a full-dynamics parent)
  // is a settled packing: what is at rest in it freezes at once.
  start_active_set(cp.activity, cp.rest_anchor, cp.rest_orientation, true);
  reset_energy_baseline();
}

Engine::~Engine() = default;

void Engine::validate_scene() const {
  const ContactLaw& l = scene_.law;
  auto bad = [](const std::string& m) { throw Error(ErrorKind::InvalidScene, m); };
  if (!(l.kn > 0.0) || !std::isfinite(l.kn)) bad("contact law: kn must be > 0, got " + number_text(l.kn));
  if (!(l.restitution > 0.0 && l.restitution <= 1.0))
    bad("contact law: restitution must be in (0, 1], got " + number_text(l.restitution));
  if (!(l.friction >= 0.0)) bad("contact law: friction must be >= 0, got " + number_text(l.friction));
  if (std::isnan(l.wall_friction)) bad("contact law: wall_friction must be a number (negative: the grains' friction)");
  if (!(l.kt_over_kn >= 0.0)) bad("contact law: kt_over_kn must be >= 0, got " + number_text(l.kt_over_kn));
  if (!(l.ct_over_cn >= 0.0)) bad("contact law: ct_over_cn must be >= 0, got " + number_text(l.ct_over_cn));
  if (!(scene_.fluid.viscosity >= 0.0)) bad("fluid: viscosity must be >= 0");
  if (!(scene_.fluid.density >= 0.0)) bad("fluid: density must be >= 0");
  if (!is_finite(scene_.gravity)) bad("gravity must be finite");
  const Integration& in = scene_.integration;
  if (!(in.dt >= 0.0)) bad("integration: dt must be >= 0 (0 = from the contact time)");
  if (!(in.dt_fraction > 0.0)) bad("integration: dt_fraction must be > 0");
  if (!(in.skin_fraction > 0.0)) bad("integration: skin_fraction must be > 0");
  if (in.blowup_check_interval < 1) bad("integration: blowup_check_interval must be >= 1");
  const AdaptiveStep& a = in.adaptive;
  if (!(a.quiet_speed >= 0.0) || !std::isfinite(a.quiet_speed))
    bad("integration.adaptive: quiet_speed must be a finite number >= 0, got " + number_text(a.quiet_speed));
  if (!(a.growth > 1.0) || !std::isfinite(a.growth))
    bad("integration.adaptive: growth must be a finite number > 1, got " + number_text(a.growth));
  if (a.level_steps < 1) bad("integration.adaptive: level_steps must be >= 1");
  if (!(a.limit_fraction > 0.0 && a.limit_fraction <= 1.0))
    bad("integration.adaptive: limit_fraction must be in (0, 1], got " + number_text(a.limit_fraction));
  const ActiveSet& as = in.active_set;
  if (!(as.rest_distance >= 0.0) || !std::isfinite(as.rest_distance))
    bad("integration.active_set: rest_distance must be a finite number >= 0, got " + number_text(as.rest_distance));
  if (!(as.rest_speed >= 0.0) || !std::isfinite(as.rest_speed))
    bad("integration.active_set: rest_speed must be a finite number >= 0, got " + number_text(as.rest_speed));
  if (!(as.rest_force >= 0.0) || !std::isfinite(as.rest_force))
    bad("integration.active_set: rest_force must be a finite number >= 0, got " + number_text(as.rest_force));
  if (!(as.wake_force >= as.rest_force) || !std::isfinite(as.wake_force))
    bad("integration.active_set: wake_force must be a finite number >= rest_force, got " +
        number_text(as.wake_force));
  if (!(as.avalanche_kinetic >= 0.0) || !std::isfinite(as.avalanche_kinetic))
    bad("integration.active_set: avalanche_kinetic must be a finite number >= 0, got " +
        number_text(as.avalanche_kinetic));
  if (!(as.removal_wake_radii >= 0.0) || !std::isfinite(as.removal_wake_radii))
    bad("integration.active_set: removal_wake_radii must be a finite number >= 0, got " +
        number_text(as.removal_wake_radii));
  if (as.check_steps < 1) bad("integration.active_set: check_steps must be >= 1");
  if (as.rest_checks < 1) bad("integration.active_set: rest_checks must be >= 1");
  for (const Wall& w : scene_.walls)
    if (w.kind == Wall::Kind::Cylinder && !(w.radius > 0.0)) bad("cylinder wall: radius must be > 0");
  const Periodicity& p = scene_.periodic;
  if (p.x && !(p.x_hi > p.x_lo)) bad("periodic x: x_hi must be > x_lo");
  if (p.y && !(p.y_hi > p.y_lo)) bad("periodic y: y_hi must be > y_lo");
}

std::optional<std::size_t> Engine::index_of(GrainId id) const {
  const auto it = std::lower_bound(state_.id.begin(), state_.id.end(), id);
  if (it == state_.id.end() || *it != id) return std::nullopt;
  return static_cast<std::size_t>(it - state_.id.begin());
}

GrainId Engine::add_grain(const GrainSpec& spec) {
  validate_grain(spec, scene_, state_.size());
  ThreadScope ts(scene_.threads);
  const std::size_t n = state_.size();
  push_grain(state_, spec, next_id_);
  if (!activity_.empty()) {  // a new grain moves
    activity_.push_back(0);
    rest_anchor_.push_back(state_.position.back());
    if (tracks_rotation()) {
      // The first non-sphere of a sphere state starts the orientation record
      // (every grain's run of checks turns from here); otherwise one more entry.
      if (rest_orientation_.empty()) rest_orientation_ = state_.orientation;
      else rest_orientation_.push_back(state_.orientation.back());
    }
  }
  kernel_->append_grain(n);
  refresh_derived();
  set_dt(dt_base_);  // a new grain may collide: the adaptive step starts again from the base
  kernel_->rebuild(state_);
  kernel_->compute(state_, current_velocities(), dt_, false);
  sync_frozen();
  reset_energy_baseline();
  return next_id_++;
}

void Engine::remove_grain(GrainId id) {
  const auto idx = index_of(id);
  if (!idx) throw Error(ErrorKind::UnknownGrain, "no grain with id " + std::to_string(id));
  ThreadScope ts(scene_.threads);
  const std::size_t n = state_.size();
  if (!activity_.empty()) {
    // The removed grain's neighbours start moving (their load changes now).
    const auto& pl = kernel_->pairs;
    for (std::size_t p = 0; p < pl.size(); ++p) {
      if (!(pl.flags[p] & kTouching)) continue;
      const std::size_t other = pl.i[p] == *idx ? pl.j[p] : pl.j[p] == *idx ? pl.i[p] : n;
      if (other == n) continue;
      begin_rest_run(other);
    }
    const double reach = scene_.integration.active_set.removal_wake_radii * state_.radius[*idx];
    for (std::size_t k = 0; k < n && reach > 0.0; ++k) {
      if (norm(kernel_->min_image(state_.position[k] - state_.position[*idx])) > reach) continue;
      begin_rest_run(k);
    }
    activity_.erase(activity_.begin() + static_cast<std::ptrdiff_t>(*idx));
    rest_anchor_.erase(rest_anchor_.begin() + static_cast<std::ptrdiff_t>(*idx));
    if (!rest_orientation_.empty())
      rest_orientation_.erase(rest_orientation_.begin() + static_cast<std::ptrdiff_t>(*idx));
  }
  state_.erase(*idx);
  kernel_->erase_grain(*idx, n);
  refresh_derived();
  set_dt(dt_base_);  // the neighbours start to move: the adaptive step starts again from the base
  kernel_->rebuild(state_);
  // F(t) without the removed grain, at the same instant (no spring increment).
  kernel_->compute(state_, current_velocities(), dt_, false);
  sync_frozen();
  reset_energy_baseline();
}

Checkpoint Engine::checkpoint() const {
  Checkpoint cp;
  cp.grains = state_;
  cp.step = step_;
  cp.time = time_;
  cp.dt = dt_;
  cp.base_dt = dt_ != dt_base_ ? dt_base_ : 0.0;
  cp.next_id = next_id_;
  cp.activity = activity_;
  cp.rest_anchor = rest_anchor_;
  cp.rest_orientation = rest_orientation_;
  const auto& pl = kernel_->pairs;
  for (std::size_t p = 0; p < pl.size(); ++p) {
    if (pl.spring[p] == Vec3{}) continue;
    cp.pair_springs.push_back({state_.id[pl.i[p]], state_.id[pl.j[p]], pl.spring[p]});
  }
  const auto& wc = kernel_->walls;
  const std::size_t n = state_.size();
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t w = 0; w < scene_.walls.size(); ++w)
      if (!(wc.spring[w * n + k] == Vec3{}))
        cp.wall_springs.push_back({state_.id[k], static_cast<std::uint32_t>(w), wc.spring[w * n + k]});
  if (kernel_->shaped()) {
    for (std::size_t p = 0; p < pl.size() && p < pl.warm.size(); ++p)
      if (pl.warm[p].valid && (pl.flags[p] & kTouching))
        cp.pair_warm.push_back({state_.id[pl.i[p]], state_.id[pl.j[p]], pl.warm[p].normal});
    for (std::size_t k = 0; k < n; ++k)
      for (std::size_t w = 0; w < scene_.walls.size(); ++w) {
        const std::size_t slot = w * n + k;
        if (slot < wc.warm.size() && wc.warm[slot].valid && (wc.flags[slot] & kTouching))
          cp.wall_warm.push_back({state_.id[k], static_cast<std::uint32_t>(w), wc.warm[slot].normal});
      }
  }
  return cp;
}

}  // namespace jamlab::core
