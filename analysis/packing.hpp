#pragma once
/// \file packing.hpp
/// Packing-fraction estimators on a grain state.
#include <cstddef>

#include "core/grain_state.hpp"

namespace jamlab::analysis {

/// A vertical cylindrical measuring region.
struct CylinderRegion {
  double cx = 0, cy = 0;   ///< axis position [m]
  double radius = 0;       ///< [m]
  double z_lo = 0, z_hi = 0; ///< vertical extent [m]
  /// Volume π r² (z_hi - z_lo).
  double volume() const;
};

/// Result of a packing-fraction estimate.
struct PackingFraction {
  double phi = 0;          ///< packing fraction
  std::size_t grains = 0;  ///< grains counted
};

/// Centre-count estimator: (Σ grain volumes with centre inside) / region volume.
/// Unbiased for a region much larger than a grain in a homogeneous packing;
/// its boundary error scales as (grain size / region size). Used by the
/// LAMMPS side-by-side benchmark, where both codes get the same estimator.
PackingFraction centre_count_fraction(const core::GrainState& s, const CylinderRegion& r);

/// Top of the packing: the highest z + R over all grains (0 for none).
double packing_top(const core::GrainState& s);

}  // namespace jamlab::analysis
