#include "crash_harness.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <thread>

#include "ledger/ledger.hpp"
#include "ledger/testing_hooks.hpp"
#include "ledger_test_support.hpp"

extern char** environ;

namespace jamlab::ledger::test {

namespace stdfs = std::filesystem;

namespace {
int g_point = -1, g_nth = 0, g_seen = 0;

void crash_hook(testing::Point p) {
  if (static_cast<int>(p) == g_point && ++g_seen == g_nth) ::raise(SIGKILL);
}

/// Grains of step k: varies so step files differ in size.
std::size_t grains_of(std::size_t grains, std::int64_t k) { return grains - static_cast<std::size_t>(k % 3); }

std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

struct Child {
  pid_t pid = -1;
  int out = -1;  // read end of the child's stdout
};

Child spawn_writer(const CrashOptions& o, const stdfs::path& dir, int point, int nth) {
  int fds[2];
  if (::pipe(fds) != 0) throw std::runtime_error("pipe failed");
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fds[1], 1);
  posix_spawn_file_actions_addclose(&fa, fds[0]);
  posix_spawn_file_actions_addclose(&fa, fds[1]);
  const std::string g = std::to_string(o.grains), s = std::to_string(o.seed), p = std::to_string(point),
                    n = std::to_string(nth), d = dir.string();
  std::vector<char*> argv = {const_cast<char*>(o.harness.c_str()), const_cast<char*>("writer"),
                             const_cast<char*>(d.c_str()),         const_cast<char*>(g.c_str()),
                             const_cast<char*>(s.c_str()),         const_cast<char*>("100000"),
                             const_cast<char*>(p.c_str()),         const_cast<char*>(n.c_str()),
                             nullptr};
  Child c;
  const int rc = posix_spawn(&c.pid, o.harness.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  ::close(fds[1]);
  if (rc != 0) {
    ::close(fds[0]);
    throw std::runtime_error(std::string("cannot start ") + o.harness + ": " + std::strerror(rc));
  }
  c.out = fds[0];
  return c;
}

/// Read the child's reports until EOF; the last complete line is the last
/// commit. `text` holds what was read before (see wait_first_report).
std::int64_t drain(int fd, std::string text = {}) {
  char buf[4096];
  ssize_t r;
  while ((r = ::read(fd, buf, sizeof buf)) != 0) {
    if (r < 0) {
      if (errno == EINTR) continue;
      break;
    }
    text.append(buf, static_cast<std::size_t>(r));
  }
  ::close(fd);
  std::int64_t last = -1;
  std::size_t pos = 0;
  while (true) {
    const std::size_t e = text.find('\n', pos);
    if (e == std::string::npos) break;  // a partial line is not a report
    last = std::stoll(text.substr(pos, e - pos));
    pos = e + 1;
  }
  return last;
}

CrashResult check(const CrashOptions& o, const stdfs::path& dir, std::int64_t committed, const std::string& how) {
  CrashResult res;
  res.committed = committed;
  auto fail = [&](const std::string& m) {
    res.passed = false;
    res.message = how + ": " + m + " (last reported commit " + std::to_string(committed) + ")";
    return res;
  };
  if (!stdfs::exists(dir)) {
    if (committed >= 0) return fail("ledger folder missing although step " + std::to_string(committed) + " committed");
    res.passed = true;
    res.message = how + ": killed before step 0 committed; no ledger, as expected";
    return res;
  }
  try {
    Ledger led = Ledger::open(dir, Mode::Write);
    res.present = led.steps();
    if (res.present < committed + 1) return fail("only " + std::to_string(res.present) + " steps present: a committed step was lost");
    if (res.present > committed + 2)
      return fail(std::to_string(res.present) + " steps present: more than one beyond the last reported commit");
    const auto problems = led.verify();
    if (!problems.empty()) return fail("verify: " + problems_text(problems));
    for (const auto& e : stdfs::directory_iterator(dir / "steps"))
      if (e.path().extension() == ".tmp") return fail("leftover " + e.path().string() + " after recovery");
    for (std::int64_t k = 0; k < res.present; ++k) {
      const auto want = state_hash(synthetic_checkpoint(grains_of(o.grains, k), o.seed, k));
      if (!(state_hash(led.read_state(k)) == want)) return fail("step " + std::to_string(k) + " holds the wrong state");
    }
    // Resume: the recovered ledger takes the next step.
    const std::int64_t k = res.present;
    led.append(synthetic_checkpoint(grains_of(o.grains, k), o.seed, k), sample_record(k));
    const auto again = led.verify();
    if (!again.empty()) return fail("verify after resume: " + problems_text(again));
  } catch (const std::exception& e) {
    return fail(std::string("open/check threw: ") + e.what());
  }
  res.passed = true;
  res.message = how + ": " + std::to_string(res.present) + " steps present, last reported " + std::to_string(committed);
  return res;
}

/// Block until the child's first report line (step 0 committed) or EOF.
std::string wait_first_report(int fd) {
  std::string text;
  char ch;
  while (true) {
    const ssize_t r = ::read(fd, &ch, 1);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) break;
    text += ch;
    if (ch == '\n') break;
  }
  return text;
}

CrashResult run_trial(const CrashOptions& o, const std::string& name, int delay_us, bool after_create, int point,
                      int nth) {
  const stdfs::path folder = o.work / name;
  stdfs::remove_all(folder);
  stdfs::create_directories(folder);
  const stdfs::path dir = folder / "t.ledger";
  Child c = spawn_writer(o, dir, point, nth);
  std::string early;
  if (delay_us >= 0) {
    // Timed from spawn, kills cover process start and create(); timed from
    // the first report, they land among appends whatever the machine's speed.
    if (after_create) early = wait_first_report(c.out);
    std::this_thread::sleep_for(std::chrono::microseconds(delay_us));
    ::kill(c.pid, SIGKILL);
  }
  const std::int64_t committed = drain(c.out, early);
  int status = 0;
  ::waitpid(c.pid, &status, 0);
  std::string how = name + (delay_us >= 0 ? " (kill " + std::to_string(delay_us) + " us after " +
                                               (after_create ? "step 0 was reported)" : "spawn)")
                                         : "");
  if (!(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)) {
    CrashResult r;
    r.message = how + ": writer was not killed (exit status " + std::to_string(status) +
                "); it must still be writing when the kill lands";
    return r;
  }
  CrashResult r = check(o, dir, committed, how);
  if (!o.keep) stdfs::remove_all(folder);
  return r;
}
}  // namespace

CrashResult random_kill_trial(const CrashOptions& o, int trial) {
  const std::uint64_t r = mix(o.seed * 1000003u + static_cast<std::uint64_t>(trial));
  const int delay = static_cast<int>(r % static_cast<std::uint64_t>(o.max_delay_us + 1));
  // One trial in four is timed from spawn (kills during start-up and create).
  const bool after_create = (r >> 32) % 4 != 0;
  return run_trial(o, "trial-" + std::to_string(trial), delay, after_create, -1, 0);
}

CrashResult commit_point_trial(const CrashOptions& o, int point, int nth) {
  return run_trial(o, "point-" + std::to_string(point) + "-" + std::to_string(nth), -1, false, point, nth);
}

int crash_writer_main(const stdfs::path& dir, std::size_t grains, std::uint64_t seed, int steps, int point, int nth) {
  g_point = point;
  g_nth = nth;
  if (point >= 0) testing::set_hook(crash_hook);
  auto report = [](std::int64_t k) {
    const std::string line = std::to_string(k) + "\n";
    // write(2), not stdio: nothing may sit in a buffer when the kill lands.
    if (::write(1, line.data(), line.size()) != static_cast<ssize_t>(line.size())) std::_Exit(3);
  };
  try {
    Ledger led = Ledger::create(dir, sample_config(seed), Provenance::current(1),
                                synthetic_checkpoint(grains_of(grains, 0), seed, 0), sample_record(0));
    report(0);
    for (int k = 1; k <= steps; ++k) {
      led.append(synthetic_checkpoint(grains_of(grains, k), seed, k), sample_record(k));
      report(k);
    }
  } catch (const std::exception& e) {
    const std::string m = std::string("writer failed: ") + e.what() + "\n";
    ::write(2, m.data(), m.size());
    return 1;
  }
  return 0;
}

}  // namespace jamlab::ledger::test
