#include "core/rng.hpp"

namespace jamlab::core {

std::uint64_t CounterRng::below(std::uint64_t n, std::uint64_t step, std::uint64_t grain,
                                std::uint64_t attempt) const {
  if (n <= 1) return 0;
  // Lemire (2019): the high word of word * n is uniform once the low word is
  // outside the biased band; retry with the next lane of the same counter.
  const std::uint64_t threshold = (0 - n) % n;
  for (std::uint64_t lane = 0;; ++lane) {
    const RandomWords r = words(step, grain, attempt, lane);
    for (int k = 0; k < 4; ++k) {
      const unsigned __int128 m = static_cast<unsigned __int128>(r.w[k]) * n;
      if (static_cast<std::uint64_t>(m) >= threshold) return static_cast<std::uint64_t>(m >> 64);
    }
  }
}

}  // namespace jamlab::core
