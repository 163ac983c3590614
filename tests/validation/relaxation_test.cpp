/// \file relaxation_test.cpp
/// An interrupted relaxation continues bit-for-bit (experiments/protocols/relaxation.cpp):
/// a stop raised between two certificate checks is honoured within
/// kStopPollSteps steps, and a restart from the engine's checkpoint with
/// `start_steps` at the step where it stopped ends in exactly the state, step
/// count and verdict of the relaxation that was never interrupted. The
/// reference is that uninterrupted run of the same scene.
#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "experiments/protocols/relaxation.hpp"
#include "experiments/protocols/sedimentation.hpp"

namespace {

using namespace jamlab;

/// 80 spheres (or prolate ellipsoids) dropped into a cylinder, μ = 0.5.
struct SettlingScene {
  core::Scene scene;
  std::vector<core::GrainSpec> grains;
};

SettlingScene settling_scene(bool ellipsoids) {
  experiments::SedimentationSpec spec;
  spec.grains = 80;
  spec.radius = 0.005;
  spec.container_radius = 0.03;
  spec.seed = 3;
  if (ellipsoids) {
    spec.semi_axes = {0.0035, 0.0035, 0.005};
    spec.exponent = 2.0;
  }
  core::Scene base;
  base.law.kn = 1e5;
  base.law.restitution = 0.5;
  base.law.friction = 0.5;
  base.threads = 1;
  return {experiments::cylinder_scene(spec, base), experiments::insertion_lattice(spec)};
}

/// The schedule under test: checks at steps 50, 150, 350, 750, then every
/// 0.002 s; a limit short enough for the test, long enough to span checks.
experiments::RelaxSchedule schedule() {
  experiments::RelaxSchedule s;
  s.max_time = 0.04;
  s.first_check = 50;
  s.max_interval = 0.002;
  return s;
}

/// True when two engines hold bit-identical positions, velocities, angular
/// velocities and orientations.
bool same_bits(const core::Engine& a, const core::Engine& b) {
  const auto& x = a.grains();
  const auto& y = b.grains();
  if (x.size() != y.size()) return false;
  auto eq = [](const auto& u, const auto& v) {
    return u.size() == v.size() && std::memcmp(u.data(), v.data(), u.size() * sizeof(u[0])) == 0;
  };
  return eq(x.position, y.position) && eq(x.velocity, y.velocity) && eq(x.angular_velocity, y.angular_velocity) &&
         eq(x.orientation, y.orientation);
}

void interrupted_relaxation_continues_bit_for_bit(bool ellipsoids) {
  const SettlingScene s = settling_scene(ellipsoids);
  const core::StabilityThresholds t;
  // Reference: never interrupted.
  core::Engine ref(s.scene, s.grains);
  std::vector<std::int64_t> ref_checks;  // steps at which the certificate was looked at
  auto record_to = [](std::vector<std::int64_t>& v) {
    return [&v](const core::Engine& e, const core::StabilityCertificate&) { v.push_back(e.step_count()); };
  };
  const experiments::RelaxOutcome whole = experiments::relax(ref, t, schedule(), nullptr, record_to(ref_checks));
  ASSERT_FALSE(whole.interrupted);
  ASSERT_GT(whole.steps, 750) << "the relaxation must run past several checks for the test to mean anything";

  // Raise the stop at step 185 (a frame boundary between the checks at 150
  // and 350): the relaxation stops there, not at the next check.
  core::Engine cut(s.scene, s.grains);
  std::atomic<bool> stop{false};
  int checks = 0;
  experiments::FrameHook frames;
  frames.every = 37;
  frames.record = [&](const core::Engine& e) {
    if (e.step_count() == 185) stop = true;
  };
  const experiments::RelaxOutcome first = experiments::relax(
      cut, t, schedule(), &stop, [&](const core::Engine&, const core::StabilityCertificate&) { ++checks; }, &frames);
  ASSERT_TRUE(first.interrupted);
  EXPECT_EQ(first.steps, 185);
  EXPECT_EQ(checks, 2);  // at 50 and 150

  // Restart from the checkpoint, as a preparation resumes.
  core::Engine rest(s.scene, cut.checkpoint());
  experiments::RelaxSchedule again = schedule();
  again.start_steps = first.steps;
  std::vector<std::int64_t> checks_after;
  const experiments::RelaxOutcome second = experiments::relax(rest, t, again, nullptr, record_to(checks_after));
  EXPECT_FALSE(second.interrupted);
  // The checks go on where the uninterrupted run made them: 350, 750, ...
  ASSERT_GE(ref_checks.size(), 3u);
  EXPECT_EQ(checks_after, std::vector<std::int64_t>(ref_checks.begin() + 2, ref_checks.end()));
  EXPECT_EQ(second.steps, whole.steps);
  EXPECT_EQ(second.passed, whole.passed);
  EXPECT_EQ(rest.step_count(), ref.step_count());
  EXPECT_TRUE(same_bits(rest, ref)) << "the continued relaxation differs from the uninterrupted one";
  EXPECT_EQ(second.certificate.kinetic_ratio, whole.certificate.kinetic_ratio);
}

TEST(Relaxation, SpheresInterruptedBetweenChecksContinueBitForBit) {
  interrupted_relaxation_continues_bit_for_bit(false);
}

TEST(Relaxation, EllipsoidsInterruptedBetweenChecksContinueBitForBit) {
  interrupted_relaxation_continues_bit_for_bit(true);
}

/// A restart exactly on a check, and a restart at or past the limit, which
/// is refused with a message naming the limit.
TEST(Relaxation, RestartOnACheckContinuesAndPastTheLimitIsRefused) {
  const SettlingScene s = settling_scene(false);
  const core::StabilityThresholds t;
  core::Engine ref(s.scene, s.grains);
  const experiments::RelaxOutcome whole = experiments::relax(ref, t, schedule());

  core::Engine cut(s.scene, s.grains);
  cut.step(350);  // the third check
  core::Engine rest(s.scene, cut.checkpoint());
  experiments::RelaxSchedule again = schedule();
  again.start_steps = 350;
  const experiments::RelaxOutcome second = experiments::relax(rest, t, again);
  EXPECT_EQ(second.steps, whole.steps);
  EXPECT_TRUE(same_bits(rest, ref));

  again.start_steps = experiments::max_relax_steps(again, rest.dt());
  EXPECT_THROW(experiments::relax(rest, t, again), std::invalid_argument);
}

}  // namespace
