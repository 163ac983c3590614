#pragma once
/// \file cli_support.hpp
/// Pieces of the jamlab command line shared by its verbs: exit codes, the
/// stop flag raised by SIGINT/SIGTERM, and the progress reporter.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <string>

#include <CLI/CLI.hpp>

#include "experiments/protocols/campaign.hpp"

namespace jamlab::experiments::cli {

/// Exit codes of every verb.
enum Exit : int {
  kOk = 0,        ///< success
  kRunFailed = 1, ///< the run failed: blow-up, not settled, verify found problems, replay mismatch
  kBadInput = 2,  ///< bad input: config, arguments, missing, foreign or damaged files, locked ledger
};

/// Upper bounds of the command line's integer options (docs/cli.md): far
/// above any use, low enough that a typo is refused before it allocates.
inline constexpr std::int64_t kMaxThreads = 4096;         ///< --threads
inline constexpr std::int64_t kMaxFrames = 1000000;       ///< replay --frames
inline constexpr std::int64_t kMaxSedimentGrains = 10000000;  ///< sediment --grains
inline constexpr double kMaxSettleTime = 1e6;             ///< sediment --max-time [s]

/// Validator of a real-valued option: the whole text is a finite number
/// (no nan, inf or 1e999) in [lo, hi]; `lo_open` excludes lo itself
/// (e.g. a radius > 0). CLI11's own Range lets NaN through (every
/// comparison with NaN is false), hence this one.
CLI::Validator real_in(double lo, double hi, bool lo_open = false);
/// Validator of an integer option: the whole text is an integer in [lo, hi]
/// (CLI11's own conversion wraps values beyond 64 bits).
CLI::Validator integer_in(std::int64_t lo, std::int64_t hi);
/// Validator of a 64-bit unsigned option (a seed): digits only, at most
/// 2^64 - 1 (CLI11's own conversion takes "-1" as 2^64 - 1).
CLI::Validator unsigned_integer();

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
