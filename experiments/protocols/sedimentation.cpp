#include "experiments/protocols/sedimentation.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/quat.hpp"
#include "core/rng.hpp"
#include "core/superellipsoid.hpp"
#include "experiments/protocols/relaxation.hpp"

namespace jamlab::experiments {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

std::vector<core::GrainSpec> insertion_lattice(const SedimentationSpec& spec) {
  using core::Error;
  using core::ErrorKind;
  if (spec.grains <= 0) throw Error(ErrorKind::InvalidScene, "grains must be > 0");
  const bool shaped = !(spec.semi_axes == core::Vec3{0.0, 0.0, 0.0});
  if (shaped) {
    const std::string why = core::validate(
        core::Superellipsoid{spec.semi_axes.x, spec.semi_axes.y, spec.semi_axes.z, spec.exponent});
    if (!why.empty()) throw Error(ErrorKind::InvalidScene, why);
  }
  // Lattice sites are spaced by the bounding diameter, so no orientation overlaps.
  const double radius = shaped ? core::bounding_radius(core::Superellipsoid{
                                     spec.semi_axes.x, spec.semi_axes.y, spec.semi_axes.z, spec.exponent})
                               : spec.radius;
  if (!(radius > 0)) throw Error(ErrorKind::InvalidScene, "radius must be > 0");
  if (!(spec.lattice_gap > 0)) throw Error(ErrorKind::InvalidScene, "lattice_gap must be > 0");
  const double a = 2.0 * radius * (1.0 + spec.lattice_gap);
  const double gap = a - 2.0 * radius;
  // Jitter within the gap so inserted grains never overlap each other or the wall.
  const double j = spec.jitter * 0.5 * gap;
  // Sites stay this far inside the cylinder: half a gap, or the largest
  // radial jitter (j along x and y at once) when that is more.
  const double reach = spec.container_radius - radius - std::max(0.5 * gap, std::sqrt(2.0) * j);
  // One layer of sites inside the container, in a fixed (row-major) order;
  // `shift` moves the whole layer by half a site in x and y (the odd layers
  // of the staggered lattice).
  // A layer never needs more sites than there are grains: a container far
  // wider than the grains need is filled from the middle (memory stays
  // O(grains) however large the container).
  const auto want = static_cast<std::size_t>(spec.grains);
  double site_x = a;  // in-plane site spacing (stretched to divide a periodic box)
  auto make_layer = [&](bool shift) {
    std::vector<std::pair<double, double>> layer;
    const double h = shift ? 0.5 : 0.0;
    if (spec.periodic_box) {
      // Spacing stretched to divide the box exactly, so the lattice is periodic.
      const double fx = std::floor(spec.box_x / a), fy = std::floor(spec.box_y / a);
      const std::int64_t mx = static_cast<std::int64_t>(std::min(fx, 1e9)), my = static_cast<std::int64_t>(std::min(fy, 1e9));
      if (mx > 0 && my > 0) site_x = std::min(spec.box_x / static_cast<double>(mx), spec.box_y / static_cast<double>(my));
      for (std::int64_t iy = 0; iy < my && layer.size() < want; ++iy)
        for (std::int64_t ix = 0; ix < mx && layer.size() < want; ++ix)
          layer.emplace_back(-0.5 * spec.box_x + (static_cast<double>(ix) + 0.5 + h) * spec.box_x / static_cast<double>(mx),
                             -0.5 * spec.box_y + (static_cast<double>(iy) + 0.5 + h) * spec.box_y / static_cast<double>(my));
    } else {
      // Half-width of the square of candidate sites: the container's, capped
      // at what `want` sites need (a disc of radius m a holds ~π m² sites).
      const double cap = std::ceil(std::sqrt(static_cast<double>(want))) + 1.0;
      const int m = static_cast<int>(std::min(std::floor(reach / a), cap));
      // Shifted sites (i + 1/2) a run from -(m + 1/2) a to (m + 1/2) a: one
      // more index below, so the layer stays centred.
      const int lo = shift ? -m - 1 : -m;
      for (int iy = lo; iy <= m; ++iy)
        for (int ix = lo; ix <= m; ++ix) {
          const double x = (ix + h) * a, y = (iy + h) * a;
          if (x * x + y * y <= reach * reach) layer.emplace_back(x, y);
        }
    }
    return layer;
  };
  const std::vector<std::pair<double, double>> even = make_layer(false);
  const std::vector<std::pair<double, double>> shifted =
      spec.staggered ? make_layer(true) : std::vector<std::pair<double, double>>{};
  if (even.empty())
    throw Error(ErrorKind::InvalidScene, "the container cannot hold one layer of grains of radius " +
                                             std::to_string(radius) + " m");
  // A cylinder too narrow for a shifted layer: stack cubic layers instead.
  const bool stagger = spec.staggered && !shifted.empty();
  const auto& odd = stagger ? shifted : even;
  // Layer pitch. Cubic: a. Staggered: the smallest pitch at which a site and
  // its four neighbours in the next layer, offset by (s/2, s/2), stay 2R
  // apart after both are jittered by up to j along every axis (per-axis
  // separations shrink by at most 2j) — an FCC-like stacking ~1.4 times
  // denser than cubic, so a grain settles from a lower column.
  // Layers two apart share sites, 2 pitch apart vertically: pitch >= R + j
  // keeps them 2R apart too (it binds at large gaps, where the four
  // neighbours of the next layer are far off sideways).
  double pitch = a;
  if (stagger) {
    const double dx = std::max(0.0, 0.5 * site_x - 2.0 * j);
    const double next = 2.0 * j + std::sqrt(std::max(0.0, 4.0 * radius * radius - 2.0 * dx * dx));
    pitch = std::min(a, std::max(next, radius + j));
  }
  const core::CounterRng rng(spec.seed, core::RngPurpose::Insertion);
  const double z0 = spec.insert_z0 > 0 ? spec.insert_z0 : radius + 0.5 * gap;
  std::vector<core::GrainSpec> out;
  out.reserve(static_cast<std::size_t>(spec.grains));
  std::size_t level = 0, site = 0;  // layer and site of grain k
  for (std::int64_t k = 0; k < spec.grains; ++k) {
    const auto& layer = level % 2 == 0 ? even : odd;
    const auto [x, y] = layer[site];
    const double z = z0 + pitch * static_cast<double>(level);
    if (++site == layer.size()) site = 0, ++level;
    const auto w = rng.words(0, static_cast<std::uint64_t>(k), 0);
    core::GrainSpec g;
    g.position = {x + j * (2 * core::CounterRng::to_unit(w.w[0]) - 1),
                  y + j * (2 * core::CounterRng::to_unit(w.w[1]) - 1),
                  z + j * (2 * core::CounterRng::to_unit(w.w[2]) - 1)};
    g.radius = radius;
    g.density = spec.density;
    if (shaped) {
      g.semi_axes = spec.semi_axes;
      g.exponent = spec.exponent;
      // Uniform random rotation from three uniforms (Shoemake 1992), from the
      // grain's counter with attempt 1 (the jitter draws attempt 0).
      const auto u = rng.words(0, static_cast<std::uint64_t>(k), 1);
      const double u1 = core::CounterRng::to_unit(u.w[0]);
      const double t2 = 2.0 * kPi * core::CounterRng::to_unit(u.w[1]);
      const double t3 = 2.0 * kPi * core::CounterRng::to_unit(u.w[2]);
      const double s1 = std::sqrt(1.0 - u1), s2 = std::sqrt(u1);
      g.orientation = core::normalised(core::Quat{s2 * std::cos(t3), s1 * std::sin(t2), s1 * std::cos(t2), s2 * std::sin(t3)});
    }
    out.push_back(g);
  }
  return out;
}

core::Scene cylinder_scene(const SedimentationSpec& spec, const core::Scene& base) {
  core::Scene sc = base;
  sc.walls = {core::Wall::floor(0.0), core::Wall::cylinder(spec.container_radius)};
  return sc;
}

SedimentationResult settle(core::Engine& engine, const SedimentationSpec& spec,
                           const std::function<void(const core::Engine&)>& progress,
                           const std::atomic<bool>* stop) {
  // A relaxation whose check period starts at, and stays at, check_interval_time.
  RelaxSchedule sched;
  sched.max_time = spec.max_time;
  sched.first_check =
      std::max<std::int64_t>(1, static_cast<std::int64_t>(std::llround(spec.check_interval_time / engine.base_dt())));
  sched.max_interval = spec.check_interval_time;
  const RelaxOutcome out = relax(engine, spec.thresholds, sched, stop,
                                 [&](const core::Engine& e, const core::StabilityCertificate&) {
                                   if (progress) progress(e);
                                 });
  SedimentationResult r;
  r.certificate = out.certificate;
  r.settled = out.passed;
  r.interrupted = out.interrupted;
  r.steps = out.steps;
  r.simulated_time = out.time;
  return r;
}

}  // namespace jamlab::experiments
