#pragma once
/// \file record.hpp
/// What the ledger stores next to each state: the step record, the RNG key,
/// optional per-grain observables, the simulation box, and verify() findings.
/// Plain values; the HDF5 layout is in docs/ledger-format.md.
#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/stability.hpp"
#include "core/vec3.hpp"
#include "ledger/state_hash.hpp"

namespace jamlab::ledger {

/// Quiet NaN: "not computed (yet)". Fields that a later stage fills stay NaN until then.
inline constexpr double kNotComputed = std::numeric_limits<double>::quiet_NaN();

/// Key of the counter-based generator (core::CounterRng): campaign seed and
/// purpose. The counters (step, grain id, attempt) need no storage.
struct RngKey {
  std::uint64_t seed = 0;     ///< campaign seed
  std::uint64_t purpose = 0;  ///< core::RngPurpose as an integer (0: none recorded)
  bool operator==(const RngKey&) const = default;
};

/// The mechanical-stability certificate of the relaxation that produced a state.
struct Certificate {
  double kinetic_ratio = kNotComputed;      ///< mean (½mv² + ½Iω²) / (m g R), constrained grains
  double unbalanced_force = kNotComputed;   ///< mean |F_net| / mean |F_contact|
  double unbalanced_torque = kNotComputed;  ///< mean |τ_net| / (mean |F_contact| · mean R)
  double sliding_fraction = kNotComputed;   ///< sliding / force-bearing contacts
  double max_force_ratio = kNotComputed;    ///< max over constrained grains of |F_net| / (m g)
  std::int64_t free_grains = -1;            ///< grains below stability.constrained_contacts (-1: not recorded)
  double free_kinetic_ratio = kNotComputed; ///< largest kinetic ratio among those free grains
  /// Largest |F_net| / (m g) among the free grains; not computed in step files
  /// written before the field existed (their max_force_ratio covers all grains).
  double free_force_ratio = kNotComputed;
  std::int64_t contacts = -1;               ///< force-bearing contacts (-1: not recorded)
  bool passed = false;                      ///< all measures below their thresholds
  bool hit_step_limit = false;              ///< relaxation stopped at its step limit, not by passing
  /// The last rest window of the relaxation (docs/physics.md, "The end of a
  /// relaxation"): steps it spanned (-1: no window, the certificate alone).
  std::int64_t window_steps = -1;
  double window_max_displacement = kNotComputed;  ///< largest |Δx| / R of a constrained grain over it
  double window_mean_displacement = kNotComputed; ///< mean |Δx| / R of the constrained grains over it
  double window_dphi = kNotComputed;              ///< |Δφ| of the bulk over it
  std::int64_t window_moving_free = -1;           ///< free grains that moved more than the max tolerance over it

  /// Copy core's certificate; `hit_limit` says whether the relaxation ran out of steps.
  static Certificate from(const core::StabilityCertificate& c, bool hit_limit);
};

/// One step of a campaign. Step 0 is the prepared packing; step k > 0 is the
/// k-th removal. Fields marked "filled by append" are overwritten by the ledger.
struct StepRecord {
  std::int64_t step = 0;           ///< step index (filled by append)
  std::int64_t parent_step = -1;   ///< k - 1, or -1 for step 0 (filled by append)
  Hash128 parent_hash;             ///< step hash of the parent (step 0: of the branch source, or zero) (filled)
  Hash128 step_hash;               ///< XXH3-128 of (parent hash, parameters, RNG key, code revision) (filled)
  Hash128 state_hash;              ///< XXH3-128 of the state's canonical bytes (filled)
  std::int64_t grains = 0;         ///< grains present in the state (filled)
  std::int64_t integrator_step = 0;///< core::Checkpoint::step of the state (filled)
  double time = 0;                 ///< core::Checkpoint::time of the state [s] (filled)

  std::int64_t removed_id = -1;    ///< id of the grain removed by this step; -1 for step 0
  std::int64_t removed_z = -1;     ///< its contact number z before removal; -1 when not recorded
  double phi_before = kNotComputed;        ///< packing fraction before the removal
  double phi_after = kNotComputed;         ///< packing fraction after relaxation
  double displacement_avg = kNotComputed;  ///< mean displacement since the parent, D_avg / R
  /// The same mean over the constrained grains only (≥ stability.constrained_contacts
  /// contacts after the relaxation), still over the mean radius (docs/fidelity.md)
  double displacement_avg_constrained = kNotComputed;
  double mean_z = kNotComputed;            ///< mean contact number Z after relaxation
  double chi_theta = kNotComputed;         ///< χ_θ, eq. 3 as printed (0.5 for random orientations)
  double chi_theta_normalised = kNotComputed; ///< χ_θ normalised: 0 random, 1 all flat
  double s2 = kNotComputed;                ///< nematic order S2 (largest Q eigenvalue)
  std::array<double, 3> q_eigenvalues{kNotComputed, kNotComputed, kNotComputed}; ///< Q-tensor eigenvalues, ascending
  std::int64_t relaxation_steps = 0;       ///< integration steps of this step's relaxation
  double simulated_time = kNotComputed;    ///< simulated duration of this step's relaxation [s]
  double wall_time = kNotComputed;         ///< wall-clock duration of this step [s]
  Certificate certificate;                 ///< stability certificate of the relaxation

  RngKey rng;                      ///< RNG key the step drew from
  /// Parameters of the step as JSON; empty means the ledger's config (filled by append).
  std::string parameters;
  std::string code_revision;       ///< git describe of the build that wrote the step (filled)
  std::string build;               ///< compiler and flags of that build (filled)
  std::string committed_at;        ///< UTC time of the commit, ISO 8601 (filled)
};

/// Narrow-phase outcomes of the step that produced a state with
/// non-spherical grains (docs/contact.md): how often the contact solver was
/// called, fell back to its slow method, or failed, and which contacts failed.
struct NarrowPhaseSummary {
  bool present = false;            ///< stored only when true (states with non-spherical grains)
  std::int64_t calls = 0;          ///< narrow-phase calls in this step's integration
  std::int64_t warm_rejected = 0;  ///< warm starts that did not converge (a cold start followed)
  std::int64_t fallbacks = 0;      ///< calls that needed the compass-search fallback (and converged)
  std::int64_t failures = 0;       ///< calls that failed (no force that step)
  std::vector<core::ContactFailure> failed_contacts; ///< the failing contacts by ids, sorted, each once (at most 64)
};

/// Optional per-grain observables stored with a state (for analysis and the
/// XDMF export). Empty vectors are not stored; non-empty ones must have one
/// entry per grain, in storage order.
struct GrainObservables {
  std::vector<std::int32_t> contact_number;  ///< force-bearing contacts of each grain
  std::vector<core::Vec3> displacement;      ///< displacement since the parent step [m]
  NarrowPhaseSummary narrow_phase;           ///< narrow-phase counts (non-spherical grains only)
};

/// Simulation box for the H5MD view and the XDMF export (ledger-wide).
struct Box {
  std::array<bool, 3> periodic{false, false, false};  ///< periodic directions
  std::array<double, 3> lower{0, 0, 0};               ///< lower corner [m] (periodic directions)
  std::array<double, 3> edges{0, 0, 0};               ///< edge lengths [m] (periodic directions)
  bool operator==(const Box&) const = default;
};

/// One finding of Ledger::verify(): which step, file and field, and what is wrong.
struct Problem {
  std::int64_t step = -1;  ///< step index, or -1 for ledger-wide files
  std::string file;        ///< path relative to the ledger folder, e.g. "steps/000003.h5"
  std::string field;       ///< HDF5 path or record field, e.g. "/particles/grains/position/value"
  std::string message;     ///< what is wrong
  /// "step 3 (steps/000003.h5), field /record/state_hash: message" on one line.
  std::string str() const;
};

/// Bitwise equality of two records (NaN == NaN when the bits agree); on a
/// difference returns the name of the first differing field, else "".
std::string first_record_difference(const StepRecord& a, const StepRecord& b, bool include_strings = true);

}  // namespace jamlab::ledger
