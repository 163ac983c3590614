#pragma once
/// \file force_kernel.hpp
/// Neighbour list, contact history and force evaluation (internal to core;
/// `Engine` is the public face). One evaluation is a list of stages, each in
/// the file of its job: the velocities at the evaluation time, then either
/// the one-thread sphere scatter, or a pair pass and a per-grain gather, for
/// spheres (sphere_contacts.cpp) or scenes with non-spherical grains
/// (shaped_contacts.cpp). The Verlet list is neighbour_list.cpp.
#include <cstdint>
#include <vector>

#include "core/contact_law.hpp"
#include "core/narrow_phase.hpp"
#include "core/spheroid_drag.hpp"
#include "core/grain_state.hpp"
#include "core/scene.hpp"

namespace jamlab::core {

/// Bits of a contact's flag byte.
/// kSettled (active set only): both grains frozen and the pair evaluated at
/// rest since, so its slots hold what any evaluation would give until one wakes.
enum ContactFlag : std::uint8_t { kTouching = 1, kSliding = 2, kSettled = 4 };

/// Verlet neighbour list of grain pairs (i < j, storage indices, sorted by (i, j))
/// with per-pair contact history and outputs, plus a per-grain index (CSR) of
/// its pairs in ascending pair order for the deterministic per-grain sum.
struct PairList {
  std::vector<std::uint32_t> i, j;   ///< pair members, storage indices
  std::vector<Vec3> spring;          ///< ξ_t per pair
  std::vector<double> damping;       ///< C_n per pair (from the pair's reduced mass)
  std::vector<Vec3> force;           ///< force on i from j
  std::vector<Vec3> moment;          ///< n × F_t per pair: torque on i is (R_i - δ/2) moment, on j (R_j - δ/2) moment (gather path only; the one-thread scatter does not store it)
  std::vector<double> overlap;       ///< δ (0 when not touching)
  std::vector<std::uint8_t> flags;   ///< ContactFlag bits
  /// Pairs with i == k are the contiguous run [i_start[k], i_start[k+1]) (the
  /// list is sorted by i); size n+1.
  std::vector<std::uint32_t> i_start;
  /// CSR of the pairs in which grain k is j, ascending: j_pair[j_start[k] ..
  /// j_start[k+1]). Every such pair has i < k, so its index is below all of
  /// k's i-side pairs: the j side then the i side is ascending pair order.
  std::vector<std::uint32_t> j_start;
  std::vector<std::uint32_t> j_pair;  ///< see j_start
  std::vector<Vec3> reference;       ///< positions at the last build
  // Scenes with non-spherical grains only (empty otherwise): torques on each
  // member (the lever arms are not along the normal), the contact normal, and
  // the narrow phase's warm start (valid only while the pair touches, so a
  // result never depends on which open pairs the Verlet list holds).
  std::vector<Vec3> torque_i;        ///< torque on i [N m]
  std::vector<Vec3> torque_j;        ///< torque on j [N m]
  std::vector<Vec3> normal;          ///< unit normal from i to j of a touching pair with a non-spherical member
  std::vector<ContactWarmStart> warm;///< narrow-phase warm start
  /// Open pairs: a proven lower bound on the gap along the stored separating
  /// axis, reduced each step by what the grains' motion could close. Scratch,
  /// not state: it only ever proves a pair apart, which is exact.
  std::vector<double> gap;
  /// Number of pairs.
  std::size_t size() const { return i.size(); }
};

/// Per (wall, grain) contact history and outputs, laid out [wall][grain].
struct WallContacts {
  std::size_t n = 0;                 ///< grains per wall row
  std::vector<Vec3> spring;          ///< ξ_t
  std::vector<Vec3> force;           ///< force on the grain
  std::vector<double> overlap;       ///< δ
  std::vector<Vec3> normal;          ///< unit normal from grain to wall
  std::vector<std::uint8_t> flags;   ///< ContactFlag bits
  std::vector<ContactWarmStart> warm;///< narrow-phase warm start (non-spherical scenes only)
  /// A contact that has just opened: drop its history (force and normal are
  /// only read while touching).
  void open(std::size_t slot) {
    spring[slot] = Vec3{};
    flags[slot] = 0;
    overlap[slot] = 0.0;
    if (!warm.empty()) warm[slot] = ContactWarmStart{};
  }
};

/// A grain–grain or grain–wall contact whose narrow phase did not converge
/// (it carried no force that step): kept so the step can be replayed.
struct NarrowPhaseFailure {
  std::size_t a = 0;       ///< storage index of the (first) grain
  std::int64_t b = -1;     ///< storage index of the second grain, or -1 for a wall
  std::size_t wall = 0;    ///< wall index when b == -1
};

/// A contact-event impulse (docs/physics.md, "Accuracy of the restitution"):
/// added to the half-step velocities after the force evaluation of the step
/// in which a sphere contact starts or ends, before the closing half kick.
struct ContactImpulse {
  std::uint32_t a = 0;   ///< storage index of the grain (pair member i)
  std::int64_t b = -1;   ///< storage index of pair member j, or -1 for a wall
  Vec3 on_a;             ///< impulse on a [N s]; b receives its opposite
};

/// Velocities the dashpots and drag see. In a step they are predicted to the
/// evaluation time, v + (dt/2) F/m from the half-step velocity and the last
/// forces; in a pure evaluation (no time passes) they are the state's
/// velocities. The kernel reads them as per-grain arrays (v_eval, w_eval:
/// the caller's, or its own, filled from this formula before the pair pass,
/// which on one thread overwrites GrainState::force as it goes).
struct VelocityPredictor {
  const Vec3* vel = nullptr;   ///< half-step (or current) velocities
  const Vec3* omg = nullptr;   ///< half-step (or current) angular velocities
  const Vec3* frc = nullptr;   ///< last forces
  const Vec3* trq = nullptr;   ///< last torques
  const double* im = nullptr;  ///< 1 / m
  const double* ii = nullptr;  ///< 1 / I
  double h = 0.0;              ///< dt / 2
  bool predict = false;        ///< false: use vel / omg as they are
  /// Non-spherical grains (null in sphere-only scenes): flag per grain, and
  /// the orientation and principal moments their inverse inertia tensor needs.
  const std::uint8_t* shaped = nullptr;
  const Quat* q = nullptr;               ///< orientations (with `shaped`)
  const Vec3* principal = nullptr;       ///< principal moments (with `shaped`)
  /// Precomputed velocities at the evaluation time, optional (Engine::step
  /// fills them in its drift pass, with the same arithmetic as the formula in
  /// v(), so they give the same bits and save the hot loop four loads and
  /// nine flops per pair member).
  const Vec3* v_eval = nullptr;
  /// Velocity of grain k at the evaluation time.
  Vec3 v(std::size_t k) const {
    if (!predict) return vel[k];
    if (v_eval != nullptr) return v_eval[k];
    return vel[k] + h * (frc[k] * im[k]);
  }
  /// Precomputed angular velocities at the evaluation time, optional, like
  /// v_eval (set by Engine::step, or by the kernel in scenes with
  /// non-spherical grains, where the prediction needs the inertia tensor:
  /// once per grain instead of once per contact).
  const Vec3* w_eval = nullptr;
  /// Angular velocity of grain k at the evaluation time.
  Vec3 w(std::size_t k) const {
    if (!predict) return omg[k];
    if (w_eval != nullptr) return w_eval[k];
    if (shaped != nullptr && shaped[k]) return omg[k] + tensor_step(k);
    return omg[k] + h * (trq[k] * ii[k]);
  }
  /// h I_lab⁻¹ τ for a non-spherical grain (out of line: the sphere path stays small).
  Vec3 tensor_step(std::size_t k) const;
};

/// Minimum-image form of a separation d in a box periodic in x (lx > 0) and
/// y (ly > 0; 0 means not periodic). Branches instead of round(): exact, and
/// grains are wrapped every step so |d| < L always holds.
[[gnu::always_inline]] inline Vec3 minimum_image(Vec3 d, double lx, double ly) {
  if (lx > 0) {
    if (d.x > 0.5 * lx) d.x -= lx;
    else if (d.x < -0.5 * lx) d.x += lx;
  }
  if (ly > 0) {
    if (d.y > 0.5 * ly) d.y -= ly;
    else if (d.y < -0.5 * ly) d.y += ly;
  }
  return d;
}

/// Raw pointers and constants of one sphere pair pass (sphere_contacts.hpp),
/// copied into a local by each thread. Why not read them through the kernel
/// and its vectors: a store to a flag byte may alias anything, so the
/// compiler would reload every vector's data pointer and every law constant
/// after each one; a local whose address never escapes cannot be aliased.
struct SpherePairView {
  const std::uint32_t* i = nullptr;   ///< pair member i
  const std::uint32_t* j = nullptr;   ///< pair member j
  const Vec3* pos = nullptr;          ///< positions
  const double* radius = nullptr;     ///< radii
  const Vec3* vel = nullptr;          ///< half-step velocities (spring increments)
  const Vec3* omg = nullptr;          ///< half-step angular velocities
  const Vec3* ve = nullptr;           ///< velocities at the evaluation time (dashpots)
  const Vec3* we = nullptr;           ///< angular velocities at the evaluation time
  const double* im = nullptr;         ///< 1/m (contact events)
  Vec3* spring = nullptr;             ///< ξ_t per pair
  const double* damping = nullptr;    ///< C_n per pair
  Vec3* force = nullptr;              ///< force on i per pair
  Vec3* moment = nullptr;             ///< n × F_t per pair
  double* overlap = nullptr;          ///< δ per pair
  std::uint8_t* flags = nullptr;      ///< ContactFlag bits per pair
  LawConstants law;                   ///< contact law
  double lx = 0, ly = 0;              ///< periodic lengths (0: not periodic)
  double dt = 0;                      ///< time step [s]
  double h = 0;                       ///< dt / 2 (contact events)
  bool update = false;                ///< advance the springs (a step, not a pure evaluation)
  bool corrections = false;           ///< contact events on
  std::vector<std::vector<ContactImpulse>>* impulses = nullptr;  ///< per-thread event lists
  Vec3* gforce = nullptr;             ///< grain forces (the one-thread scatter only)
  Vec3* gtorque = nullptr;            ///< grain torques (the one-thread scatter only)
};

/// Raw pointers and constants of the per-grain pass for spheres: body force,
/// drag and wall contacts of one grain (sphere_contacts.hpp), copied into a local
/// by each thread for the reason given at SpherePairView.
struct SphereGrainView {
  const Vec3* pos = nullptr;          ///< positions
  const Vec3* vel = nullptr;          ///< half-step velocities
  const Vec3* omg = nullptr;          ///< half-step angular velocities
  const Vec3* ve = nullptr;           ///< velocities at the evaluation time
  const Vec3* we = nullptr;           ///< angular velocities at the evaluation time
  Vec3* gforce = nullptr;             ///< grain forces: the running sums the walls add to
  Vec3* gtorque = nullptr;            ///< grain torques: the running sums the walls add to
  const double* radius = nullptr;     ///< radii
  const double* mass = nullptr;       ///< masses
  const double* density = nullptr;    ///< grain densities
  const double* im = nullptr;         ///< 1/m (contact events; null without them)
  const double* wall_damping = nullptr;  ///< C_n of a wall contact per grain
  const Wall* wall = nullptr;         ///< the scene's walls
  std::size_t nw = 0;                 ///< number of walls
  std::size_t n = 0;                  ///< grains per wall row
  Vec3* wspring = nullptr;            ///< wall ξ_t, [wall][grain]
  Vec3* wforce = nullptr;             ///< wall contact force on the grain
  Vec3* wnormal = nullptr;            ///< wall contact normal
  double* woverlap = nullptr;         ///< wall contact δ
  std::uint8_t* wflags = nullptr;     ///< wall contact flags
  ContactWarmStart* wwarm = nullptr;  ///< wall warm starts (null in sphere scenes)
  LawConstants law;                   ///< contact law
  Vec3 gravity;                       ///< g
  double rho_f = 0;                   ///< fluid density
  double eta = 0;                     ///< fluid viscosity
  double dt = 0;                      ///< time step [s]
  double h = 0;                       ///< dt / 2
  bool update = false;                ///< advance the springs
  bool corrections = false;           ///< contact events on
  std::vector<std::vector<ContactImpulse>>* impulses = nullptr;  ///< per-thread wall event lists
};

/// A grain's running force and torque sums, and the largest wall overlap met
/// (passed by value through the inlined per-grain steps, so they stay in registers).
struct GrainSum {
  Vec3 f;              ///< force [N]
  Vec3 tq;             ///< torque [N m]
  double worst = 0.0;  ///< largest wall overlap [m]
};

/// Evaluates all forces of a scene on a GrainState.
class ForceKernel {
 public:
  /// Prepare for a scene, which must outlive the kernel (the engine's own);
  /// `skin` is the Verlet skin [m], `dt` the time step (the contact
  /// corrections calibrate C_n to it).
  ForceKernel(const Scene& scene, double skin, double dt);

  /// Rebuild the list now (sizing the wall rows for the grain count);
  /// carries springs of surviving pairs.
  void rebuild(const GrainState& s);
  /// Rebuild when `max_displacement2` (largest squared displacement since the
  /// last build, measured by the caller) exceeds (skin/2)², or when forced.
  void update_neighbours(const GrainState& s, bool force, double max_displacement2);
  /// Refresh per-grain derived constants (wall damping) after grains change.
  void refresh_grain_constants(const GrainState& s);
  /// Change the time step the damping is calibrated to (the adaptive step):
  /// C_n of every listed pair and wall contact, as a list build at `dt` gives.
  void set_dt(double dt, const GrainState& s);
  /// True when the list is valid for n grains (no forced rebuild pending).
  bool list_valid(std::size_t n) const { return pairs.reference.size() == n; }
  /// Compute F and τ on every grain into s.force / s.torque. `pred` gives the
  /// velocities at the evaluation time; s.velocity / s.angular_velocity hold
  /// the half-step velocities used for spring increments. When `update` is
  /// false, springs are left untouched (a pure evaluation, no time passes).
  void compute(GrainState& s, const VelocityPredictor& pred, double dt, bool update);

  /// Add the contact-event impulses of the last compute() to the velocities
  /// (`im`: 1/m per grain): pair events in ascending pair index, then wall
  /// events in ascending grain and wall order, whatever the thread count.
  void apply_impulses(GrainState& s, const double* im) const;

  /// Drop grain slot r from all contact data (indices above r shift down by one).
  void erase_grain(std::size_t r, std::size_t n_before);
  /// Append an empty slot for a new grain at the end.
  void append_grain(std::size_t n_before);

  /// Largest overlap δ in the last compute(), as a fraction of the smallest
  /// radius present (division-free in the loop; conservative for polydisperse scenes).
  double max_overlap_fraction() const { return max_overlap_fraction_; }
  /// The touching contact with the largest overlap in the last compute():
  /// storage indices (b = -1 for a wall, then `wall` is its index), for error
  /// messages. A serial scan: only called once a blow-up is found.
  struct WorstContact {
    std::size_t a = 0;
    std::int64_t b = -1;
    std::size_t wall = 0;
    double overlap = 0;
  };
  /// See WorstContact.
  WorstContact worst_contact(std::size_t n) const;
  /// Have each compute() of a sphere scene record the fastest closing speed
  /// (closing_speed.hpp) over the pairs and walls it evaluates: the adaptive
  /// step's collision test, read by Engine::next_dt in place of a pass of
  /// its own over every pair.
  void track_closing(bool on) { track_closing_ = on; }
  /// True when the last compute() recorded that speed and no contact event
  /// has changed a velocity since: every sphere path, never the shaped one.
  bool closing_known() const { return closing_known_; }
  /// The fastest closing speed of the last compute() [m/s] (when closing_known()).
  double fastest_closing() const { return closing_; }
  /// Verlet rebuilds so far.
  std::int64_t builds() const { return builds_; }
  /// True when some grain is non-spherical (the narrow phase is in use).
  bool shaped() const { return any_shaped_; }
  /// Per grain 1 for a non-spherical one (current after rebuild()); null when every grain is a sphere.
  const std::uint8_t* shaped_flags() const { return any_shaped_ ? shaped_.data() : nullptr; }
  /// Narrow-phase outcome counts since construction (summed over threads in thread order).
  const NarrowPhaseCounters& narrow_phase_counters() const { return counters_; }
  /// Contacts whose narrow phase failed since the last clear (order may vary with threads; at most 64 kept).
  const std::vector<NarrowPhaseFailure>& narrow_phase_failures() const { return failures_; }
  /// Forget the recorded failures.
  void clear_narrow_phase_failures() { failures_.clear(); }

  /// Minimum-image form of a separation in the periodic directions.
  Vec3 min_image(Vec3 d) const { return minimum_image(d, lx_, ly_); }

  /// The active set (Integration::active_set). `frozen` holds 1 per frozen
  /// grain (size n, or empty: every grain moves). A frozen grain has zero
  /// velocity and its evaluation velocities are zero, so a pair of two
  /// frozen grains evaluated without a spring update gives the same bits
  /// every time: a step evaluates it once (kSettled) and skips it after.
  /// The caller marks the lists stale when `frozen` changes.
  std::vector<std::uint8_t> frozen;
  /// Grains not frozen, ascending (valid after refresh_active_lists).
  const std::vector<std::uint32_t>& moving() const { return moving_; }
  /// Grains whose sums a step recomputes, ascending: the moving ones and the
  /// frozen ones with a pair still evaluated (the others keep their forces).
  const std::vector<std::uint32_t>& gathered() const { return gathered_; }
  /// Pairs evaluated this step: all but those of two frozen grains already
  /// evaluated at rest, ascending (valid after refresh_active_lists).
  const std::vector<std::uint32_t>& live_pairs() const { return live_pairs_; }
  /// Mark the active lists stale (a grain froze or woke, grains changed).
  void mark_active_stale() { active_stale_ = true; }
  /// Rebuild moving(), gathered() and the evaluated pairs when stale (and
  /// after a list build): serial, in ascending order.
  void refresh_active_lists(std::size_t n);
  /// After a gather pass with the active set: the frozen grains it gathered
  /// have their sums at rest (serial; marks the lists stale when one of them
  /// has no pair left to evaluate).
  void note_rest_sums();
  /// True when the active set is in use (frozen sized to the grains).
  bool active_set() const { return !frozen.empty(); }

  PairList pairs;        ///< grain–grain list and history
  WallContacts walls;    ///< grain–wall history
  /// Velocities and angular velocities at the evaluation time (scratch, a
  /// function of the state): Engine::step's drift pass writes them for the
  /// dashpots; compute() fills them itself when the predictor brings none.
  std::vector<Vec3> v_eval, w_eval;

 private:
  /// Result of one grain–grain evaluation.
  struct PairResult {
    bool touching = false;
    bool failed = false;  ///< the narrow phase failed (the pair counts as open)
    Vec3 force;   ///< force on i
    Vec3 moment;  ///< n × F_t; torque on each grain is its lever arm (R - δ/2) times this
    double overlap = 0;
  };
  void build(const GrainState& s);
  bool open_pair_proven_apart(const GrainState& s, std::size_t p, const Vec3& d, double dt,
                              NarrowPhaseCounters& counters);
  PairResult evaluate_shaped_pair(const GrainState& s, const VelocityPredictor& pred, double dt, bool update,
                                  std::size_t p, NarrowPhaseCounters& counters);
  double shaped_wall_forces(const GrainState& s, const Vec3& v_eval, const Vec3& w_eval, double dt, bool update,
                            std::size_t k, Vec3& f, Vec3& tq, NarrowPhaseCounters& counters);
  void note_failure(const NarrowPhaseFailure& f);
  // The stages of compute(); each returns the largest overlap it met.
  /// pred with its velocities at the evaluation time as arrays (the caller's, the state's, or v_eval/w_eval).
  VelocityPredictor evaluation_velocities(const VelocityPredictor& pred, std::size_t n, bool par);
  /// Empty the per-thread event lists, one list per thread of this compute().
  void clear_impulses(bool par);
  /// Spheres on one thread: body forces, then each pair added to its grains
  /// as it is evaluated (ascending pair index, the gather's order), then the walls.
  /// With `track`, each of the three sphere passes raises closing_ by the
  /// closing speeds of what it evaluates (pairs of a moving grain, moving
  /// grains' walls).
  double sphere_scatter(GrainState& s, const VelocityPredictor& pred, double dt, bool update, bool track);
  /// Spheres on any thread count: pass 1, every pair into its own slots,
  /// then pass 2, each grain sums body force, its pairs in ascending pair
  /// index (open ones skipped while fewer than 40 % of the pairs touch) and
  /// its walls; both passes in one parallel region.
  double sphere_passes(GrainState& s, const VelocityPredictor& pred, double dt, bool update, bool par, bool track);
  /// Pass 1 with non-spherical grains: narrow phase for pairs with a shaped member, the sphere kernel otherwise.
  double shaped_pairs(GrainState& s, const VelocityPredictor& pred, double dt, bool update, bool par,
                      std::int64_t& touching);
  /// Pass 2 with non-spherical grains: body force and drag, touching pairs, walls.
  double shaped_gather(GrainState& s, const VelocityPredictor& pred, double dt, bool update, bool par);
  /// The active set's passes for spheres, in one parallel region: pass 1
  /// over the evaluated pairs only, a pair of two frozen grains at rest (no
  /// spring update, no events) and marked kSettled; pass 2 over the gathered
  /// grains only, a frozen one's walls at rest.
  double sphere_passes_active(GrainState& s, const VelocityPredictor& pred, double dt, bool par, bool track);
  SpherePairView sphere_pair_view(GrainState& s, const Vec3* ve, const Vec3* we, const double* im, double dt,
                                  bool update);
  SphereGrainView sphere_grain_view(GrainState& s, const Vec3* ve, const Vec3* we, const double* im, double dt,
                                    bool update);

  const Scene& scene_;  ///< the engine's scene
  LawConstants law_;
  LawConstants wall_law_;  ///< law_ with the walls' μ (ContactLaw::wall_friction)
  double skin_;
  double dt_;           ///< the time step the damping is calibrated to
  double zeta_ = 0;     ///< damping ratio ζ of the law
  double lx_ = 0, ly_ = 0;
  std::int64_t builds_ = 0;
  double max_overlap_fraction_ = 0;
  bool track_closing_ = false;  ///< see track_closing()
  bool closing_known_ = false;  ///< see closing_known()
  double closing_ = 0.0;        ///< see fastest_closing()
  double rmin_ = 1.0;
  std::vector<double> wall_damping_;  ///< C_n per grain for wall contacts (m* = m)
  // Non-spherical grains.
  bool any_shaped_ = false;
  std::vector<std::uint8_t> shaped_;           ///< 1 for a non-spherical grain
  std::vector<SpheroidResistance> drag_;       ///< Stokes resistance per shaped grain (η > 0)
  std::vector<OrientedShape> oriented_;        ///< each shaped grain's oriented shape this step (shaped_pairs)
  std::vector<NarrowPhaseCounters> thread_counters_;
  NarrowPhaseCounters counters_;
  std::vector<NarrowPhaseFailure> failures_;
  // Contact corrections (Integration::contact_corrections): the calibrated
  // C_n always; the events on for this compute() when time passes (a step,
  // not a pure evaluation). Events are rare, so each thread lists its own, in
  // the ascending order of its static block; capacity is kept between steps.
  bool corrections_ = false;
  std::vector<std::vector<ContactImpulse>> pair_impulses_, wall_impulses_;
  std::vector<double> spin_bound_;             ///< I_max / I_min per grain: |ω| during a free rotation <= this × |ω| at its ends
  // The active set's lists (refresh_active_lists); stale after any change
  // of `frozen`, a list build or a pair settling.
  std::vector<std::uint32_t> moving_, gathered_, live_pairs_;
  std::vector<std::uint8_t> needs_gather_;
  /// 1 for a frozen grain whose sums were formed at rest since it froze: a
  /// grain freezes at the end of a moving step, with forces that hold its
  /// last dashpot terms, and is gathered once more at rest whatever its
  /// pairs, so its stored force is a function of the state alone (not of
  /// which pairs the neighbour list happens to hold).
  std::vector<std::uint8_t> rest_summed_;
  /// One thread's results in sphere_passes and sphere_passes_active, on its own cache line.
  struct alignas(64) ThreadPartial {
    double pair_worst = 0;
    double grain_worst = 0;
    std::int64_t touching = 0;
    double closing = 0;
    bool settled = false;
  };
  std::vector<ThreadPartial> thread_partials_;
  /// Inside a pass's parallel region, after the barrier that ends its pair
  /// loop: true when fewer than 40 % of the `listed` pairs touch (every
  /// thread's count in `part` summed, exact in any order), so the gather
  /// skips open pairs.
  static bool sparse_gather(const ThreadPartial* part, std::size_t listed);
  /// One ThreadPartial per thread a pass may use (kept between steps).
  ThreadPartial* partials(bool par);
  bool active_stale_ = true;
  // Scratch, reused between builds (no allocation in steady state).
  std::vector<std::uint32_t> cell_start_, cell_items_, cell_of_;
  std::vector<std::vector<std::uint32_t>> thread_i_, thread_j_;
};

}  // namespace jamlab::core
