#include "experiments/protocols/timed_relaxation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "experiments/protocols/campaign.hpp"
#include "experiments/protocols/relaxation.hpp"

namespace jamlab::experiments {

TimedOutcome relax_for(core::Engine& e, const Setup& s, const TimedRelaxation& spec, const std::atomic<bool>* stop,
                       const SampleFn& sample) {
  if (!(spec.duration > 0) || !std::isfinite(spec.duration))
    throw std::invalid_argument("relax_for: the duration must be a positive number of seconds");
  if (!(spec.every > 0) || !(spec.every <= spec.duration) || !(spec.duration / spec.every <= kMaxTimedSamples))
    throw std::invalid_argument("relax_for: the sample period must lie in (0, duration] and give at most 1e7 samples");
  TimedOutcome out;
  const double t0 = e.time();
  const std::int64_t step0 = e.step_count();
  // The start state and its measures are the "parent" of every sample, so
  // D_avg/R and max/R come from the one implementation the step records use
  // (analysis::measure_state: grains matched by id, periodic images unwrapped).
  const core::GrainState start = e.grains();
  const analysis::StepMeasures start_measures = measure(e, s);
  const analysis::Parent parent{start, start_measures, -1};
  auto take = [&] {
    const analysis::StepMeasures m = measure(e, s, &parent);
    const core::StabilityCertificate cert = e.stability(s.config.stability);
    RelaxSample r;
    r.time = e.time() - t0;
    r.steps = e.step_count() - step0;
    r.phi = m.phi;
    r.displacement_avg = m.displacement_avg;
    r.max_displacement = m.max_displacement_over_r;
    r.kinetic_ratio = cert.kinetic_ratio;
    r.unbalanced_force = cert.unbalanced_force;
    r.mean_z = m.contacts.mean_z;
    ++out.samples;
    if (sample) sample(r);
  };
  auto stopped = [&] { return stop && stop->load(); };

  const auto& ad = e.scene().integration.adaptive;
  // Interior sample times j·every (j >= 1) strictly before the end; a sample
  // closer to the end than a billionth of a period is the end's own. Times are
  // j·every, not a running sum, so no drift accumulates over many periods.
  const double eps = 1e-9 * spec.every;
  auto interior = [&](std::int64_t j) { return static_cast<double>(j) * spec.every < spec.duration - eps; };

  take();
  if (!ad.enabled) {
    // Fixed step: every target is a whole number of steps, so the schedule
    // is exact and the same for any thread count.
    const double dt = e.dt();
    const std::int64_t total = std::max<std::int64_t>(1, std::llround(spec.duration / dt));
    auto advance_to = [&](std::int64_t target) {
      while (e.step_count() - step0 < target) {
        if (stopped()) return false;
        e.step(std::min(target - (e.step_count() - step0), kStopPollSteps));
      }
      return true;
    };
    std::int64_t last = 0;
    for (std::int64_t j = 1;; ++j) {
      const bool end = !interior(j);
      const std::int64_t target = end ? total : std::llround(static_cast<double>(j) * spec.every / dt);
      if (!end && (target <= last || target >= total)) continue;  // a period under dt: one sample per step
      if (!advance_to(target)) {
        out.interrupted = true;
        break;
      }
      take();
      last = target;
      if (end) break;
    }
  } else {
    // Adaptive step: step until the clock reaches each target. dt grows by at
    // most `growth` every `level_steps` steps, so chunks of
    // remaining / (growth · dt) steps (at most level_steps) cannot pass the
    // target; the last steps go one at a time and overshoot by less than one step.
    const std::int64_t longest = std::min<std::int64_t>(kStopPollSteps, std::max<std::int64_t>(1, ad.level_steps));
    auto advance_to = [&](double target) {
      for (;;) {
        const double left = target - (e.time() - t0);
        if (left <= 1e-9 * e.dt()) return true;
        if (stopped()) return false;
        const double n = std::floor(left / (std::max(1.0, ad.growth) * e.dt()));
        e.step(std::clamp<std::int64_t>(static_cast<std::int64_t>(std::min(n, 1e9)), 1, longest));
      }
    };
    std::int64_t last = e.step_count();
    for (std::int64_t j = 1;; ++j) {
      const bool end = !interior(j);
      if (!advance_to(end ? spec.duration : static_cast<double>(j) * spec.every)) {
        out.interrupted = true;
        break;
      }
      // A period shorter than the step: the state already sampled is not repeated.
      if (e.step_count() != last) take();
      last = e.step_count();
      if (end) break;
    }
  }
  out.steps = e.step_count() - step0;
  out.time = e.time() - t0;
  return out;
}

}  // namespace jamlab::experiments
