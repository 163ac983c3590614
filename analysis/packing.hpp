#pragma once
/// \file packing.hpp
/// Packing-fraction estimators on a grain state.
#include <cstddef>
#include <vector>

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

/// Height of the free surface, found from the grains: the mean top (z + R)
/// of the highest `layer` grains, where `layer` is the number of grains that
/// fill one monolayer of the container's cross-section `area` at the packing
/// fraction of a random monolayer (0.5 of the area covered by discs). This
/// ignores the odd grain perched above the surface, which the highest top
/// would not.
double free_surface(const core::GrainState& s, double area);

/// The bulk measuring region of a cylinder of radius `rc` with a floor at
/// z = 0: `margin` [m] inside the wall, above the floor and below the free surface.
CylinderRegion bulk_cylinder(const core::GrainState& s, double rc, double margin);

/// Displacement x_now - x_then of every grain of `now` (storage order),
/// matched by id in `then` and unwrapped through the periodic image counts;
/// `lx`, `ly` are the periodic edges (0: none). Every grain of `now` must be
/// in `then` (a removal only takes grains away); throws std::invalid_argument otherwise.
std::vector<core::Vec3> displacements(const core::GrainState& then, const core::GrainState& now, double lx = 0,
                                      double ly = 0);

/// Mean |displacement| divided by the mean radius of `now`: the paper's D_avg / R.
double mean_displacement_over_radius(const std::vector<core::Vec3>& displacement, const core::GrainState& now);

}  // namespace jamlab::analysis
