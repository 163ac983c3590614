#pragma once
/// \file step_file.hpp
/// Internal: one self-contained step file, steps/NNNNNN.h5 — the H5MD view of
/// the packing (particles/grains), the exact-restart data (restart), the step
/// record (record) and the H5MD metadata (h5md). Layout: docs/ledger-format.md.
#include <filesystem>
#include <string>

#include "core/checkpoint.hpp"
#include "ledger/error.hpp"
#include "ledger/file_error.hpp"
#include "ledger/record.hpp"

namespace jamlab::ledger::detail {

/// What a step file holds besides the state.
struct StepMeta {
  std::string ledger_id;   ///< owning ledger
  std::string author;      ///< H5MD author name
  std::string creator_version; ///< H5MD creator version ("0.1.0 (git describe)")
  Box box;                 ///< H5MD box
};

/// Write a step file at `p` (a .tmp path): HDF5 content, closed, sealed, fsynced.
void write_step_file(const std::filesystem::path& p, const core::Checkpoint& cp, const StepRecord& rec,
                     const GrainObservables& obs, const StepMeta& meta);

/// Root attributes of a step file.
struct StepIdentity {
  std::string ledger_id;   ///< ledger id attribute
  std::int64_t step = -1;  ///< step attribute
  bool has_contact_number = false; ///< particles/grains/contact_number is stored
  bool has_displacement = false;   ///< particles/grains/displacement is stored
};

/// Read only the record and root attributes (after the full seal check, like
/// every read). Throws FileError.
StepRecord read_step_record(const std::filesystem::path& p, const std::string& display, StepIdentity& id);

/// Everything in a step file.
struct StepData {
  core::Checkpoint state;  ///< exact-restart state
  StepRecord record;       ///< step record
  GrainObservables observables; ///< optional per-grain observables
  StepIdentity identity;   ///< root attributes
};

/// Read and check a whole step file (full seal check, then HDF5 from the
/// checked bytes). Throws FileError naming the field.
StepData read_step_file(const std::filesystem::path& p, const std::string& display);

}  // namespace jamlab::ledger::detail
