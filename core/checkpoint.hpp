#pragma once
/// \file checkpoint.hpp
/// The full integrator state (determinism contract, rule 5): restoring it in a
/// fresh process continues exactly. Plain arrays, no file format (that is ledger/).
#include <cstdint>
#include <vector>

#include "core/grain_state.hpp"

namespace jamlab::core {

/// Tangential spring of one grain–grain contact, keyed by stable ids (id_a < id_b).
struct PairSpring {
  GrainId id_a = 0;   ///< smaller id
  GrainId id_b = 0;   ///< larger id
  Vec3 spring;        ///< accumulated tangential displacement ξ_t [m]
  bool operator==(const PairSpring&) const = default;
};

/// Tangential spring of one grain–wall contact.
struct WallSpring {
  GrainId id = 0;        ///< grain
  std::uint32_t wall = 0;///< index into Scene::walls
  Vec3 spring;           ///< ξ_t [m]
  bool operator==(const WallSpring&) const = default;
};

/// Narrow-phase warm start of one touching grain–grain contact with a
/// non-spherical member: the contact normal of the last evaluation. Part of
/// the state because the converged contact point depends (to tolerance) on it.
struct PairWarmStart {
  GrainId id_a = 0;   ///< smaller id
  GrainId id_b = 0;   ///< larger id
  Vec3 normal;        ///< unit normal from id_a to id_b
  bool operator==(const PairWarmStart&) const = default;
};

/// Narrow-phase warm start of one touching non-spherical grain–wall contact.
struct WallWarmStart {
  GrainId id = 0;        ///< grain
  std::uint32_t wall = 0;///< index into Scene::walls
  Vec3 normal;           ///< unit normal from the grain to the wall
  bool operator==(const WallWarmStart&) const = default;
};

/// Which states carry a restart list.
enum class ListPresence : std::uint8_t {
  Always,          ///< every state (possibly empty)
  WithWarmStarts,  ///< only states with warm starts (Checkpoint::has_warm_starts): sphere states store and hash no more
};

/// Checkpoint::activity of a frozen grain.
inline constexpr std::int32_t kFrozen = -1;

/// Everything needed to continue a run bit-for-bit.
struct Checkpoint {
  GrainState grains;                 ///< positions, velocities, forces (at the phase Verlet needs), ...
  std::vector<PairSpring> pair_springs; ///< non-zero grain–grain springs, sorted by (id_a, id_b)
  std::vector<WallSpring> wall_springs; ///< non-zero grain–wall springs, sorted by (id, wall)
  std::vector<PairWarmStart> pair_warm; ///< warm starts of touching shaped pairs, sorted by (id_a, id_b); empty for spheres
  std::vector<WallWarmStart> wall_warm; ///< warm starts of touching shaped grain–wall contacts, sorted by (id, wall)
  std::int64_t step = 0;             ///< integration steps taken
  double time = 0.0;                 ///< simulated time [s]
  double dt = 0.0;                   ///< the time step in use [s]
  /// The base step of an adaptive run whose dt has grown above it [s]; 0
  /// when dt is the base step (every state of a fixed-step run).
  double base_dt = 0.0;
  GrainId next_id = 0;               ///< next id to hand out (ids are never reused)
  /// The active set's per-grain state, in storage order (Integration::active_set):
  /// kFrozen for a frozen grain, else the rest checks it passed in a row.
  /// Empty when the run has no active set (those states keep their hashes).
  std::vector<std::int32_t> activity;
  /// With `activity`: each grain's position when its current run of rest
  /// checks began [m] (the rest check measures its drift from there).
  std::vector<Vec3> rest_anchor;
  /// With `activity`, in runs with non-spherical grains and
  /// ActiveSet::rest_rotation: each grain's orientation when its current run
  /// of rest checks began (the rest check bounds its turn since then).
  /// Empty otherwise (those states keep their hashes).
  std::vector<Quat> rest_orientation;
  /// True when the state has warm starts (some grain is non-spherical and touches).
  bool has_warm_starts() const { return !pair_warm.empty() || !wall_warm.empty(); }
  /// True when this state carries the lists of `presence`.
  bool carries(ListPresence presence) const { return presence == ListPresence::Always || has_warm_starts(); }
};

/// One contact list of the restart state (for_each_restart_list). Its
/// entries are keyed by a pair of ids (id_a, id_b) or by a grain and a wall
/// (id, wall), and carry one vector.
struct RestartList {
  const char* name;       ///< canonical name: the state hash's and the ledger's group name
  const char* vector;     ///< name of the entries' vector ("spring", "normal")
  const char* unit;       ///< its SI unit, or nullptr when dimensionless
  ListPresence presence;  ///< which states carry it
};

/// Visit the restart lists of `cp` (a Checkpoint, const or not) in canonical
/// order, f(const RestartList&, vector of entries&, pointer to the entries'
/// vector member): the one list of them, in the order the state hash reads them.
template <class State, class F>
void for_each_restart_list(State& cp, F&& f) {
  f(RestartList{"pair_springs", "spring", "m", ListPresence::Always}, cp.pair_springs, &PairSpring::spring);
  f(RestartList{"wall_springs", "spring", "m", ListPresence::Always}, cp.wall_springs, &WallSpring::spring);
  f(RestartList{"pair_warm", "normal", nullptr, ListPresence::WithWarmStarts}, cp.pair_warm, &PairWarmStart::normal);
  f(RestartList{"wall_warm", "normal", nullptr, ListPresence::WithWarmStarts}, cp.wall_warm, &WallWarmStart::normal);
}

/// True for the entry types keyed by two grains (id_a, id_b); the others are keyed by (id, wall).
template <class Entry>
constexpr bool kPairEntry = requires(const Entry& e) { e.id_a; };

}  // namespace jamlab::core
