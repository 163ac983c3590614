// Superellipsoid grains in the engine: rest, restitution, conservation laws
// and thread-count independence, each against an analytic expectation.
#include <cstring>

#include "core/quat.hpp"
#include "core/spheroid_drag.hpp"
#include "core/superellipsoid.hpp"
#include "validation_support.hpp"

namespace jamlab::validation {
namespace {

using core::Quat;

/// The paper's prolate grain: aspect ratio 0.7, long semi-axis 5 mm along body z.
constexpr double kA = 0.0035, kC = 0.005;

/// Tolerance of the resting ellipsoid's overlap, relative to m g / k_n
/// (measured 2026-12-20: 5e-11; the orientation's height is taken into
/// account). Small enough to see a plane depth off by 1e-6 of itself.
constexpr double kRestOverlapTol = 2e-7;

GrainSpec ellipsoid(Vec3 x, Quat q, Vec3 v = {}, double m = 2.0) {
  GrainSpec g;
  g.position = x;
  g.velocity = v;
  g.semi_axes = {kA, kA, kC};
  g.exponent = m;
  g.orientation = core::normalised(q);
  g.density = kDensity;
  return g;
}

double grain_mass() { return core::mass(core::Superellipsoid{kA, kA, kC, 2.0}, kDensity); }

Scene no_gravity(double e, double mu) {
  Scene sc;
  sc.gravity = {0, 0, 0};
  sc.law.restitution = e;
  sc.law.friction = mu;
  sc.threads = 1;
  return sc;
}

TEST(Ellipsoid, DroppedInAViscousFluidComesToRestLyingFlat) {
  // The contact law has no rolling resistance, so a lone ellipsoid rolling on
  // a plane dissipates almost nothing (the contact point does not slide); the
  // Stokes torque of the fluid brings it to rest. It must end lying flat: the
  // only stable orientation has the long axis horizontal.
  Scene sc;
  sc.law.friction = 0.5;
  sc.law.restitution = 0.5;
  sc.fluid.viscosity = 0.05;
  sc.walls = {Wall::floor(0.0)};
  sc.threads = 1;
  // Long axis tilted 30 degrees from the vertical: it must topple and lie flat.
  const Quat q = core::axis_angle({1, 0, 0}, 30.0 * kPi / 180.0);
  Engine e(sc, {ellipsoid({0, 0, 0.012}, q)});
  e.step(static_cast<std::int64_t>(2.5 / e.dt()));  // the rocking decays with a time constant of ~0.3 s
  const auto& s = e.grains();
  const Vec3 axis = core::rotate(s.orientation[0], {0, 0, 1});
  // At rest on its side the centre sits one short semi-axis up, less the
  // static overlap δ_s = m g / k_n of the single contact (no buoyancy: the
  // fluid's density is 0). δ_s = 6.8e-8 m, 2e-5 of kA, so the height is
  // held to a small fraction of δ_s itself: a tolerance in units of kA would
  // pass with no overlap at all. A residual tilt φ lifts the centre by about
  // (kC² - kA²) φ²/(2 kA) (1.8e-9 m at φ = 1e-3, 3 % of δ_s), so the height
  // of the lowest point is taken from the grain's orientation: the support
  // function of the ellipsoid along -z, sqrt(Σ (a_i d_i)²), d = -z in the body.
  const double static_overlap = grain_mass() * kG / kStiffness;
  const Vec3 d = core::rotate_inverse(s.orientation[0], {0, 0, -1});
  const double lowest = std::sqrt(kA * kA * (d.x * d.x + d.y * d.y) + kC * kC * d.z * d.z);
  const double z_rest = lowest - static_overlap;
  report("ellipsoid at rest: height of the centre", z_rest, s.position[0].z);
  report("ellipsoid at rest: overlap with the floor / (m g / k_n)", 1.0, (lowest - s.position[0].z) / static_overlap);
  report("ellipsoid at rest: |long axis . z| (expected 0)", 0.0, std::abs(axis.z));
  EXPECT_LT(std::abs(axis.z), 1e-3);
  EXPECT_LT(std::abs(s.position[0].z - z_rest), kRestOverlapTol * static_overlap);
  EXPECT_LT(norm(s.velocity[0]), 1e-4);
}

TEST(Ellipsoid, RockingOnTheFloorNeverGainsEnergy) {
  // Without a fluid the ellipsoid rocks on the floor (no rolling resistance);
  // the contact forces can only remove energy. Total mechanical energy
  // (kinetic + gravitational + elastic) sampled after the impacts must never
  // exceed its value at the first sample, beyond the O(dt²) wobble of the scheme.
  Scene sc;
  sc.law.friction = 0.5;
  sc.law.restitution = 0.5;
  sc.walls = {Wall::floor(0.0)};
  sc.threads = 1;
  Engine e(sc, {ellipsoid({0, 0, 0.012}, core::axis_angle({1, 0, 0}, 30.0 * kPi / 180.0))});
  auto energy = [&] {
    const auto d = e.diagnostics();
    return d.kinetic_energy + d.elastic_energy + grain_mass() * kG * e.grains().position[0].z;
  };
  e.step(static_cast<std::int64_t>(0.1 / e.dt()));
  const double e0 = energy();
  double emax = e0;
  for (int k = 0; k < 50; ++k) {
    e.step(static_cast<std::int64_t>(0.01 / e.dt()));
    emax = std::max(emax, energy());
  }
  report("rocking ellipsoid: max energy / energy at t = 0.1 s", 1.0, emax / e0);
  EXPECT_LT(emax / e0, 1.0 + 1e-3);
}

TEST(Ellipsoid, TipToTipCollisionHasTheSphereRestitution) {
  // Two ellipsoids with their long axes along x meet tip to tip: the normal
  // passes through both centres, so no torque acts and the contact is the
  // spheres' one-dimensional spring-dashpot with the same reduced mass.
  for (const double e_target : {0.5, 0.9}) {
    Scene sc = no_gravity(e_target, 0.5);
    sc.integration.dt_fraction = 1.0 / 100.0;
    const Quat along_x = core::axis_angle({0, 1, 0}, kPi / 2);
    const double v = 0.1;
    Engine e(sc, {ellipsoid({-kC - 1e-4, 0, 0}, along_x, {v, 0, 0}), ellipsoid({kC + 1e-4, 0, 0}, along_x, {-v, 0, 0})});
    e.step(static_cast<std::int64_t>(4e-3 / e.dt()));
    const auto& s = e.grains();
    const double e_measured = (s.velocity[1].x - s.velocity[0].x) / (2 * v);
    report("ellipsoid tip-to-tip restitution, e = " + std::to_string(e_target), e_target, e_measured);
    EXPECT_LT(rel_err(e_measured, e_target), 1e-3);
    EXPECT_LT(norm(s.angular_velocity[0]) + norm(s.angular_velocity[1]), 1e-9);
  }
}

TEST(Ellipsoid, ElasticOffCentreCollisionConservesEnergyAndMomenta) {
  // e = 1, no friction: the contact force is conservative, so kinetic energy
  // (translational + rotational) after the collision equals that before, to
  // the scheme's O(dt²); linear and angular momentum are conserved by the
  // equal-and-opposite forces and torques about the contact point.
  Scene sc = no_gravity(1.0, 0.0);
  sc.integration.dt_fraction = 1.0 / 100.0;
  const Quat qa = core::axis_angle(Vec3{1, 2, 0.5} * (1.0 / std::sqrt(5.25)), 0.7);
  const Quat qb = core::axis_angle({0, 0.6, 0.8}, 1.9);
  const double v = 0.2;
  Engine e(sc, {ellipsoid({-0.0052, 0.0011, 0.0004}, qa, {v, 0, 0}), ellipsoid({0.0052, -0.0011, 0.0}, qb, {-v, 0, 0})});
  auto energy = [&] { return e.diagnostics().kinetic_energy; };
  auto momenta = [&](Vec3& p, Vec3& L) {
    const auto& s = e.grains();
    p = {};
    L = {};
    for (std::size_t k = 0; k < s.size(); ++k) {
      p += s.mass[k] * s.velocity[k];
      const Vec3 I = s.principal_inertia[k];
      const Vec3 wb = core::rotate_inverse(s.orientation[k], s.angular_velocity[k]);
      L += cross(s.position[k], s.mass[k] * s.velocity[k]) +
           core::rotate(s.orientation[k], {I.x * wb.x, I.y * wb.y, I.z * wb.z});
    }
  };
  const double e0 = energy();
  Vec3 p0, L0;
  momenta(p0, L0);
  e.step(static_cast<std::int64_t>(0.1 / e.dt()));
  ASSERT_EQ(e.diagnostics().contacts, 0) << "the grains must have separated";
  const double spin = norm(e.grains().angular_velocity[0]) + norm(e.grains().angular_velocity[1]);
  ASSERT_GT(spin, 1.0) << "an off-centre hit must set the grains spinning";
  Vec3 p1, L1;
  momenta(p1, L1);
  report("ellipsoid elastic collision: kinetic energy after / before", 1.0, energy() / e0);
  EXPECT_LT(rel_err(energy(), e0), 1e-3);
  const double pscale = grain_mass() * v;
  EXPECT_LT(norm(p1 - p0), 1e-12 * pscale);
  EXPECT_LT(norm(L1 - L0), 1e-9 * pscale * kC);
}

TEST(Ellipsoid, SettlesInStokesFluidAtTheSpheroidTerminalVelocity) {
  // A spheroid falling with its axis vertical or horizontal keeps that
  // orientation (no torque by symmetry) and reaches U = (m - ρ_f V) g / R_t
  // with R_t the Oberbeck resistance along or across the axis. Expectation
  // from the resistance formulas; the engine supplies gravity, buoyancy, drag
  // and the integration.
  const double eta = 0.5, rho_f = 1000.0;
  const double v = core::volume(core::Superellipsoid{kA, kA, kC, 2.0});
  const core::SpheroidResistance r = core::spheroid_resistance(kA, kC, eta);
  struct Case {
    const char* name;
    Quat q;
    double resistance;
  };
  for (const Case& c : {Case{"axis vertical", Quat{}, r.translation_axial},
                        Case{"axis horizontal", core::axis_angle({1, 0, 0}, kPi / 2), r.translation_transverse}}) {
    Scene sc;
    sc.fluid.viscosity = eta;
    sc.fluid.density = rho_f;
    sc.threads = 1;
    Engine e(sc, {ellipsoid({0, 0, 0}, c.q)});
    // Relaxation time m / R_t is about 20 ms; 0.6 s is 30 of them (e^-30 ~ 1e-13).
    e.step(static_cast<std::int64_t>(0.6 / e.dt()));
    const double expected = (kDensity - rho_f) * v * kG / c.resistance;
    const double measured = -e.grains().velocity[0].z;
    report(std::string("spheroid terminal velocity, ") + c.name, expected, measured);
    EXPECT_LT(rel_err(measured, expected), 1e-6);
    EXPECT_LT(std::abs(e.grains().velocity[0].x) + std::abs(e.grains().velocity[0].y), 1e-12);
  }
}

TEST(Ellipsoid, ResultsDoNotDependOnTheThreadCount) {
  auto run = [](int threads) {
    Scene sc;
    sc.law.friction = 0.5;
    sc.walls = {Wall::floor(0.0)};
    sc.periodic.x = sc.periodic.y = true;
    sc.periodic.x_lo = sc.periodic.y_lo = -0.02;
    sc.periodic.x_hi = sc.periodic.y_hi = 0.02;
    sc.threads = threads;
    sc.parallel_min_grains = 1;  // run the parallel loops even for this small scene
    std::vector<GrainSpec> g;
    for (int k = 0; k < 48; ++k) {
      // 3 x 3 sites per layer across the 4 cm period: 13.3 mm apart, more than a bounding diameter.
      const double pitch = 0.04 / 3.0;
      const double x = -0.02 + pitch * (0.5 + k % 3), y = -0.02 + pitch * (0.5 + (k / 3) % 3), z = 0.006 + 0.0115 * (k / 9);
      const Vec3 axis = (k % 2) ? Vec3{0.6, 0.0, 0.8} : Vec3{0.0, 0.6, 0.8};
      g.push_back(ellipsoid({x, y, z}, core::axis_angle(axis, 0.3 * k)));
    }
    Engine e(sc, g);
    e.step(25000);  // ~0.1 s: the layers have landed on each other
    return e.checkpoint();
  };
  const auto a = run(1), b = run(2);
  ASSERT_EQ(a.grains.size(), b.grains.size());
  const std::size_t n = a.grains.size();
  EXPECT_EQ(std::memcmp(a.grains.position.data(), b.grains.position.data(), n * sizeof(Vec3)), 0);
  EXPECT_EQ(std::memcmp(a.grains.orientation.data(), b.grains.orientation.data(), n * sizeof(Quat)), 0);
  EXPECT_EQ(std::memcmp(a.grains.angular_velocity.data(), b.grains.angular_velocity.data(), n * sizeof(Vec3)), 0);
  EXPECT_EQ(a.pair_warm.size(), b.pair_warm.size());
  EXPECT_FALSE(a.pair_warm.empty()) << "the grains should be touching by now";
}

}  // namespace
}  // namespace jamlab::validation
