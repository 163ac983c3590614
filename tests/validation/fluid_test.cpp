/// \file fluid_test.cpp
/// Quiescent Stokes fluid: settling, buoyancy and rotational drag of a single
/// sphere far from walls.
///
/// With buoyancy (1 - ρ_f/ρ_p) m g and drag -6πηR v, the sphere started from
/// rest obeys m v' = (ρ_p - ρ_f) V g - 6πηR v: v(t) = v_∞ (1 - e^{-t/τ}) with
/// v_∞ = 2/9 (ρ_p - ρ_f) g R² / η and τ = m / (6πηR) (no added mass or Basset
/// force in the model). A spinning sphere obeys I ω' = -8πηR³ ω:
/// ω(t) = ω₀ e^{-t/τ_r}, τ_r = I / (8πηR³).
#include <gtest/gtest.h>

#include <cmath>

#include "tests/validation/validation_support.hpp"

namespace jamlab::validation {
namespace {

/// Fluid viscosity [Pa s] (a glycerol-like oil).
constexpr double kViscosity = 1.0;
/// Fluid density [kg/m³] (the paper's 1000).
constexpr double kFluidDensity = 1000.0;
/// Steps per relaxation time. (τ/100 would exceed the contact stability
/// limit the engine enforces for the settling sphere.)
constexpr double kStepsPerTau = 200.0;
/// Stokes times simulated before reading the terminal velocity: the transient
/// e^{-30} = 1e-13 is gone; the terminal state is a fixed point of the
/// scheme (the drag on a constant velocity balances exactly).
constexpr double kSettlingTaus = 30.0;
/// Terminal velocity tolerance (relative): the fixed point is exact, what is
/// left is the transient e^{-30} and round-off.
constexpr double kTerminalTol = 1.0e-9;
/// Buoyancy-only acceleration tolerance (relative): a constant force is
/// integrated exactly by velocity Verlet, up to round-off.
constexpr double kBuoyancyTol = 1.0e-9;
/// Tolerances of the decaying parts, in units of the scheme's own error
/// (scheme_decay_error below): "a few times" it, and the measured error must
/// also be at least this fraction of it (the error is the scheme's, not a
/// different one that happens to be small).
constexpr double kSchemeErrorsAllowed = 3.0;
constexpr double kSchemeErrorsAtLeast = 0.5;
/// The measured error is the predicted one to this fraction of it (measured
/// 2026-12-20: within 0.3 % at v(τ) and at 1, 2, 3 τ_r).
constexpr double kSchemeErrorMatch = 0.02;

/// The engine's drag step for a velocity obeying v' = -v/τ (velocity Verlet,
/// drag evaluated on the predicted velocity v + a dt): with u = dt/τ and the
/// state (v, b = a τ) of the last force evaluation,
///   v_half = v + (u/2) b,   b_new = -(v_half + (u/2) b) = -v - u b,
///   v_new = v_half + (u/2) b_new = (1 - u/2) v + (u/2)(1 - u) b,
/// a linear map with trace 1 - 3u/2 and determinant -u/2. Its dominant
/// eigenvalue λ = (1 - 3u/2 + sqrt(1 - u + 9u²/4)) / 2
///            = 1 - u + u²/2 + u³/4 + O(u⁴)
/// against the exact e^{-u} = 1 - u + u²/2 - u³/6: each step decays too
/// little by 5u³/12 (the other eigenvalue, about -u/2, dies within a few
/// steps). After n steps the decaying part is therefore too large by the
/// factor (λ e^u)^n, relative error ≈ (5/12) u² t/τ: 3.1e-5 at t = 3τ with
/// u = 1/200. Returned: (λ e^u)^n - 1, the expected relative error.
double scheme_decay_error(double u, double n) {
  const double lambda = 0.5 * (1.0 - 1.5 * u + std::sqrt(1.0 - u + 2.25 * u * u));
  return std::pow(lambda * std::exp(u), n) - 1.0;
}

/// A scene with the fluid and no walls (contacts cannot occur).
Scene fluid_scene(double viscosity, double fluid_density, const Vec3& gravity) {
  Scene sc;
  sc.gravity = gravity;
  sc.fluid.viscosity = viscosity;
  sc.fluid.density = fluid_density;
  sc.threads = 1;
  return sc;
}

/// Settling from rest reaches the Stokes terminal velocity.
TEST(StokesFluid, TerminalVelocity) {
  const double m = sphere_mass();
  const double tau = m / (6.0 * kPi * kViscosity * kRadius);
  const double v_inf =
      2.0 / 9.0 * (kDensity - kFluidDensity) * kG * kRadius * kRadius / kViscosity;
  Scene sc = fluid_scene(kViscosity, kFluidDensity, {0, 0, -kG});
  sc.integration.dt = tau / kStepsPerTau;
  GrainSpec g;
  g.position = {0, 0, 1.0};
  Engine en(sc, {g});
  en.step(static_cast<std::int64_t>(kSettlingTaus * kStepsPerTau));
  const double v = -en.grains().velocity[0].z;
  report("Stokes terminal velocity [m/s]", v_inf, v);
  EXPECT_LT(rel_err(v, v_inf), kTerminalTol);
  // The transient too: v(τ) = v_∞ (1 - 1/e), read in a fresh run. The
  // decaying part v_∞ - v is too large by the scheme's factor, so v(τ) is
  // too small by (1/e)/(1 - 1/e) times the relative error of the decay.
  Engine en2(sc, {g});
  en2.step(static_cast<std::int64_t>(kStepsPerTau));
  const double v_tau = -en2.grains().velocity[0].z;
  const double v_tau_exact = v_inf * (1.0 - std::exp(-1.0));
  const double scheme = std::exp(-1.0) / (1.0 - std::exp(-1.0)) * scheme_decay_error(1.0 / kStepsPerTau, kStepsPerTau);
  report("Stokes v(tau) [m/s]", v_tau_exact, v_tau);
  std::printf("[measure] Stokes v(tau): scheme error expected %.3e measured %.3e\n", scheme,
              rel_err(v_tau, v_tau_exact));
  EXPECT_LT(rel_err(v_tau, v_tau_exact), kSchemeErrorsAllowed * scheme);
  EXPECT_GT(rel_err(v_tau, v_tau_exact), kSchemeErrorsAtLeast * scheme);
  EXPECT_NEAR(rel_err(v_tau, v_tau_exact), scheme, kSchemeErrorMatch * scheme);
  EXPECT_LT(v_tau, v_tau_exact) << "the scheme decays too little: v(tau) must fall short";
}

/// Buoyancy alone (no viscosity): constant acceleration (1 - ρ_f/ρ_p) g.
TEST(StokesFluid, BuoyancyAcceleration) {
  constexpr std::int64_t kSteps = 1000;
  Scene sc = fluid_scene(0.0, kFluidDensity, {0, 0, -kG});
  Engine en(sc, {GrainSpec{}});
  en.step(kSteps);
  const double a = en.grains().velocity[0].z / en.time();
  const double expected = -(1.0 - kFluidDensity / kDensity) * kG;
  report("buoyancy acceleration [m/s^2]", expected, a);
  EXPECT_LT(rel_err(a, expected), kBuoyancyTol);
  // Position too: z = ½ a t² exactly for a constant force.
  const double z = en.grains().position[0].z;
  report("buoyancy displacement [m]", 0.5 * expected * en.time() * en.time(), z);
  EXPECT_LT(rel_err(z, 0.5 * expected * en.time() * en.time()), kBuoyancyTol);
}

/// Rotational Stokes drag: exponential decay of the spin with τ_r = I/(8πηR³).
TEST(StokesFluid, SpinDecay) {
  constexpr double kOmega0 = 50.0;     // [rad/s]
  constexpr double kDecayTimes = 3.0;  // read at 1, 2, 3 τ_r
  const double tau_r = sphere_inertia() / (8.0 * kPi * kViscosity * kRadius * kRadius * kRadius);
  Scene sc = fluid_scene(kViscosity, 0.0, {0, 0, 0});
  sc.integration.dt = tau_r / kStepsPerTau;
  GrainSpec g;
  g.angular_velocity = {0, 0, kOmega0};
  Engine en(sc, {g});
  for (int k = 1; k <= static_cast<int>(kDecayTimes); ++k) {
    en.step(static_cast<std::int64_t>(kStepsPerTau));
    const double w = en.grains().angular_velocity[0].z;
    const double expected = kOmega0 * std::exp(-static_cast<double>(k));
    const double scheme = scheme_decay_error(1.0 / kStepsPerTau, k * kStepsPerTau);
    report("spin decay omega(" + std::to_string(k) + " tau_r) [rad/s]", expected, w);
    std::printf("[measure] spin decay at %d tau_r: scheme error expected %.3e measured %.3e\n", k, scheme,
                rel_err(w, expected));
    EXPECT_LT(rel_err(w, expected), kSchemeErrorsAllowed * scheme);
    EXPECT_GT(rel_err(w, expected), kSchemeErrorsAtLeast * scheme);
    EXPECT_NEAR(rel_err(w, expected), scheme, kSchemeErrorMatch * scheme);
    EXPECT_GT(w, expected) << "the scheme decays too little";
    // Measured decay time from the log of the ratio: t / ln(ω₀/ω); its
    // relative error is that of ω over ln(ω₀/ω) = k.
    const double tau_measured = en.time() / std::log(kOmega0 / w);
    report("spin decay time tau_r [s] at " + std::to_string(k) + " tau_r", tau_r, tau_measured);
    EXPECT_LT(rel_err(tau_measured, tau_r), kSchemeErrorsAllowed * scheme / k);
  }
}

}  // namespace
}  // namespace jamlab::validation
