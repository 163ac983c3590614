#pragma once
/// \file state_hash.hpp
/// Canonical bytes of a checkpoint and their 128-bit XXH3 hash
/// (determinism contract, rule 6).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/checkpoint.hpp"

namespace jamlab::ledger {

/// A 128-bit hash, high and low words.
struct Hash128 {
  std::uint64_t high = 0;  ///< upper 64 bits
  std::uint64_t low = 0;   ///< lower 64 bits
  bool operator==(const Hash128&) const = default;
  /// 32 lowercase hex digits, high word first.
  std::string hex() const;
};

/// The canonical byte string of a checkpoint: every field in a fixed order,
/// little-endian IEEE-754 doubles and fixed-width integers, arrays in
/// storage (= id) order. Two checkpoints are bitwise equal iff these are.
std::vector<std::uint8_t> canonical_bytes(const core::Checkpoint& cp);

/// XXH3-128 of the canonical bytes.
Hash128 state_hash(const core::Checkpoint& cp);

/// Name of the first field (and grain id, when per grain) in which two
/// checkpoints differ, or an empty string when they are bitwise equal.
std::string first_difference(const core::Checkpoint& a, const core::Checkpoint& b);

}  // namespace jamlab::ledger
