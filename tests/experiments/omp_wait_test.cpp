// OpenMP's wait at barriers (experiments/omp_wait.hpp, issue 17 item 5):
// without a wait setting of the user's, jamlab runs with GOMP_SPINCOUNT = 300
// (it re-executes itself once, since libgomp reads the variable when it
// loads); a setting of the user's is kept. Read from /proc/PID/environ, the
// environment the running image started with.
#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>

#include "cli_harness.hpp"
#include "experiments/omp_wait.hpp"

namespace {

using namespace jamlab;
using namespace jamlab::experiments::test;

/// The value of `name` in the environment process `pid` started with.
std::optional<std::string> started_with(pid_t pid, const std::string& name) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/environ", std::ios::binary);
  std::string entry;
  while (std::getline(in, entry, '\0'))
    if (entry.rfind(name + "=", 0) == 0) return entry.substr(name.size() + 1);
  return std::nullopt;
}

/// Sets (or with nullptr unsets) a variable for the scope, then restores it.
class EnvScope {
 public:
  EnvScope(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    value ? ::setenv(name, value, 1) : ::unsetenv(name);
  }
  ~EnvScope() { old_ ? ::setenv(name_.c_str(), old_->c_str(), 1) : ::unsetenv(name_.c_str()); }
  EnvScope(const EnvScope&) = delete;
  EnvScope& operator=(const EnvScope&) = delete;

 private:
  std::string name_;
  std::optional<std::string> old_;
};

/// GOMP_SPINCOUNT of a running `jamlab sediment` started in the current
/// environment (nullopt: unset), once its image has settled.
std::optional<std::string> spin_count_of_a_run(const fs::path& dir) {
  Child c({"sediment", "--grains", "2000", "--max-time", "60", "-q"}, dir);
  // The re-execution happens before main does anything; give it time to start.
  c.sleep_while_running(1.0);
  EXPECT_TRUE(c.running()) << "the sedimentation ended before it could be looked at";
  const auto v = started_with(c.pid(), "GOMP_SPINCOUNT");
  c.send(SIGTERM);
  c.wait(30);
  return v;
}

TEST(OmpWait, DefaultSpinCountOnlyWithoutTheUsersSetting) {
  std::map<std::string, const char*> env;
  auto look = [&](const char* n) -> const char* {
    const auto it = env.find(n);
    return it == env.end() ? nullptr : it->second;
  };
  EXPECT_TRUE(experiments::wants_default_spin(look));
  for (const char* name : {"OMP_WAIT_POLICY", "GOMP_SPINCOUNT", "JAMLAB_KEEP_OMP_WAIT", "OMPI_COMM_WORLD_RANK",
                           "PMIX_RANK", "PMI_RANK"}) {
    env = {{name, "x"}};
    EXPECT_FALSE(experiments::wants_default_spin(look)) << name;
  }
}

TEST(OmpWait, JamlabRunsWithTheDefaultSpinCountUnlessTheUserSetsAWaitPolicy) {
  TempDir tmp("omp_wait");
  {
    EnvScope policy("OMP_WAIT_POLICY", nullptr);
    EnvScope spin("GOMP_SPINCOUNT", nullptr);
    EXPECT_EQ(spin_count_of_a_run(tmp.path()), std::string(experiments::kDefaultSpinCount));
  }
  {
    EnvScope policy("OMP_WAIT_POLICY", "PASSIVE");
    EnvScope spin("GOMP_SPINCOUNT", nullptr);
    EXPECT_EQ(spin_count_of_a_run(tmp.path()), std::nullopt);
  }
  {
    EnvScope policy("OMP_WAIT_POLICY", nullptr);
    EnvScope spin("GOMP_SPINCOUNT", "12345");
    EXPECT_EQ(spin_count_of_a_run(tmp.path()), std::string("12345"));
  }
}

}  // namespace
