#pragma once
/// \file ledger_test_support.hpp
/// Shared helpers of the ledger tests: deterministic synthetic checkpoints,
/// sample records, temporary folders, byte surgery on files.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/checkpoint.hpp"
#include "ledger/ledger.hpp"

namespace jamlab::ledger::test {

/// A deterministic pseudo-random checkpoint of n spheres in a cylinder
/// (R = 5 mm, settled-looking: small velocities, ~2.5 springs per grain).
/// Same (n, seed, step) give the same bits in every process.
core::Checkpoint synthetic_checkpoint(std::size_t n, std::uint64_t seed, std::int64_t step = 0);

/// Like synthetic_checkpoint with awkward bit patterns mixed in (NaN payloads,
/// -0.0, subnormals, infinities, extreme ids) to prove the round trip is bitwise.
core::Checkpoint awkward_checkpoint(std::size_t n, std::uint64_t seed);

/// A record with every measured field set to a distinct value (k-dependent).
StepRecord sample_record(std::int64_t k);

/// A small valid config JSON.
std::string sample_config(std::uint64_t seed = 7);

/// A fresh, empty temporary folder, removed (recursively) on destruction.
class TempDir {
 public:
  /// mkdtemp under $TMPDIR (or /tmp) with `tag` in the name.
  explicit TempDir(const std::string& tag = "ledger");
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  /// The folder.
  const std::filesystem::path& path() const { return path_; }
  /// path() / name.
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

/// Overwrite one byte (XOR with mask) at an offset.
void flip_byte(const std::filesystem::path& p, std::uint64_t offset, std::uint8_t mask = 0xff);
/// Truncate a file to `size` bytes.
void truncate_file(const std::filesystem::path& p, std::uint64_t size);
/// Replace a file's content.
void write_file(const std::filesystem::path& p, const std::string& content);
/// True when some problem mentions step `step` and its field contains `field` (or any field when empty).
bool has_problem(const std::vector<Problem>& ps, std::int64_t step, const std::string& field = "");
/// All problems, one per line (for failure messages).
std::string problems_text(const std::vector<Problem>& ps);

}  // namespace jamlab::ledger::test
