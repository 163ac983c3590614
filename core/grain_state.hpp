#pragma once
/// \file grain_state.hpp
/// Struct-of-arrays hot state of the grains. Storage index i is always in
/// ascending stable-id order (removal compacts without reordering), so loops
/// over i follow stable ids (determinism contract, rule 2).
#include <cstdint>
#include <vector>

#include "core/vec3.hpp"

namespace jamlab::core {

/// Stable grain identifier; never reused after removal.
using GrainId = std::uint64_t;

/// Per-grain arrays, all of length size(). Index i is a storage slot, `id[i]` its stable id.
struct GrainState {
  std::vector<GrainId> id;           ///< stable ids, strictly ascending
  std::vector<Vec3> position;        ///< centre x(t) [m]; wrapped into the box in periodic directions
  std::vector<Vec3> velocity;        ///< v(t) [m/s] at full steps
  std::vector<Vec3> angular_velocity;///< ω(t) [rad/s], lab frame
  std::vector<Quat> orientation;     ///< body-to-lab rotation; identity for spheres (not integrated)
  std::vector<Vec3> force;           ///< total force F(t) at x(t) [N]; part of the checkpoint
  std::vector<Vec3> torque;          ///< total torque τ(t) [N m]; part of the checkpoint
  std::vector<double> radius;        ///< sphere radius / bounding radius [m]
  std::vector<double> mass;          ///< [kg]
  std::vector<double> inertia;       ///< scalar moment of inertia (sphere: 2/5 m R²) [kg m²]
  std::vector<double> density;       ///< ρ_p [kg/m³]
  std::vector<std::int32_t> image_x; ///< periodic image count in x (unwrapped x = x + image_x L_x)
  std::vector<std::int32_t> image_y; ///< periodic image count in y

  /// Number of grains present.
  std::size_t size() const { return id.size(); }
  /// Remove storage slot i, keeping the order of the others.
  void erase(std::size_t i);
  /// Reserve capacity for n grains.
  void reserve(std::size_t n);
};

}  // namespace jamlab::core
