#pragma once
/// \file cli_support.hpp
/// Pieces of the jamlab command line shared by its verbs: exit codes, the
/// stop flag raised by SIGINT/SIGTERM, and the progress reporter.
#include <atomic>
#include <chrono>
#include <string>

#include "experiments/campaign.hpp"

namespace jamlab::experiments::cli {

/// Exit codes of every verb.
enum Exit : int {
  kOk = 0,        ///< success
  kRunFailed = 1, ///< the run failed: blow-up, not settled, verify found problems, replay mismatch
  kBadInput = 2,  ///< bad input: config, arguments, missing or foreign files, locked ledger
};

/// Raised by SIGINT / SIGTERM; protocols check it between chunks of steps.
std::atomic<bool>& stop_flag();
/// Install the SIGINT / SIGTERM handlers that raise stop_flag().
void install_signal_handlers();

/// Progress for a terminal (one rewritten line) or a log (a line every 10 s).
class Reporter {
 public:
  /// `quiet` suppresses everything.
  explicit Reporter(bool quiet);
  /// Report; throttled.
  void operator()(const Progress& p);
  /// End a terminal line.
  void finish();

 private:
  bool quiet_, tty_;
  std::chrono::steady_clock::time_point start_, last_;
  std::int64_t first_step_ = -1;
  bool open_line_ = false;
};

}  // namespace jamlab::experiments::cli
