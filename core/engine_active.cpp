// The active set of Engine (Integration::active_set): which grains are
// frozen, the rest check that freezes them and the wake pass that frees them.
// Every decision reads one grain's own state and runs serially in storage
// order, so the set is the same for any thread count and after a restart.
#include <algorithm>
#include <cmath>

#include "core/engine.hpp"
#include "core/force_kernel.hpp"
#include "core/quat.hpp"

namespace jamlab::core {

std::size_t Engine::frozen_count() const {
  std::size_t c = 0;
  for (const std::int32_t a : activity_) c += a == kFrozen ? 1 : 0;
  return c;
}

bool Engine::tracks_rotation() const {
  return scene_.integration.active_set.enabled && scene_.integration.active_set.rest_rotation && state_.has_shapes();
}

void Engine::begin_rest_run(std::size_t k) {
  activity_[k] = 0;
  rest_anchor_[k] = state_.position[k];
  if (!rest_orientation_.empty()) rest_orientation_[k] = state_.orientation[k];
}

namespace {

/// The angle [rad] of the rotation taking orientation `from` to `to`, from
/// the vector part of their difference quaternion: asin keeps full relative
/// precision for the micro-radian turns the rest check compares, where
/// acos of the scalar part would lose half the digits.
double turn_angle(const Quat& from, const Quat& to) {
  const Quat d = conjugate(from) * to;
  const double s = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
  return 2.0 * std::asin(std::min(1.0, s));
}

}  // namespace

void Engine::start_active_set(const std::vector<std::int32_t>& from, const std::vector<Vec3>& anchors,
                              const std::vector<Quat>& orientations, bool settled) {
  const std::size_t n = state_.size();
  if (!scene_.integration.active_set.enabled) {
    activity_.clear();
    rest_anchor_.clear();
    rest_orientation_.clear();
    kernel_->frozen.clear();
    return;
  }
  activity_.assign(n, 0);
  // A state without stored orientations (none tracked when it was written,
  // e.g. a ledger from before the bound branched with rest_rotation on)
  // starts every run of rest checks' turn from here, while the drift keeps
  // its stored anchors; deterministic, since every restore of that state
  // takes this path.
  rest_orientation_.clear();
  if (tracks_rotation()) rest_orientation_ = orientations.size() == n ? orientations : state_.orientation;
  if (from.size() == n) {
    rest_anchor_ = anchors;
    for (std::size_t k = 0; k < n; ++k) {
      // A frozen grain is at rest exactly; one that is not starts moving.
      const bool still = state_.velocity[k] == Vec3{} && state_.angular_velocity[k] == Vec3{};
      activity_[k] = (from[k] == kFrozen && !still) || from[k] < kFrozen ? 0 : from[k];
    }
  } else {
    // No history: every run of rest checks starts here, and in a settled
    // state (a stored packing) a grain at rest now, by every measure but
    // the drift it has no record of, freezes at once.
    rest_anchor_ = state_.position;
    sync_frozen();  // sizes the kernel's per-grain arrays; nothing is frozen yet
    for (std::size_t k = 0; k < n && settled; ++k)
      if (at_rest(k, false)) freeze(k);
    return;
  }
  sync_frozen();
}

bool Engine::at_rest(std::size_t k, bool with_drift) const {
  const ActiveSet& a = scene_.integration.active_set;
  const GrainState& s = state_;
  const auto& pl = kernel_->pairs;
  if (pl.i_start.size() != s.size() + 1) return false;  // no pair index yet (a list build is due)
  for (std::uint32_t e = pl.j_start[k]; e < pl.j_start[k + 1]; ++e)
    if (pl.flags[pl.j_pair[e]] & kSliding) return false;
  for (std::uint32_t p = pl.i_start[k]; p < pl.i_start[k + 1]; ++p)
    if (pl.flags[p] & kSliding) return false;
  const double r = s.radius[k];
  const double w = a.rest_force * s.mass[k] * norm(effective_gravity(s.density[k]));
  if (with_drift && norm(kernel_->min_image(s.position[k] - rest_anchor_[k])) > a.rest_distance * r) return false;
  // A turn by θ moves the tip of the bounding radius by θ R: the same bound.
  if (with_drift && !rest_orientation_.empty() && !s.spherical(k) &&
      turn_angle(rest_orientation_[k], s.orientation[k]) > a.rest_distance)
    return false;
  return norm(s.velocity[k]) <= a.rest_speed && r * norm(s.angular_velocity[k]) <= a.rest_speed &&
         norm(s.force[k]) <= w && norm(s.torque[k]) <= w * r;
}

void Engine::sync_frozen() {
  const std::size_t n = state_.size();
  if (activity_.empty()) return;
  auto& fz = kernel_->frozen;
  fz.assign(n, 0);
  kernel_->v_eval.resize(n);
  kernel_->w_eval.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    if (activity_[k] != kFrozen) continue;
    fz[k] = 1;
    // The evaluation velocities are scratch the drift pass writes for moving
    // grains only: a frozen grain's must be its (zero) velocities.
    kernel_->v_eval[k] = Vec3{};
    kernel_->w_eval[k] = Vec3{};
  }
  kernel_->mark_active_stale();
}

void Engine::freeze(std::size_t k) {
  // At rest exactly: its contacts with other frozen grains then evaluate to
  // the same bits every step (ForceKernel::frozen). The evaluation
  // velocities are scratch the drift pass writes for moving grains only.
  activity_[k] = kFrozen;
  state_.velocity[k] = Vec3{};
  state_.angular_velocity[k] = Vec3{};
  kernel_->frozen[k] = 1;
  kernel_->v_eval[k] = Vec3{};
  kernel_->w_eval[k] = Vec3{};
  kernel_->mark_active_stale();
}

void Engine::wake(std::size_t k) {
  begin_rest_run(k);
  kernel_->frozen[k] = 0;
  kernel_->mark_active_stale();
}

std::int32_t Engine::touching_contacts(std::size_t k) const {
  const auto& pl = kernel_->pairs;
  const auto& wc = kernel_->walls;
  std::int32_t z = 0;
  if (pl.i_start.size() == state_.size() + 1) {
    for (std::uint32_t e = pl.j_start[k]; e < pl.j_start[k + 1]; ++e) z += pl.flags[pl.j_pair[e]] & kTouching ? 1 : 0;
    for (std::uint32_t p = pl.i_start[k]; p < pl.i_start[k + 1]; ++p) z += pl.flags[p] & kTouching ? 1 : 0;
  }
  for (std::size_t w = 0; w < scene_.walls.size(); ++w) {
    const std::size_t slot = w * state_.size() + k;
    if (slot < wc.flags.size()) z += wc.flags[slot] & kTouching ? 1 : 0;
  }
  return z;
}

bool Engine::held_frozen(std::size_t k, std::int32_t z) const {
  if (!frozen(k) || z < 1) return false;
  const ActiveSet& a = scene_.integration.active_set;
  const GrainState& s = state_;
  const double r = s.radius[k];
  const double w = a.wake_force * s.mass[k] * norm(effective_gravity(s.density[k]));
  const double kn = scene_.law.kn, kt = scene_.law.kt_over_kn * scene_.law.kn;
  const double f = norm(s.force[k]), tq = norm(s.torque[k]);
  // The displacement the unbalance implies on z springs, against the rest
  // drift; and an absolute bound for a grain losing its support.
  const double reach = a.rest_distance * r * static_cast<double>(z);
  return f <= reach * kn && tq <= reach * kt * r && f <= w && tq <= w * r;
}

bool Engine::stirred() const {
  const double limit = scene_.integration.active_set.avalanche_kinetic;
  if (!(limit > 0.0)) return false;
  // Serial, in storage order: the same sum for any thread count. A frozen
  // grain adds zero; once per rest check it costs a fraction of a step.
  double sum = 0.0;
  const std::size_t n = state_.size();
  for (std::size_t k = 0; k < n; ++k) sum += kinetic_ratio(k);
  return n > 0 && sum > limit * static_cast<double>(n);
}

bool Engine::wake_pass(bool rest_step) {
  const GrainState& s = state_;
  bool woke = false;
  if (rest_step && stirred()) {
    // The avalanche guard: the whole packing moves, so frozen grains would
    // stand in it as fixed obstacles; wake them all, before the closing kick
    // as any wake.
    for (std::size_t k = 0; k < s.size(); ++k)
      if (activity_[k] == kFrozen) {
        wake(k);
        woke = true;
      }
    return woke;
  }
  for (const std::uint32_t k : kernel_->gathered()) {
    if (activity_[k] != kFrozen) continue;
    // A moving neighbour loads it, or a contact event gave it a velocity.
    const bool loaded = !held_frozen(k, touching_contacts(k));
    const bool hit = !(s.velocity[k] == Vec3{}) || !(s.angular_velocity[k] == Vec3{});
    if (loaded || hit) {
      wake(k);
      woke = true;
    }
  }
  return woke;
}

void Engine::rest_check() {
  const ActiveSet& a = scene_.integration.active_set;
  if (stirred()) {
    // No grain freezes while the guard holds; each run of rest checks starts
    // again once the packing calms.
    for (const std::uint32_t k : kernel_->moving()) begin_rest_run(k);
    return;
  }
  // Freezing marks the lists stale but leaves moving() as it is until the
  // next refresh, so this loop walks the list it started with.
  for (const std::uint32_t k : kernel_->moving()) {
    if (!at_rest(k, true)) {
      // The next run of rest checks measures the drift from here.
      begin_rest_run(k);
      continue;
    }
    if (++activity_[k] >= a.rest_checks) freeze(k);
  }
}

}  // namespace jamlab::core
