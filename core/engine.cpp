#include "core/engine.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/contact_law.hpp"
#include "core/force_kernel.hpp"
#include "core/quat.hpp"
#include "core/rigid_body.hpp"
#include "core/superellipsoid.hpp"

namespace jamlab::core {

namespace {
constexpr double kPi = 3.14159265358979323846;

std::string fmt(double v) {
  std::ostringstream o;
  o.precision(6);
  o << v;
  return o.str();
}

/// Sets the OpenMP thread count for the lifetime of a call and restores it.
class ThreadScope {
 public:
  explicit ThreadScope(int threads) : saved_(omp_get_max_threads()) {
    if (threads > 0) omp_set_num_threads(threads);
  }
  ~ThreadScope() { omp_set_num_threads(saved_); }

 private:
  int saved_;
};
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
    throw Error(ErrorKind::InvalidScene, where + "radius must be > 0, got " + fmt(g.radius));
  if (!(g.density > 0.0) || !std::isfinite(g.density))
    throw Error(ErrorKind::InvalidScene, where + "density must be > 0, got " + fmt(g.density));
  if (!is_finite(g.position) || !is_finite(g.velocity) || !is_finite(g.angular_velocity))
    throw Error(ErrorKind::InvalidScene, where + "position and velocities must be finite");
  if (g.shaped()) {
    const std::string why = validate(Superellipsoid{g.semi_axes.x, g.semi_axes.y, g.semi_axes.z, g.exponent});
    if (!why.empty()) throw Error(ErrorKind::InvalidScene, where + why);
    const double qn = norm2(g.orientation);
    if (!(std::abs(qn - 1.0) < 1e-6))
      throw Error(ErrorKind::InvalidScene, where + "orientation must be a unit quaternion, |q|^2 = " + fmt(qn));
  }
  if (sc.fluid.density >= g.density)
    throw Error(ErrorKind::InvalidScene, where + "fluid density " + fmt(sc.fluid.density) +
                                             " >= grain density " + fmt(g.density) +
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
  if (scene_.integration.dt <= 0.0 && cp.dt > 0.0) dt_ = cp.dt;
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
  reset_energy_baseline();
}

Engine::~Engine() = default;

void Engine::validate_scene() const {
  const ContactLaw& l = scene_.law;
  auto bad = [](const std::string& m) { throw Error(ErrorKind::InvalidScene, m); };
  if (!(l.kn > 0.0) || !std::isfinite(l.kn)) bad("contact law: kn must be > 0, got " + fmt(l.kn));
  if (!(l.restitution > 0.0 && l.restitution <= 1.0))
    bad("contact law: restitution must be in (0, 1], got " + fmt(l.restitution));
  if (!(l.friction >= 0.0)) bad("contact law: friction must be >= 0, got " + fmt(l.friction));
  if (std::isnan(l.wall_friction)) bad("contact law: wall_friction must be a number (negative: the grains' friction)");
  if (!(l.kt_over_kn >= 0.0)) bad("contact law: kt_over_kn must be >= 0, got " + fmt(l.kt_over_kn));
  if (!(l.ct_over_cn >= 0.0)) bad("contact law: ct_over_cn must be >= 0, got " + fmt(l.ct_over_cn));
  if (!(scene_.fluid.viscosity >= 0.0)) bad("fluid: viscosity must be >= 0");
  if (!(scene_.fluid.density >= 0.0)) bad("fluid: density must be >= 0");
  if (!is_finite(scene_.gravity)) bad("gravity must be finite");
  const Integration& in = scene_.integration;
  if (!(in.dt >= 0.0)) bad("integration: dt must be >= 0 (0 = from the contact time)");
  if (!(in.dt_fraction > 0.0)) bad("integration: dt_fraction must be > 0");
  if (!(in.skin_fraction > 0.0)) bad("integration: skin_fraction must be > 0");
  if (in.blowup_check_interval < 1) bad("integration: blowup_check_interval must be >= 1");
  for (const Wall& w : scene_.walls)
    if (w.kind == Wall::Kind::Cylinder && !(w.radius > 0.0)) bad("cylinder wall: radius must be > 0");
  const Periodicity& p = scene_.periodic;
  if (p.x && !(p.x_hi > p.x_lo)) bad("periodic x: x_hi must be > x_lo");
  if (p.y && !(p.y_hi > p.y_lo)) bad("periodic y: y_hi must be > y_lo");
}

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
                "time step " + fmt(dt_) + " s exceeds the stability limit " + fmt(t.stability_limit) +
                    " s (contact time t_c = " + fmt(t.contact_time) +
                    " s for the lightest pair); lower dt or set integration.force_dt");
  }
}

std::optional<std::size_t> Engine::index_of(GrainId id) const {
  const auto it = std::lower_bound(state_.id.begin(), state_.id.end(), id);
  if (it == state_.id.end() || *it != id) return std::nullopt;
  return static_cast<std::size_t>(it - state_.id.begin());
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
  double h = 0, dt = 0;                 ///< dt/2, dt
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
    vel[k] += (h * im[k]) * frc[k];
    if (shaped != nullptr && shaped[k]) omg[k] += angular_velocity_lab(ori[k], h * trq[k], pin[k]);
    else omg[k] += (h * ii[k]) * trq[k];
    return is_finite(vel[k]) && is_finite(omg[k]) && is_finite(pos[k]);
  }
};

}  // namespace

void Engine::step(std::int64_t nsteps) {
  if (nsteps <= 0) return;
  ThreadScope ts(scene_.threads);
  const std::size_t n = state_.size();
  if (inv_mass_.size() != n) refresh_derived();
  const double h = 0.5 * dt_;
  const double dt = dt_;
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
#pragma omp parallel if (par)
    {
      const StepView v = base;
#pragma omp for schedule(static) reduction(max : d2)
      for (std::size_t k = 0; k < n; ++k) d2 = std::max(d2, v.kick_drift(k, list_ok));
    }
    return d2;
  };

  double disp2 = drift_pass();
  for (std::int64_t it = 0; it < nsteps; ++it) {
    kern.update_neighbours(s, false, disp2);
    kern.compute(s, predictor, dt, true);
    // Contact-event impulses into the half-step velocities, before the closing kick.
    if (corrections) kern.apply_impulses(s, view.im);
    ++step_;
    time_ = static_cast<double>(step_) * dt_;  // no drift from repeated addition
    if (kern.max_overlap_fraction() > scene_.integration.max_overlap_fraction) {
      const auto w = kern.worst_contact(n);
      const std::string who =
          w.b >= 0 ? "grains " + std::to_string(s.id[w.a]) + " and " + std::to_string(s.id[static_cast<std::size_t>(w.b)])
                   : "grain " + std::to_string(s.id[w.a]) + " and wall \"" + scene_.walls[w.wall].name + "\"";
      throw Error(ErrorKind::BlowUp,
                  "blow-up at step " + std::to_string(step_) + ": " + who + " overlap by " +
                      fmt(kern.max_overlap_fraction()) + " of the smallest radius (limit " +
                      fmt(scene_.integration.max_overlap_fraction) + "); dt " + fmt(dt_) +
                      " s, stability limit " + fmt(limits().stability_limit) + " s");
    }
    // The closing kick of this step and the opening kick and drift of the
    // next share one pass over the grains (same arithmetic as two passes),
    // except after the last step and where the energy check needs the
    // full-step velocities.
    const bool fuse = it + 1 < nsteps && step_ % check != 0;
    bool finite = true;
    disp2 = 0.0;
    const StepView base = with_reference();
    const bool list_ok = base.reference != nullptr;
    if (fuse) {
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
                                             " has a non-finite position or velocity (dt " + fmt(dt_) +
                                             " s, stability limit " + fmt(limits().stability_limit) + " s)");
      }
    }
    if (!fuse) {
      if (step_ % check == 0) check_blowup();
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
                      fmt(last_energy_) + " J to " + fmt(e) + " J; fastest grain " +
                      std::to_string(state_.size() ? state_.id[worst] : 0) + " at " +
                      fmt(std::sqrt(std::max(vmax, 0.0))) + " m/s (dt " + fmt(dt_) +
                      " s, stability limit " + fmt(limits().stability_limit) + " s)");
    }
  }
  last_energy_ = e;
  last_active_ = d.kinetic_energy + d.elastic_energy;
  have_last_energy_ = true;
}

GrainId Engine::add_grain(const GrainSpec& spec) {
  validate_grain(spec, scene_, state_.size());
  ThreadScope ts(scene_.threads);
  const std::size_t n = state_.size();
  push_grain(state_, spec, next_id_);
  kernel_->append_grain(n);
  refresh_derived();
  kernel_->rebuild(state_);
  kernel_->compute(state_, current_velocities(), dt_, false);
  reset_energy_baseline();
  return next_id_++;
}

void Engine::remove_grain(GrainId id) {
  const auto idx = index_of(id);
  if (!idx) throw Error(ErrorKind::UnknownGrain, "no grain with id " + std::to_string(id));
  ThreadScope ts(scene_.threads);
  const std::size_t n = state_.size();
  state_.erase(*idx);
  kernel_->erase_grain(*idx, n);
  refresh_derived();
  kernel_->rebuild(state_);
  // F(t) without the removed grain, at the same instant (no spring increment).
  kernel_->compute(state_, current_velocities(), dt_, false);
  reset_energy_baseline();
}

Checkpoint Engine::checkpoint() const {
  Checkpoint cp;
  cp.grains = state_;
  cp.step = step_;
  cp.time = time_;
  cp.dt = dt_;
  cp.next_id = next_id_;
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
