/// \file rest_window_test.cpp
/// The rest window that ends a removal's relaxation (experiments/protocols/relaxation.hpp,
/// docs/physics.md "The end of a relaxation"), with the config's default
/// tolerances:
/// - a layer of spheres gliding as a whole on a frictionless floor passes the
///   instantaneous certificate at every check, yet at the paper's compaction
///   rate it is never certified; the same layer at rest is, after one window;
/// - measure_window against displacements computed by hand (periodic wrap,
///   free grains counted apart);
/// - removals of a small campaign end with the window passed, stay put when
///   stepped one more window, and are the same bits at 1 and 3 threads and
///   from a checkpoint restored in a fresh engine;
/// - a packing sedimented in a fluid is at rest in the campaign's air at
///   step 0 when the medium relaxation ends the preparation, and moves
///   beyond the window's tolerances when it does not.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <vector>

#include "experiments/protocols/campaign.hpp"
#include "experiments/config.hpp"
#include "experiments/protocols/relaxation.hpp"
#include "ledger/state_hash.hpp"

namespace {

using namespace jamlab;

constexpr double kR = 0.005;

/// The paper's mean displacement per removal for z = 3 (Fig. 5): 0.25 % of R.
constexpr double kPaperDisplacementOverR = 2.5e-3;

/// A 4 x 4 square layer of spheres in a periodic box on a frictionless floor,
/// neighbours pressed together by 2e-8 m and the floor overlap at its static
/// value m g / k_n, every grain moving at `vx` along x: with μ = 0 nothing
/// resists a uniform glide, so the layer creeps at vx for ever while its
/// forces stay balanced.
struct Layer {
  core::Scene scene;
  std::vector<core::GrainSpec> grains;
};

Layer gliding_layer(double vx) {
  Layer l;
  l.scene.law.kn = 1e5;
  l.scene.law.restitution = 0.5;
  l.scene.law.friction = 0.0;
  l.scene.threads = 1;
  const double spacing = 2 * kR - 2e-8;
  const int n = 4;
  l.scene.walls.push_back(core::Wall::floor(0.0));
  l.scene.periodic.x = l.scene.periodic.y = true;
  l.scene.periodic.x_hi = l.scene.periodic.y_hi = n * spacing;
  const double mass = 2700.0 * 4.0 / 3.0 * M_PI * kR * kR * kR;
  const double z = kR - mass * 9.81 / l.scene.law.kn;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      core::GrainSpec g;
      g.radius = kR;
      g.position = {(i + 0.5) * spacing, (j + 0.5) * spacing, z};
      g.velocity = {vx, 0, 0};
      l.grains.push_back(g);
    }
  return l;
}

/// The defaults' window for an engine, without the bulk φ (a single layer has no bulk).
experiments::RestWindow default_window(const core::Engine& e) {
  experiments::RestWindow w = experiments::rest_window(experiments::resolve(experiments::Config{}), e.dt());
  w.bulk_phi = {};
  return w;
}

/// The removal schedule of the default config with the default window.
experiments::RelaxSchedule schedule_for(const core::Engine& e, double max_time) {
  experiments::Config c;
  experiments::RelaxSchedule s;
  s.max_time = max_time;
  s.first_check = c.campaign.first_check_steps;
  s.max_interval = c.campaign.check_interval;
  s.window = default_window(e);
  return s;
}

TEST(RestWindow, DefaultsResolveTheCreepTheyClaim) {
  // What docs/physics.md states: the window catches a uniform creep at the
  // paper's mean displacement per removal spread over up to 5 s.
  const experiments::RestWindowConfig d;
  EXPECT_GT(kPaperDisplacementOverR * d.time / 5.0, d.mean_displacement * 0.999);
  EXPECT_LT(d.time, experiments::Config{}.campaign.max_relax_time);
}

TEST(RestWindow, LayerAtRestIsCertifiedAfterOneWindow) {
  Layer l = gliding_layer(0.0);
  core::Engine e(l.scene, l.grains);
  const auto sched = schedule_for(e, 1.0);
  const auto out = experiments::relax(e, {}, sched);
  ASSERT_TRUE(out.passed);
  // Not before one window, and within one check period of it.
  EXPECT_GE(out.steps, sched.window.steps);
  EXPECT_LE(out.steps, sched.window.steps + std::llround(sched.max_interval / e.dt()) + 1);
  EXPECT_EQ(out.window.steps, out.steps);
  EXPECT_LT(out.window.mean_displacement, 1e-6);
  EXPECT_EQ(out.window.moving_free, 0);
}

TEST(RestWindow, WithoutAWindowTheLayerAtRestIsCertifiedBeforeAnyStep) {
  // The certificate alone (stability.window.time = 0): the behaviour the window replaces.
  Layer l = gliding_layer(0.0);
  core::Engine e(l.scene, l.grains);
  auto sched = schedule_for(e, 1.0);
  sched.window = {};
  const auto out = experiments::relax(e, {}, sched);
  ASSERT_TRUE(out.passed);
  EXPECT_EQ(out.steps, 0);
  EXPECT_EQ(out.window.steps, -1);
}

TEST(RestWindow, LayerCreepingAtThePaperRateIsNotCertified) {
  // The paper's displacement of one removal spread over 4 s.
  const double v = kPaperDisplacementOverR * kR / 4.0;
  Layer l = gliding_layer(v);
  core::Engine e(l.scene, l.grains);
  const core::StabilityThresholds t;
  // The instantaneous certificate cannot tell: kinetic ratio ½v²/(gR) ~ 1e-10.
  int certified_checks = 0, checks = 0;
  const auto sched = schedule_for(e, 0.2);
  const auto out = experiments::relax(e, t, sched, nullptr,
                                      [&](const core::Engine&, const core::StabilityCertificate& c) {
                                        ++checks;
                                        certified_checks += c.check(t) ? 1 : 0;
                                      });
  EXPECT_FALSE(out.passed);
  EXPECT_TRUE(out.hit_limit);
  ASSERT_GT(checks, 10);
  EXPECT_GE(certified_checks, checks - 3);  // all but the first few, while the floor contacts settle
  // Every grain moved v · window: the mean is that, to rounding.
  const double expected = v * static_cast<double>(out.window.steps) * e.dt() / kR;
  EXPECT_NEAR(out.window.mean_displacement, expected, 1e-3 * expected);
  EXPECT_GT(out.window.mean_displacement, sched.window.mean_displacement);
}

/// The gliding layer with the adaptive time step on.
Layer adaptive_layer(double vx) {
  Layer l = gliding_layer(vx);
  l.scene.integration.adaptive.enabled = true;
  return l;
}

TEST(RestWindow, AdaptiveStepMeasuresTheWindowAndTheLimitInSimulatedTime) {
  // With the adaptive step (docs/physics.md) steps differ in length: the
  // window spans its 0.05 s and the limit its max_time of simulated time.
  const Layer rest = adaptive_layer(0.0);
  core::Engine e(rest.scene, rest.grains);
  const auto sched = schedule_for(e, 1.0);
  const double t0 = e.time();
  const auto out = experiments::relax(e, {}, sched);
  ASSERT_TRUE(out.passed);
  EXPECT_GT(e.dt(), 1.5 * e.base_dt());  // nothing closes: dt grew
  EXPECT_EQ(out.time, e.time() - t0);
  EXPECT_GE(out.time, experiments::Config{}.rest_window.time);
  EXPECT_LT(out.steps, sched.window.steps);  // fewer steps than the base-step window

  // The creeping layer: never certified, stopped once max_time has passed.
  const Layer creep = adaptive_layer(kPaperDisplacementOverR * kR / 4.0);
  core::Engine c(creep.scene, creep.grains);
  const auto limited = schedule_for(c, 0.2);
  const double c0 = c.time();
  const auto stopped = experiments::relax(c, {}, limited);
  EXPECT_FALSE(stopped.passed);
  EXPECT_TRUE(stopped.hit_limit);
  EXPECT_GE(stopped.time, 0.2);
  EXPECT_LT(stopped.time, 0.2 + 2.0 * c.dt());
  EXPECT_EQ(stopped.time, c.time() - c0);
  EXPECT_LT(stopped.steps, experiments::max_relax_steps(limited, c.base_dt()));
  EXPECT_GT(stopped.window.mean_displacement, limited.window.mean_displacement);
}

TEST(RestWindow, MeasureWindowAgainstHandComputedDisplacements) {
  core::GrainState a;
  for (int i = 0; i < 4; ++i) {
    a.id.push_back(static_cast<core::GrainId>(i));
    a.position.push_back({0.01 * i, 0.0, 0.005});
    a.radius.push_back(i < 2 ? 0.004 : 0.006);  // mean radius 0.005
  }
  core::GrainState b = a;
  b.position[0].x += 1e-7;                     // constrained
  b.position[1].y += 5e-8;                     // constrained
  b.position[2].x = b.position[2].x + 6e-8 - 0.1;  // constrained, wrapped across the 0.1 m periodic edge
  b.position[3].z += 1e-5;                     // free: counted, not failing
  const std::vector<std::int32_t> z{3, 5, 4, 2};
  experiments::RestWindow w;
  w.max_displacement = 5e-4;
  w.mean_displacement = 2.5e-5;
  w.phi = 1e-5;
  w.constrained_contacts = 3;
  auto m = experiments::measure_window(a, b, z, w, 0.1, 0.0, 2e-6, 10);
  EXPECT_NEAR(m.max_displacement, 1e-7 / 0.005, 1e-12);
  EXPECT_NEAR(m.mean_displacement, (1e-7 + 5e-8 + 6e-8) / 3.0 / 0.005, 1e-12);
  EXPECT_EQ(m.moving_free, 1);
  EXPECT_EQ(m.steps, 10);
  EXPECT_TRUE(m.passed);
  // Each tolerance fails the window on its own.
  b.position[0].x += 3e-6;  // 6.6e-4 R: above max_displacement
  EXPECT_FALSE(experiments::measure_window(a, b, z, w, 0.1, 0.0, 2e-6, 10).passed);
  b.position[0].x -= 3e-6;
  EXPECT_FALSE(experiments::measure_window(a, b, z, w, 0.1, 0.0, 2e-5, 10).passed);  // Δφ
  w.mean_displacement = 1e-5;
  EXPECT_FALSE(experiments::measure_window(a, b, z, w, 0.1, 0.0, 2e-6, 10).passed);  // mean 1.4e-5 R
  EXPECT_THROW(experiments::measure_window(a, b, {3, 3}, w, 0, 0, -1, 1), std::invalid_argument);
}

/// A small campaign config: 200 spheres in a cylinder, the default window.
experiments::Config small_campaign(int threads) {
  experiments::Config c;
  c.seed = 77;
  c.threads = threads;
  c.grains.count = 200;
  c.container.radius = 0.025;
  c.preparation.medium.friction = 0.5;
  c.preparation.max_time = 2.0;
  c.campaign.removals = 2;
  c.measure.bulk_margin_diameters = 1.0;
  return c;
}

/// How a step-0 state moves over one rest window stepped in the campaign's scene.
experiments::WindowMeasures one_more_window(const experiments::Setup& s, const core::Checkpoint& cp) {
  core::Engine more(s.campaign, cp);
  const core::GrainState start = more.grains();
  more.step(std::llround(s.config.rest_window.time / more.dt()));
  std::vector<std::int32_t> z(start.size(), 0);
  for (const auto& ct : more.contacts()) {
    ++z[ct.i];
    if (ct.j >= 0) ++z[static_cast<std::size_t>(ct.j)];
  }
  return experiments::measure_window(start, more.grains(), z, experiments::rest_window(s, more.dt()), 0, 0, -1, 0);
}

bool same_positions(const core::GrainState& x, const core::GrainState& y) {
  return x.size() == y.size() &&
         std::memcmp(x.position.data(), y.position.data(), x.size() * sizeof(core::Vec3)) == 0 &&
         std::memcmp(x.velocity.data(), y.velocity.data(), x.size() * sizeof(core::Vec3)) == 0;
}

TEST(RestWindow, RemovalsPassStayPutAndAreTheSameBitsAtAnyThreadCountAndAfterRestart) {
  const experiments::Config c = small_campaign(1);
  const experiments::Setup s = experiments::resolve(c);
  experiments::StepResult prep;
  auto e = experiments::prepare(s, prep, nullptr, {});
  ASSERT_TRUE(prep.record.certificate.passed);
  const core::Checkpoint start = e->checkpoint();
  for (std::int64_t k = 1; k <= c.campaign.removals; ++k) {
    const auto res = experiments::removal_step(*e, s, k, nullptr, {});
    ASSERT_TRUE(res.record.certificate.passed) << "removal " << k;
    const auto& cert = res.record.certificate;
    EXPECT_GE(cert.window_steps, std::llround(c.rest_window.time / e->dt())) << "removal " << k;
    EXPECT_LE(cert.window_mean_displacement, c.rest_window.mean_displacement);
    EXPECT_LE(cert.window_dphi, c.rest_window.phi);
    // D_avg over the constrained grains is part of the mean over all grains.
    EXPECT_LE(res.record.displacement_avg_constrained * 0.999,
              res.record.displacement_avg * static_cast<double>(e->grains().size()));
    EXPECT_TRUE(std::isfinite(res.record.displacement_avg_constrained));
    // Stepped one more window, the packing stays within the tolerances.
    const core::GrainState settled = e->grains();
    core::Engine more(s.campaign, e->checkpoint());
    more.step(std::llround(c.rest_window.time / more.dt()));
    experiments::RestWindow w = experiments::rest_window(s, more.dt());
    std::vector<std::int32_t> z(settled.size(), 0);
    for (const auto& ct : more.contacts()) {
      ++z[ct.i];
      if (ct.j >= 0) ++z[static_cast<std::size_t>(ct.j)];
    }
    const auto m = experiments::measure_window(settled, more.grains(), z, w, 0, 0, -1, 0);
    EXPECT_TRUE(m.passed) << "removal " << k << ": moved " << m.mean_displacement << " R on average, at most "
                          << m.max_displacement << " R one window later";
  }
  const core::GrainState one_thread = e->grains();

  // Three threads (parallel from any grain count), and a fresh engine from the step-0 checkpoint.
  const experiments::Setup s3 = experiments::resolve(small_campaign(3));
  core::Scene sc3 = s3.campaign;
  sc3.parallel_min_grains = 1;
  core::Engine e3(sc3, start);
  for (std::int64_t k = 1; k <= c.campaign.removals; ++k) experiments::removal_step(e3, s3, k, nullptr, {});
  EXPECT_TRUE(same_positions(one_thread, e3.grains()));
}

/// 150 spheres sedimented at μ = 1000 in a light fluid (η = 0.02 Pa s,
/// ρ_f = 1000 kg/m³), removals in air; no removals run.
experiments::Config fluid_prepared() {
  experiments::Config c = small_campaign(1);
  c.grains.count = 150;
  c.preparation.medium.friction = 1000.0;
  c.preparation.medium.viscosity = 0.02;
  c.preparation.medium.fluid_density = 1000.0;
  c.campaign.removals = 0;
  return c;
}

TEST(MediumSwitch, StepZeroIsAtRestInTheCampaignsMediumOnlyWhenTheMediumRelaxationEndsThePreparation) {
  // Sedimented at μ = 1000 in a light fluid, removed in air: the buoyancy
  // goes (the grains weigh 1/(1 − ρ_f/ρ) = 1.59 times more), every contact
  // compresses and the column rings, by far more than the window's 2.5e-5 R
  // mean. Same seed, so both preparations are the same bits up to the switch.
  experiments::Config c = fluid_prepared();
  c.campaign.medium_relaxation = 0;
  const experiments::Setup without = experiments::resolve(c);
  c.campaign.medium_relaxation = 1.0;
  const experiments::Setup with = experiments::resolve(c);
  experiments::StepResult r0, r1;
  const auto e0 = experiments::prepare(without, r0, nullptr, {});
  const auto e1 = experiments::prepare(with, r1, nullptr, {});
  ASSERT_FALSE(r0.record.certificate.hit_step_limit);
  ASSERT_FALSE(r1.record.certificate.hit_step_limit);

  EXPECT_EQ(r0.medium_switch.steps, -1);
  EXPECT_EQ(r0.record.certificate.window_steps, -1);  // the sedimentation has no rest window
  ASSERT_GT(r1.medium_switch.steps, 0);
  EXPECT_EQ(r1.record.relaxation_steps, r0.record.relaxation_steps + r1.medium_switch.steps);
  EXPECT_NEAR(r1.record.simulated_time, r0.record.simulated_time + r1.medium_switch.time, 1e-12);
  EXPECT_TRUE(r1.record.certificate.passed);
  EXPECT_GE(r1.record.certificate.window_steps, std::llround(c.rest_window.time / e1->dt()));
  EXPECT_EQ(r1.medium_switch.phi_before, r0.record.phi_after);  // φ of the same state, measured alike

  const auto moved_without = one_more_window(without, e0->checkpoint());
  const auto moved_with = one_more_window(with, e1->checkpoint());
  EXPECT_FALSE(moved_without.passed) << "mean " << moved_without.mean_displacement << " R";
  EXPECT_GT(moved_without.mean_displacement, 10 * c.rest_window.mean_displacement);
  EXPECT_TRUE(moved_with.passed) << "mean " << moved_with.mean_displacement << " R, max "
                                 << moved_with.max_displacement << " R";
}

TEST(MediumSwitch, InterruptedDuringTheMediumRelaxationResumesToTheSameStepZero) {
  experiments::Config c = fluid_prepared();
  const experiments::Setup s = experiments::resolve(c);
  experiments::StepResult whole;
  const auto e_whole = experiments::prepare(s, whole, nullptr, {});
  ASSERT_GT(whole.medium_switch.steps, 0);

  // Stop at the medium relaxation's first check; the point saved on the
  // interruption is the sedimentation's end, marked ended.
  std::atomic<bool> stop{false};
  std::vector<ledger::PreparationPoint> saved;
  experiments::PreparationCheckpoints ck;
  ck.every = 1e9;  // no periodic save, only the one on the interruption
  ck.save = [&](const ledger::PreparationPoint& p) { saved.push_back(p); };
  experiments::StepResult cut;
  (void)experiments::prepare(s, cut, &stop, [&](const experiments::Progress& p) {
    if (p.phase == "medium switch") stop = true;
  }, &ck);
  ASSERT_TRUE(cut.interrupted);
  ASSERT_EQ(saved.size(), 1u);
  EXPECT_TRUE(saved[0].sedimented);
  EXPECT_EQ(saved[0].state.step, whole.record.relaxation_steps - whole.medium_switch.steps);

  experiments::PreparationCheckpoints again;
  again.restart = &saved[0];
  experiments::StepResult resumed;
  const auto e_resumed = experiments::prepare(s, resumed, nullptr, {}, &again);
  ASSERT_FALSE(resumed.interrupted);
  EXPECT_EQ(ledger::state_hash(e_resumed->checkpoint()).hex(), ledger::state_hash(e_whole->checkpoint()).hex());
  EXPECT_EQ(resumed.record.relaxation_steps, whole.record.relaxation_steps);
  EXPECT_EQ(resumed.record.simulated_time, whole.record.simulated_time);
  EXPECT_EQ(resumed.record.phi_after, whole.record.phi_after);
  EXPECT_EQ(resumed.record.certificate.passed, whole.record.certificate.passed);
  EXPECT_EQ(resumed.record.certificate.hit_step_limit, whole.record.certificate.hit_step_limit);
  EXPECT_EQ(resumed.record.certificate.window_steps, whole.record.certificate.window_steps);
}

}  // namespace
