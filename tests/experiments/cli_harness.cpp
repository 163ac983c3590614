#include "cli_harness.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <bit>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "ledger/ledger.hpp"

#ifndef JAMLAB_BIN
#error "JAMLAB_BIN (the path of the jamlab binary) must be defined by the build"
#endif

extern char** environ;

namespace jamlab::experiments::test {

TempDir::TempDir(const std::string& tag) {
  std::string templ = "/tmp/jamlab-exp-" + tag + "-XXXXXX";
  if (!::mkdtemp(templ.data())) throw std::runtime_error("mkdtemp failed for " + templ);
  path_ = templ;
}

TempDir::~TempDir() {
  if (std::getenv("JAMLAB_KEEP_TEST_DIRS")) return;
  std::error_code ec;
  fs::remove_all(path_, ec);
}

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream o(p, std::ios::binary | std::ios::trunc);
  o << text;
  if (!o) throw std::runtime_error("cannot write " + p.string());
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string ChildResult::describe() const {
  std::string s = timed_out ? "timed out (killed)"
                  : signaled ? "killed by signal " + std::to_string(signal)
                             : "exit " + std::to_string(code);
  s += " after " + std::to_string(seconds) + " s\n--- stdout:\n" + out + "--- stderr:\n" + err;
  return s;
}

namespace {
/// Distinct log file names within one test process.
std::atomic<int> g_child_counter{0};
}  // namespace

Child::Child(const std::vector<std::string>& args, const fs::path& log_dir, const std::vector<std::string>& wrapper) {
  const int n = g_child_counter.fetch_add(1);
  out_ = log_dir / ("child-" + std::to_string(n) + ".out");
  err_ = log_dir / ("child-" + std::to_string(n) + ".err");
  std::vector<std::string> storage = wrapper;
  storage.push_back(JAMLAB_BIN);
  storage.insert(storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& s : storage) argv.push_back(s.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, out_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, err_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  start_ = std::chrono::steady_clock::now();
  // The child inherits the environment: ctest's OMP_NUM_THREADS=1 and
  // OMP_WAIT_POLICY=PASSIVE keep it from spinning on a shared machine.
  const std::string program = storage.front();
  const int rc = posix_spawn(&pid_, program.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error("posix_spawn " + program + ": " + std::strerror(rc));
}

Child::~Child() {
  if (!done_ && pid_ > 0) {
    ::kill(pid_, SIGKILL);
    int st = 0;
    ::waitpid(pid_, &st, 0);
  }
}

void Child::reap(int status) {
  done_ = true;
  status_ = status;
  seconds_ = elapsed();
}

bool Child::running() {
  if (done_) return false;
  int st = 0;
  const pid_t r = ::waitpid(pid_, &st, WNOHANG);
  if (r == pid_) reap(st);
  return !done_;
}

void Child::send(int sig) {
  if (running()) ::kill(pid_, sig);
}

double Child::elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

bool Child::sleep_while_running(double seconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until) {
    if (!running()) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return running();
}

ChildResult Child::wait(double timeout_s) {
  if (sleep_while_running(timeout_s)) {
    timed_out_ = true;
    ::kill(pid_, SIGKILL);
    int st = 0;
    ::waitpid(pid_, &st, 0);
    reap(st);
  }
  ChildResult r;
  r.exited = WIFEXITED(status_);
  r.code = r.exited ? WEXITSTATUS(status_) : -1;
  r.signaled = WIFSIGNALED(status_);
  r.signal = r.signaled ? WTERMSIG(status_) : 0;
  r.timed_out = timed_out_;
  r.seconds = seconds_;
  r.out = read_text(out_);
  r.err = read_text(err_);
  return r;
}

ChildResult run_jamlab(const std::vector<std::string>& args, const fs::path& log_dir, double timeout_s) {
  Child c(args, log_dir);
  return c.wait(timeout_s);
}

ChildResult run_jamlab_limited(const std::vector<std::string>& args, const fs::path& log_dir, double timeout_s,
                               std::int64_t max_kib) {
  // sh -c SCRIPT NAME ARGS...: "$0" is the jamlab path, "$@" its arguments.
  Child c(args, log_dir, {"/bin/sh", "-c", "ulimit -v " + std::to_string(max_kib) + " && exec \"$0\" \"$@\""});
  return c.wait(timeout_s);
}

nlohmann::json tiny_config(std::int64_t grains, std::int64_t removals, std::uint64_t seed) {
  return {
      {"seed", seed},
      {"grains", {{"count", grains}, {"radius", 0.005}}},
      {"container", {{"kind", "cylinder"}, {"radius", 0.025}}},
      {"preparation", {{"max_time", 1.0}}},
      {"campaign", {{"removals", removals}, {"max_relax_time", 0.1}}},
      {"measure", {{"bulk_margin_diameters", 1}}},
  };
}

std::vector<StepRow> read_table(const fs::path& dir) {
  const auto led = ledger::Ledger::open(dir, ledger::Mode::Read);
  std::vector<StepRow> rows;
  for (std::int64_t k = 0; k < led.steps(); ++k) {
    const auto& r = led.summary(k);
    StepRow s;
    s.step = r.step;
    s.grains = r.grains;
    s.removed_id = r.removed_id;
    s.removed_z = r.removed_z;
    s.relaxation_steps = r.relaxation_steps;
    s.phi_before = r.phi_before;
    s.phi_after = r.phi_after;
    s.state_hash = r.state_hash;
    s.step_hash = r.step_hash;
    s.parent_hash = r.parent_hash;
    rows.push_back(s);
  }
  return rows;
}

std::int64_t committed_steps(const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return -1;
  try {
    return ledger::Ledger::open(dir, ledger::Mode::Read).steps();
  } catch (const std::exception&) {
    return -1;  // not a ledger (yet): e.g. the instant before the atomic rename of step 0
  }
}

namespace {
std::string row_difference(const StepRow& a, const StepRow& b, bool step_hash) {
  auto num = [](const char* name, std::int64_t x, std::int64_t y) {
    return x == y ? std::string() : std::string(name) + " " + std::to_string(x) + " vs " + std::to_string(y);
  };
  // Doubles bitwise: NaN (phi_before of step 0) equals itself, -0 differs from 0.
  auto dbl = [](const char* name, double x, double y) {
    std::ostringstream o;
    o.precision(17);
    o << name << " " << x << " vs " << y;
    return std::bit_cast<std::uint64_t>(x) == std::bit_cast<std::uint64_t>(y) ? std::string() : o.str();
  };
  auto hash = [](const char* name, const ledger::Hash128& x, const ledger::Hash128& y) {
    return x == y ? std::string() : std::string(name) + " " + x.hex() + " vs " + y.hex();
  };
  for (const std::string& d :
       {num("grains", a.grains, b.grains), num("removed_id", a.removed_id, b.removed_id),
        num("removed_z", a.removed_z, b.removed_z), num("relaxation_steps", a.relaxation_steps, b.relaxation_steps),
        dbl("phi_before", a.phi_before, b.phi_before), dbl("phi_after", a.phi_after, b.phi_after),
        hash("state_hash", a.state_hash, b.state_hash),
        step_hash ? hash("step_hash", a.step_hash, b.step_hash) : std::string(),
        step_hash ? hash("parent_hash", a.parent_hash, b.parent_hash) : std::string()})
    if (!d.empty()) return d;
  return {};
}
}  // namespace

std::string table_difference(const std::vector<StepRow>& expected, const std::vector<StepRow>& actual,
                             bool step_hash) {
  if (expected.size() != actual.size())
    return "step count " + std::to_string(expected.size()) + " vs " + std::to_string(actual.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    const std::string d = row_difference(expected[k], actual[k], step_hash);
    if (!d.empty()) return "step " + std::to_string(k) + ": " + d;
  }
  return {};
}

std::string prefix_difference(const std::vector<StepRow>& expected, const std::vector<StepRow>& actual) {
  if (actual.size() > expected.size())
    return "more steps than the reference: " + std::to_string(actual.size()) + " vs " +
           std::to_string(expected.size());
  return table_difference(std::vector<StepRow>(expected.begin(), expected.begin() + actual.size()), actual);
}

std::size_t line_count(const std::string& s) {
  std::size_t n = 0;
  for (char c : s) n += c == '\n';
  if (!s.empty() && s.back() != '\n') ++n;
  return n;
}

}  // namespace jamlab::experiments::test
