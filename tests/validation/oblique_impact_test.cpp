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
/// formula with the compressive phase's restitution e_c in place of e
/// (compressive_restitution; the input e would be off by 0.11 % at e = 0.9),
/// and clip_tensile = true is tested at e = 0.5 against the formula with the
/// measured normal restitution e_m of the same impact in place of e: there the
/// normal force is never tensile, friction is μF_n at every step, and
/// Δv_t = μ Δv_n exactly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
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
/// Relative tolerance of the sliding-regime ratios and spins (the brief's
/// was 1 %). Measured 2026-12-20 against the formulas with e_c: at most
/// 4.9e-4 (wall, initial spin: Δv_x), 3.0e-4 (equal pair), 2.5e-4 (unequal
/// pair), 2.7e-4 (incidence sweep): the scheme at t_c/50 and the lever
/// R - δ/2 (δ/R ≈ 2e-3 at 0.1 m/s).
constexpr double kTol = 1.5e-3;
/// Normal restitution of the oblique pair impacts: the line of centres turns
/// during the contact (measured 1.16e-3 equal, 9.8e-4 unequal).
constexpr double kPairNormalTol = 3e-3;
/// The unequal pair's tangential velocity changes, compared as changes:
/// the turning line of centres mixes about (v_t/v_n)(v_t t_c/(R_A + R_B))
/// of v_n into them, up to ~6e-3 of the change here (measured 2.4e-3).
constexpr double kPairChangeTol = 5e-3;
/// Incidence angles from the normal [deg]; all satisfy tan θ > 3.5 μ(1+e)
/// (≤ 0.70 for the cases below, i.e. θ > 35°).
constexpr double kAnglesDeg[] = {45.0, 60.0, 75.0};
/// Relative tolerance of the no-slip case: no tangential force at all.
constexpr double kNoSlipTol = 1.0e-9;

/// The restitution of the compressive phase alone, e_c = |u(t*)|/u₀ at t*
/// where the default law's normal force k_n δ + C_n δ' reaches zero (the
/// clipped law's closed form, binary_collision_test's ClippedLaw): friction
/// acts only while the force is compressive, so the friction impulse is
/// μ (1 + e_c) m* v_n, not μ (1 + e) m* v_n (0.11 % more at e = 0.9).
double compressive_restitution(double e) {
  const double z = zeta_of(e), wd = std::sqrt(1.0 - z * z);
  const double phi = kPi - std::atan(2.0 * z * wd / (1.0 - 2.0 * z * z));
  return std::exp(-z * phi / wd) * std::abs(std::cos(phi) - (z / wd) * std::sin(phi));
}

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
    const double e_use = c.clip ? r.normal_restitution : compressive_restitution(c.e);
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
    const double ec = compressive_restitution(kE);
    const double dw_expected = sign * 2.5 * kMu * (1.0 + ec) * kVn / kRadius;
    const double dv_expected = -sign * kMu * (1.0 + ec) * kVn;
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
  const double ec = compressive_restitution(kE);
  const double dv = kMu * (1.0 + ec) * kVn / 2.0;
  const double dw = 1.25 * kMu * (1.0 + ec) * kVn / kRadius;
  report("pair gross sliding v_x(A)", 0.5 * kVt - dv, r.va.x);
  report("pair gross sliding v_x(B)", -0.5 * kVt + dv, r.vb.x);
  report("pair gross sliding omega_y(A)", -dw, r.wa.y);
  report("pair gross sliding omega_y(B)", -dw, r.wb.y);
  EXPECT_LT(rel_err(r.va.x, 0.5 * kVt - dv), kTol);
  EXPECT_LT(rel_err(r.vb.x, -0.5 * kVt + dv), kTol);
  EXPECT_LT(rel_err(r.wa.y, -dw), kTol);
  EXPECT_LT(rel_err(r.wb.y, -dw), kTol);
  // Normal restitution of the pair, for the record.
  report("pair gross sliding normal restitution", kE, (r.vb.z - r.va.z) / kVn);
  EXPECT_LT(rel_err((r.vb.z - r.va.z) / kVn, kE), kPairNormalTol);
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

namespace jamlab::validation {
namespace {

// ---------------------------------------------------------------------------
// Chung & Ooi (2011) test 4 over the whole range of incidence angles,
// through the stick–slip transition at small angles.
//
// Below tan θ = 3.5 μ(1+e) the contact point stops slipping during the
// impact and the rigid-body formula above no longer holds: the rebound then
// depends on the tangential spring (Chung & Ooi's Fig. 6-7: the codes differ
// only there). Two exact anchors bound the curve:
//
// - gross sliding (large θ): v_t'/v_t = 1 - μ(1+e) cot θ,
//   ω' = 2.5 μ(1+e) v_n / R (= 5 μ(1+e) v_n / (2R));
// - no slip at all (μ → ∞): the slip s = v_x - R ω_y of the contact point
//   obeys m_t s' = F_t with 1/m_t = 1/m + R²/I = 3.5/m, and F_t = -k_t y -
//   C_t s with y' = s (the spring is -y): a damped oscillator with
//   ω_t = sqrt(3.5 k_t/m) (= ω₀ at k_t = 2/7 k_n) and ζ_t = C_t/(2 m_t ω_t)
//   (= 1.75 ζ with the defaults), from s(0) = s₀ = v_t:
//     s(t) = s₀ e^{-ζ_t ω_t t} (cos ω_dt t - ζ_t/sqrt(1-ζ_t²) sin ω_dt t).
//   Friction holds only while the normal force is compressive, until t*
//   where k_n δ + C_n δ' = 0 (ω_d t* = π - atan(2ζ sqrt(1-ζ²)/(1 - 2ζ²)),
//   the clipped law's end in binary_collision_test); then no tangential force
//   acts (the Coulomb bound is 0). So s_f = s(t*), and the grain leaves with
//   Δv_x = (m_t/m)(s_f - s₀) = (s_f - s₀)/3.5, Δω_y = -(R m_t/I)(s_f - s₀).
//
// Between them (partial slip, the transition) the answer has no closed form:
// the expectation is a reference integration of the same law for this one
// contact (SlidingReference: scalar, written from docs/physics.md, run at
// t_c/20000 where its own error is ~1e-5), checked here against both anchors.

/// Reference integration of a sphere hitting the floor obliquely (no
/// gravity): normal f_n = k_n δ - C_n v_n (v_n = v_z, tensile tail kept),
/// Cundall–Strack spring ξ (x component; the floor's normal does not turn),
/// trial force F = k_t ξ - C_t s on the grain (s = v_x - r ω_y the slip of
/// the contact point, r = R - δ/2 the engine's lever), capped at μ max(f_n, 0)
/// with the spring truncated to the cap; torque -r F about y. Velocity
/// Verlet with the dashpots on the predicted velocity, at a fine step.
struct SlidingReference {
  double vx, vz, wy;  ///< after the impact
};

SlidingReference sliding_reference(double e, double mu, double vt, double vn, double steps_per_tc) {
  const double m = sphere_mass(), I = sphere_inertia();
  const double kn = kStiffness, kt = 2.0 / 7.0 * kStiffness;
  const double cn = 2.0 * zeta_of(e) * std::sqrt(m * kn), ct = 0.5 * cn;
  const double dt = analytic_contact_time(e, m) / steps_per_tc, h = 0.5 * dt;
  double z = kRadius, vz = -vn, vx = vt, wy = 0, xi = 0;
  double az = 0, ax = 0, aw = 0;  // accelerations of the last evaluation (open contact: 0)
  bool started = false;
  for (long k = 0; k < 4 * static_cast<long>(steps_per_tc); ++k) {
    vz += h * az, vx += h * ax, wy += h * aw;
    z += dt * vz;
    const double d = kRadius - z;
    if (!(d > 0.0)) {
      if (started) break;  // the contact is over
      az = ax = aw = 0;
      continue;
    }
    started = true;
    const double r = kRadius - 0.5 * d;
    const double vz_p = vz + h * az, vx_p = vx + h * ax, wy_p = wy + h * aw;
    const double fn = kn * d - cn * vz_p;
    const double s_half = vx - r * wy, s_pred = vx_p - r * wy_p;
    xi += -s_half * dt;
    double F = kt * xi - ct * s_pred;
    const double cap = mu * std::max(fn, 0.0);
    if (std::abs(F) > cap) {
      F = F > 0 ? cap : -cap;
      xi = (F + ct * s_pred) / kt;
    }
    az = fn / m, ax = F / m, aw = -r * F / I;
    vz += h * az, vx += h * ax, wy += h * aw;
  }
  return {vx, vz, wy};
}

/// The no-slip closed form above: (Δv_x, Δω_y) for impact slip s₀ = v_t.
std::pair<double, double> no_slip_closed_form(double e, double vt) {
  const double m = sphere_mass(), I = sphere_inertia();
  const double zeta = zeta_of(e);
  const double w0 = std::sqrt(kStiffness / m), wd = w0 * std::sqrt(1.0 - zeta * zeta);
  const double t_star = (kPi - std::atan(2.0 * zeta * std::sqrt(1.0 - zeta * zeta) / (1.0 - 2.0 * zeta * zeta))) / wd;
  const double mt = m / 3.5, kt = 2.0 / 7.0 * kStiffness;
  const double wt = std::sqrt(kt / mt);
  const double zt = 0.5 * 2.0 * zeta * std::sqrt(m * kStiffness) / (2.0 * mt * wt);
  const double wdt = wt * std::sqrt(1.0 - zt * zt);
  const double s_f = vt * std::exp(-zt * wt * t_star) *
                     (std::cos(wdt * t_star) - zt / std::sqrt(1.0 - zt * zt) * std::sin(wdt * t_star));
  return {(s_f - vt) * mt / m, -(kRadius * mt / I) * (s_f - vt)};
}

/// Speed of the sweep [m/s]: δ/R = 2.4e-4, so the lever R - δ/2 differs
/// from R by 1.2e-4 (the anchors take r = R, the reference the engine's lever).
constexpr double kSweepSpeed = 0.02;

/// The reference against the two exact anchors: gross sliding at 60° and 80°
/// (μ = 0.1) and no slip (μ = 1e6) at 2°, 10° and 30°. Tolerances: 2e-4 of
/// v_t (the lever's 1.2e-4, the reference's own step error ~1e-5).
TEST(ObliqueStickSlip, ReferenceMatchesTheExactLimits) {
  constexpr double kE = 0.9;
  for (double deg : {60.0, 80.0}) {
    const double th = deg * kPi / 180.0, vn = kSweepSpeed * std::cos(th), vt = kSweepSpeed * std::sin(th);
    const SlidingReference r = sliding_reference(kE, kMu, vt, vn, 20000.0);
    // The tensile tail carries no friction: μ times the compressive impulse,
    // (1 + e + ε) m v_n, ε = e_clip - e (binary_collision_test's ClippedLaw).
    const double z = zeta_of(kE), wd = std::sqrt(1.0 - z * z);
    const double phi = kPi - std::atan(2.0 * z * wd / (1.0 - 2.0 * z * z));
    const double e_clip = std::exp(-z * phi / wd) * std::abs(std::cos(phi) - (z / wd) * std::sin(phi));
    const double dvx = -kMu * (1.0 + e_clip) * vn, dwy = 2.5 * kMu * (1.0 + e_clip) * vn / kRadius;
    report("stick-slip reference gross sliding theta=" + std::to_string(int(deg)) + " delta v_x", dvx, r.vx - vt);
    EXPECT_LT(std::abs(r.vx - vt - dvx), 2e-4 * vt);
    EXPECT_LT(std::abs(r.wy - dwy) * kRadius, 2e-4 * vt);
  }
  for (double deg : {2.0, 10.0, 30.0}) {
    const double th = deg * kPi / 180.0, vn = kSweepSpeed * std::cos(th), vt = kSweepSpeed * std::sin(th);
    const SlidingReference r = sliding_reference(kE, 1e6, vt, vn, 20000.0);
    const auto [dvx, dwy] = no_slip_closed_form(kE, vt);
    report("stick-slip reference no slip theta=" + std::to_string(int(deg)) + " delta v_x", dvx, r.vx - vt);
    report("stick-slip reference no slip theta=" + std::to_string(int(deg)) + " delta omega_y", dwy, r.wy);
    EXPECT_LT(std::abs(r.vx - vt - dvx), 2e-4 * vt);
    EXPECT_LT(std::abs(r.wy - dwy) * kRadius, 2e-4 * vt);
  }
}

/// Engine at its default step ratio t_c/50 against the reference over
/// incidence angles 1° to 85° at μ = 0.1, e = 0.9 (the transition is at
/// tan θ = 3.5 μ(1+e) = 0.665, θ = 33.6°, for rigid bodies), and in the
/// no-slip limit (μ = 1e6). Compared: the tangential velocity and the
/// surface speed R ω after the impact, both relative to the incident v_t, and
/// the rebound angle atan(v_x'/v_z'). Bound: kStickSlipTol of v_t, the
/// scheme's error on the tangential dashpot's jump at the touch and on the
/// stick–slip switches; measured 2026-12-20: worst 1.06e-3 (μ = 0.1) and
/// 1.09e-3 (no slip) of v_t.
constexpr double kStickSlipTol = 2.5e-3;

TEST(ObliqueStickSlip, EngineFollowsTheReferenceThroughTheTransition) {
  constexpr double kE = 0.9;
  for (double mu : {kMu, 1e6}) {
    double worst = 0;
    for (double deg : {1.0, 3.0, 6.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 50.0, 65.0, 85.0}) {
      const double th = deg * kPi / 180.0, vn = kSweepSpeed * std::cos(th), vt = kSweepSpeed * std::sin(th);
      Scene sc = zero_gravity_scene(kE, mu);
      sc.walls = {Wall::floor(0.0)};
      sc.integration.dt = analytic_contact_time(kE, sphere_mass()) / kStepsPerContact;
      GrainSpec g;
      g.position = {0, 0, kRadius + vn * sc.integration.dt * 3.5};
      g.velocity = {vt, 0, -vn};
      Engine en(sc, {g});
      ASSERT_TRUE(run_through_contact(en, [&] { return floor_overlap(en); }, 400));
      const Vec3 v = en.grains().velocity[0], w = en.grains().angular_velocity[0];
      const SlidingReference r = sliding_reference(kE, mu, vt, vn, 20000.0);
      const std::string tag = "stick-slip mu=" + std::string(mu > 1 ? "1e6" : "0.1") +
                              " theta=" + std::to_string(int(deg));
      report(tag + " v_t'/v_t", r.vx / vt, v.x / vt);
      report(tag + " R omega'/v_t", r.wy * kRadius / vt, w.y * kRadius / vt);
      report(tag + " rebound angle [deg]", std::atan2(r.vx, r.vz) * 180 / kPi, std::atan2(v.x, v.z) * 180 / kPi);
      const double err = std::max(std::abs(v.x - r.vx), std::abs(w.y - r.wy) * kRadius) / vt;
      worst = std::max(worst, err);
      EXPECT_LT(err, kStickSlipTol) << tag;
    }
    std::printf("[measure] stick-slip sweep mu=%g: worst |engine - reference| / v_t %.3e\n", mu, worst);
  }
}

/// Chung & Ooi test 7 with unequal spheres (radii R and 2R, densities ρ and
/// ρ/2: m_B = 4 m_A) in gross sliding. J_n = (1+e) m* v_n with
/// m* = m_A m_B/(m_A + m_B); friction μ J_n changes v_x by μ J_n/m_i against
/// each sphere's motion relative to the other and ω_y by
/// R_i μ J_n / I_i = 2.5 μ J_n/(m_i R_i), both in the -y sense (as for the
/// equal pair); gross sliding needs the relative slip above
/// μ J_n (1/m_A + 1/m_B + R_A²/I_A + R_B²/I_B) = 3.5 μ(1+e) v_n. Low speeds
/// as in ObliquePairImpact.GrossSliding (the line of centres turns little);
/// J_n with the compressive restitution e_c, as there.
TEST(ObliquePairImpact, UnequalSpheresGrossSliding) {
  constexpr double kE = 0.9;
  constexpr double kVn = 0.01, kVt = 0.02;
  ASSERT_GT(kVt, 3.5 * kMu * (1.0 + kE) * kVn);
  const double ra = kRadius, rb = 2.0 * kRadius;
  const double ma = sphere_mass(ra), mb = sphere_mass(rb, 0.5 * kDensity);
  const double mstar = ma * mb / (ma + mb);
  Scene sc = zero_gravity_scene(kE, kMu);
  sc.integration.dt = analytic_contact_time(kE, mstar) / kStepsPerContact;
  GrainSpec a, b;
  a.radius = ra;
  b.radius = rb;
  b.density = 0.5 * kDensity;
  a.velocity = {kVt * mb / (ma + mb), 0, kVn * mb / (ma + mb)};
  b.velocity = {-kVt * ma / (ma + mb), 0, -kVn * ma / (ma + mb)};
  const double gap = kVn * sc.integration.dt * 3.5;
  a.position = {0, 0, -ra - gap * mb / (ma + mb)};
  b.position = {0, 0, rb + gap * ma / (ma + mb)};
  Engine en(sc, {a, b});
  ASSERT_TRUE(run_through_contact(en, [&] { return pair_overlap(en); }, 400));
  const auto& g = en.grains();
  const double jn = (1.0 + compressive_restitution(kE)) * mstar * kVn;
  const double va = a.velocity.x - kMu * jn / ma, vb = b.velocity.x + kMu * jn / mb;
  const double wa = -2.5 * kMu * jn / (ma * ra), wb = -2.5 * kMu * jn / (mb * rb);
  report("unequal pair gross sliding v_x(A)", va, g.velocity[0].x);
  report("unequal pair gross sliding v_x(B)", vb, g.velocity[1].x);
  report("unequal pair gross sliding omega_y(A)", wa, g.angular_velocity[0].y);
  report("unequal pair gross sliding omega_y(B)", wb, g.angular_velocity[1].y);
  report("unequal pair normal restitution", kE, (g.velocity[1].z - g.velocity[0].z) / kVn);
  // The velocity changes are what friction does, so they are compared, not
  // the totals (kPairChangeTol); the spins start from zero (kTol).
  EXPECT_LT(rel_err(g.velocity[0].x - a.velocity.x, va - a.velocity.x), kPairChangeTol);
  EXPECT_LT(rel_err(g.velocity[1].x - b.velocity.x, vb - b.velocity.x), kPairChangeTol);
  EXPECT_LT(rel_err(g.angular_velocity[0].y, wa), kTol);
  EXPECT_LT(rel_err(g.angular_velocity[1].y, wb), kTol);
  // Normal restitution: the line of centres turns during the contact
  // (measured 9.8e-4, as for the equal pair).
  EXPECT_LT(rel_err((g.velocity[1].z - g.velocity[0].z) / kVn, kE), kPairNormalTol);
  // Momentum: exactly conserved by equal and opposite forces.
  EXPECT_LT(std::abs(ma * g.velocity[0].x + mb * g.velocity[1].x), 1e-15);
}

}  // namespace
}  // namespace jamlab::validation
