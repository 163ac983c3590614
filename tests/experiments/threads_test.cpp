// Threads: the same campaign with --threads 1 and --threads 2 writes the same
// ledger, hash for hash (issue 4, "Tests"; determinism contract, rule 3).
#include <gtest/gtest.h>

#include "cli_harness.hpp"
#include "ledger/ledger.hpp"

namespace {

using namespace jamlab;
using namespace jamlab::experiments::test;

TEST(Threads, OneAndTwoThreadsWriteIdenticalLedgers) {
  TempDir tmp("threads");
  // core runs single-threaded below Scene::parallel_min_grains (256) grains
  // and the config does not expose it, so the scene needs more: 300 grains
  // in a 4 cm cylinder (~11 layers). A short, uncertified preparation (the
  // grains are still landing: collisions, neighbour-list rebuilds) and two
  // short relaxations keep it cheap even when the two cores are contended;
  // bitwise identity needs no stable packing.
  nlohmann::json cfg = tiny_config(300, 2, 11);
  cfg["container"]["radius"] = 0.04;
  cfg["preparation"]["max_time"] = 0.15;
  cfg["campaign"]["max_relax_time"] = 0.03;
  const auto path = tmp / "threads.json";
  write_text(path, cfg.dump(2));

  std::vector<std::vector<StepRow>> tables;
  for (const char* threads : {"1", "2"}) {
    const auto dir = tmp / (std::string("t") + threads + ".ledger");
    // 2 s on a quiet machine; with both cores taken by other tests each
    // OpenMP barrier of the 2-thread run waits for a scheduler slice, which
    // was measured to stretch it past the default 120 s. Stay under ctest's 300 s.
    const ChildResult r =
        run_jamlab({"run", path.string(), "--ledger", dir.string(), "--threads", threads, "-q"}, tmp.path(), 140);
    ASSERT_TRUE(r.exited && r.code == 0) << "--threads " << threads << ": " << r.describe();
    // The thread count reached the run: it is recorded as provenance.
    EXPECT_EQ(ledger::Ledger::open(dir).provenance().threads, std::atoi(threads));
    tables.push_back(read_table(dir));
  }
  ASSERT_EQ(tables[0].size(), 3u);
  EXPECT_GE(tables[0].back().grains, 256) << "too few grains for core to use threads";
  // Everything reproducible, state hashes and the step-hash chain included.
  EXPECT_EQ(table_difference(tables[0], tables[1]), "");
  // replay and verify take --threads too: the 1-thread ledger's last step,
  // re-executed at 2 threads, reproduces its recorded state hash.
  const auto one = tmp / "t1.ledger";
  const ChildResult rp = run_jamlab({"replay", one.string(), "--step", "2", "--threads", "2"}, tmp.path(), 140);
  ASSERT_TRUE(rp.exited && rp.code == 0) << rp.describe();
  EXPECT_NE(rp.out.find("reproduces state hash"), std::string::npos) << rp.out;
  EXPECT_NE(rp.out.find("replaying step 2 at 2 threads"), std::string::npos) << rp.out;  // the log is on stdout
  const ChildResult vf = run_jamlab({"verify", one.string(), "--replay", "1", "--threads", "2", "-q"}, tmp.path(), 140);
  EXPECT_TRUE(vf.exited && vf.code == 0) << vf.describe();
}

}  // namespace
