/// \file oblique_impact_test.cpp
/// Oblique impacts in the gross-sliding regime, after Chung & Ooi (2011),
/// "Benchmark tests for verifying discrete element modelling codes at particle
/// impact level", tests 4 (sphere onto a wall at incidence θ), 6 (constant
/// normal velocity, varying initial spin) and 7 (two identical spheres).
///
/// Gross sliding: the Coulomb force μF_n acts during the whole contact, so the
/// friction impulse is μ times the normal impulse J_n = (1+e) m* v_n. For a
/// sphere on a wall this gives
///   v_t'/v_t = 1 - μ(1+e) cot θ,   Δω = (R J_t / I) = 2.5 μ(1+e) v_n / R,
/// valid while the contact point never stops slipping: the slip velocity
/// changes by (1 + mR²/I) μ(1+e) v_n = 3.5 μ(1+e) v_n, so tan θ > 3.5 μ(1+e).
///
/// Spin direction (checked by hand, not taken from the paper's sign
/// convention): a sphere moving in +x on a floor below it feels friction -x at
/// its contact point r = (0, 0, -R); the torque r × F = (0, 0, -R) × (-F, 0, 0)
/// = (0, +RF, 0) spins it about +y, towards rolling (rolling in +x is ω_y = v/R
/// > 0). Chung & Ooi's "ω = -2.5 μ(1+e) v cos θ / R" is the same magnitude in
/// their clockwise-positive 2D convention.
///
/// The tensile tail of the default law: with clip_tensile = false the normal
/// force goes slightly negative at the end of the contact, where friction is 0
/// (the Coulomb bound uses max(F_n, 0)). The friction impulse is then
/// μ · (compressive impulse) = μ (1 + e + ε) m v_n, where the tensile impulse
/// ε m v_n is a fraction ε/(1+e) of the normal impulse: 3.4% at e = 0.5,
/// 0.11% at e = 0.9, 1e-5 at e = 0.99 (closed form in binary_collision_test,
/// ClippedLaw). So the default law is tested at e = 0.9 and 0.99 against the
/// formula with the input e (off by ≤ 0.11%, inside the 1% tolerance), and
/// clip_tensile = true is tested at e = 0.5 against the formula with the
/// measured normal restitution e_m of the same impact in place of e: there the
/// normal force is never tensile, friction is μF_n at every step, and
/// Δv_t = μ Δv_n exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "tests/validation/validation_support.hpp"

namespace jamlab::validation {
namespace {

/// Coulomb coefficient of the impacts (Chung & Ooi use 0.092 and 0.4; a small
/// μ keeps the gross-sliding range of angles wide).
constexpr double kMu = 0.1;
/// Impact speed [m/s]. Small, so the overlap stays δ/R ≈ 2e-3: the engine's
/// torque lever is R - δ/2 (the contact point sits half the overlap in), which
/// would shift Δω by ~δ/(2R) at Chung & Ooi's 3.9 m/s.
constexpr double kSpeed = 0.1;
/// Steps per contact time (the engine default t_c/50).
constexpr double kStepsPerContact = 50.0;
/// Relative tolerance of the brief for the sliding-regime ratios and spins.
constexpr double kTol = 0.01;
/// Incidence angles from the normal [deg]; all satisfy tan θ > 3.5 μ(1+e)
/// (≤ 0.70 for the cases below, i.e. θ > 35°).
constexpr double kAnglesDeg[] = {45.0, 60.0, 75.0};
/// Relative tolerance of the no-slip case: no tangential force at all.
constexpr double kNoSlipTol = 1.0e-9;

/// Result of one sphere–wall impact.
struct WallImpact {
  Vec3 v_before, v_after;  ///< centre velocity [m/s]
  Vec3 w_before, w_after;  ///< angular velocity [rad/s]
  double normal_restitution = 0;  ///< -v_z'/v_z
};

/// A sphere hits the floor z = 0 with velocity v0 and spin w0 (no gravity).
WallImpact impact_on_floor(double e, bool clip, const Vec3& v0, const Vec3& w0) {
  Scene sc = zero_gravity_scene(e, kMu);
  sc.law.clip_tensile = clip;
  sc.walls = {Wall::floor(0.0)};
  const double m = sphere_mass();
  sc.integration.dt = analytic_contact_time(e, m) / kStepsPerContact;  // wall: m* = m
  GrainSpec g;
  // Touch after 3.5 steps of free flight (onset mid-step).
  g.position = {0, 0, kRadius + (-v0.z) * sc.integration.dt * 3.5};
  g.velocity = v0;
  g.angular_velocity = w0;
  Engine en(sc, {g});
  const bool done = run_through_contact(en, [&] { return floor_overlap(en); },
                                        static_cast<int>(4 * kStepsPerContact));
  EXPECT_TRUE(done) << "impact did not finish";
  WallImpact r;
  r.v_before = v0;
  r.w_before = w0;
  r.v_after = en.grains().velocity[0];
  r.w_after = en.grains().angular_velocity[0];
  r.normal_restitution = -r.v_after.z / v0.z;
  return r;
}

/// One oblique-impact case: restitution and whether the tensile tail is clipped.
struct ObliqueCase {
  double e;   ///< normal restitution of the law
  bool clip;  ///< ContactLaw::clip_tensile
};

/// Readable gtest output for a case.
void PrintTo(const ObliqueCase& c, std::ostream* os) {
  *os << "e=" << c.e << (c.clip ? " clipped" : " default");
}

/// gtest name suffix of a case, e.g. e90_default.
std::string oblique_name(const ::testing::TestParamInfo<ObliqueCase>& info) {
  return "e" + std::to_string(static_cast<int>(std::lround(info.param.e * 100))) +
         (info.param.clip ? "_clipped" : "_default");
}

/// Chung & Ooi test 4: incidence angle sweep in the gross-sliding regime.
class ObliqueWallImpact : public ::testing::TestWithParam<ObliqueCase> {};

TEST_P(ObliqueWallImpact, TangentialRestitutionAndSpin) {
  const ObliqueCase c = GetParam();
  for (double deg : kAnglesDeg) {
    const double th = deg * kPi / 180.0;
    const double vn = kSpeed * std::cos(th), vt = kSpeed * std::sin(th);
    ASSERT_GT(std::tan(th), 3.5 * kMu * (1.0 + c.e)) << "not in the gross-sliding regime";
    const WallImpact r = impact_on_floor(c.e, c.clip, {vt, 0, -vn}, {0, 0, 0});
    // e in the formula: the law's e (default law), or the measured one (clipped).
    const double e_use = c.clip ? r.normal_restitution : c.e;
    const double ratio_expected = 1.0 - kMu * (1.0 + e_use) / std::tan(th);
    const double spin_expected = 2.5 * kMu * (1.0 + e_use) * vn / kRadius;  // about +y
    const std::string tag = "oblique " + std::string(c.clip ? "clipped" : "default") +
                            " e=" + std::to_string(c.e).substr(0, 4) +
                            " theta=" + std::to_string(static_cast<int>(deg));
    report(tag + " v_t'/v_t", ratio_expected, r.v_after.x / vt);
    report(tag + " omega_y [rad/s]", spin_expected, r.w_after.y);
    EXPECT_LT(rel_err(r.v_after.x / vt, ratio_expected), kTol) << tag;
    EXPECT_LT(rel_err(r.w_after.y, spin_expected), kTol) << tag;
    // No out-of-plane motion.
    EXPECT_EQ(r.v_after.y, 0.0);
    EXPECT_EQ(r.w_after.x, 0.0);
    EXPECT_EQ(r.w_after.z, 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Validation, ObliqueWallImpact,
                         ::testing::Values(ObliqueCase{0.9, false}, ObliqueCase{0.99, false},
                                           ObliqueCase{0.5, true}),
                         oblique_name);

/// Chung & Ooi test 6: constant normal velocity, varying initial spin. In gross
/// sliding the spin changes by 2.5 μ(1+e) v_n / R against the slip and the
/// tangential velocity by μ(1+e) v_n, whatever the initial spin. The slip
/// velocity of the contact point is s = v_x - R ω_y (floor below the centre).
TEST(ObliqueWallImpact, InitialSpinGrossSliding) {
  constexpr double kE = 0.9;
  constexpr double kVn = kSpeed;
  constexpr double kVt = 0.05;
  // Initial slips s0 [m/s]; |s0| > 3.5 μ(1+e) v_n = 0.0665 m/s for gross sliding.
  constexpr double kSlips[] = {-0.4, -0.15, 0.15, 0.4};
  for (double s0 : kSlips) {
    ASSERT_GT(std::abs(s0), 3.5 * kMu * (1.0 + kE) * kVn);
    const double w0 = (kVt - s0) / kRadius;  // ω_y giving slip s0
    const WallImpact r = impact_on_floor(kE, false, {kVt, 0, -kVn}, {0, w0, 0});
    const double sign = s0 > 0 ? 1.0 : -1.0;  // friction opposes the slip
    const double dw_expected = sign * 2.5 * kMu * (1.0 + kE) * kVn / kRadius;
    const double dv_expected = -sign * kMu * (1.0 + kE) * kVn;
    const std::string tag = "initial spin slip=" + std::to_string(s0).substr(0, 5);
    report(tag + " delta omega_y", dw_expected, r.w_after.y - w0);
    report(tag + " delta v_x", dv_expected, r.v_after.x - kVt);
    EXPECT_LT(rel_err(r.w_after.y - w0, dw_expected), kTol) << tag;
    EXPECT_LT(rel_err(r.v_after.x - kVt, dv_expected), kTol) << tag;
  }
}

/// Result of a two-sphere impact (A below, B above, line of centres along z).
struct PairImpact {
  Vec3 va, vb, wa, wb;  ///< velocities and spins after the impact
};

/// Sphere A at -z moves with (va, wa), sphere B at +z with (vb, wb); the
/// contact starts mid-step after 3.5 steps. No gravity.
PairImpact impact_pair(double e, const Vec3& va, const Vec3& wa, const Vec3& vb, const Vec3& wb) {
  Scene sc = zero_gravity_scene(e, kMu);
  const double m = sphere_mass();
  sc.integration.dt = analytic_contact_time(e, 0.5 * m) / kStepsPerContact;  // m* = m/2
  const double closing = va.z - vb.z;
  const double gap = closing * sc.integration.dt * 3.5;
  GrainSpec a, b;
  a.position = {0, 0, -kRadius - 0.5 * gap};
  a.velocity = va;
  a.angular_velocity = wa;
  b.position = {0, 0, kRadius + 0.5 * gap};
  b.velocity = vb;
  b.angular_velocity = wb;
  Engine en(sc, {a, b});
  const bool done = run_through_contact(en, [&] { return pair_overlap(en); },
                                        static_cast<int>(4 * kStepsPerContact));
  EXPECT_TRUE(done) << "impact did not finish";
  const auto& g = en.grains();
  return {g.velocity[0], g.velocity[1], g.angular_velocity[0], g.angular_velocity[1]};
}

/// Chung & Ooi test 7 (a): two identical spheres in gross sliding. The normal
/// impulse is J_n = (1+e) m* v_n with m* = m/2; friction μJ_n changes each
/// sphere's tangential velocity by μ(1+e) v_n / 2 against its own motion
/// relative to the other, and both spins by R μ J_n / I = 1.25 μ(1+e) v_n / R
/// in the same sense: with A below moving +x and B above moving -x, the
/// torques (0,0,R)×(-F,0,0) on A and (0,0,-R)×(F,0,0) on B are both -RF ŷ.
/// The relative slip changes by 2 μJ_n/m + 2 R²μJ_n/I = 3.5 μ(1+e) v_n, so gross
/// sliding needs the initial relative tangential speed above that.
///
/// The formulas assume a fixed contact normal. Between two spheres the line of
/// centres turns by about v_t t_c / 2R during the contact (a wall's normal does
/// not turn), mixing ~(v_t/v_n)(v_t t_c/2R) of the tangential velocity into the
/// normal one: 1% at v_t = 0.2 m/s, v_n = 0.1 m/s. Speeds ten times lower make
/// this geometric effect ~1e-3 while keeping v_t/v_n (the sliding regime).
TEST(ObliquePairImpact, GrossSliding) {
  constexpr double kE = 0.9;
  constexpr double kVn = 0.01;  // relative normal speed [m/s]
  constexpr double kVt = 0.02;  // relative tangential speed [m/s]
  ASSERT_GT(kVt, 3.5 * kMu * (1.0 + kE) * kVn);
  const PairImpact r =
      impact_pair(kE, {0.5 * kVt, 0, 0.5 * kVn}, {0, 0, 0}, {-0.5 * kVt, 0, -0.5 * kVn}, {0, 0, 0});
  const double dv = kMu * (1.0 + kE) * kVn / 2.0;
  const double dw = 1.25 * kMu * (1.0 + kE) * kVn / kRadius;
  report("pair gross sliding v_x(A)", 0.5 * kVt - dv, r.va.x);
  report("pair gross sliding v_x(B)", -0.5 * kVt + dv, r.vb.x);
  report("pair gross sliding omega_y(A)", -dw, r.wa.y);
  report("pair gross sliding omega_y(B)", -dw, r.wb.y);
  EXPECT_LT(rel_err(r.va.x, 0.5 * kVt - dv), kTol);
  EXPECT_LT(rel_err(r.vb.x, -0.5 * kVt + dv), kTol);
  EXPECT_LT(rel_err(r.wa.y, -dw), kTol);
  EXPECT_LT(rel_err(r.wb.y, -dw), kTol);
  // Normal restitution of the pair, for the record (tolerance as above).
  report("pair gross sliding normal restitution", kE, (r.vb.z - r.va.z) / kVn);
  EXPECT_LT(rel_err((r.vb.z - r.va.z) / kVn, kE), kTol);
}

/// Chung & Ooi test 7 (b): no slip at the contact point, hence no tangential
/// force. Equal spheres counter-rotating about y (ω_A = -ω_B) with the same
/// tangential velocity: the contact point moves with (R - δ/2) ω_A × n on
/// both surfaces, so the relative tangential velocity is zero throughout the
/// contact, exactly, for any overlap. (A translation difference compensated by
/// co-rotating spins would only cancel for the lever R, not R - δ/2, and so
/// would slip by ~δ/2R of the tangential speed: not a no-slip case.)
TEST(ObliquePairImpact, NoSlipNoTangentialForce) {
  constexpr double kE = 0.9;
  constexpr double kVn = kSpeed;
  constexpr double kVt = 0.07;      // common tangential velocity [m/s]
  constexpr double kSpin = 30.0;    // ω_A = +30 ŷ, ω_B = -30 ŷ [rad/s]
  const Vec3 va{kVt, 0, 0.5 * kVn}, vb{kVt, 0, -0.5 * kVn};
  const Vec3 wa{0, kSpin, 0}, wb{0, -kSpin, 0};
  const PairImpact r = impact_pair(kE, va, wa, vb, wb);
  report("no-slip v_x(A)", kVt, r.va.x);
  report("no-slip v_x(B)", kVt, r.vb.x);
  report("no-slip omega_y(A)", kSpin, r.wa.y);
  report("no-slip omega_y(B)", -kSpin, r.wb.y);
  EXPECT_LT(rel_err(r.va.x, kVt), kNoSlipTol);
  EXPECT_LT(rel_err(r.vb.x, kVt), kNoSlipTol);
  EXPECT_LT(rel_err(r.wa.y, kSpin), kNoSlipTol);
  EXPECT_LT(rel_err(r.wb.y, -kSpin), kNoSlipTol);
  // The impact did happen: the normal velocities reversed.
  EXPECT_GT(r.vb.z - r.va.z, 0.5 * kVn);
}

}  // namespace
}  // namespace jamlab::validation
