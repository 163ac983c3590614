// Hashes are a property of the bits, not of the process: a second process
// computes the same state hash, and reads back what this one wrote (and vice versa).
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>

#include "ledger/ledger.hpp"
#include "ledger_test_support.hpp"

namespace jamlab::ledger::test {
namespace {

std::string run(const std::string& cmd) {
  std::unique_ptr<FILE, int (*)(FILE*)> p(::popen(cmd.c_str(), "r"), ::pclose);
  if (!p) return "popen failed";
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p.get())) > 0) out.append(buf, n);
  return out;
}

TEST(HashAcrossProcesses, SameStateSameHash) {
  const std::string tool = JAMLAB_LEDGER_HASH_TOOL;
  const std::string a = run(tool + " hash 300 9");
  const std::string b = run(tool + " hash 300 9");
  EXPECT_EQ(a, b);
  EXPECT_EQ(a, state_hash(synthetic_checkpoint(300, 9)).hex() + "\n");
  EXPECT_NE(a, run(tool + " hash 300 10"));
}

TEST(HashAcrossProcesses, WrittenByOneProcessReadByAnother) {
  TempDir tmp;
  const std::string tool = JAMLAB_LEDGER_HASH_TOOL;
  const auto dir = tmp / "x.ledger";
  ASSERT_NE(run(tool + " write " + dir.string() + " 120 4 3").find("\"steps\": 4"), std::string::npos);
  // This process reads the other's ledger...
  const Ledger led = Ledger::open(dir);
  ASSERT_EQ(led.steps(), 4);
  std::string mine;
  for (std::int64_t k = 0; k < 4; ++k) {
    const auto st = led.read_state(k);
    EXPECT_EQ(state_hash(st), state_hash(synthetic_checkpoint(120 - k, 4, k))) << "step " << k;
    mine += std::to_string(k) + " " + state_hash(st).hex() + " " + led.read_record(k).step_hash.hex() + "\n";
  }
  // ...and a third process reads the same bits and hashes.
  EXPECT_EQ(run(tool + " read " + dir.string()), mine);
  EXPECT_TRUE(led.verify().empty()) << problems_text(led.verify());
}

}  // namespace
}  // namespace jamlab::ledger::test
