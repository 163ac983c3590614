#pragma once
/// \file packing.hpp
/// Packing-fraction estimators on a grain state: the container and bulk
/// region derived from a scene, the centre-count estimator, and the exact
/// estimator that clips every sphere by the region (docs/analysis.md §1).
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "core/grain_state.hpp"
#include "core/scene.hpp"

namespace jamlab::analysis {

/// A vertical cylindrical measuring region.
struct CylinderRegion {
  double cx = 0, cy = 0;   ///< axis position [m]
  double radius = 0;       ///< [m]
  double z_lo = 0, z_hi = 0; ///< vertical extent [m]
  /// Volume π r² (z_hi - z_lo).
  double volume() const;
};

/// An axis-aligned box measuring region.
struct BoxRegion {
  double x_lo = 0, x_hi = 0;  ///< [m]
  double y_lo = 0, y_hi = 0;  ///< [m]
  double z_lo = 0, z_hi = 0;  ///< [m]
  /// Volume (x_hi - x_lo)(y_hi - y_lo)(z_hi - z_lo), 0 when empty.
  double volume() const;
};

/// The container of a scene, as the measures need it: a vertical cylinder or
/// an axis-aligned box (periodic and/or walled in x and y), both with a floor.
struct Container {
  /// Which kind of cross-section.
  enum class Kind { Cylinder, Box };
  Kind kind = Kind::Cylinder;  ///< cross-section kind
  double cx = 0, cy = 0, radius = 0;  ///< cylinder axis and radius [m] (Kind::Cylinder)
  double x_lo = 0, x_hi = 0, y_lo = 0, y_hi = 0;  ///< box cross-section [m] (Kind::Box)
  bool periodic_x = false, periodic_y = false;    ///< periodic box directions (Kind::Box)
  double floor_z = 0;  ///< height of the floor [m]
  /// Cross-section area: π r² or (x_hi - x_lo)(y_hi - y_lo).
  double area() const;
  /// Periodic edge in x, 0 when not periodic.
  double lx() const { return periodic_x ? x_hi - x_lo : 0.0; }
  /// Periodic edge in y, 0 when not periodic.
  double ly() const { return periodic_y ? y_hi - y_lo : 0.0; }
};

/// The container of `scene`: a Wall::Cylinder wall gives a cylinder; else a
/// box whose x (y) extent is the periodic extent or the two plane walls with
/// normals ±x (±y). The floor is the plane wall with normal +z (z = 0 when
/// there is none). Throws std::invalid_argument when the cross-section is unbounded.
Container container_of(const core::Scene& scene);

/// The bulk measuring region: a cylinder or a box `margin` [m] inside the side
/// walls (not inside periodic directions: there are no walls there), above
/// the floor and below the free surface.
struct BulkRegion {
  bool cylinder = true;   ///< which of the two is in use
  CylinderRegion cyl;     ///< when `cylinder`
  BoxRegion box;          ///< when !`cylinder`
  double lx = 0, ly = 0;  ///< periodic edges of the container (0: none); images count in volume estimates
  /// Region volume [m³].
  double volume() const;
  /// Whether a centre lies in the region (half-open in z: z_lo <= z < z_hi;
  /// strict inside the cylinder radius; box x/y half-open [lo, hi)).
  bool contains(const core::Vec3& p) const;
};

/// Bulk region of state `s` in container `c`: `margin` [m] from side walls,
/// floor and the free surface (free_surface() with the container's area).
BulkRegion bulk_region(const core::GrainState& s, const Container& c, double margin);

/// Result of a packing-fraction estimate.
struct PackingFraction {
  double phi = 0;          ///< packing fraction
  std::size_t grains = 0;  ///< grains counted (centre-count) or grains with a non-zero share (exact)
};

/// Centre-count estimator: (Σ grain volumes with centre inside) / region volume.
/// Unbiased for a region much larger than a grain in a homogeneous packing;
/// its boundary error scales as (grain size / region size). Used by the
/// LAMMPS side-by-side benchmark, where both codes get the same estimator.
PackingFraction centre_count_fraction(const core::GrainState& s, const CylinderRegion& r);
/// Centre-count estimator on a bulk region (cylinder or box).
PackingFraction centre_count_fraction(const core::GrainState& s, const BulkRegion& r);

/// Exact estimator for spheres: (Σ_i |B_i ∩ region|) / |region|, where each
/// sphere is clipped by the region and, in periodic directions, all its
/// periodic images are clipped too. The campaign records this one.
PackingFraction exact_fraction(const core::GrainState& s, const BulkRegion& r);

/// Volume of the sphere (centre c, radius R) inside the cylinder region.
/// 1-D Gauss–Legendre quadrature over z of the closed-form disc–disc
/// intersection area, split where the integrand has kinks and with a
/// smoothstep substitution that removes the square-root end behaviour;
/// relative error below 1e-12 (tests/analysis/packing_test.cpp).
double sphere_in_cylinder(const core::Vec3& c, double R, const CylinderRegion& r);
/// Volume of the sphere inside the box (no periodic images): the same
/// quadrature with the closed-form disc–rectangle area.
double sphere_in_box(const core::Vec3& c, double R, const BoxRegion& b);
/// Volume of the sphere inside the bulk region, summing periodic images in x/y.
double sphere_in_region(const core::Vec3& c, double R, const BulkRegion& r);

/// Area of the disc (centre (x, y), radius rho) inside the circle (cx, cy, rc); closed form.
double disc_in_disc_area(double x, double y, double rho, double cx, double cy, double rc);
/// Area of the disc (centre (x, y), radius rho) inside [x_lo, x_hi] × [y_lo, y_hi]; closed form.
double disc_in_rectangle_area(double x, double y, double rho, double x_lo, double x_hi, double y_lo, double y_hi);

/// Volume of grain `i` of a state inside the region [m³]; the hook for
/// non-spherical grains (the shape module supplies it).
using GrainVolumeInRegion = std::function<double(const core::GrainState& s, std::size_t i, const BulkRegion& r)>;
/// Generic exact estimator: (Σ_i volume_in(s, i, r)) / |region|. `grains`
/// counts grains with a positive share.
PackingFraction fraction_with(const core::GrainState& s, const BulkRegion& r, const GrainVolumeInRegion& volume_in);

/// Inside test of grain `i` of a state: is lab point `p` inside the grain?
using GrainInside = std::function<bool(const core::GrainState& s, std::size_t i, const core::Vec3& p)>;
/// Numerical volume of grain i inside the region for any shape: `samples`
/// points of the 3-D Halton sequence (bases 2, 3, 5) over the grain's
/// bounding cube (side 2 R_bounding), each counted when inside both the
/// grain and the region (periodic images in x/y included). Deterministic;
/// error O(log³ n / n) times the cube volume (measured on spheres in the tests).
double sampled_volume_in_region(const core::GrainState& s, std::size_t i, const BulkRegion& r, const GrainInside& inside,
                                std::int64_t samples = 1 << 16);

/// Exact-in-the-limit packing fraction of a state that may hold superellipsoids:
/// (Σ_i |G_i ∩ region|) / |region|. Spheres (no shape arrays, or
/// core::GrainState::spherical(i)) are clipped exactly by sphere_in_region.
/// A superellipsoid is first tested through its bounding sphere (radius[i]):
/// no share when the bounding sphere misses the region, the exact
/// core::volume(shape) when the bounding sphere lies wholly inside; only a
/// grain that the region boundary may cut is sampled, by `samples` Halton
/// points over its body-frame box [-a, a]×[-b, b]×[-c, c] and the ratio estimator
/// V_exact · #(inside grain and region) / #(inside grain) (docs/analysis.md §1),
/// which is exact for a grain wholly inside and whose error is measured in
/// tests/analysis/packing_test.cpp. Periodic images in x/y included.
PackingFraction exact_fraction_shaped(const core::GrainState& s, const BulkRegion& r, std::int64_t samples = 1 << 14);

/// Volume of grain `i` of a state inside the region as exact_fraction_shaped
/// counts it (sphere: exact; superellipsoid: bounding-sphere tests, then the
/// sampled ratio estimator).
double shaped_volume_in_region(const core::GrainState& s, std::size_t i, const BulkRegion& r,
                               std::int64_t samples = 1 << 14);

/// Whether lab point `p` lies inside grain `i` (superellipsoid inside function
/// of the body-frame point rotate_inverse(q, p − centre); a sphere when the
/// state has no shape arrays). `p` is taken near the stored centre (no periodic wrap).
bool inside_grain(const core::GrainState& s, std::size_t i, const core::Vec3& p);

/// Volume of grain `i` [m³]: 4/3 π R³ for a sphere, the superellipsoid's
/// exact volume 8abc Γ(1+1/m)³ / Γ(1+3/m) otherwise.
double grain_volume(const core::GrainState& s, std::size_t i);

/// Radius of the sphere of grain i's volume: R for a sphere (bitwise), the
/// equal-volume radius (3 V / 4π)^(1/3) for a superellipsoid (whose `radius`
/// is its bounding radius).
double equal_volume_radius(const core::GrainState& s, std::size_t i);

/// Highest point of grain i: z + R for a sphere; centre z plus the support
/// function h(e_z) of the oriented superellipsoid (its exact top, below the
/// bounding sphere's z + R unless the long axis is vertical).
double grain_top(const core::GrainState& s, std::size_t i);

/// Top of the packing: the highest grain_top over all grains (0 for none).
double packing_top(const core::GrainState& s);

/// Height of the free surface, found from the grains: the mean top
/// (grain_top: z + R for spheres) of the highest `layer` grains, where
/// `layer` (equal-volume radii for superellipsoids) is the number of grains that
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

/// The same mean over the grains with at least `min_contacts` contacts in `z`
/// (the constrained grains), still over the mean radius of all grains: D_avg
/// without the rattlers and the grains rocking on two contacts, whose wandering
/// grows with the relaxation's length (docs/fidelity.md). 0 when none qualifies.
double mean_displacement_over_radius(const std::vector<core::Vec3>& displacement, const core::GrainState& now,
                                     const std::vector<std::int32_t>& z, int min_contacts);

}  // namespace jamlab::analysis
