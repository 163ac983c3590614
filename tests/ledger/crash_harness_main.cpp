// ledger_crash_harness: the writer child of the crash tests, and a driver
// for long series of trials (tests/ledger/crash_trials.sh).
//
//   ledger_crash_harness writer DIR GRAINS SEED STEPS POINT NTH
//   ledger_crash_harness trials N [--seed S] [--work DIR] [--grains G] [--max-delay-us U] [--keep]
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "crash_harness.hpp"
#include "ledger_test_support.hpp"

using namespace jamlab::ledger::test;

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "writer" && argc == 8)
    return crash_writer_main(argv[2], std::stoul(argv[3]), std::stoull(argv[4]), std::stoi(argv[5]),
                             std::stoi(argv[6]), std::stoi(argv[7]));
  if (mode != "trials" || argc < 3) {
    std::fprintf(stderr, "usage: %s trials N [--seed S] [--work DIR] [--grains G] [--max-delay-us U] [--keep]\n", argv[0]);
    return 2;
  }
  CrashOptions o;
  char self[4096];
  const ssize_t len = ::readlink("/proc/self/exe", self, sizeof self - 1);
  o.harness = len > 0 ? std::string(self, static_cast<std::size_t>(len)) : argv[0];
  const int n = std::atoi(argv[2]);
  std::filesystem::path work;
  for (int i = 3; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
    if (a == "--seed") o.seed = std::stoull(next());
    else if (a == "--work") work = next();
    else if (a == "--grains") o.grains = std::stoul(next());
    else if (a == "--max-delay-us") o.max_delay_us = std::stoi(next());
    else if (a == "--keep") o.keep = true;
    else {
      std::fprintf(stderr, "unknown option %s\n", a.c_str());
      return 2;
    }
  }
  std::unique_ptr<TempDir> tmp;
  if (work.empty()) {
    tmp = std::make_unique<TempDir>("crash");
    work = tmp->path();
  }
  o.work = work;
  int passed = 0, failed = 0;
  for (int t = 0; t < n; ++t) {
    const CrashResult r = random_kill_trial(o, t);
    if (r.passed) ++passed;
    else {
      ++failed;
      std::printf("FAILED %s\n", r.message.c_str());
    }
    std::fflush(stdout);
  }
  std::printf("%d passed, %d failed\n", passed, failed);
  return failed == 0 ? 0 : 1;
}
