// sediment: spheres settled into a cylinder, outside any ledger.
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <limits>
#include <memory>

#include "analysis/packing.hpp"
#include "core/engine.hpp"
#include "experiments/protocols/campaign.hpp"
#include "experiments/cli/verbs.hpp"
#include "experiments/cli_support.hpp"
#include "experiments/protocols/sedimentation.hpp"
#include "ledger/state_hash.hpp"

namespace jamlab::experiments::cli {

namespace {

int run_sediment(const SedimentationSpec& spec, const core::Scene& base, bool quiet) {
  const auto t0 = std::chrono::steady_clock::now();
  const core::Scene scene = cylinder_scene(spec, base);
  core::Engine engine(scene, insertion_lattice(spec));
  const auto lim = engine.limits();
  spdlog::info("sedimentation: {} spheres R = {} m in a cylinder of radius {} m; mu = {}, eta = {} Pa s", spec.grains,
               spec.radius, spec.container_radius, scene.law.friction, scene.fluid.viscosity);
  spdlog::info("dt = {:.3g} s (t_c = {:.3g} s, stability limit {:.3g} s)", engine.dt(), lim.contact_time,
               lim.stability_limit);
  Reporter rep(quiet);
  const auto res = settle(
      engine, spec, [&](const core::Engine& e) { rep(preparation_progress(e, e.stability())); }, &stop_flag());
  rep.finish();
  if (res.interrupted)
    throw Failure{kRunFailed, "interrupted after " + std::to_string(res.steps) + " steps (" +
                                  std::to_string(res.simulated_time) + " s simulated): nothing is kept"};
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto& s = engine.grains();
  const double d = 2 * spec.radius;
  const auto bulk = analysis::bulk_cylinder(s, spec.container_radius, 2 * d);
  const auto phi = analysis::centre_count_fraction(s, bulk);
  const auto cert = res.certificate;
  spdlog::info("{} after {} steps ({:.3f} s simulated, {:.1f} s wall): KE/(mgR) = {:.2e}, unbalanced force {:.2e}, "
               "torque {:.2e}, max force ratio {:.2e}",
               res.settled ? "settled" : "NOT settled (time limit)", res.steps, res.simulated_time, wall,
               cert.kinetic_ratio, cert.unbalanced_force, cert.unbalanced_torque, cert.max_force_ratio);
  std::printf("packing fraction (bulk, centres 2 diameters from wall, floor and free surface; %zu grains): %.4f\n",
              phi.grains, phi.phi);
  std::printf("state hash: %s\n", ledger::state_hash(engine.checkpoint()).hex().c_str());
  return res.settled ? kOk : kRunFailed;
}

}  // namespace

void add_sediment_verb(CLI::App& app, const Globals& g, Action& chosen) {
  struct SedimentArgs {
    SedimentationSpec spec;
    core::Scene base;
  };
  auto a = std::make_shared<SedimentArgs>();
  a->base.law.friction = 0.5;
  SedimentationSpec& spec = a->spec;
  core::Scene& base = a->base;
  auto* sed = app.add_subcommand("sediment", "sediment spheres into a cylinder and print the bulk packing fraction");
  // Every number is checked whole, finite and in range before it reaches the
  // engine (CLI11's own Range lets NaN through); the bounds are in docs/cli.md.
  constexpr double kBig = std::numeric_limits<double>::max();
  sed->add_option("--grains", spec.grains, "number of spheres")->capture_default_str()
      ->check(integer_in(1, kMaxSedimentGrains));
  sed->add_option("--radius", spec.radius, "sphere radius [m]")->capture_default_str()->check(real_in(0, kBig, true));
  sed->add_option("--container-radius", spec.container_radius, "cylinder radius [m]")->capture_default_str()
      ->check(real_in(0, kBig, true));
  sed->add_option("--seed", spec.seed, "insertion seed")->capture_default_str()->check(unsigned_integer());
  sed->add_option("--mu", base.law.friction, "friction coefficient")->capture_default_str()->check(real_in(0, kBig));
  sed->add_option("--restitution", base.law.restitution, "restitution coefficient e in (0,1]")->capture_default_str()
      ->check(real_in(0, 1, true));
  sed->add_option("--kn", base.law.kn, "normal stiffness [N/m]")->capture_default_str()->check(real_in(0, kBig, true));
  sed->add_option("--eta", base.fluid.viscosity, "fluid viscosity [Pa s]")->capture_default_str()
      ->check(real_in(0, kBig));
  sed->add_option("--fluid-density", base.fluid.density, "fluid density [kg/m^3]")->capture_default_str()
      ->check(real_in(0, kBig));
  sed->add_option("--max-time", spec.max_time, "settling time limit [s]")->capture_default_str()
      ->check(real_in(0, kMaxSettleTime, true));
  sed->callback([a, &g, &chosen] {
    chosen = [a, &g] {
      a->base.threads = g.threads;
      return run_sediment(a->spec, a->base, g.quiet);
    };
  });
}

}  // namespace jamlab::experiments::cli
