#pragma once
/// \file closing_speed.hpp
/// How fast two bounding spheres, or a bounding sphere and a wall, close
/// their gap (internal to core): the adaptive step's collision test
/// (Engine::next_dt). One definition for the engine's scan over every pair
/// and wall and for the sphere passes that record the same maximum while
/// they evaluate the forces, so the two agree bit for bit.
#include <algorithm>
#include <cmath>
#include <cstddef>

#include "core/scene.hpp"
#include "core/vec3.hpp"

namespace jamlab::core {

/// Rate [m/s] at which two bounding spheres with centre offset d (from i to
/// j), dist = |d|, approach when j moves at dv relative to i; coincident
/// centres count the whole relative speed.
[[gnu::always_inline]] inline double pair_closing_speed(const Vec3& d, double dist, const Vec3& dv) {
  return dist > 0.0 ? -dot(dv, d) / dist : norm(dv);
}

/// Speed [m/s] towards `wall` of a grain at x moving at v whose bounding
/// sphere (radius r) overlaps it, into `towards`; false, `towards`
/// untouched, when the bounding sphere is clear of the wall.
[[gnu::always_inline]] inline bool wall_closing_speed(const Wall& wall, const Vec3& x, const Vec3& v, double r,
                                                      double& towards) {
  if (wall.kind == Wall::Kind::Plane) {
    const double gap = dot(x - wall.point, wall.normal) - r;
    if (!(gap < 0.0)) return false;
    towards = -dot(v, wall.normal);
    return true;
  }
  const double dx = x.x - wall.point.x, dy = x.y - wall.point.y;
  const double rho = std::sqrt(dx * dx + dy * dy);
  const double gap = wall.radius - rho - r;
  if (!(gap < 0.0)) return false;
  towards = rho > 0.0 ? (v.x * dx + v.y * dy) / rho : std::hypot(v.x, v.y);
  return true;
}

/// A sphere's wall contributions to the fastest closing speed `fastest`.
[[gnu::always_inline]] inline void walls_closing_speed(const Wall* walls, std::size_t nw, const Vec3& x, const Vec3& v,
                                                       double r, double& fastest) {
  for (std::size_t w = 0; w < nw; ++w) {
    double towards = 0.0;
    if (wall_closing_speed(walls[w], x, v, r, towards)) fastest = std::max(fastest, towards);
  }
}

}  // namespace jamlab::core
