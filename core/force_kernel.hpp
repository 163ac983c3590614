#pragma once
/// \file force_kernel.hpp
/// Neighbour list, contact history and force evaluation for spheres
/// (internal to core; `Engine` is the public face).
#include <cstdint>
#include <vector>

#include "core/contact_law.hpp"
#include "core/grain_state.hpp"
#include "core/scene.hpp"

namespace jamlab::core {

/// Bits of a contact's flag byte.
enum ContactFlag : std::uint8_t { kTouching = 1, kSliding = 2 };

/// Verlet neighbour list of grain pairs (i < j, storage indices, sorted by (i, j))
/// with per-pair contact history and outputs, plus a per-grain index (CSR) of
/// its pairs in ascending pair order for the deterministic per-grain sum.
struct PairList {
  std::vector<std::uint32_t> i, j;   ///< pair members, storage indices
  std::vector<Vec3> spring;          ///< ξ_t per pair
  std::vector<Vec3> force;           ///< force on i from j
  std::vector<Vec3> torque_i, torque_j; ///< torques on i and on j
  std::vector<double> overlap;       ///< δ (0 when not touching)
  std::vector<std::uint8_t> flags;   ///< ContactFlag bits
  std::vector<std::uint32_t> grain_start; ///< CSR offsets, size n+1
  std::vector<std::uint32_t> grain_entry; ///< pair index << 1 | (grain is j)
  std::vector<Vec3> reference;       ///< positions at the last build
  std::size_t size() const { return i.size(); }
};

/// Per (wall, grain) contact history and outputs, laid out [wall][grain].
struct WallContacts {
  std::size_t n = 0;                 ///< grains per wall row
  std::vector<Vec3> spring;          ///< ξ_t
  std::vector<Vec3> force;           ///< force on the grain
  std::vector<double> overlap;       ///< δ
  std::vector<Vec3> normal;          ///< unit normal from grain to wall
  std::vector<std::uint8_t> flags;   ///< ContactFlag bits
};

/// Evaluates all forces of a scene on a GrainState.
class ForceKernel {
 public:
  /// Prepare for a scene; `skin` is the Verlet skin [m].
  ForceKernel(const Scene& scene, double skin);

  /// Rebuild the list if any grain moved more than skin/2 since the last build
  /// (or always when `force`); carries springs of surviving pairs.
  void update_neighbours(const GrainState& s, bool force);
  /// Compute F and τ on every grain into s.force / s.torque.
  /// v_eval/w_eval: velocities at the evaluation time; s.velocity / s.angular_velocity
  /// hold the half-step velocities used for spring increments. When `update` is
  /// false, springs are left untouched (a pure evaluation, no time passes).
  void compute(GrainState& s, const std::vector<Vec3>& v_eval, const std::vector<Vec3>& w_eval,
               double dt, bool update);

  /// Drop grain slot r from all contact data (indices above r shift down by one).
  void erase_grain(std::size_t r, std::size_t n_before);
  /// Append an empty slot for a new grain at the end.
  void append_grain(std::size_t n_before);

  /// Largest δ / min(R_i, R_j) seen in the last compute().
  double max_overlap_fraction() const { return max_overlap_fraction_; }
  /// Storage index pair with the largest overlap fraction in the last compute().
  std::uint32_t worst_grain() const { return worst_grain_; }
  /// Verlet rebuilds so far.
  std::int64_t builds() const { return builds_; }

  PairList pairs;        ///< grain–grain list and history
  WallContacts walls;    ///< grain–wall history

 private:
  void build(const GrainState& s);
  Vec3 min_image(Vec3 d) const;

  Scene scene_;
  LawConstants law_;
  double skin_;
  double lx_ = 0, ly_ = 0;
  std::int64_t builds_ = 0;
  double max_overlap_fraction_ = 0;
  std::uint32_t worst_grain_ = 0;
  // Scratch, reused between builds (no allocation in steady state).
  std::vector<std::uint32_t> cell_start_, cell_items_, cell_of_;
  std::vector<std::vector<std::uint32_t>> thread_i_, thread_j_;
};

/// Law constants from a ContactLaw.
LawConstants make_law_constants(const ContactLaw& law);

}  // namespace jamlab::core
