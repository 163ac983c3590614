#pragma once
/// \file shape_scene.hpp
/// The scene of the shape benchmark (docs/benchmarks.md, "Cost per step by
/// shape"), shared by jamlab_bench_shapes and jamlab_shape_steps: 400 grains of
/// equal volume in a 5 cm periodic box with a floor, sedimented in air with
/// μ = 0.5 for 0.3 s by the campaign's preparation code, one thread, dt = 3 µs
/// for every shape. Both cost levers are off (they are on by default for
/// spheres only, and the benchmark compares the cost of one full step). Header-only so the bench targets stay cheap to compile.
#include <string>

#include "experiments/config.hpp"

namespace jamlab::bench {

/// Common time step [s] of every shape.
inline constexpr double kShapeDt = 3.0e-6;

/// The config of one shape: 0 sphere (R = 3.94 mm, the ellipsoid's volume),
/// 1 ellipsoid (m = 2, a = b = 3.5 mm, c = 5 mm), 2 superellipsoid m = 4 of the same semi-axes.
inline experiments::Config shape_config(int shape) {
  const std::string grains =
      shape == 0 ? R"("grains": {"count": 400, "radius": 0.003941865, "density": 2700})"
                 : std::string(R"("grains": {"count": 400, "shape": "superellipsoid", "semi_axes": [0.0035, 0.0035, 0.005], "exponent": )") +
                       (shape == 1 ? "2.0" : "4.0") + R"(, "density": 2700})";
  const std::string json = std::string("{\"seed\": 11, ") + grains + R"(,
    "container": {"kind": "periodic_box", "size_x": 0.05, "size_y": 0.05},
    "contact": {"kn": 1e5, "kt_over_kn": 0.2857142857142857, "restitution": 0.5, "ct_over_cn": 0.5},
    "integration": {"dt": 3e-6, "adaptive": {"enabled": false}, "active_set": {"enabled": false}},
    "preparation": {"friction": 0.5, "viscosity": 0.0, "fluid_density": 0.0, "max_time": 0.3,
                    "lattice": "staggered", "checkpoint_every": 0},
    "campaign": {"removals": 0, "friction": 0.5, "viscosity": 0.0},
    "threads": 1})";
  return experiments::parse_config(json);
}

/// Label of a shape in the benchmark output.
inline const char* shape_label(int shape) {
  return shape == 0 ? "sphere" : shape == 1 ? "ellipsoid m=2" : "superellipsoid m=4";
}

}  // namespace jamlab::bench
