#pragma once
/// \file file_seal.hpp
/// Internal: the seal in the HDF5 user block of every ledger file.
///
/// HDF5 ignores the first `userblock` bytes of a file created with a user
/// block; the ledger writes there, after HDF5 has closed the file and before
/// the commit rename, a short text header: magic, format version, file kind,
/// committed size, XXH3-128 of everything after the user block, and XXH3-64
/// of the byte range of every dataset and object header. Checking it needs no
/// HDF5 parsing, so a damaged file is recognised (and the damaged object
/// named) before any of its bytes reach the HDF5 library. Layout in
/// docs/ledger-format.md ("The seal").
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "ledger/error.hpp"
#include "ledger/state_hash.hpp"

namespace jamlab::ledger::seal {

/// The ledger format version this build writes and the newest it reads.
inline constexpr int kFormatVersion = 1;
/// User block size of step files (room for the per-object range lines).
inline constexpr std::uint64_t kStepUserblock = 8192;
/// User block size of ledger.h5 and index.h5.
inline constexpr std::uint64_t kSmallUserblock = 4096;

/// A named byte range with its XXH3-64.
struct Range {
  std::string name;          ///< HDF5 object path
  std::uint64_t offset = 0;  ///< absolute file offset
  std::uint64_t length = 0;  ///< bytes
  std::uint64_t hash = 0;    ///< XXH3-64 of the bytes
};

/// The parsed seal.
struct Header {
  int format = 0;              ///< ledger format version
  std::string kind;            ///< "step", "index" or "ledger"
  std::uint64_t userblock = 0; ///< user block size
  std::uint64_t size = 0;      ///< committed file size
  Hash128 body;                ///< XXH3-128 of bytes [userblock, size)
  std::vector<Range> ranges;   ///< per-object ranges
};

/// Write the seal into the user block of a closed file at `p` and fsync the
/// file. `ranges` carry name, offset and length; their hashes are computed
/// here. Range lines that do not fit are dropped (the body hash still covers
/// them; only the naming of a damaged object is lost).
void write(const std::filesystem::path& p, const std::string& kind, std::uint64_t userblock,
           std::vector<Range> ranges);

/// Outcome of checking a sealed file.
struct Check {
  bool ok = false;                 ///< the file is exactly as committed
  ErrorKind error = ErrorKind::Damaged; ///< when !ok: NotALedger, FormatVersion or Damaged
  std::string field;               ///< when !ok: the damaged object(s) or "user block seal"
  std::string message;             ///< when !ok: what is wrong, one line
  Header header;                   ///< parsed seal (when it could be parsed)
  std::vector<std::uint8_t> bytes; ///< the whole file (when `full` and readable)
};

/// Check the file at `p` against its seal. `full`: read and hash the whole
/// file (else only the seal and the size are checked: cheap, catches truncation).
Check check(const std::filesystem::path& p, const std::string& expected_kind, bool full);

}  // namespace jamlab::ledger::seal
