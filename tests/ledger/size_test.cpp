// Storage: bytes per 5000-sphere step (must stay under 1 MB; docs/ledger-format.md
// explains why full-precision exact-restart data cannot go far below ~0.8 MB).
#include <gtest/gtest.h>

#include <chrono>

#include "ledger/ledger.hpp"
#include "ledger_test_support.hpp"

namespace jamlab::ledger::test {
namespace {

TEST(Storage, FiveThousandSpheresUnderOneMegabyte) {
  TempDir tmp;
  const auto cp = synthetic_checkpoint(5000, 42);
  const auto t0 = std::chrono::steady_clock::now();
  auto led = Ledger::create(tmp / "s.ledger", sample_config(), Provenance::current(1), cp, sample_record(0));
  const auto t1 = std::chrono::steady_clock::now();
  led.append(synthetic_checkpoint(4999, 42, 1), sample_record(1));
  const auto t2 = std::chrono::steady_clock::now();
  const auto bytes = std::filesystem::file_size(tmp / "s.ledger/steps/000001.h5");
  const double raw = static_cast<double>(canonical_bytes(synthetic_checkpoint(4999, 42, 1)).size());
  std::printf("5000-sphere step: %ju bytes on disk (canonical state %.0f bytes, %zu pair springs); "
              "create %.1f ms, append %.1f ms\n",
              static_cast<std::uintmax_t>(bytes), raw, cp.pair_springs.size(),
              std::chrono::duration<double, std::milli>(t1 - t0).count(),
              std::chrono::duration<double, std::milli>(t2 - t1).count());
  EXPECT_LT(bytes, 1000u * 1000u);  // see docs/ledger-format.md, "Storage cost"
  const auto t3 = std::chrono::steady_clock::now();
  const auto back = led.read_state(1);
  const auto t4 = std::chrono::steady_clock::now();
  std::printf("read_state (seal check + decompress + state hash): %.1f ms\n",
              std::chrono::duration<double, std::milli>(t4 - t3).count());
  EXPECT_EQ(back.grains.size(), 4999u);
}

}  // namespace
}  // namespace jamlab::ledger::test
