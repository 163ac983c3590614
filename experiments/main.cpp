// The jamlab command line. Exit codes: 0 ok, 1 run failed, 2 bad input.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <unistd.h>

#include "analysis/packing.hpp"
#include "core/engine.hpp"
#include "experiments/sedimentation.hpp"
#include "ledger/state_hash.hpp"

namespace {

using namespace jamlab;

int run_sediment(const experiments::SedimentationSpec& spec, const core::Scene& base, bool quiet) {
  const auto t0 = std::chrono::steady_clock::now();
  const core::Scene scene = experiments::cylinder_scene(spec, base);
  core::Engine engine(scene, experiments::insertion_lattice(spec));
  const auto lim = engine.limits();
  spdlog::info("sedimentation: {} spheres R = {} m in a cylinder of radius {} m; mu = {}, eta = {} Pa s",
               spec.grains, spec.radius, spec.container_radius, scene.law.friction, scene.fluid.viscosity);
  spdlog::info("dt = {:.3g} s (t_c = {:.3g} s, stability limit {:.3g} s)", engine.dt(), lim.contact_time,
               lim.stability_limit);
  const bool tty = isatty(fileno(stderr));
  const auto res = experiments::settle(engine, spec, [&](const core::Engine& e) {
    if (quiet) return;
    const auto c = e.stability();
    if (tty)
      std::fprintf(stderr, "\r  t = %6.3f s  KE/(mgR) = %9.3e  unbalanced = %9.3e   ", e.time(), c.kinetic_ratio,
                   c.unbalanced_force);
  });
  if (tty && !quiet) std::fprintf(stderr, "\n");
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto& s = engine.grains();
  const double d = 2 * spec.radius;
  const double top = analysis::packing_top(s);
  analysis::CylinderRegion bulk{0, 0, spec.container_radius - 2 * d, 2 * d, top - 2 * d};
  const auto phi = analysis::centre_count_fraction(s, bulk);
  const auto cert = res.certificate;
  spdlog::info("{} after {} steps ({:.3f} s simulated, {:.1f} s wall): KE/(mgR) = {:.2e}, unbalanced force {:.2e}, "
               "torque {:.2e}, sliding {:.3f}",
               res.settled ? "settled" : "NOT settled (time limit)", res.steps, res.simulated_time, wall,
               cert.kinetic_ratio, cert.unbalanced_force, cert.unbalanced_torque, cert.sliding_fraction);
  std::printf("packing fraction (bulk, centres 2 diameters from wall, floor and top; %zu grains): %.4f\n",
              phi.grains, phi.phi);
  std::printf("state hash: %s\n", ledger::state_hash(engine.checkpoint()).hex().c_str());
  return res.settled ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"jamlab: mechanically stable random packings of frictional grains (DEM)"};
  app.require_subcommand(1);
  experiments::SedimentationSpec spec;
  core::Scene base;
  base.law.friction = 0.5;
  bool quiet = false;
  int threads = 0;

  auto* sed = app.add_subcommand("sediment", "sediment spheres into a cylinder and print the bulk packing fraction");
  sed->add_option("--grains", spec.grains, "number of spheres")->capture_default_str()->check(CLI::PositiveNumber);
  sed->add_option("--radius", spec.radius, "sphere radius [m]")->capture_default_str()->check(CLI::PositiveNumber);
  sed->add_option("--container-radius", spec.container_radius, "cylinder radius [m]")->capture_default_str();
  sed->add_option("--seed", spec.seed, "insertion seed")->capture_default_str();
  sed->add_option("--mu", base.law.friction, "friction coefficient")->capture_default_str()->check(CLI::NonNegativeNumber);
  sed->add_option("--restitution", base.law.restitution, "restitution coefficient e in (0,1]")->capture_default_str();
  sed->add_option("--kn", base.law.kn, "normal stiffness [N/m]")->capture_default_str()->check(CLI::PositiveNumber);
  sed->add_option("--eta", base.fluid.viscosity, "fluid viscosity [Pa s]")->capture_default_str()->check(CLI::NonNegativeNumber);
  sed->add_option("--fluid-density", base.fluid.density, "fluid density [kg/m^3]")->capture_default_str()->check(CLI::NonNegativeNumber);
  sed->add_option("--max-time", spec.max_time, "settling time limit [s]")->capture_default_str()->check(CLI::PositiveNumber);
  sed->add_option("--threads", threads, "OpenMP threads (0 = default)")->capture_default_str()->check(CLI::NonNegativeNumber);
  sed->add_flag("--quiet", quiet, "no progress line");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  spdlog::set_pattern("[%H:%M:%S] %v");
  base.threads = threads;
  try {
    if (*sed) return run_sediment(spec, base, quiet);
  } catch (const core::Error& e) {
    std::fprintf(stderr, "jamlab: %s\n", e.what());
    return (e.kind() == core::ErrorKind::InvalidScene || e.kind() == core::ErrorKind::TimeStepTooLarge) ? 2 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "jamlab: %s\n", e.what());
    return 1;
  }
  return 0;
}
