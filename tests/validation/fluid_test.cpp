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
/// Steps per relaxation time. Velocity Verlet with the drag on the predicted
/// velocity reproduces e^{-h/τ} to (h/τ)³/6 per step: 2e-8 per step at
/// h = τ/200, 1.3e-5 relative after 3 τ. (τ/100 would exceed the contact
/// stability limit the engine enforces for the settling sphere.)
constexpr double kStepsPerTau = 200.0;
/// Stokes times simulated before reading the terminal velocity: the transient
/// e^{-30} = 1e-13 is gone; the terminal state is a fixed point of the
/// scheme (the drag on a constant velocity balances exactly).
constexpr double kSettlingTaus = 30.0;
/// Terminal velocity tolerance of the brief (relative).
constexpr double kTerminalTol = 5.0e-3;
/// Buoyancy-only acceleration tolerance (relative): a constant force is
/// integrated exactly by velocity Verlet, up to round-off.
constexpr double kBuoyancyTol = 1.0e-9;
/// Rotational decay-time tolerance of the brief (relative).
constexpr double kDecayTol = 5.0e-3;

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
  // The transient too: v(τ) = v_∞ (1 - 1/e), read in a fresh run.
  Engine en2(sc, {g});
  en2.step(static_cast<std::int64_t>(kStepsPerTau));
  const double v_tau = -en2.grains().velocity[0].z;
  report("Stokes v(tau) [m/s]", v_inf * (1.0 - std::exp(-1.0)), v_tau);
  EXPECT_LT(rel_err(v_tau, v_inf * (1.0 - std::exp(-1.0))), kTerminalTol);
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
    report("spin decay omega(" + std::to_string(k) + " tau_r) [rad/s]", expected, w);
    EXPECT_LT(rel_err(w, expected), kDecayTol);
    // Measured decay time from the log of the ratio: t / ln(ω₀/ω).
    const double tau_measured = en.time() / std::log(kOmega0 / w);
    report("spin decay time tau_r [s] at " + std::to_string(k) + " tau_r", tau_r, tau_measured);
    EXPECT_LT(rel_err(tau_measured, tau_r), kDecayTol);
  }
}

}  // namespace
}  // namespace jamlab::validation
