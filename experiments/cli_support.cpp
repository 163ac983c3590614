#include "experiments/cli_support.hpp"

#include <spdlog/spdlog.h>

#include <csignal>
#include <cstdio>
#include <unistd.h>

namespace jamlab::experiments::cli {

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
          : fmt::format("preparation: t = {:.3f} s, KE/(mgR) {:.2e}, unbalanced {:.2e}", p.time, p.kinetic_ratio,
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
