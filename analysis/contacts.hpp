#pragma once
/// \file contacts.hpp
/// Contact numbers from an engine's force-bearing contacts.
#include <cstdint>
#include <vector>

#include "core/engine.hpp"

namespace jamlab::analysis {

/// Per-grain contact counts (storage order) and the mean contact number.
struct ContactNumbers {
  std::vector<std::int32_t> z;        ///< force-bearing contacts per grain, grain–grain plus grain–wall
  std::vector<std::int32_t> z_walls;  ///< of which grain–wall
  double mean_z = 0;                  ///< mean z over non-rattlers
  std::int64_t rattlers = 0;          ///< grains with z < rattler_below
};

/// Count contacts with overlap > 0. A grain with fewer than `rattler_below`
/// contacts is a rattler (2 for frictional grains: one contact cannot hold a
/// grain against gravity except a wall below it, and a grain with no contact
/// carries no load) and is left out of the mean.
ContactNumbers contact_numbers(const core::Engine& e, int rattler_below = 2);

}  // namespace jamlab::analysis
