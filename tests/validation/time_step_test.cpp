/// \file time_step_test.cpp
/// The explicit time-step limit: refused above it, stable below it, and the
/// blow-up detector catching a forced step above it.
///
/// The engine states one limit per scene, contact_times(law, m*, R)
/// .stability_limit for the most restrictive reduced mass present (two of the
/// lightest grains, m* = m/2), and refuses a larger dt unless force_dt is set.
/// A contact's own limit is the same formula with its own m* (m for a wall).
///
/// The real boundary of the scheme is measured here by bisection, for the
/// normal and for the tangential mode of a sphere resting on the floor
/// (m* = m), in units of that contact's stated limit, and compared with 1: the
/// stated limit promises that every dt below it is stable.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "tests/validation/validation_support.hpp"

namespace jamlab::validation {
namespace {

using core::Error;
using core::ErrorKind;

/// Restitution coefficients of the brief.
constexpr double kRestitutions[] = {0.1, 0.5, 0.9};
/// Below-limit factor of the brief.
constexpr double kBelow = 0.95;
/// Above-limit factor for the refusal (any factor > 1 must be refused).
constexpr double kAbove = 1.01;
/// Forced factor of the brief for the blow-up detector.
constexpr double kForced = 1.5;
/// Steps a resting contact must survive (≈ 1000 oscillation periods at the
/// limit, enough for any growth factor above 1 + 5e-4 per step to be caught).
constexpr std::int64_t kRestSteps = 20000;
/// Steps within which a forced blow-up must be caught.
constexpr std::int64_t kBlowUpSteps = 20000;
/// Bisection iterations of the empirical boundary (resolution 2^-14 of the
/// 0.2..1.6 bracket, ≈ 1e-4).
constexpr int kBisections = 14;

/// Scene for the time-step tests: floor, gravity, one thread.
Scene floor_scene(double e) {
  Scene sc;
  sc.gravity = {0, 0, -kG};
  sc.law.kn = kStiffness;
  sc.law.restitution = e;
  sc.walls = {Wall::floor(0.0)};
  sc.threads = 1;
  return sc;
}

/// The engine's stated limit for a scene of our spheres: lightest pair, m* = m/2.
double engine_limit(const ContactLaw& law) {
  return core::contact_times(law, 0.5 * sphere_mass(), kRadius).stability_limit;
}

/// The stated limit of a sphere–wall contact (m* = m).
double wall_contact_limit(const ContactLaw& law) {
  return core::contact_times(law, sphere_mass(), kRadius).stability_limit;
}

/// True when a sphere released touching the floor survives kRestSteps at dt
/// (forced), finite and without a blow-up error; `corrections` selects the
/// scheme (Integration::contact_corrections).
bool resting_contact_stable(double e, double dt, bool corrections = true) {
  Scene sc = floor_scene(e);
  sc.integration.contact_corrections = corrections;
  sc.integration.dt = dt;
  sc.integration.force_dt = true;
  GrainSpec g;
  g.position = {0, 0, kRadius};
  try {
    Engine en(sc, {g});
    en.step(kRestSteps);
    return core::is_finite(en.grains().velocity[0]) && core::is_finite(en.grains().position[0]);
  } catch (const Error& err) {
    return false;
  }
}

/// Coulomb coefficient of the tangential-mode probe: large, so the Coulomb cap
/// cannot bound a growing tangential oscillation (with μ = 0.5 the cap turns
/// the instability into a bounded chatter that spins the sphere up).
constexpr double kStickyMu = 1.0e3;
/// Initial sliding speed that excites the tangential mode [m/s].
constexpr double kSlideSpeed = 1.0e-3;

/// True when a sphere resting on the floor, launched sliding at kSlideSpeed,
/// settles into rolling (ω = (5/7) v₀ / R, angular momentum about the contact
/// point) within kRestSteps at dt (forced) instead of spinning up.
bool tangential_mode_stable(double e, double dt) {
  Scene sc = floor_scene(e);
  sc.law.friction = kStickyMu;
  sc.integration.dt = dt;
  sc.integration.force_dt = true;
  GrainSpec g;
  g.position = {0, 0, kRadius - sphere_mass() * kG / kStiffness};
  g.velocity = {kSlideSpeed, 0, 0};
  try {
    Engine en(sc, {g});
    en.step(kRestSteps);
    const double rolling = 5.0 / 7.0 * kSlideSpeed / kRadius;
    return std::abs(en.grains().angular_velocity[0].y) < 2.0 * rolling;
  } catch (const Error& err) {
    return false;
  }
}

/// Bisection of a stability predicate over dt in units of `limit`.
template <class Stable>
double bisect_boundary(const Stable& stable, double limit) {
  double lo = 0.2, hi = 2.5;  // bracket in units of the stated limit
  EXPECT_TRUE(stable(lo * limit)) << "unstable at the bottom of the bracket";
  EXPECT_FALSE(stable(hi * limit)) << "stable at the top of the bracket";
  for (int k = 0; k < kBisections; ++k) {
    const double mid = 0.5 * (lo + hi);
    (stable(mid * limit) ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

/// A dt above the stated limit is refused with a clear error.
TEST(TimeStep, RefusedAboveLimit) {
  for (double e : kRestitutions) {
    Scene sc = floor_scene(e);
    sc.integration.dt = kAbove * engine_limit(sc.law);
    GrainSpec g;
    g.position = {0, 0, kRadius};
    try {
      Engine en(sc, {g});
      ADD_FAILURE() << "dt = " << kAbove << " x limit accepted at e = " << e;
    } catch (const Error& err) {
      EXPECT_EQ(err.kind(), ErrorKind::TimeStepTooLarge);
      EXPECT_NE(std::string(err.what()).find("stability limit"), std::string::npos) << err.what();
    }
  }
}

/// A head-on grain–grain collision at 0.95 of the stated limit stays finite and
/// dissipative: 0 < e_measured <= 1 (the collision lasts only ~2-3 steps there,
/// so accuracy is not expected, only sanity).
TEST(TimeStep, CollisionStableBelowLimit) {
  constexpr double kSpeed = 0.1;
  for (double e : kRestitutions) {
    Scene sc = zero_gravity_scene(e, 0.5);
    sc.integration.dt = kBelow * engine_limit(sc.law);
    GrainSpec a, b;
    const double gap = kSpeed * sc.integration.dt * 2.5;
    a.position = {-kRadius - 0.5 * gap, 0, 0};
    a.velocity = {0.5 * kSpeed, 0, 0};
    b.position = {kRadius + 0.5 * gap, 0, 0};
    b.velocity = {-0.5 * kSpeed, 0, 0};
    Engine en(sc, {a, b});
    ASSERT_NO_THROW({
      const bool done = run_through_contact(en, [&] { return pair_overlap(en); }, 1000);
      EXPECT_TRUE(done);
    });
    const double measured = (en.grains().velocity[1].x - en.grains().velocity[0].x) / kSpeed;
    report("collision at 0.95 limit e=" + std::to_string(e).substr(0, 3) + " restitution", e,
           measured);
    EXPECT_TRUE(std::isfinite(measured));
    EXPECT_GT(measured, 0.0);
    EXPECT_LE(measured, 1.0);
  }
}

// History (fixed since core::critical_step): with the first engine's
// central-difference limit this failed at e = 0.1. The limit is computed for
// the lightest pair (m* = m/2), so a floor contact (m* = m) ran at
// ω₀ dt = 0.95 · 1.141 / sqrt(2) = 0.767, above the scheme's real boundary
// ω₀ dt = 0.732 at ζ = 0.59 (see RealBoundaryMatchesStatedLimit): the damping
// on the predicted velocity v + a dt is less stable than that formula assumes.
/// A sphere resting on the floor at 0.95 of the engine's stated limit (the
/// largest dt a user gets without force_dt) is stable and settles at
/// δ = m g / k_n.
TEST(TimeStep, RestingContactStableBelowLimit) {
  for (double e : kRestitutions) {
    Scene sc = floor_scene(e);
    sc.integration.dt = kBelow * engine_limit(sc.law);
    GrainSpec g;
    g.position = {0, 0, kRadius};
    const std::string tag = "resting at 0.95 engine limit e=" + std::to_string(e).substr(0, 3);
    try {
      Engine en(sc, {g});
      en.step(kRestSteps);
      const double expected = sphere_mass() * kG / kStiffness;
      report(tag + " overlap [m]", expected, floor_overlap(en));
      EXPECT_LT(rel_err(floor_overlap(en), expected), 1e-6) << tag;
    } catch (const Error& err) {
      ADD_FAILURE() << tag << ": " << err.what();
    }
  }
}

// History: the first engine stated the central-difference limit
// (2/ω₀)(sqrt(1+ζ²) - ζ), and the measured boundaries were 0.642 (e = 0.1),
// 0.815 (e = 0.5) and 0.967 (e = 0.9) of it; velocity Verlet with the damping
// force on the predicted velocity v(t) + a(t) dt has a smaller stable range,
// which core::critical_step now computes from the scheme's 3x3 step map.
/// The real stability boundary of a resting (normal-mode) contact, measured by
/// bisection, is at or above the stated limit of that contact.
///
/// The stated limit comes from the eigenvalues of the plain scheme's step map
/// (core::critical_step); the measured boundary of the plain scheme must
/// match them. The contact corrections (the default) lower C_n slightly,
/// which only raises the boundary, so for them the analysis is a lower bound.
TEST(TimeStep, RealBoundaryMatchesStatedLimit) {
  for (double e : kRestitutions) {
    const double limit = wall_contact_limit(floor_scene(e).law);
    const double omega = std::sqrt(kStiffness / sphere_mass());
    const double predicted = core::critical_step(omega, core::damping_ratio(e)) / limit;
    const std::string tag = " e=" + std::to_string(e).substr(0, 3);
    const double plain =
        bisect_boundary([e](double dt) { return resting_contact_stable(e, dt, false); }, limit);
    report("normal-mode stability boundary / stated limit, plain scheme" + tag, predicted, plain);
    EXPECT_LT(rel_err(plain, predicted), 1e-3) << "plain boundary differs from the eigenvalue analysis" << tag;
    const double corrected = bisect_boundary([e](double dt) { return resting_contact_stable(e, dt); }, limit);
    report("normal-mode stability boundary / stated limit, corrected" + tag, predicted, corrected);
    EXPECT_GE(corrected, predicted * (1.0 - 1e-3)) << "corrections lowered the boundary" << tag;
    EXPECT_GE(corrected, 1.0) << "stated limit is not stable" << tag;
  }
}

// History (fixed): the first engine's limit failed the tangential test for
// all three e, with boundaries 0.401 (e = 0.1), 0.617 (e = 0.5), 0.920
// (e = 0.9) of it. contact_times() took the tangential mode's frequency right
// (ω_t = sqrt(3.5 k_t/m*) = ω₀ for k_t/k_n = 2/7) but not its damping ratio:
// ζ_t = C_t / (2 sqrt(k_t m_t)) with m_t = m*/3.5 is
// (C_t/C_n) ζ sqrt(k_n m* / (k_t m_t)) = 0.5 · 3.5 ζ = 1.75 ζ, whereas the
// code used ζ·C_t/C_n. It now uses 1.75 ζ, and the test below holds the
// measured boundary to the step map's at that ζ_t.
/// The contact corrections' damping calibration, written out from
/// docs/physics.md (not core's function): C_num/C_n = exp(τ² (k2 + k3 τ)),
/// k2 = (20ζ² - 11)/24, k3 = ζ(4ζ² - 3)/4, for τ = sqrt(k_n/m*) dt <= 0.5; 1 above.
double calibration_of(double zeta, double tau) {
  if (tau > 0.5) return 1.0;
  const double k2 = (20.0 * zeta * zeta - 11.0) / 24.0, k3 = zeta * (4.0 * zeta * zeta - 3.0) / 4.0;
  return std::exp(tau * tau * (k2 + k3 * tau));
}

/// Expected stability boundary of the tangential (stick) mode of a sphere on
/// the floor [s]. The mode: spring k_t on the effective mass m_t = m/3.5
/// (1/m_t = 1/m + R²/I), so ω_t = sqrt(3.5 k_t/m) (= ω₀ at k_t = 2/7 k_n),
/// with the dashpot C_t = (C_t/C_n) C_n: ζ_t = C_t / (2 sqrt(k_t m_t))
/// = (C_t/C_n) ζ / sqrt((k_t/k_n)/3.5) = 1.75 ζ with the defaults. Its
/// boundary is that of the step map at (ω_t, ζ_t) (core::critical_step, whose
/// normal-mode boundary RealBoundaryMatchesStatedLimit checks by bisection).
/// With the corrections C_n carries calibration_of(ζ, ω₀ dt), which itself
/// depends on dt: a dt is stable when dt < critical_step(ω_t, ζ_t · cal(dt)),
/// and above τ = 0.5 the calibration is off. Bisected on that predicate.
double tangential_boundary_expected(double e, bool corrections) {
  const ContactLaw law = floor_scene(e).law;
  const double m = sphere_mass();
  const double w0 = std::sqrt(kStiffness / m);
  const double wt = std::sqrt(3.5 * law.kt_over_kn * kStiffness / m);
  const double zt = law.ct_over_cn * zeta_of(e) / std::sqrt(law.kt_over_kn / 3.5);
  auto stable = [&](double dt) {
    const double cal = corrections ? calibration_of(zeta_of(e), w0 * dt) : 1.0;
    return dt < core::critical_step(wt, zt * cal);
  };
  double lo = 0.05 / w0, hi = 2.0 / w0;
  for (int k = 0; k < 60; ++k) (stable(0.5 * (lo + hi)) ? lo : hi) = 0.5 * (lo + hi);
  return 0.5 * (lo + hi);
}

/// The tangential (stick) mode of a resting contact: its measured boundary,
/// in units of the stated limit, against the step map's (the stated limit is
/// 0.99 of the plain tangential boundary for these e, so the plain scheme's
/// boundary must come out at 1/0.99 = 1.0101). With the corrections (the
/// default) the expectation is 1.0722 at e = 0.1 (the calibration lowers
/// ζ_t by about 6 % at τ ≈ 0.46) and 1.0101 at e = 0.5 and 0.9 (τ > 0.5:
/// no calibration). Measured 2026-12-20: 1.0731, 1.0106, 1.0096 (plain,
/// e = 0.5: 1.0106), i.e. within 8.4e-4 (bisection resolution 1.4e-4, and
/// a mode growing by less than ~5e-4 per step passes as stable); held to
/// kTangentialBoundaryTol.
constexpr double kTangentialBoundaryTol = 1.5e-3;

TEST(TimeStep, RealBoundaryTangentialMode) {
  for (double e : kRestitutions) {
    const double limit = wall_contact_limit(floor_scene(e).law);
    const std::string tag = " e=" + std::to_string(e).substr(0, 3);
    const double expected = tangential_boundary_expected(e, true) / limit;
    const double boundary = bisect_boundary([e](double dt) { return tangential_mode_stable(e, dt); }, limit);
    report("tangential-mode stability boundary / stated limit, corrected" + tag, expected, boundary);
    EXPECT_LT(rel_err(boundary, expected), kTangentialBoundaryTol) << tag;
    EXPECT_GE(boundary, 1.0) << "stated limit is not stable" << tag;
  }
  // The plain scheme at one e: the boundary the stated limit is made from.
  constexpr double e = 0.5;
  const double limit = wall_contact_limit(floor_scene(e).law);
  const double expected = tangential_boundary_expected(e, false) / limit;
  EXPECT_LT(rel_err(expected, 1.0 / 0.99), 1e-9) << "the stated limit is 0.99 of the plain tangential boundary";
  const double plain = bisect_boundary(
      [](double dt) {
        Scene sc = floor_scene(e);
        sc.integration.contact_corrections = false;
        sc.law.friction = kStickyMu;
        sc.integration.dt = dt;
        sc.integration.force_dt = true;
        GrainSpec g;
        g.position = {0, 0, kRadius - sphere_mass() * kG / kStiffness};
        g.velocity = {kSlideSpeed, 0, 0};
        try {
          Engine en(sc, {g});
          en.step(kRestSteps);
          return std::abs(en.grains().angular_velocity[0].y) < 2.0 * 5.0 / 7.0 * kSlideSpeed / kRadius;
        } catch (const Error&) {
          return false;
        }
      },
      limit);
  report("tangential-mode stability boundary / stated limit, plain scheme e=0.5", expected, plain);
  EXPECT_LT(rel_err(plain, expected), kTangentialBoundaryTol);
}

/// Below e ≈ 0.03 the contact corrections' calibration raises C_n (by up to
/// 2 % at τ = 0.5), and a larger ζ lowers the stability limit, so the engine
/// states the limit of the raised ζ. At e = 0.001 the resting contact, normal
/// and tangential modes, is stable at the stated limit with the corrections.
TEST(TimeStep, LimitAccountsForTheCalibrationAtTinyRestitution) {
  constexpr double e = 1e-3;
  ContactLaw law = floor_scene(e).law;
  const double plain = core::contact_times(law, sphere_mass(), kRadius, false).stability_limit;
  const double corrected = core::contact_times(law, sphere_mass(), kRadius, true).stability_limit;
  report("stated wall-contact limit, corrections / plain, e=0.001", 1.0, corrected / plain);
  EXPECT_LT(corrected, plain);
  EXPECT_TRUE(resting_contact_stable(e, corrected)) << "normal mode unstable at the stated limit";
  EXPECT_TRUE(tangential_mode_stable(e, corrected)) << "tangential mode unstable at the stated limit";
  // The same scene at e = 0.5: the calibration lowers C_n and the limit is the plain one.
  law.restitution = 0.5;
  EXPECT_EQ(core::contact_times(law, sphere_mass(), kRadius, true).stability_limit,
            core::contact_times(law, sphere_mass(), kRadius, false).stability_limit);
}

/// Forcing dt = 1.5 x the stated limit: the blow-up detector stops a sphere
/// resting on the floor with a BlowUp error naming the step. The stated limit
/// is that of the most restrictive mode, the tangential (stick) one, so the
/// scene excites it: a small sliding speed and μ = kStickyMu, so the
/// Coulomb bound cannot cap the growing oscillation. (At μ = 0.5 the cap does
/// cap it: the sphere chatters with a bounded spurious spin and no energy
/// runaway — one more reason the engine refuses such a dt unless forced.)
TEST(TimeStep, BlowUpDetectedWhenForced) {
  for (double e : kRestitutions) {
    Scene sc = floor_scene(e);
    sc.law.friction = kStickyMu;
    // 1.5 x the floor contact's own limit (the engine's limit is the pair's,
    // only 1.06 x below the floor's at e = 0.1, where a marginal instability
    // grows too slowly to see in a short test).
    sc.integration.dt = kForced * wall_contact_limit(sc.law);
    sc.integration.force_dt = true;
    GrainSpec g;
    g.position = {0, 0, kRadius - sphere_mass() * kG / kStiffness};  // at equilibrium
    g.velocity = {kSlideSpeed, 0, 0};
    Engine en(sc, {g});
    try {
      en.step(kBlowUpSteps);
      ADD_FAILURE() << "no blow-up detected at e = " << e << " after " << kBlowUpSteps << " steps";
    } catch (const Error& err) {
      EXPECT_EQ(err.kind(), ErrorKind::BlowUp);
      EXPECT_NE(std::string(err.what()).find("blow-up at step"), std::string::npos) << err.what();
      std::printf("[measure] forced 1.5x limit e=%.1f: caught at step %lld: %s\n", e,
                  static_cast<long long>(en.step_count()), err.what());
    }
  }
}

/// The normal mode alone (no tangential motion) forced past its own boundary
/// (1.5 x critical_step of the normal mode), started from twice the
/// equilibrium overlap so the unstable mode has a finite amplitude, runs away.
TEST(TimeStep, NormalModeBlowUpDetectedWhenForced) {
  for (double e : kRestitutions) {
    Scene sc = floor_scene(e);
    // The plain scheme, whose normal boundary critical_step states (the
    // corrections' calibrated damping moves it up by up to 1.48x at e = 0.5;
    // BlowUpDetectedWhenForced covers the default scheme).
    sc.integration.contact_corrections = false;
    const double omega = std::sqrt(kStiffness / sphere_mass());
    sc.integration.dt = kForced * jamlab::core::critical_step(omega, jamlab::core::damping_ratio(e));
    sc.integration.force_dt = true;
    GrainSpec g;
    g.position = {0, 0, kRadius - 2.0 * sphere_mass() * kG / kStiffness};
    Engine en(sc, {g});
    try {
      en.step(kBlowUpSteps);
      ADD_FAILURE() << "no blow-up detected at e = " << e << " after " << kBlowUpSteps << " steps";
    } catch (const Error& err) {
      EXPECT_EQ(err.kind(), ErrorKind::BlowUp);
      std::printf("[measure] forced 1.5x normal boundary e=%.1f: caught at step %lld\n", e,
                  static_cast<long long>(en.step_count()));
    }
  }
}

}  // namespace
}  // namespace jamlab::validation
