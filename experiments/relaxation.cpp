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
  // Advance n steps, stopping at frame boundaries (relative to the start).
  auto advance = [&](std::int64_t n) {
    if (!framing) {
      engine.step(n);
      out.steps += n;
      return;
    }
    while (n > 0) {
      const std::int64_t to_frame = frames->every - out.steps % frames->every;
      const std::int64_t m = std::min(n, to_frame);
      engine.step(m);
      out.steps += m;
      n -= m;
      if (out.steps % frames->every == 0) frames->record(engine);
    }
  };
  const double dt = engine.dt();
  const std::int64_t max_steps = max_relax_steps(schedule, dt);
  const std::int64_t longest = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::llround(schedule.max_interval / dt)));
  std::int64_t chunk = std::clamp<std::int64_t>(schedule.first_check, 1, longest);
  if (schedule.start_steps > 0) {
    // Continue a relaxation that stopped after a check that did not pass,
    // before the limit (the only points a preparation saves): walk the
    // schedule to that check. At least one more chunk follows, so the final
    // certificate is always one the uninterrupted run computed too (a
    // restored engine's contact list is rebuilt from full-step velocities,
    // so its certificate before stepping could differ in the last bits).
    while (out.steps < schedule.start_steps && out.steps < max_steps) {
      out.steps += std::min(chunk, max_steps - out.steps);
      chunk = std::min(2 * chunk, longest);
    }
    if (out.steps != schedule.start_steps || out.steps >= max_steps)
      throw std::invalid_argument("relaxation restart at step " + std::to_string(schedule.start_steps) +
                                  " is not a certificate check before the limit of " + std::to_string(max_steps) +
                                  " steps");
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
    if (stop && stop->load()) {
      out.interrupted = true;
      break;
    }
    advance(std::min(chunk, max_steps - out.steps));
    out.certificate = engine.stability(thresholds);
    if (progress) progress(engine, out.certificate);
    if (out.certificate.check(thresholds)) {
      out.passed = true;
      break;
    }
    chunk = std::min(2 * chunk, longest);
  }
  out.hit_limit = !out.passed && !out.interrupted;
  out.certificate.passed = out.passed;
  out.time = static_cast<double>(out.steps) * dt;
  return out;
}

}  // namespace jamlab::experiments
