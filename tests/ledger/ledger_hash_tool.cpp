// ledger_hash_tool: a second process for the cross-process tests.
//   ledger_hash_tool hash N SEED           print the state hash of synthetic_checkpoint(N, SEED)
//   ledger_hash_tool write DIR N SEED K    create DIR with steps 0..K, print a JSON summary
//   ledger_hash_tool read DIR              print "k state_hash step_hash" per step, recomputed from the files
#include <cstdio>
#include <string>

#include "experiments/export.hpp"
#include "ledger/ledger.hpp"
#include "ledger_test_support.hpp"

using namespace jamlab;
using namespace jamlab::ledger;

int main(int argc, char** argv) {
  try {
    const std::string mode = argc > 1 ? argv[1] : "";
    if (mode == "hash" && argc == 4) {
      std::printf("%s\n", state_hash(test::synthetic_checkpoint(std::stoul(argv[2]), std::stoull(argv[3]))).hex().c_str());
      return 0;
    }
    if (mode == "write" && argc == 6) {
      const std::size_t n = std::stoul(argv[3]);
      const std::uint64_t seed = std::stoull(argv[4]);
      const int steps = std::stoi(argv[5]);
      GrainObservables obs;
      auto cp0 = test::synthetic_checkpoint(n, seed, 0);
      for (std::size_t i = 0; i < cp0.grains.size(); ++i) obs.contact_number.push_back(static_cast<int>(i % 9));
      Box box;
      box.periodic = {true, true, false};
      box.lower = {-0.04, -0.04, 0};
      box.edges = {0.08, 0.08, 0.3};
      Ledger led = Ledger::create(argv[2], test::sample_config(seed), Provenance::current(1), cp0,
                                  test::sample_record(0), obs, box);
      for (int k = 1; k <= steps; ++k) led.append(test::synthetic_checkpoint(n - k, seed, k), test::sample_record(k));
      const auto last = test::synthetic_checkpoint(n - steps, seed, steps);
      std::printf("{\"steps\": %d, \"ledger_id\": \"%s\", \"last_grains\": %zu, \"last_state_hash\": \"%s\", "
                  "\"last_position0\": [%.17g, %.17g, %.17g], \"last_id0\": %llu, \"last_pair_springs\": %zu}\n",
                  steps + 1, led.provenance().ledger_id.c_str(), last.grains.size(), state_hash(last).hex().c_str(),
                  last.grains.position[0].x, last.grains.position[0].y, last.grains.position[0].z,
                  static_cast<unsigned long long>(last.grains.id[0]), last.pair_springs.size());
      return 0;
    }
    if (mode == "read" && argc == 3) {
      const Ledger led = Ledger::open(argv[2]);
      for (std::int64_t k = 0; k < led.steps(); ++k)
        std::printf("%lld %s %s\n", static_cast<long long>(k), state_hash(led.read_state(k)).hex().c_str(),
                    led.read_record(k).step_hash.hex().c_str());
      return 0;
    }
    if (mode == "xdmf" && argc == 5) {
      const Ledger led = Ledger::open(argv[2]);
      experiments::exporting::write_xdmf(led, argv[3], 0, std::stoll(argv[4]));
      return 0;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ledger_hash_tool: %s\n", e.what());
    return 1;
  }
  std::fprintf(stderr, "usage: ledger_hash_tool hash N SEED | write DIR N SEED K | read DIR | xdmf DIR OUT LAST\n");
  return 2;
}
