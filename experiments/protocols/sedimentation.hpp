#pragma once
/// \file sedimentation.hpp
/// Preparation protocol: seeded insertion of spheres above a container floor,
/// then settling under gravity until the stability certificate passes.
#include <atomic>
#include <cstdint>
#include <functional>
#include <vector>

#include "core/engine.hpp"
#include "core/scene.hpp"

namespace jamlab::experiments {

/// What to sediment and in what.
struct SedimentationSpec {
  std::int64_t grains = 500;        ///< number of spheres
  double radius = 0.005;            ///< sphere radius [m] (paper: diameter 1 cm); ignored for superellipsoids
  /// Superellipsoid semi-axes (a, b, c) [m]; all zero: spheres of `radius`.
  core::Vec3 semi_axes{0.0, 0.0, 0.0};
  double exponent = 2.0;            ///< superellipsoid exponent m (2: ellipsoid)
  double density = 2700.0;          ///< ρ_p [kg/m³]
  double container_radius = 0.04;   ///< cylinder radius [m]
  bool periodic_box = false;        ///< insert into a periodic box centred on the z axis instead
  double box_x = 0.1, box_y = 0.1;  ///< periodic box edges [m]
  double lattice_gap = 0.1;         ///< insertion lattice spacing = 2R (1 + gap)
  double jitter = 0.4;              ///< random offset per axis, as a fraction of the gap
  /// Staggered (FCC-like) layers: odd layers shifted by half a site and the
  /// layer pitch reduced to what keeps grains apart; false: simple cubic.
  bool staggered = false;
  double insert_z0 = 0.0;           ///< lowest insertion height above the floor [m] (0: one radius)
  std::uint64_t seed = 1;           ///< campaign seed (insertion jitter)
  double max_time = 4.0;            ///< settling time limit [s]
  double check_interval_time = 0.01;///< how often the certificate is evaluated [s]
  core::StabilityThresholds thresholds; ///< certificate thresholds
};

/// Outcome of a sedimentation.
struct SedimentationResult {
  core::StabilityCertificate certificate; ///< at the end
  std::int64_t steps = 0;                 ///< integration steps taken
  double simulated_time = 0;              ///< [s]
  bool settled = false;                   ///< certificate passed before max_time
  bool interrupted = false;               ///< stopped because `stop` was raised
};

/// Seeded insertion positions: a jittered simple cubic (or staggered) lattice
/// inside the cylinder (or the periodic box), filled bottom-up, spaced by the bounding
/// diameter; superellipsoids get uniformly random orientations (seeded). Throws
/// core::Error(InvalidScene) if the container cannot hold a single layer.
std::vector<core::GrainSpec> insertion_lattice(const SedimentationSpec& spec);

/// A cylinder-with-floor scene for the spec (law and fluid taken from `base`).
core::Scene cylinder_scene(const SedimentationSpec& spec, const core::Scene& base);

/// Settle until the certificate passes or max_time; `progress` (may be empty)
/// is called at every check with the engine; `stop` (may be null) abandons
/// the settling within kStopPollSteps steps.
SedimentationResult settle(core::Engine& engine, const SedimentationSpec& spec,
                           const std::function<void(const core::Engine&)>& progress = {},
                           const std::atomic<bool>* stop = nullptr);

}  // namespace jamlab::experiments
