#include "experiments/protocols/relaxation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "analysis/contacts.hpp"

namespace jamlab::experiments {

WindowMeasures measure_window(const core::GrainState& from, const core::GrainState& now,
                              const std::vector<std::int32_t>& z, const RestWindow& w, double lx, double ly,
                              double dphi, std::int64_t steps) {
  if (from.size() != now.size() || z.size() != now.size())
    throw std::invalid_argument("measure_window: the two states and the contact counts must hold the same grains");
  WindowMeasures m;
  m.steps = steps;
  m.dphi = dphi;
  const std::size_t n = now.size();
  double rsum = 0;
  for (std::size_t i = 0; i < n; ++i) rsum += now.radius[i];
  const double r = n > 0 ? rsum / static_cast<double>(n) : 1.0;
  double largest = 0, sum = 0;
  std::int64_t constrained = 0, moving_free = 0;
  // Serial, in storage order: the sums are the same bits for any thread count.
  for (std::size_t i = 0; i < n; ++i) {
    core::Vec3 d = now.position[i] - from.position[i];
    if (lx > 0) d.x -= lx * std::nearbyint(d.x / lx);  // minimum image across a periodic wrap
    if (ly > 0) d.y -= ly * std::nearbyint(d.y / ly);
    const double dist = core::norm(d);
    if (z[i] >= w.constrained_contacts) {
      largest = std::max(largest, dist);
      sum += dist;
      ++constrained;
    } else if (dist > w.max_displacement * r) {
      ++moving_free;
    }
  }
  m.max_displacement = largest / r;
  m.mean_displacement = constrained > 0 ? sum / static_cast<double>(constrained) / r : 0.0;
  m.moving_free = moving_free;
  m.passed = m.max_displacement <= w.max_displacement && m.mean_displacement <= w.mean_displacement &&
             (dphi < 0 || dphi <= w.phi);
  return m;
}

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
  // Check periods in base steps (a restart may find the adaptive step grown).
  const double dt = engine.base_dt();
  const bool adaptive = engine.scene().integration.adaptive.enabled;
  const double clock_start = engine.time() - schedule.start_time;
  const RestWindow& window = schedule.window;
  const bool windowed = window.steps > 0;
  if (windowed && schedule.start_steps > 0)
    throw std::invalid_argument("a relaxation with a rest window cannot restart mid-way (its first state is not kept)");
  const double lx = engine.scene().periodic.x ? engine.scene().periodic.x_hi - engine.scene().periodic.x_lo : 0.0;
  const double ly = engine.scene().periodic.y ? engine.scene().periodic.y_hi - engine.scene().periodic.y_lo : 0.0;
  // The window's first state, its step and the bulk φ in the region it fixes.
  core::GrainState anchor;
  std::int64_t anchor_step = 0;
  double anchor_time = 0;
  std::function<double(const core::GrainState&)> phi_in_region;
  double anchor_phi = 0;
  auto start_window = [&] {
    anchor = engine.grains();
    anchor_step = out.steps;
    anchor_time = engine.time();
    if (window.bulk_phi) {
      phi_in_region = window.bulk_phi(anchor);
      anchor_phi = phi_in_region(anchor);
    }
  };
  // At a check: true when the window has run its length and passed. A window
  // that has run its length and failed (or whose certificate failed) starts
  // again here, so the window trails the relaxation by at most one check period.
  auto window_passes = [&](bool certified) {
    // With the adaptive step the window spans its length in simulated time.
    const bool spans = adaptive && window.time > 0 ? engine.time() - anchor_time >= window.time
                                                   : out.steps - anchor_step >= window.steps;
    if (!spans) return false;
    const double dphi = phi_in_region ? std::abs(phi_in_region(engine.grains()) - anchor_phi) : -1.0;
    out.window = measure_window(anchor, engine.grains(), analysis::contact_numbers(engine).z, window, lx, ly, dphi,
                                out.steps - anchor_step);
    const bool ok = certified && out.window.passed;
    if (!ok) start_window();
    return ok;
  };
  if (windowed) start_window();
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
    if (adaptive ? !(schedule.start_time < schedule.max_time) : schedule.start_steps >= max_steps)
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
  } else if (!windowed) {
    // A removal that unloaded nothing (a rattler) leaves a certified state: no step needed.
    out.certificate = engine.stability(thresholds);
    if (out.certificate.check(thresholds)) {
      out.passed = true;
      out.certificate.passed = true;
      return out;
    }
  }
  // Steps left before the limit: exact for a fixed step; with the adaptive
  // step, enough at the current dt to reach max_time.
  auto steps_left = [&]() -> std::int64_t {
    if (!adaptive) return max_steps - out.steps;
    const double left = schedule.max_time - (engine.time() - clock_start);
    return left > 0.0 ? std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(left / engine.dt()))) : 0;
  };
  while (steps_left() > 0) {
    const std::int64_t n = first > 0 ? first : chunk;
    if (!advance(std::min(n, steps_left()))) {
      out.interrupted = true;
      break;
    }
    out.certificate = engine.stability(thresholds);
    if (progress) progress(engine, out.certificate);
    const bool certified = out.certificate.check(thresholds);
    if (windowed ? window_passes(certified) : certified) {
      out.passed = true;
      break;
    }
    if (first > 0) first = 0;
    else chunk = std::min(2 * chunk, longest);
  }
  out.hit_limit = !out.passed && !out.interrupted;
  out.certificate.passed = out.passed;
  out.time = adaptive ? engine.time() - clock_start : static_cast<double>(out.steps) * dt;
  return out;
}

}  // namespace jamlab::experiments
