#pragma once
/// \file validation_support.hpp
/// Shared constants and helpers of the physics validation suite.
///
/// Every validation test compares a number measured on the engine with an
/// analytic expectation derived in the test itself (never with a stored engine
/// output). The helpers here only build scenes and report measurements.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "core/engine.hpp"
#include "core/scene.hpp"

namespace jamlab::validation {

using core::ContactLaw;
using core::ContactTimes;
using core::Engine;
using core::GrainSpec;
using core::Scene;
using core::Vec3;
using core::Wall;

/// π to double precision.
inline constexpr double kPi = 3.14159265358979323846;
/// Standard gravity used by the scenes [m/s²].
inline constexpr double kG = 9.81;
/// Sphere radius of the paper's grains (diameter 1 cm) [m].
inline constexpr double kRadius = 0.005;
/// Glass-bead density of the paper [kg/m³].
inline constexpr double kDensity = 2700.0;
/// The paper's normal stiffness [N/m].
inline constexpr double kStiffness = 1.0e5;

/// Mass of a solid sphere [kg].
inline double sphere_mass(double radius = kRadius, double density = kDensity) {
  return density * 4.0 / 3.0 * kPi * radius * radius * radius;
}

/// Moment of inertia of a solid sphere, 2/5 m R² [kg m²].
inline double sphere_inertia(double radius = kRadius, double density = kDensity) {
  return 0.4 * sphere_mass(radius, density) * radius * radius;
}

/// Relative error |measured - expected| / |expected|.
inline double rel_err(double measured, double expected) {
  return std::abs(measured - expected) / std::abs(expected);
}

/// Print one measurement as a greppable line and attach it to the gtest XML
/// record, so the suite's numbers can be tabulated from any CI log.
inline void report(const std::string& name, double expected, double measured) {
  std::printf("[measure] %-58s expected %.9g measured %.9g rel_err %.3e\n", name.c_str(),
              expected, measured, rel_err(measured, expected));
  std::fflush(stdout);
  ::testing::Test::RecordProperty(name + ".expected", std::to_string(expected));
  ::testing::Test::RecordProperty(name + ".measured", std::to_string(measured));
}

/// A scene without gravity, with one contact law, run on one thread (the
/// validation scenes hold one or two grains; more threads only add overhead).
inline Scene zero_gravity_scene(double restitution, double friction) {
  Scene sc;
  sc.gravity = {0, 0, 0};
  sc.law.kn = kStiffness;
  sc.law.restitution = restitution;
  sc.law.friction = friction;
  sc.threads = 1;
  return sc;
}

/// Normal velocity of a grain against the floor (positive = away from it).
inline double floor_normal_velocity(const Engine& en, std::size_t i = 0) {
  return en.grains().velocity[i].z;
}

/// Geometric overlap of grain i with the floor z = 0 (negative when apart) [m].
inline double floor_overlap(const Engine& en, std::size_t i = 0) {
  return en.grains().radius[i] - en.grains().position[i].z;
}

/// Geometric overlap of grains a and b (negative when apart) [m].
inline double pair_overlap(const Engine& en, std::size_t a = 0, std::size_t b = 1) {
  const auto& g = en.grains();
  return g.radius[a] + g.radius[b] - core::norm(g.position[b] - g.position[a]);
}

/// Step until a contact (overlap() > 0) has begun and ended, then two more
/// steps of free flight; returns false when max_steps pass first.
inline bool run_through_contact(Engine& en, const std::function<double()>& overlap,
                                int max_steps) {
  bool touched = false;
  for (int s = 0; s < max_steps; ++s) {
    en.step(1);
    const double d = overlap();
    if (d > 0.0) touched = true;
    if (touched && d <= 0.0) {
      en.step(2);
      return true;
    }
  }
  return false;
}

/// ζ from e, written out here (independently of core::damping_ratio):
/// ζ = -ln e / sqrt(π² + ln² e), 0 for e = 1.
inline double zeta_of(double e) {
  if (e >= 1.0) return 0.0;
  const double l = std::log(e);
  return -l / std::sqrt(kPi * kPi + l * l);
}

/// Analytic contact time π / sqrt(k/m* - (C_n/2m*)²), C_n = 2ζ sqrt(m* k).
inline double analytic_contact_time(double e, double mstar, double k = kStiffness) {
  const double zeta = zeta_of(e);
  const double w0 = std::sqrt(k / mstar);
  const double cn = 2.0 * zeta * std::sqrt(mstar * k);
  const double h = cn / (2.0 * mstar);
  return kPi / std::sqrt(w0 * w0 - h * h);
}

}  // namespace jamlab::validation
