#include "experiments/relaxation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace jamlab::experiments {

std::int64_t max_relax_steps(const RelaxSchedule& schedule, double dt) {
  return std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(schedule.max_time / dt)));
}

RelaxOutcome relax(core::Engine& engine, const core::StabilityThresholds& thresholds, const RelaxSchedule& schedule,
                   const std::atomic<bool>* stop,
                   const std::function<void(const core::Engine&, const core::StabilityCertificate&)>& progress,
                   const FrameHook* frames) {
  RelaxOutcome out;
  const bool framing = frames && frames->every > 0 && frames->record;
  if (framing) frames->record(engine);
  // Advance n steps, stopping at frame boundaries (relative to the start) and
  // every kStopPollSteps to look at `stop`, so an interruption is honoured
  // within a fraction of a second even where a check period is many seconds
  // of wall time (4500 ellipsoids on one core). Returns false when stopped
  // early. Splitting a call to Engine::step changes no bit of the result.
  auto advance = [&](std::int64_t n) {
    while (n > 0) {
      if (stop && stop->load()) return false;
      std::int64_t m = std::min(n, kStopPollSteps);
      if (framing) m = std::min(m, frames->every - out.steps % frames->every);
      engine.step(m);
      out.steps += m;
      n -= m;
      if (framing && out.steps % frames->every == 0) frames->record(engine);
    }
    return true;
  };
  const double dt = engine.dt();
  const std::int64_t max_steps = max_relax_steps(schedule, dt);
  const std::int64_t longest = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::llround(schedule.max_interval / dt)));
  std::int64_t chunk = std::clamp<std::int64_t>(schedule.first_check, 1, longest);
  std::int64_t first = 0;  // steps to the first check when that is not a whole chunk
  if (schedule.start_steps > 0) {
    // Continue a relaxation that stopped before the limit, after a check that
    // did not pass or between two checks (an interruption): walk the
    // schedule to the check at or after that step, so the checks go on where
    // the uninterrupted run made them. At least one step follows, so the
    // final certificate is always one the uninterrupted run computed too (a
    // restored engine's contact list is rebuilt from full-step velocities,
    // so its certificate before stepping could differ in the last bits).
    if (schedule.start_steps >= max_steps)
      throw std::invalid_argument("relaxation restart at step " + std::to_string(schedule.start_steps) +
                                  " is not before the limit of " + std::to_string(max_steps) + " steps");
    std::int64_t at = 0;  // the checks the uninterrupted run makes
    while (at + chunk <= schedule.start_steps) {
      at += chunk;
      chunk = std::min(2 * chunk, longest);
    }
    out.steps = schedule.start_steps;
    if (at < out.steps) {
      // Mid-chunk: finish this chunk first, then the schedule goes on.
      first = at + chunk - out.steps;
      chunk = std::min(2 * chunk, longest);
    }
  } else {
    // A removal that unloaded nothing (a rattler) leaves a certified state: no step needed.
    out.certificate = engine.stability(thresholds);
    if (out.certificate.check(thresholds)) {
      out.passed = true;
      out.certificate.passed = true;
      return out;
    }
  }
  while (out.steps < max_steps) {
    const std::int64_t n = first > 0 ? first : chunk;
    if (!advance(std::min(n, max_steps - out.steps))) {
      out.interrupted = true;
      break;
    }
    out.certificate = engine.stability(thresholds);
    if (progress) progress(engine, out.certificate);
    if (out.certificate.check(thresholds)) {
      out.passed = true;
      break;
    }
    if (first > 0) first = 0;
    else chunk = std::min(2 * chunk, longest);
  }
  out.hit_limit = !out.passed && !out.interrupted;
  out.certificate.passed = out.passed;
  out.time = static_cast<double>(out.steps) * dt;
  return out;
}

}  // namespace jamlab::experiments
