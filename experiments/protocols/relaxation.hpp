#pragma once
/// \file relaxation.hpp
/// Relax a packing until the stability certificate passes or a time limit.
#include <atomic>
#include <cstdint>
#include <functional>
#include <vector>

#include "core/engine.hpp"

namespace jamlab::experiments {

/// The rest window: the end of a relaxation judged over a span of time, not
/// at one instant. A relaxation ends only when the certificate passes *and*
/// over the last `steps` steps no constrained grain moved more than
/// `max_displacement` R, their mean displacement stayed under
/// `mean_displacement` R and the bulk φ (in a region fixed at the window's
/// start) changed by less than `phi` (docs/physics.md, "The end of a
/// relaxation"). R is the grains' mean (bounding) radius, as in D_avg/R.
struct RestWindow {
  std::int64_t steps = 0;           ///< window length in steps (0: the instantaneous certificate alone)
  /// Window length in simulated time [s]: what the adaptive step measures
  /// the window by (its steps vary in length); 0: steps × dt.
  double time = 0;
  double max_displacement = 0;      ///< largest |Δx| / R of a constrained grain over the window
  double mean_displacement = 0;     ///< mean |Δx| / R of the constrained grains over the window
  double phi = 0;                   ///< largest |Δφ| of the bulk over the window
  int constrained_contacts = 3;     ///< force-bearing contacts that make a grain constrained
  /// Given the window's first state, returns the bulk φ of a state measured
  /// in the region fixed by that first state (empty: φ is not checked).
  std::function<std::function<double(const core::GrainState&)>(const core::GrainState&)> bulk_phi;
};

/// What the last rest window measured (all NaN / -1 when no window was evaluated).
struct WindowMeasures {
  std::int64_t steps = -1;            ///< steps the window spanned
  double max_displacement = -1;       ///< largest |Δx| / R of a constrained grain
  double mean_displacement = -1;      ///< mean |Δx| / R over constrained grains
  double dphi = -1;                   ///< |Δφ| of the bulk (-1: not checked)
  std::int64_t moving_free = -1;      ///< free grains (rattlers, rockers, rollers) that moved more than max_displacement R
  bool passed = false;                ///< every measure within its tolerance
};

/// Compare two states of the same grains (same storage order) over a window:
/// `z` are the force-bearing contact counts at the end, `lx`, `ly` the
/// periodic box edges (0: not periodic), `dphi` the bulk φ change (negative:
/// not checked). Grains with fewer than `w.constrained_contacts` contacts are
/// counted in `moving_free` when they moved more than the tolerance but do not
/// fail the window: without rolling resistance some never stop (docs/physics.md).
WindowMeasures measure_window(const core::GrainState& from, const core::GrainState& now,
                              const std::vector<std::int32_t>& z, const RestWindow& w, double lx, double ly,
                              double dphi, std::int64_t steps);

/// When to look at the certificate.
struct RelaxSchedule {
  double max_time = 1.0;            ///< simulated time limit [s]
  std::int64_t first_check = 50;    ///< steps before the first check
  double max_interval = 0.002;      ///< the check period doubles from first_check up to this [s]
  /// Steps this relaxation already took before a restart (a preparation
  /// continued from its checkpoint), anywhere before the limit: the checks
  /// then go on exactly as in the uninterrupted run. 0: a fresh start.
  std::int64_t start_steps = 0;
  /// Simulated time those steps covered [s] (with the adaptive step, where
  /// time is not steps × dt; the relaxation's clock starts at
  /// Engine::time() - start_time).
  double start_time = 0.0;
  /// The rest window that must pass with the certificate. Only for a fresh
  /// start (start_steps = 0): the window's first state is not checkpointed.
  RestWindow window;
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
  WindowMeasures window;                    ///< the last rest window evaluated (steps -1: none)
  bool passed = false;                      ///< certificate passed
  bool hit_limit = false;                   ///< stopped at max_time without passing
  bool interrupted = false;                 ///< stopped because `stop` was raised
};

/// The step limit of a relaxation: max_time / dt, rounded up (at least 1).
/// With the adaptive step the limit is max_time itself (relax).
std::int64_t max_relax_steps(const RelaxSchedule& schedule, double dt);

/// Step `engine` until its certificate meets `thresholds` (and, with a rest
/// window, the window passes). Checks come early and then ever less often
/// (first_check, 2x, 4x, ... up to max_interval). Without a window a removal
/// after which nothing moves is certified before any step; with one, after
/// one window. The window starts at step 0 and restarts at the first check
/// at least `window.steps` after its start whose window fails.
/// Check periods are counted in steps of the engine's base step; the limit is
/// max_time of simulated time (steps × dt, or the sum of adaptive steps).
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
