#pragma once
/// \file timed_relaxation.hpp
/// A control relaxation (issue 16, experiment e): a stored packing integrated
/// for a fixed span of simulated time with no removal and no end criterion,
/// sampled on a regular clock, to show whether it still creeps when nothing
/// is taken away. The samples use the campaign's own measures
/// (experiments::measure, i.e. analysis::measure_state) against the start
/// state, so φ, D_avg/R and Z here are the quantities the ledger records.
#include <atomic>
#include <cstdint>
#include <functional>

#include "core/engine.hpp"
#include "experiments/setup.hpp"

namespace jamlab::experiments {

/// One sample of a timed relaxation, everything measured on the engine's
/// current state against the state it started from.
struct RelaxSample {
  double time = 0;                  ///< simulated time since the start [s]
  std::int64_t steps = 0;           ///< integration steps since the start
  double phi = 0;                   ///< bulk φ: the measure and margin of the ledger's phi_after
  double displacement_avg = 0;      ///< D_avg / R of all grains since the start (the step records' D_avg)
  double max_displacement = 0;      ///< max |d| / R_mean since the start
  double kinetic_ratio = 0;         ///< the certificate's mean KE / (m g R) over constrained grains
  double unbalanced_force = 0;      ///< the certificate's mean |F_net| / mean |F_contact| (progress only)
  double mean_z = 0;                ///< mean contact number without rattlers (the ledger's mean_z)
};

/// Most samples one timed relaxation may ask for (duration / every): far
/// above any use (20 s at 1e-5 s is 2e6), low enough that a typo in the
/// period is refused before it loops for hours or fills a disk.
inline constexpr double kMaxTimedSamples = 1e7;

/// How long to relax and how often to sample.
struct TimedRelaxation {
  double duration = 0;  ///< simulated time to integrate [s] (> 0)
  double every = 0;     ///< sample period [s] (0 < every <= duration, duration / every <= kMaxTimedSamples)
};

/// How a timed relaxation ended.
struct TimedOutcome {
  std::int64_t steps = 0;       ///< integration steps taken
  double time = 0;              ///< simulated time covered [s]
  std::int64_t samples = 0;     ///< samples delivered
  bool interrupted = false;     ///< stopped by `stop` before the end
};

/// Called with each sample, in time order.
using SampleFn = std::function<void(const RelaxSample&)>;

/// Integrate `e` for `spec.duration` of simulated time, with no removal and
/// no end-of-relaxation test, delivering a sample at t = 0, at every multiple
/// of `spec.every` before the end, and at the end. With a fixed step the
/// duration and the sample times are rounded to the nearest whole step (the
/// sample's `time` says where it was taken); with the adaptive step the
/// engine steps until its clock reaches each sample time, overshooting by
/// less than one step. The schedule depends only on the start state and
/// `spec`, so the samples are the same bits for any thread count. `stop` (may
/// be null) is looked at every kStopPollSteps steps; a stopped run delivers
/// no further sample. Throws std::invalid_argument for a bad `spec`,
/// core::Error from the engine.
TimedOutcome relax_for(core::Engine& e, const Setup& s, const TimedRelaxation& spec, const std::atomic<bool>* stop,
                       const SampleFn& sample);

}  // namespace jamlab::experiments
