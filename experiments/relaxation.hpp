#pragma once
/// \file relaxation.hpp
/// Relax a packing until the stability certificate passes or a time limit.
#include <atomic>
#include <cstdint>
#include <functional>

#include "core/engine.hpp"

namespace jamlab::experiments {

/// When to look at the certificate.
struct RelaxSchedule {
  double max_time = 1.0;            ///< simulated time limit [s]
  std::int64_t first_check = 50;    ///< steps before the first check
  double max_interval = 0.002;      ///< the check period doubles from first_check up to this [s]
  /// Steps this relaxation already took before a restart (a preparation
  /// continued from its checkpoint), anywhere before the limit: the checks
  /// then go on exactly as in the uninterrupted run. 0: a fresh start.
  std::int64_t start_steps = 0;
};

/// Longest run of steps between two looks at the stop flag: about 1 s of wall
/// time for 4500 ellipsoids on one core, and few enough calls of
/// Engine::step (each ends with an unfused closing kick) to keep their overhead small.
inline constexpr std::int64_t kStopPollSteps = 128;

/// Record the state every `every` steps of a relaxation (replay --frames).
/// Stepping in smaller chunks changes no bit of the result.
struct FrameHook {
  std::int64_t every = 0;                               ///< steps between frames (0: none)
  std::function<void(const core::Engine&)> record;      ///< called at step 0 and every `every` steps
};

/// How a relaxation ended.
struct RelaxOutcome {
  std::int64_t steps = 0;                   ///< integration steps taken
  double time = 0;                          ///< simulated time [s]
  core::StabilityCertificate certificate;   ///< at the end
  bool passed = false;                      ///< certificate passed
  bool hit_limit = false;                   ///< stopped at max_time without passing
  bool interrupted = false;                 ///< stopped because `stop` was raised
};

/// The step limit of a relaxation: max_time / dt, rounded up (at least 1).
std::int64_t max_relax_steps(const RelaxSchedule& schedule, double dt);

/// Step `engine` until its certificate meets `thresholds`. Checks come early
/// and then ever less often (first_check, 2x, 4x, ... up to max_interval), so a
/// removal after which nothing moves is certified after a few dozen steps.
/// The schedule depends only on steps since the start, so a relaxation is a
/// pure function of its start state (resume and replay rely on it). `stop`
/// (may be null) abandons the relaxation within kStopPollSteps steps, also
/// between checks (`RelaxOutcome::steps` says where; a restart with
/// `start_steps` there continues bit-for-bit); `progress` (may be empty) is
/// called after every check.
RelaxOutcome relax(core::Engine& engine, const core::StabilityThresholds& thresholds, const RelaxSchedule& schedule,
                   const std::atomic<bool>* stop = nullptr,
                   const std::function<void(const core::Engine&, const core::StabilityCertificate&)>& progress = {},
                   const FrameHook* frames = nullptr);

}  // namespace jamlab::experiments
