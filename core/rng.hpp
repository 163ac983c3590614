#pragma once
/// \file rng.hpp
/// Counter-based random numbers (determinism contract, rule 1).
///
/// Every draw is a pure function of (campaign seed, purpose) as key and
/// (step, grain id, attempt) as counter, through Random123's Philox4x64-10.
/// There is no generator state to save, no global state, and no
/// std::*_distribution (whose algorithms differ between standard libraries).
#include <cstdint>

#include <Random123/philox.h>

namespace jamlab::core {

/// What a random draw is for; part of the Philox key so streams never overlap.
enum class RngPurpose : std::uint64_t {
  Insertion = 1,     ///< positions (and orientations) of inserted grains
  Removal = 2,       ///< which grain a removal step takes
  Perturbation = 3,  ///< any deliberate noise a protocol adds
};

/// Four 64-bit words of randomness for one (key, counter).
struct RandomWords {
  std::uint64_t w[4];
};

/// The counter-based generator; copyable value, holds only its key.
class CounterRng {
 public:
  /// Key the generator by campaign seed and purpose.
  CounterRng(std::uint64_t seed, RngPurpose purpose) : seed_(seed), purpose_(purpose) {}

  /// Four words for counter (step, grain, attempt); the fourth counter word is `lane`.
  RandomWords words(std::uint64_t step, std::uint64_t grain, std::uint64_t attempt,
                    std::uint64_t lane = 0) const {
    r123::Philox4x64 gen;
    r123::Philox4x64::ctr_type c = {{step, grain, attempt, lane}};
    r123::Philox4x64::key_type k = {{seed_, static_cast<std::uint64_t>(purpose_)}};
    const auto r = gen(c, k);
    return {{r[0], r[1], r[2], r[3]}};
  }

  /// Uniform double in [0, 1) from the top 53 bits of a word (exact, portable).
  static double to_unit(std::uint64_t word) {
    return static_cast<double>(word >> 11) * 0x1.0p-53;
  }

  /// Uniform integer in [0, n) without modulo bias (Lemire's multiply-shift with
  /// rejection on the next words of the same counter; deterministic).
  std::uint64_t below(std::uint64_t n, std::uint64_t step, std::uint64_t grain,
                      std::uint64_t attempt) const;

  /// The seed half of the key.
  std::uint64_t seed() const { return seed_; }
  /// The purpose half of the key.
  RngPurpose purpose() const { return purpose_; }

 private:
  std::uint64_t seed_;
  RngPurpose purpose_;
};

}  // namespace jamlab::core
