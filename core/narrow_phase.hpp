#pragma once
/// \file narrow_phase.hpp
/// Contact geometry of superellipsoids against superellipsoids, spheres, planes
/// and the inside of a vertical cylinder.
///
/// Overlap definition (docs/physics.md, "Superellipsoid contact: overlap
/// definition"): the penetration depth of convex bodies A and B is
///   δ = min over unit n of  Φ(n) = h_A(n) + h_B(-n) - n·(c_B - c_A),
/// h the support functions about the centres. The minimiser n (from A to B) is
/// the common normal: the support points p_A (of A along n) and p_B (of B along
/// -n) satisfy p_A - p_B = δ n. Any n with Φ(n) < 0 is a separating axis.
///
/// Robustness contract: every call either converges to tolerance (Newton on
/// the sphere with a line search, from the caller's warm start or a cold
/// start), or falls back to a derivative-free compass search on the sphere that
/// converges for any continuous Φ, or reports Failed. Never NaN; a Failed
/// result has touching = false and must carry no force. Every outcome is
/// counted in the caller's NarrowPhaseCounters.
///
/// Hot-path rules: no allocation, no virtual call, no logging; the result is a
/// pure function of the arguments (warm start included).
#include <cstdint>

#include "core/quat.hpp"
#include "core/superellipsoid.hpp"
#include "core/vec3.hpp"

namespace jamlab::core {

/// How a narrow-phase call ended.
enum class ContactStatus : std::uint8_t {
  Separated = 0,          ///< a separating axis was found (or the bounding spheres are apart)
  ConvergedWarm = 1,      ///< touching; Newton from the caller's warm start converged
  ConvergedCold = 2,      ///< touching; Newton from the cold start converged (analytic cases report this too)
  ConvergedFallback = 3,  ///< touching; Newton failed, the compass-search fallback converged
  Failed = 4,             ///< nothing converged: touching = false, no force; store the pair for replay
};

/// Contact geometry in the lab frame.
struct ContactGeometry {
  bool touching = false;                        ///< depth > 0 and converged
  double depth = 0.0;                           ///< penetration depth δ [m] (> 0 when touching)
  Vec3 normal{0.0, 0.0, 1.0};                   ///< unit normal from A to B (body to wall for walls)
  Vec3 point;                                   ///< force application point: midway between p_A and p_B
  ContactStatus status = ContactStatus::Failed; ///< how the call ended
  std::uint16_t iterations = 0;                 ///< Newton iterations (or compass evaluations) spent
};

/// Per contact pair state the caller stores between calls (zero-initialised = none).
struct ContactWarmStart {
  Vec3 normal;             ///< lab-frame unit normal (or separating axis) of the last call
  std::uint8_t valid = 0;  ///< 1 when `normal` holds a previous answer
};

/// Outcome counts; one per thread, summed by the caller in a fixed order.
struct NarrowPhaseCounters {
  std::uint64_t calls = 0;              ///< narrow-phase calls
  std::uint64_t separated = 0;          ///< calls that ended Separated
  std::uint64_t converged_warm = 0;     ///< ... ConvergedWarm
  std::uint64_t converged_cold = 0;     ///< ... ConvergedCold
  std::uint64_t converged_fallback = 0; ///< ... ConvergedFallback
  std::uint64_t failed = 0;             ///< ... Failed
  std::uint64_t warm_rejected = 0;      ///< warm starts whose Newton did not converge (a cold start followed)
  std::uint64_t newton_iterations = 0;  ///< total Newton iterations
  /// Add another thread's counts (integer sums: order-independent, still do it in a fixed order).
  void add(const NarrowPhaseCounters& o) {
    calls += o.calls; separated += o.separated; converged_warm += o.converged_warm;
    converged_cold += o.converged_cold; converged_fallback += o.converged_fallback; failed += o.failed;
    warm_rejected += o.warm_rejected; newton_iterations += o.newton_iterations;
  }
};

/// A superellipsoid placed in the lab: shape, centre and body-to-lab orientation.
struct PlacedSuperellipsoid {
  Superellipsoid shape;  ///< body-frame shape
  Vec3 centre;           ///< centre [m], lab frame (image-shifted by the caller)
  Quat orientation;      ///< unit quaternion, body to lab
};

/// Superellipsoid A against superellipsoid B; normal from A to B.
ContactGeometry collide(const PlacedSuperellipsoid& A, const PlacedSuperellipsoid& B, ContactWarmStart& warm,
                        NarrowPhaseCounters& counters);

/// Superellipsoid A against a sphere of `radius` at `centre`; normal from A to the sphere.
ContactGeometry collide_sphere(const PlacedSuperellipsoid& A, const Vec3& centre, double radius,
                               ContactWarmStart& warm, NarrowPhaseCounters& counters);

/// What the solver needs of a grain's orientation, shared by all its contacts
/// in one step: the rotation and, for m = 2, the quadratic form
/// R diag(a², b², c²) Rᵀ, with the radii of its early tests. The engine
/// computes it once per grain per step (`orient`); collide on it gives the
/// same bits as on the PlacedSuperellipsoid.
struct OrientedShape {
  Superellipsoid shape;  ///< body-frame shape
  Mat3 R;                ///< body to lab
  Sym3 M;                ///< R diag(a², b², c²) Rᵀ (m = 2 only)
  double r_bound = 0;    ///< bounding radius of the solver's early test (m > 2: the power-free |(a, b, c)|)
  double r_inner = 0;    ///< smallest semi-axis: the inscribed sphere's radius
};

/// The oriented shape of `s` at orientation `q` (unit, body to lab).
OrientedShape orient(const Superellipsoid& s, const Quat& q);

/// collide for oriented shapes centred at `ca` and `cb` (image-shifted by the caller).
ContactGeometry collide(const OrientedShape& A, const Vec3& ca, const OrientedShape& B, const Vec3& cb,
                        ContactWarmStart& warm, NarrowPhaseCounters& counters);

/// collide_sphere for an oriented shape centred at `ca`.
ContactGeometry collide_sphere(const OrientedShape& A, const Vec3& ca, const Vec3& centre, double radius,
                               ContactWarmStart& warm, NarrowPhaseCounters& counters);

/// Superellipsoid A against the half-space behind the plane through `point` with unit
/// normal `normal` (pointing to the grain's side); analytic through the support point.
/// The contact normal points from the grain into the wall (= -normal).
ContactGeometry collide_plane(const PlacedSuperellipsoid& A, const Vec3& point, const Vec3& normal,
                              NarrowPhaseCounters& counters);

/// Superellipsoid A inside a vertical (z) cylinder of `radius` around (cx, cy): depth is
/// how far the body's point farthest from the axis lies beyond the cylinder; the
/// normal is horizontal, radially outwards (grain to wall).
ContactGeometry collide_cylinder_inside(const PlacedSuperellipsoid& A, double cx, double cy, double radius,
                                        ContactWarmStart& warm, NarrowPhaseCounters& counters);

/// Tolerances of the sphere-search (documented in docs/contact.md).
struct NarrowPhaseTolerances {
  static constexpr double angle = 1e-9;        ///< Newton stops when its step turns n by less [rad]
  static constexpr int max_newton = 40;        ///< Newton iterations before giving up on a start
  static constexpr int max_compass_evals = 4000;  ///< compass-search evaluations before Failed
};

}  // namespace jamlab::core
