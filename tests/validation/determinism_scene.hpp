#pragma once
/// \file determinism_scene.hpp
/// The 500-grain settling scene shared by the determinism test and the
/// determinism_probe executable (so both run exactly the same thing).
#include <cstdint>
#include <vector>

#include "core/engine.hpp"
#include "core/rng.hpp"
#include "experiments/protocols/sedimentation.hpp"

namespace jamlab::validation {

/// Grains of the determinism scene (the brief's 500).
inline constexpr std::int64_t kDeterminismGrains = 500;
/// Steps of the full run: 0.032 s of settling, by which the bottom layers
/// have landed (~230 lasting contacts, dozens of Verlet rebuilds). Kept short:
/// the 2-thread runs pay an OpenMP barrier per loop, slow on a loaded machine.
inline constexpr std::int64_t kDeterminismSteps = 6000;
/// Step at which the interrupted run checkpoints and restarts (mid-settling,
/// with springs loaded).
inline constexpr std::int64_t kDeterminismSplit = 2222;
/// Cylinder radius [m]: sixteen diameters, ~160 grains per lattice layer, so
/// the 500 grains start in four layers and the lower ones land within the run.
inline constexpr double kDeterminismContainer = 0.08;
/// Campaign seed of the scene.
inline constexpr std::uint64_t kDeterminismSeed = 20260101;
/// Amplitude of the random initial velocity per axis [m/s] and spin [rad/s]:
/// makes grains collide (and springs load) from the first steps instead of
/// falling as a rigid lattice.
inline constexpr double kKickSpeed = 0.3;
inline constexpr double kKickSpin = 50.0;

/// The insertion spec: 500 default spheres in a wide cylinder, a tight
/// lattice so contacts start early.
inline experiments::SedimentationSpec determinism_spec() {
  experiments::SedimentationSpec spec;
  spec.grains = kDeterminismGrains;
  spec.container_radius = kDeterminismContainer;
  spec.lattice_gap = 0.05;
  spec.seed = kDeterminismSeed;
  return spec;
}

/// The scene, with the given thread count.
inline core::Scene determinism_scene(int threads) {
  core::Scene base;
  base.threads = threads;
  return experiments::cylinder_scene(determinism_spec(), base);
}

/// The grains: the seeded lattice plus seeded random velocities and spins
/// (counter-based Philox, purpose Perturbation; no std distributions).
inline std::vector<core::GrainSpec> determinism_grains() {
  std::vector<core::GrainSpec> g = experiments::insertion_lattice(determinism_spec());
  const core::CounterRng rng(kDeterminismSeed, core::RngPurpose::Perturbation);
  auto unit = [](std::uint64_t w) { return 2.0 * core::CounterRng::to_unit(w) - 1.0; };
  for (std::size_t k = 0; k < g.size(); ++k) {
    const auto a = rng.words(0, k, 0);
    const auto b = rng.words(0, k, 1);
    g[k].velocity = {kKickSpeed * unit(a.w[0]), kKickSpeed * unit(a.w[1]),
                     kKickSpeed * unit(a.w[2])};
    g[k].angular_velocity = {kKickSpin * unit(b.w[0]), kKickSpin * unit(b.w[1]),
                             kKickSpin * unit(b.w[2])};
  }
  return g;
}

}  // namespace jamlab::validation
