#pragma once
/// \file cli_harness.hpp
/// Shared helpers of the jamlab command-line tests: temporary folders, the
/// jamlab binary run in a child process (with a timeout, output captured),
/// tiny configs, a deterministic PRNG, and the per-step table of a ledger.
///
/// Every test here judges jamlab against an independent expectation: another
/// run, a hash the ledger recorded, an in-process parse. None compares with a
/// hard-coded engine output.
#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ledger/state_hash.hpp"

namespace jamlab::experiments::test {

namespace fs = std::filesystem;

/// A fresh, empty folder under /tmp (mkdtemp), removed recursively on
/// destruction unless JAMLAB_KEEP_TEST_DIRS is set (for debugging).
class TempDir {
 public:
  /// `tag` goes into the folder name, so a leftover says which test made it.
  explicit TempDir(const std::string& tag);
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  /// The folder (absolute).
  const fs::path& path() const { return path_; }
  /// path() / name.
  fs::path operator/(const std::string& name) const { return path_ / name; }

 private:
  fs::path path_;
};

/// Write `text` to `p` (replacing it).
void write_text(const fs::path& p, const std::string& text);
/// The whole content of `p` ("" when it cannot be read).
std::string read_text(const fs::path& p);

/// How a child process ended, with what it printed.
struct ChildResult {
  bool exited = false;     ///< WIFEXITED
  int code = -1;           ///< WEXITSTATUS when exited
  bool signaled = false;   ///< WIFSIGNALED (a crash, or our own kill)
  int signal = 0;          ///< WTERMSIG when signaled
  bool timed_out = false;  ///< we killed it because it ran past its limit
  double seconds = 0;      ///< wall time from spawn to exit
  std::string out;         ///< its stdout
  std::string err;         ///< its stderr
  /// "exit 2" / "killed by signal 9" / "timed out", then stdout and stderr, for failure messages.
  std::string describe() const;
};

/// A jamlab process started with posix_spawn; stdout and stderr go to files
/// (no pipes, so a chatty child can never block on a full pipe). The
/// destructor SIGKILLs and reaps a child that is still running.
class Child {
 public:
  /// Start `jamlab args...`; output files go into `log_dir`. A non-empty
  /// `wrapper` runs `wrapper... jamlab args...` instead (wrapper[0] is a path).
  Child(const std::vector<std::string>& args, const fs::path& log_dir, const std::vector<std::string>& wrapper = {});
  ~Child();
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  /// True while the process has not exited (reaps it when it has).
  bool running();
  /// Send a signal (no-op once it has exited).
  void send(int sig);
  /// Sleep up to `seconds`, returning early (false) when the child exits first.
  bool sleep_while_running(double seconds);
  /// Wait for the exit; after `timeout_s` the child is SIGKILLed and the result says timed_out.
  ChildResult wait(double timeout_s);
  /// Seconds since the spawn.
  double elapsed() const;
  /// The child's process id.
  pid_t pid() const { return pid_; }

 private:
  void reap(int status);
  pid_t pid_ = -1;
  bool done_ = false;
  int status_ = 0;
  bool timed_out_ = false;
  fs::path out_, err_;
  std::chrono::steady_clock::time_point start_;
  double seconds_ = 0;
};

/// Run `jamlab args...` to completion (SIGKILL after `timeout_s`); output files in `log_dir`.
ChildResult run_jamlab(const std::vector<std::string>& args, const fs::path& log_dir, double timeout_s = 120);
/// Like run_jamlab with the child's address space limited to `max_kib` KiB
/// (`ulimit -v` in /bin/sh, then exec), so a runaway allocation fails fast
/// instead of pushing a shared CI machine into the OOM killer.
ChildResult run_jamlab_limited(const std::vector<std::string>& args, const fs::path& log_dir, double timeout_s,
                               std::int64_t max_kib);

/// The tiny campaign of these tests: `grains` spheres of radius 5 mm in a
/// cylinder of radius 2.5 cm, a 1 s preparation, `removals` removals with
/// 0.1 s relaxations, a bulk margin of one diameter. Seconds per run on a
/// 2-core machine; every key is one `jamlab config --defaults` lists.
nlohmann::json tiny_config(std::int64_t grains = 70, std::int64_t removals = 5, std::uint64_t seed = 7);

/// xorshift64* (Vigna): the tests' only randomness, seeded with constants so
/// every CI run draws the same sequence. Deliberately not <random>'s
/// distributions, whose output is implementation-defined.
class XorShift {
 public:
  /// Any seed; 0 is replaced by a fixed odd constant (xorshift needs a non-zero state).
  explicit XorShift(std::uint64_t seed) : s_(seed ? seed : 0x9E3779B97F4A7C15ull) {}
  /// Next 64 random bits.
  std::uint64_t next() {
    s_ ^= s_ >> 12;
    s_ ^= s_ << 25;
    s_ ^= s_ >> 27;
    return s_ * 0x2545F4914F6CDD1Dull;
  }
  /// Uniform in [0, 1) (53 bits).
  double unit() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  /// Uniform in 0..n-1 (n > 0; the modulo bias is irrelevant for tests).
  std::uint64_t below(std::uint64_t n) { return next() % n; }

 private:
  std::uint64_t s_;
};

/// The fields of one ledger step that must be reproducible (everything in the
/// table except wall_time and committed_at, which are clocks).
struct StepRow {
  std::int64_t step = 0, grains = 0, removed_id = 0, removed_z = 0, relaxation_steps = 0;
  double phi_before = 0, phi_after = 0;
  ledger::Hash128 state_hash, step_hash, parent_hash;
};

/// The per-step table of the ledger at `dir`, read through the C++ API
/// (ledger::Ledger::open in Read mode, summary(k)).
std::vector<StepRow> read_table(const fs::path& dir);
/// Committed steps of the ledger at `dir`, or -1 when there is no ledger
/// there (yet): safe to call while a writer is appending.
std::int64_t committed_steps(const fs::path& dir);

/// Compare two tables field by field (doubles bitwise). Returns "" when equal,
/// else the first difference ("step 3: removed_id 12 vs 40"). `step_hash`
/// false skips step_hash and parent_hash (a branch's chain differs by design).
std::string table_difference(const std::vector<StepRow>& expected, const std::vector<StepRow>& actual,
                             bool step_hash = true);
/// Like table_difference for the first rows of `expected` only (a prefix
/// left by an interrupted run): "" when `actual` equals its first rows.
std::string prefix_difference(const std::vector<StepRow>& expected, const std::vector<StepRow>& actual);

/// Number of lines of `s` (a final line without '\n' counts).
std::size_t line_count(const std::string& s);

}  // namespace jamlab::experiments::test
