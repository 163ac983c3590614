#pragma once
/// \file bench_scene.hpp
/// The LAMMPS side-by-side scene, shared by jamlab_bench_scene and
/// jamlab_bench_kernel. Header-only so the bench targets stay cheap to compile.
///
/// Scene: spheres of diameter 0.01 m, density 2700 kg/m³, on a simple cubic
/// lattice of spacing 0.0105 m with origin (0, 0, 0.006): the sites
/// (i a, j a, 0.006 + k a), i, j, k integers, whose centres lie within radius
/// 0.07 m of the axis and with 0.006 <= z <= 0.38. That is 137 sites per
/// layer (i² + j² <= 44) times 36 layers = 4932 grains exactly, so no offset
/// is needed. Order: k (z) outermost, then j (y), then i (x), all ascending.
/// Every grain starts with v = (0, 0, -0.5) m/s and no spin.
///
/// Caveat (see docs/benchmarks.md): with this exact lattice nothing ever breaks
/// the symmetry. Horizontal neighbours never touch (0.5 mm gaps), the outer
/// grains never reach the wall, and vertically aligned contacts have exactly
/// zero horizontal force, so the lattice collapses into 137 standing columns
/// of 36 grains. The optional `jitter` (a deterministic, seeded offset of each
/// centre, uniform in [-jitter, jitter] per axis; 0.2 mm keeps all initial gaps
/// open) breaks the symmetry so that a disordered packing forms.
#include <cmath>
#include <cstdint>
#include <vector>

#include "analysis/packing.hpp"
#include "core/engine.hpp"
#include "core/rng.hpp"
#include "core/scene.hpp"

namespace jamlab::bench {

inline constexpr double kDiameter = 0.01;      ///< [m]
inline constexpr double kDensity = 2700.0;     ///< [kg/m³]
inline constexpr double kSpacing = 0.0105;     ///< lattice spacing [m]
inline constexpr double kLatticeRadius = 0.07; ///< centres within this radius [m]
inline constexpr double kZLo = 0.006;          ///< lowest lattice layer [m]
inline constexpr double kZHi = 0.38;           ///< no centre above this [m]
inline constexpr double kWallRadius = 0.075;   ///< cylinder wall [m]
inline constexpr double kDt = 5e-6;            ///< [s]
inline constexpr double kVz0 = -0.5;           ///< initial vertical velocity [m/s]

/// Lattice sites of the side-by-side scene (4932 of them), in LAMMPS id order,
/// each optionally offset by up to `jitter` [m] per axis (Philox, seed 1,
/// purpose Perturbation, counter (0, grain index, 0)).
inline std::vector<core::GrainSpec> lattice_grains(double jitter = 0.0) {
  const core::CounterRng rng(1, core::RngPurpose::Perturbation);
  std::vector<core::GrainSpec> out;
  const int m = static_cast<int>(std::ceil(kLatticeRadius / kSpacing)) + 1;
  for (int k = 0;; ++k) {
    const double z = kZLo + k * kSpacing;
    if (z > kZHi) break;
    for (int j = -m; j <= m; ++j)
      for (int i = -m; i <= m; ++i) {
        const double x = i * kSpacing, y = j * kSpacing;
        if (x * x + y * y > kLatticeRadius * kLatticeRadius) continue;
        core::GrainSpec g;
        g.position = {x, y, z};
        if (jitter > 0.0) {
          const auto w = rng.words(0, out.size(), 0);
          auto u = [&](int q) { return jitter * (2.0 * core::CounterRng::to_unit(w.w[q]) - 1.0); };
          g.position = {x + u(0), y + u(1), z + u(2)};
        }
        g.velocity = {0, 0, kVz0};
        g.radius = 0.5 * kDiameter;
        g.density = kDensity;
        out.push_back(g);
      }
  }
  return out;
}

/// The scene: floor z = 0, cylinder r = 0.075, k_n = 1e5, k_t = 2/7 k_n,
/// e = 0.5, C_t/C_n = 0.5, μ = 1000, g = 9.81, dt = 5e-6.
inline core::Scene side_by_side_scene(int threads) {
  core::Scene sc;
  sc.law.kn = 1e5;
  sc.law.kt_over_kn = 2.0 / 7.0;
  sc.law.restitution = 0.5;
  sc.law.ct_over_cn = 0.5;
  sc.law.friction = 1000.0;
  sc.gravity = {0, 0, -9.81};
  sc.walls = {core::Wall::floor(0.0), core::Wall::cylinder(kWallRadius)};
  sc.integration.dt = kDt;
  sc.threads = threads;
  return sc;
}

/// The bulk measuring region: a cylinder two diameters in from the wall,
/// from z = 0.02 to top - 0.02 (top = highest sphere top). The LAMMPS side
/// (tests/bench/phi_from_dump.py) uses exactly this definition.
inline analysis::CylinderRegion bulk_region(double top) {
  analysis::CylinderRegion r;
  r.radius = kWallRadius - 2.0 * kDiameter;
  r.z_lo = 2.0 * kDiameter;
  r.z_hi = top - 2.0 * kDiameter;
  return r;
}

}  // namespace jamlab::bench
