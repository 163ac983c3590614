#pragma once
/// \file sidecar.hpp
/// The measures of a ledger's steps, as the report reads them, and the
/// analysis sidecar that `jamlab analyse` writes: DIR/analysis/measures.csv
/// and DIR/analysis/measures.json (docs/ledger-format.md, "Sidecars").
///
/// Step files are sealed and hashed, so measures recomputed by a newer build
/// never go into them; they go into the sidecar, which the report prefers
/// for every step it holds that is not newer than the sidecar.
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "experiments/protocols/campaign.hpp"
#include "experiments/config.hpp"
#include "ledger/ledger.hpp"
#include "ledger/record.hpp"

namespace jamlab::experiments {

/// The measures of one step as the sidecar and the report hold them: a step
/// record with only its state-measure fields (ledger::visit_measure_fields)
/// set, the others left at their defaults (NaN: not computed; -1: not
/// recorded). Recorded and recomputed rows both come from
/// analysis::record_measures, so they compare bit for bit.
using StepMeasures = ledger::StepRecord;

/// The state-measure fields of a step record.
StepMeasures measures_of(const ledger::StepRecord& r);

/// Bitwise comparison of two rows (NaN equals NaN): "" when equal, else the first differing field.
std::string measures_difference(const StepMeasures& a, const StepMeasures& b);

/// The analysis sidecar of a ledger.
struct Sidecar {
  std::string ledger_id;      ///< the ledger the measures belong to
  std::string code_revision;  ///< git describe of the build that computed them
  std::string computed_at;    ///< UTC, ISO 8601
  std::vector<StepMeasures> rows;  ///< ascending steps (not necessarily all of them)
};

/// DIR/analysis: the sidecar folder of a ledger.
std::filesystem::path sidecar_dir(const std::filesystem::path& ledger_dir);

/// Read the sidecar of the ledger at `ledger_dir`; nullopt when there is none.
/// Throws std::runtime_error naming the file and line when it is malformed.
std::optional<Sidecar> read_sidecar(const std::filesystem::path& ledger_dir);

/// Write the sidecar (the folder is created; each file is written whole
/// under a temporary name and renamed, so a reader never sees half of one).
void write_sidecar(const std::filesystem::path& ledger_dir, const Sidecar& s);

/// `jamlab analyse --full`: every measure of analysis::measure_step for
/// steps a..b (Voronoi included) written to DIR/analysis/full_measures.csv
/// (columns in docs/cli.md), whole under a temporary name and renamed.
/// Returns the file's path. `progress` (may be empty) is called before each step.
std::filesystem::path write_full_measures(const ledger::Ledger& led, const Setup& s, std::int64_t a, std::int64_t b,
                                          const std::function<void(std::int64_t)>& progress = {});

/// Recomputes the measures of consecutive steps with the current code
/// (experiments::measure, the function the campaign records them with),
/// keeping the last step's state so that a range costs one state read and
/// one measurement per step.
class Recomputer {
 public:
  /// For ledger `led` (kept by reference) with its resolved config `s`.
  Recomputer(const ledger::Ledger& led, Setup s);
  /// The measures of step k (0 <= k < led.steps()).
  StepMeasures step(std::int64_t k);

 private:
  /// A step's state and its state measures.
  struct Measured {
    std::int64_t step = -1;     ///< which step (-1: none)
    core::Checkpoint state;     ///< its state
    analysis::StepMeasures measures;  ///< its measures (against its parent when it has one)
  };
  /// Read and measure step k, against `parent` (step k − 1) when given.
  Measured measure_step(std::int64_t k, const Measured* parent) const;
  const ledger::Ledger& led_;
  Setup setup_;
  Measured last_;
};

}  // namespace jamlab::experiments
