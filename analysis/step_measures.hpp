#pragma once
/// \file step_measures.hpp
/// The one measurement of a state: φ, contacts, orientation and, against a
/// parent, the removal's displacements, into one result type, and its one
/// mapping to the step record. The campaign records with it, `analyse`,
/// `report` and `render` recompute with it, so recorded and recomputed
/// values cannot drift apart. The ledger does not parse configs and analysis/
/// cannot depend on experiments/, so the caller passes the campaign scene
/// and options of the ledger's resolved config (experiments::resolve):
///
///     const experiments::Setup s = experiments::resolve(cfg);
///     const analysis::StepMeasures m = analysis::measure_step(led, k, s.campaign, s.measure);
///
/// Definitions of every field: docs/analysis.md.
#include <array>
#include <cstdint>
#include <vector>

#include "analysis/contacts.hpp"
#include "analysis/packing.hpp"
#include "core/engine.hpp"
#include "core/scene.hpp"
#include "ledger/ledger.hpp"

namespace jamlab::analysis {

/// What to compute and with which parameters.
struct MeasureOptions {
  /// Bulk margin [m] from side walls, floor and free surface; < 0: use
  /// margin_diameters × the mean grain diameter of the state (equal-volume
  /// diameters for superellipsoids). The campaign
  /// passes margin_diameters · 2 R of its config, so pass that to reproduce
  /// its recorded φ bit for bit.
  double margin = -1;
  double margin_diameters = 4.0;  ///< used when margin < 0
  int rattler_below = kRattlerBelowFrictional;  ///< rattler rule: z < rattler_below
  double moved_over_r = 0.1;      ///< a grain "moved" when |d| > moved_over_r · R_mean
  bool voronoi = false;           ///< also tessellate (~0.1 s for 5000 grains, 50x the exact φ)
  /// Whether to measure the grains' orientation order. A state with shape
  /// arrays is always measured; a sphere state only when this is set (its
  /// orientations are identities: the campaign leaves those fields NaN).
  bool oriented = false;
  core::Vec3 body_axis{0, 0, 1};  ///< the grains' symmetry axis in the body frame (when oriented)
  /// Contacts that make a grain constrained, for displacement_avg_constrained
  /// (the campaign passes its stability.constrained_contacts).
  int constrained_contacts = 3;
  double period_x = 0;  ///< periodic edge in x [m] for displacements (0: not periodic)
  double period_y = 0;  ///< periodic edge in y [m] for displacements (0: not periodic)
};

/// Every measure of one state; NaN / −1 where not computed or not applicable.
struct StepMeasures {
  std::int64_t step = -1;           ///< ledger step (−1 for a state not from a ledger)
  std::int64_t grains = 0;          ///< grains in the state
  BulkRegion bulk;                  ///< the bulk region used
  double phi = 0;                   ///< bulk φ, exact sphere ∩ region estimator (what the campaign records)
  double phi_centre_count = 0;      ///< bulk φ, centre-count estimator
  std::int64_t bulk_grains = 0;     ///< grains with centre in the bulk region
  ContactNumbers contacts;          ///< per-grain z, wall contacts, mean Z without rattlers, rattlers, histogram
  bool has_parent = false;          ///< measured against a parent: the removal fields below are set
  std::int64_t removed_id = -1;     ///< id of the grain removed from the parent (−1: no parent)
  double phi_before = ledger::kNotComputed; ///< the parent's φ (NaN: no parent measured)
  std::vector<core::Vec3> displacement; ///< per grain (storage order) since the parent [m] (empty: no parent)
  double displacement_avg = ledger::kNotComputed; ///< D_avg / R since the parent step (NaN for step 0)
  /// D_avg / R over the grains with ≥ constrained_contacts contacts (mean radius of all grains)
  double displacement_avg_constrained = ledger::kNotComputed;
  double max_displacement_over_r = ledger::kNotComputed; ///< max |d| / R_mean since the parent step
  std::int64_t moved = -1;          ///< grains with |d| > moved_over_r · R_mean (−1 for step 0)
  std::int64_t removed_z = -1;      ///< removed grain's z in the parent (−1: no parent)
  double chi_theta = ledger::kNotComputed;             ///< χ_θ as printed (eq. 3)
  double chi_theta_normalised = ledger::kNotComputed;  ///< 2 χ_θ − 1
  double s2 = ledger::kNotComputed;                    ///< nematic S2
  std::array<double, 3> q_eigenvalues{ledger::kNotComputed, ledger::kNotComputed, ledger::kNotComputed}; ///< ascending
  core::Vec3 director{ledger::kNotComputed, ledger::kNotComputed, ledger::kNotComputed}; ///< nematic director
  double voronoi_bulk_phi = ledger::kNotComputed;      ///< mean local φ of bulk grains (opt.voronoi)
  std::int64_t voronoi_bulk_cells_touching_walls = -1; ///< should be 0 (opt.voronoi)
};

/// The parent of a removal step: the state a grain was taken from, and that
/// state's own measures (its φ and the removed grain's z).
struct Parent {
  const core::GrainState& grains;  ///< the parent state
  const StepMeasures& measures;    ///< measure_state of the parent
  std::int64_t removed_id = -1;    ///< the grain the step removed from it
};

/// Measure an engine's current state in the container of its scene; `step` = −1.
/// With a parent, also the removal's fields: φ before, the removed grain's z,
/// and the displacements since the parent (per grain and their summaries).
StepMeasures measure_state(const core::Engine& e, const MeasureOptions& opt, const Parent* parent = nullptr);

/// Set the displacement measures of `m` (per grain, D_avg / R, its
/// constrained mean, max, moved) from displacements `d` of the grains of `now`.
void add_displacements(StepMeasures& m, std::vector<core::Vec3> d, const core::GrainState& now,
                    const MeasureOptions& opt);

/// The one mapping of measures to the step record. State measures always:
/// phi_after, mean_z, and the orientation fields when they were measured
/// (NaN for spheres). Removal fields when `m.has_parent`: removed_id,
/// removed_z, phi_before, displacement_avg, displacement_avg_constrained.
/// The rest (hashes, timing, the certificate, and its window_* fields, which
/// come from the relaxation's dynamics, not from a state) is recorded by the
/// protocol and never recomputed.
void record_measures(const StepMeasures& m, ledger::StepRecord& r);

/// Measure step k of a ledger: rebuild an engine from its checkpoint with
/// `scene` (contact numbers need the contact state), measure it, and take
/// the displacements from the step's stored observables, or, when none are
/// stored, from the states of steps k − 1 and k (periodic edges from the
/// ledger's box); removed_id and removed_z from the record, phi_before NaN
/// (it would need the parent's contacts too). Throws ledger::Error for an
/// unreadable step and std::out_of_range for k outside 0 .. steps() − 1.
StepMeasures measure_step(const ledger::Ledger& led, std::int64_t k, const core::Scene& scene,
                          const MeasureOptions& opt);

}  // namespace jamlab::analysis
