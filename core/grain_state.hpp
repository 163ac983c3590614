#pragma once
/// \file grain_state.hpp
/// Struct-of-arrays hot state of the grains, and its schema. Storage index i
/// is always in ascending stable-id order (removal compacts without
/// reordering), so loops over i follow stable ids (determinism contract, rule 2).
///
/// Adding a per-grain field: declare it in GrainState and give it its line in
/// for_each_grain_array. Erase, reserve, the engine's push, the ledger's
/// writer, reader and validation and the state hash all loop over that list
/// (the hash and the file in its order); the new field starts at zero for a
/// new grain unless push_grain (engine.cpp) sets it.
#include <cstdint>
#include <type_traits>
#include <vector>

#include "core/vec3.hpp"

namespace jamlab::core {

/// Stable grain identifier; never reused after removal.
using GrainId = std::uint64_t;

/// Which states carry a per-grain array.
enum class Presence : std::uint8_t {
  Always,      ///< every state
  WithShapes,  ///< only states with shape arrays (GrainState::has_shapes): a sphere state stores and hashes no more
};

/// One per-grain array of the schema (for_each_grain_array). Its width and
/// element type are those of the vector's element (double, Vec3, Quat, ...).
struct GrainField {
  const char* name;   ///< canonical name: the state hash's and the ledger's default element name
  const char* unit;   ///< SI unit in H5MD notation ("m s-1"), or nullptr when dimensionless
  Presence presence;  ///< which states carry it
};

/// Numbers per grain of an element type (Vec3: 3, Quat: 4, a scalar: 1).
template <class T>
constexpr int element_width() {
  if constexpr (std::is_same_v<T, Vec3>) return 3;
  else if constexpr (std::is_same_v<T, Quat>) return 4;
  else return 1;
}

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

  // Shapes. Either all three are empty (every grain a sphere: a sphere scene
  // stores and hashes nothing more than before) or all have size().
  std::vector<Vec3> semi_axes;         ///< superellipsoid semi-axes (a, b, c) along body x, y, z [m]; sphere (R, R, R)
  std::vector<double> exponent;        ///< superellipsoid exponent m >= 2; sphere 2
  std::vector<Vec3> principal_inertia; ///< principal moments along body x, y, z [kg m²]; sphere (I, I, I)

  /// Number of grains present.
  std::size_t size() const { return id.size(); }
  /// True when the shape arrays are filled (some grain may be non-spherical).
  bool has_shapes() const { return !exponent.empty(); }
  /// True when grain k is a sphere (no shape arrays, or a = b = c = R and m = 2).
  bool spherical(std::size_t k) const {
    if (!has_shapes()) return true;
    const Vec3& s = semi_axes[k];
    return exponent[k] == 2.0 && s.x == radius[k] && s.y == radius[k] && s.z == radius[k];
  }
  /// Fill the shape arrays with sphere values for every grain (before a first non-sphere is added).
  void fill_sphere_shapes();
  /// Remove storage slot i, keeping the order of the others.
  void erase(std::size_t i);
  /// Reserve capacity for n grains (the arrays every state carries).
  void reserve(std::size_t n);
  /// True when this state carries the arrays of `presence`.
  bool carries(Presence presence) const { return presence == Presence::Always || has_shapes(); }
};

/// Visit every per-grain array of `s` (a GrainState, const or not) in
/// canonical order, f(const GrainField&, vector&): the one list of the
/// arrays, in the order the state hash reads them.
template <class State, class F>
void for_each_grain_array(State& s, F&& f) {
  f(GrainField{"id", nullptr, Presence::Always}, s.id);
  f(GrainField{"position", "m", Presence::Always}, s.position);
  f(GrainField{"velocity", "m s-1", Presence::Always}, s.velocity);
  f(GrainField{"angular_velocity", "rad s-1", Presence::Always}, s.angular_velocity);
  f(GrainField{"orientation", nullptr, Presence::Always}, s.orientation);
  f(GrainField{"force", "N", Presence::Always}, s.force);
  f(GrainField{"torque", "N m", Presence::Always}, s.torque);
  f(GrainField{"radius", "m", Presence::Always}, s.radius);
  f(GrainField{"mass", "kg", Presence::Always}, s.mass);
  f(GrainField{"inertia", "kg m2", Presence::Always}, s.inertia);
  f(GrainField{"density", "kg m-3", Presence::Always}, s.density);
  f(GrainField{"image_x", nullptr, Presence::Always}, s.image_x);
  f(GrainField{"image_y", nullptr, Presence::Always}, s.image_y);
  f(GrainField{"semi_axes", "m", Presence::WithShapes}, s.semi_axes);
  f(GrainField{"exponent", nullptr, Presence::WithShapes}, s.exponent);
  f(GrainField{"principal_inertia", "kg m2", Presence::WithShapes}, s.principal_inertia);
}

}  // namespace jamlab::core
