#pragma once
/// \file report.hpp
/// `jamlab report`: the paper's figures for one or several ledgers — φ
/// against grains removed (Fig. 3/6), the contact numbers of the removed
/// grains (Fig. 4), D_avg/R by that contact number (Fig. 5), χ_θ against
/// grains removed (Fig. 7, non-spherical grains only), Z against grains
/// removed, and the avalanche table — as CSV, gnuplot scripts, PNG and SVG,
/// with a report.md giving each ledger's provenance and what is missing.
///
/// The figure data are pure functions of the loaded series (tested without
/// gnuplot); drawing is one gnuplot run per figure.
#include <cstdint>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "analysis/avalanche.hpp"
#include "experiments/sidecar.hpp"

namespace jamlab::experiments::report {

/// One ledger's steps and provenance, as the report uses them.
struct Series {
  std::string name;                  ///< legend title: the ledger folder's name
  std::filesystem::path dir;         ///< the ledger folder
  std::vector<StepMeasures> steps;   ///< one row per committed step, ascending
  std::vector<bool> certified;       ///< per step: the stability certificate passed
  std::vector<bool> hit_limit;       ///< per step: the relaxation stopped at its time limit
  std::int64_t removed_offset = 0;   ///< grains removed before this ledger's step 0 (a branch's rng_step_offset)
  std::int64_t from_sidecar = 0;     ///< rows taken from the analysis sidecar
  std::string sidecar_note;          ///< where the measures came from, one sentence
  std::vector<std::string> provenance;  ///< "key: value" lines for report.md
  std::vector<std::string> lineage;     ///< format_lineage lines
  std::vector<std::string> missing;     ///< what this ledger lacks, one sentence each
  /// Per removal step k >= 1 (index k - 1): analysis::classify_step on the
  /// step's measures as loaded (sidecar or record) and its stored displacements.
  std::vector<analysis::StepAvalanche> avalanche;
  /// Grains removed at step k of this ledger.
  std::int64_t removed(std::size_t k) const { return removed_offset + steps[k].step; }
  /// True when some step has a χ_θ (non-spherical grains).
  bool has_chi_theta() const;
};

/// Load the ledger at `dir` read-only (no lock: a running campaign keeps
/// writing). Measures come from the sidecar for every step it holds whose
/// step file is not newer than it, else from the step records.
Series load_series(const std::filesystem::path& dir);

/// A table: a header and rows of already-formatted cells.
struct Table {
  std::vector<std::string> header;            ///< column names
  std::vector<std::vector<std::string>> rows; ///< cells
  /// As CSV (no quoting is needed: no cell holds a comma).
  std::string csv() const;
};

/// Fig. 3/6: ledger, removed, step, phi (one row per step of each series).
Table phi_vs_removed(const std::vector<Series>& s);
/// Z against grains removed: ledger, removed, step, mean_z.
Table z_vs_removed(const std::vector<Series>& s);
/// Fig. 7: ledger, removed, step, chi_theta (steps with a χ_θ only).
Table chi_theta_vs_removed(const std::vector<Series>& s);
/// Fig. 4: ledger, z, count, fraction of the removals with a recorded z.
Table removed_z_histogram(const std::vector<Series>& s);
/// Fig. 5: ledger, z, count, mean_D_over_R, standard_error (sample standard
/// deviation / √count; nan for a single removal).
Table displacement_by_z(const std::vector<Series>& s);
/// Avalanches (docs/analysis.md §6, analysis::AvalancheThresholds defaults:
/// Δφ = φ_after − φ_before > 1e-4, or D_avg/R > 0.05, or max |d| / R̄ > 0.5 with
/// at least 6 grains moved by more than R̄/10):
/// ledger, step, removed, delta_phi, phi_after, removed_z, D_over_R,
/// max_over_R, moved, vertical_extent, horizontal_extent, triggers.
Table avalanches(const std::vector<Series>& s);

/// One value the paper states in its text (examples/paper/paper-values.csv).
struct PaperValue {
  int figure = 0;           ///< the paper's figure number (3 to 7)
  std::string scene;        ///< "spheres" or "ellipsoids"
  std::string quantity;     ///< "phi", "D_avg_over_R", "mean_Z", "chi_theta", ...
  double x = NAN;           ///< grains removed or removed-grain z (NaN: none given)
  double x_end = NAN;       ///< end of a span (rises), NaN otherwise
  double value = NAN;       ///< the stated number (NaN: a statement without one)
  std::string kind;         ///< "point", "approx", "rise", "max_rise", ...
};

/// Read the paper's values: CSV with a header line, `#` comment lines, and the
/// columns figure, scene, quantity, x, x_end, value, kind, note (a quoted
/// note may hold commas). Throws std::runtime_error naming the line on a
/// malformed row or a missing file.
std::vector<PaperValue> load_paper_values(const std::filesystem::path& csv);

/// What `write_report` did.
struct Outcome {
  std::vector<std::string> figures_drawn;  ///< figure names with PNG and SVG written
  std::vector<std::string> notes;          ///< what is missing or went wrong (also in report.md)
  bool gnuplot_found = false;              ///< gnuplot was found
  bool gnuplot_failed = false;             ///< gnuplot ran and failed on some figure
};

/// Write every CSV, gnuplot script, figure and report.md of `series` into
/// folder `out` (created). gnuplot is found through `find_program("gnuplot",
/// "JAMLAB_GNUPLOT")`; without it the figures are skipped and report.md says so.
/// With `paper` values, Figs. 3/6 (φ), 5 (D_avg/R by z), Z and Fig. 7 (χ_θ)
/// also show the paper's stated values as black circles (scene "ellipsoids"
/// when any ledger has χ_θ, else "spheres"), and `paper_values.csv` lists them.
Outcome write_report(const std::vector<Series>& series, const std::filesystem::path& out,
                     const std::vector<PaperValue>* paper = nullptr);

}  // namespace jamlab::experiments::report
