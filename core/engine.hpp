#pragma once
/// \file engine.hpp
/// The DEM engine: runtime state of one scene (OpenMM's `Context`).
///
/// One step (velocity Verlet, second order):
///   1. half kick   v += F/m dt/2, ω += τ/I dt/2; drift x += v dt (periodic wrap);
///   2. forces at x(t+dt) with the velocity predicted to t+dt
///      (v + a(t) dt/2) for the dissipative terms and the half-step velocity for
///      the tangential spring increment; grain–grain pairs are evaluated in
///      parallel into per-pair slots, then each grain sums its pairs in
///      ascending pair order (thread-count independent, rule 3);
///   3. half kick   v += F/m dt/2.
/// With Integration::adaptive on, dt changes between steps (adaptive_step):
/// the closing kick of a step uses the step's own dt/2, the next opening kick
/// the next dt/2.
/// Failures are reported by throwing `core::Error`; core never logs.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/checkpoint.hpp"
#include "core/error.hpp"
#include "core/grain_state.hpp"
#include "core/narrow_phase.hpp"
#include "core/scene.hpp"
#include "core/stability.hpp"

namespace jamlab::core {

/// Instantaneous counts and energies for monitoring and the blow-up detector.
struct EngineDiagnostics {
  double kinetic_energy = 0;      ///< Σ ½mv² + ½Iω² [J]
  double elastic_energy = 0;      ///< Σ ½k_n δ² + ½k_t |ξ_t|² [J]
  double potential_energy = 0;    ///< Σ m g_eff · (-x) [J] relative to the origin
  std::int64_t contacts = 0;      ///< force-bearing contacts (grain–grain + grain–wall)
  std::int64_t wall_contacts = 0; ///< of which grain–wall
  std::int64_t neighbour_pairs = 0; ///< pairs in the Verlet list
  std::int64_t list_builds = 0;   ///< Verlet list rebuilds so far
  double max_overlap_fraction = 0;///< max δ / min(R_i, R_j)
};

/// Per-contact data for analysis: one entry per force-bearing contact.
struct ContactRecord {
  std::size_t i = 0;          ///< storage index of the first grain
  std::int64_t j = -1;        ///< storage index of the second grain, or -1 for a wall
  std::uint32_t wall = 0;     ///< wall index when j == -1
  double overlap = 0;         ///< δ [m]
  Vec3 normal;                ///< unit normal from i towards j (or towards the wall)
  Vec3 force;                 ///< force on i [N]
  bool sliding = false;       ///< tangential force at the Coulomb limit
};

class ForceKernel;
struct VelocityPredictor;

/// The runtime engine. Not copyable; one per scene.
class Engine {
 public:
  /// Build from a scene and initial grains; ids 0..n-1 in the order given.
  /// Throws Error(InvalidScene | TimeStepTooLarge).
  Engine(const Scene& scene, const std::vector<GrainSpec>& grains);
  /// Restore from a checkpoint. The time step is the checkpoint's unless the
  /// scene sets an explicit integration.dt (then that one, checked against the limit).
  Engine(const Scene& scene, const Checkpoint& checkpoint);
  ~Engine();
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  /// Advance n steps. Throws Error(BlowUp) naming the step and grain.
  void step(std::int64_t n = 1);

  /// Add a grain; returns its new id. Forces are refreshed so the state is consistent.
  GrainId add_grain(const GrainSpec& spec);
  /// Remove the grain with this id (its contacts and springs go with it).
  void remove_grain(GrainId id);

  /// The stability certificate from the current forces, `passed` judged by
  /// `t`. A grain with fewer than `t.constrained_contacts` force-bearing
  /// contacts is free: left out of the kinetic ratio and held to
  /// `t.free_force_ratio` instead of `t.max_force_ratio`.
  StabilityCertificate stability(const StabilityThresholds& t = {}) const;
  /// Monitoring values (energies, counts).
  EngineDiagnostics diagnostics() const;
  /// Force-bearing contacts in canonical order (pairs by (i, j), then walls by (i, wall)).
  std::vector<ContactRecord> contacts() const;

  /// Full integrator state.
  Checkpoint checkpoint() const;

  /// Current grain state (read only).
  const GrainState& grains() const { return state_; }
  /// Storage index of a grain id, or nullopt when absent.
  std::optional<std::size_t> index_of(GrainId id) const;
  /// The scene this engine runs.
  const Scene& scene() const { return scene_; }
  /// Time step in use [s] (the next step's, with the adaptive step).
  double dt() const { return dt_; }
  /// The base step [s]: dt of a fixed-step run, and the adaptive step's floor.
  double base_dt() const { return dt_base_; }
  /// The adaptive step's ceiling before Integration::adaptive.limit_fraction
  /// [s]: the stability limit with every mode stiffened by s f, s the largest
  /// (z_i + z_j)/2 over touching contacts now (z: touching contacts of a
  /// grain; a wall counts as z = 1) and f the largest 1 + m r_b² / I_min of
  /// a non-spherical grain (1 for spheres).
  double adaptive_limit() const;
  /// Contact time and limit for the most restrictive reduced mass present.
  ContactTimes limits() const;
  /// Steps taken so far.
  std::int64_t step_count() const { return step_; }
  /// Simulated time [s].
  double time() const { return time_; }
  /// Effective gravity (with buoyancy) for a grain of density rho.
  Vec3 effective_gravity(double rho) const;
  /// True when some grain is non-spherical (the narrow phase is in use).
  bool shaped() const;
  /// Narrow-phase outcome counts since this engine was built (cumulative).
  NarrowPhaseCounters narrow_phase_counters() const;
  /// Grains frozen by the active set now (0 without it).
  std::size_t frozen_count() const;
  /// True when grain storage index k is frozen by the active set.
  bool frozen(std::size_t k) const { return k < activity_.size() && activity_[k] == kFrozen; }
  /// What Engine::step's adaptive collision test saw while audited (tests).
  struct ClosingAudit {
    std::int64_t recorded = 0;  ///< steps whose force passes recorded the fastest closing speed
    std::int64_t differed = 0;  ///< of those, steps where it differed from the scan over every pair and wall
    double largest = 0.0;       ///< the largest scanned speed of those steps [m/s]
  };
  /// With `on`, each adaptive step decides by the scan over every pair and
  /// wall and compares it with the value the force passes recorded (the
  /// default decides by that value where there is one).
  void audit_closing(bool on) { audit_closing_ = on; }
  /// The counts since the audit was turned on (see ClosingAudit).
  ClosingAudit closing_audit() const { return closing_audit_; }
  /// Contacts whose narrow phase failed since the last call (sorted by ids,
  /// each once; at most 64 are kept), and forget them.
  std::vector<ContactFailure> take_narrow_phase_failures();

 private:
  void validate_scene() const;
  void choose_dt();
  double next_dt(double dt);
  double fastest_closing() const;
  void set_dt(double dt);
  void ensure_neighbours(bool force_rebuild);
  void compute_forces();
  void check_blowup();
  void refresh_derived();
  void reset_energy_baseline();
  VelocityPredictor current_velocities() const;
  // The active set (engine_active.cpp).
  void start_active_set(const std::vector<std::int32_t>& from, const std::vector<Vec3>& anchors,
                        const std::vector<Quat>& orientations, bool settled);
  bool tracks_rotation() const;
  void begin_rest_run(std::size_t k);
  bool at_rest(std::size_t k, bool with_drift) const;
  bool held_frozen(std::size_t k, std::int32_t z) const;
  std::int32_t touching_contacts(std::size_t k) const;
  void sync_frozen();
  bool wake_pass(bool rest_step);
  void rest_check();
  double kinetic_ratio(std::size_t k) const;
  bool stirred() const;
  void freeze(std::size_t k);
  void wake(std::size_t k);

  Scene scene_;
  GrainState state_;
  std::unique_ptr<ForceKernel> kernel_;
  double dt_ = 0;
  double dt_base_ = 0;  // dt_ of a fixed-step run; the adaptive step's floor
  mutable std::vector<std::int32_t> touching_;  // adaptive_limit's per-grain contact counts (scratch)
  std::int64_t step_ = 0;
  double time_ = 0;
  GrainId next_id_ = 0;
  // Derived per-grain constants, not part of the checkpoint (the kernel owns
  // its own: shape flags, wall damping, drag, and the evaluation velocities).
  std::vector<double> inv_mass_, inv_inertia_;
  // The active set's per-grain state (Checkpoint::activity); empty without it.
  std::vector<std::int32_t> activity_;
  std::vector<Vec3> rest_anchor_;  // Checkpoint::rest_anchor
  std::vector<Quat> rest_orientation_;  // Checkpoint::rest_orientation; empty unless tracks_rotation()
  double last_energy_ = 0;
  double last_active_ = 0;
  bool have_last_energy_ = false;
  bool audit_closing_ = false;        ///< see audit_closing()
  ClosingAudit closing_audit_;        ///< see closing_audit()
};

}  // namespace jamlab::core
