#pragma once
/// \file provenance.hpp
/// Where a ledger came from: the build that wrote it, the machine, the time,
/// and (for a branch) the parent ledger. Written once into ledger.h5.
#include <cstdint>
#include <string>

#include "ledger/state_hash.hpp"

namespace jamlab::ledger {

/// Provenance of a ledger. `Provenance::current()` fills the build and host
/// fields; create() fills format_version, ledger_id and start_time when empty
/// and branch() fills the parent_* fields.
struct Provenance {
  int format_version = 0;        ///< ledger format version (filled by create)
  std::string ledger_id;         ///< 32 hex digits, random, unique per ledger (filled by create)
  std::string jamlab_version;    ///< project version, "0.1.0"
  std::string git_describe;      ///< `git describe --always --dirty --tags` of the build
  bool git_dirty = false;        ///< the build's tree had uncommitted changes
  std::string compiler;          ///< compiler id and version, "GNU 12.2.0"
  std::string build_type;        ///< CMake build type
  std::string compiler_flags;    ///< C++ flags of the build (determinism flags included)
  std::string hdf5_version;      ///< HDF5 library version at run time
  std::string eigen_version;     ///< Eigen version at build time
  std::string xxhash_version;    ///< xxHash library version at run time
  std::string json_version;      ///< nlohmann-json version at build time
  std::string host;              ///< host name
  std::string user;              ///< login name (H5MD author)
  int threads = 0;               ///< OpenMP threads of the run
  std::string start_time;        ///< creation time, UTC ISO 8601 (filled by create)

  std::string parent_ledger_id;   ///< branch: ledger id of the parent, else ""
  std::string parent_ledger_path; ///< branch: absolute path of the parent when branched
  std::int64_t parent_step = -1;  ///< branch: the parent's step copied as this ledger's step 0
  Hash128 parent_step_hash;       ///< branch: that step's step hash
  Hash128 parent_state_hash;      ///< branch: that step's state hash

  /// The running build and machine; `threads` 0 means OpenMP's default.
  static Provenance current(int threads = 0);
  /// "git describe" of this build: the code revision recorded with every step.
  static std::string code_revision();
  /// Compiler, build type and flags of this build, one line: the build fingerprint
  /// that replay compares.
  static std::string build_fingerprint();
};

}  // namespace jamlab::ledger
