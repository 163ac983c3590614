#pragma once
/// \file ledger_impl.hpp
/// Internal: the state behind a Ledger object, shared by ledger*.cpp.
#include <filesystem>
#include <string>
#include <vector>

#include "ledger/ledger.hpp"
#include "ledger/ledger_file.hpp"
#include "ledger/lock.hpp"

namespace jamlab::ledger {

struct Ledger::Impl {
  std::filesystem::path dir;          ///< ledger folder
  Mode mode = Mode::Read;             ///< open mode
  WriterLock lock;                    ///< held in Write mode
  detail::LedgerInfo info;            ///< ledger.h5
  std::vector<StepRecord> summaries;  ///< step k at k; fixed-size fields only (strings cleared)
  std::vector<std::string> notes;     ///< what open() repaired or noticed
  StepRecord last_appended;           ///< the full record returned by append()

  /// steps/NNNNNN.h5 of step k.
  std::filesystem::path step_path(std::int64_t k) const;
  /// "steps/NNNNNN.h5" for messages.
  static std::string step_display(std::int64_t k);
  /// Throw Error(Usage) unless 0 <= k < steps.
  void check_step(std::int64_t k) const;
  /// Rewrite index.h5 from `summaries` (tmp + fsync + rename).
  void write_index() const;
};

namespace detail {
/// Throw Error(Usage) when the checkpoint's arrays disagree in length or its
/// springs are not sorted as core::Checkpoint documents.
void validate_checkpoint(const core::Checkpoint& cp);
/// The record as append()/create() store it: derived fields filled in.
StepRecord fill_record(StepRecord rec, const core::Checkpoint& cp, std::int64_t k, const Hash128& parent_hash,
                       const std::string& config);
/// A record with its string fields (and parameters) cleared, as kept in memory.
StepRecord summary_of(const StepRecord& rec);
/// Canonical JSON (sorted keys, no whitespace); throws Error(Usage) for invalid JSON.
std::string canonical_json(const std::string& text);

/// Remove sibling build folders "NAME.tmp-PID" (in `parent`) of creators that are no longer alive.
void remove_stale_build_folders(const std::filesystem::path& parent, const std::string& name);
}  // namespace detail

}  // namespace jamlab::ledger
