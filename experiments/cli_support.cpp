#include "experiments/cli_support.hpp"

#include <spdlog/spdlog.h>

#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <unistd.h>

namespace jamlab::experiments::cli {

namespace {
std::string shown(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}
}  // namespace

CLI::Validator real_in(double lo, double hi, bool lo_open) {
  const std::string range = (lo_open ? "(" : "[") + shown(lo) + ", " + shown(hi) + "]";
  return CLI::Validator(
      [lo, hi, lo_open, range](std::string& s) -> std::string {
        // strtod, not CLI11's conversion: it reads "nan", "inf" and "1e999"
        // (as HUGE_VAL with ERANGE), which are all refused here.
        const char* b = s.c_str();
        char* end = nullptr;
        errno = 0;
        const double v = std::strtod(b, &end);
        if (s.empty() || end != b + s.size()) return "\"" + s + "\" is not a number";
        if (!std::isfinite(v) || (errno == ERANGE && std::fabs(v) > 1))
          return "\"" + s + "\" is not a finite number";
        if (v < lo || v > hi || (lo_open && v == lo)) return s + " is outside " + range;
        return {};
      },
      "REAL in " + range);
}

CLI::Validator integer_in(std::int64_t lo, std::int64_t hi) {
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
      [lo, hi, range](std::string& s) -> std::string {
        const char* b = s.c_str();
        char* end = nullptr;
        errno = 0;
        const long long v = std::strtoll(b, &end, 10);
        if (s.empty() || end != b + s.size()) return "\"" + s + "\" is not an integer";
        if (errno == ERANGE || v < lo || v > hi) return s + " is outside " + range;
        return {};
      },
      "INT in " + range);
}

CLI::Validator unsigned_integer() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        const char* b = s.c_str();
        char* end = nullptr;
        errno = 0;
        const unsigned long long v = std::strtoull(b, &end, 10);
        (void)v;
        if (s.empty() || s[0] < '0' || s[0] > '9' || end != b + s.size())
          return "\"" + s + "\" is not an unsigned integer";
        if (errno == ERANGE) return s + " is outside [0, 18446744073709551615]";
        return {};
      },
      "UINT64");
}

std::atomic<bool>& stop_flag() {
  static std::atomic<bool> flag{false};
  return flag;
}

namespace {
extern "C" void on_signal(int) { stop_flag().store(true); }
}  // namespace

void install_signal_handlers() {
  static_assert(std::atomic<bool>::is_always_lock_free, "the stop flag must be async-signal-safe");
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

Reporter::Reporter(bool quiet)
    : quiet_(quiet), tty_(isatty(fileno(stderr)) != 0), start_(std::chrono::steady_clock::now()), last_(start_) {}

void Reporter::operator()(const Progress& p) {
  if (quiet_) return;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_).count();
  if (since < (tty_ ? 0.2 : 10.0)) return;
  last_ = now;
  std::string eta;
  if (p.phase == "removal") {
    if (first_step_ < 0) first_step_ = p.step;
    const double el = std::chrono::duration<double>(now - start_).count();
    const std::int64_t done = p.step - first_step_;
    if (done > 0) {
      const double left = el / static_cast<double>(done) * static_cast<double>(p.total - p.step + 1);
      eta = fmt::format(", ~{:.0f} s left", left);
    }
  }
  const std::string line =
      p.phase == "removal"
          ? fmt::format("removal {}/{}: phi {:.4f}, relaxing t = {:.4f} s, KE/(mgR) {:.2e}, unbalanced {:.2e}{}", p.step,
                        p.total, p.phi, p.time, p.kinetic_ratio, p.unbalanced_force, eta)
          : fmt::format("{}: t = {:.3f} s, KE/(mgR) {:.2e}, unbalanced {:.2e}", p.phase, p.time, p.kinetic_ratio,
                        p.unbalanced_force);
  if (tty_) {
    std::fprintf(stderr, "\r%-110s", line.c_str());
    open_line_ = true;
  } else {
    spdlog::info("{}", line);
  }
}

void Reporter::finish() {
  if (open_line_) std::fprintf(stderr, "\n");
  open_line_ = false;
}

}  // namespace jamlab::experiments::cli
