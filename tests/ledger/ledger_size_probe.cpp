// ledger_size_probe: bytes per step of a real packing, for docs/ledger-format.md.
//   ledger_size_probe GRAINS SIM_TIME OUT_DIR [THREADS]
// Sediments GRAINS spheres (R = 5 mm, μ = 0.5) for SIM_TIME seconds, stores
// the state as step 0, removes the top grain, relaxes 0.05 s, stores step 1,
// and prints the sizes of both step files.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "core/engine.hpp"
#include "experiments/protocols/sedimentation.hpp"
#include "ledger/ledger.hpp"

using namespace jamlab;

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: ledger_size_probe GRAINS SIM_TIME OUT_DIR [THREADS]\n");
    return 2;
  }
  experiments::SedimentationSpec spec;
  spec.grains = std::stoll(argv[1]);
  spec.container_radius = 0.04 * std::max(1.0, std::cbrt(static_cast<double>(spec.grains) / 1000.0));
  spec.max_time = std::stod(argv[2]);
  core::Scene base;
  base.law.friction = 0.5;
  base.threads = argc > 4 ? std::stoi(argv[4]) : 0;
  const auto scene = experiments::cylinder_scene(spec, base);
  core::Engine engine(scene, experiments::insertion_lattice(spec));
  const auto t0 = std::chrono::steady_clock::now();
  const auto res = experiments::settle(engine, spec);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto cp0 = engine.checkpoint();
  const std::filesystem::path dir = std::filesystem::path(argv[3]) / "probe.ledger";
  std::filesystem::remove_all(dir);
  ledger::StepRecord r0;
  r0.certificate = ledger::Certificate::from(res.certificate, !res.settled);
  auto led = ledger::Ledger::create(dir, "{\"probe\": true}", ledger::Provenance::current(), cp0, r0);
  // Remove the highest grain and relax briefly: a removal step.
  const auto& g = engine.grains();
  std::size_t top = 0;
  for (std::size_t i = 0; i < g.size(); ++i)
    if (g.position[i].z > g.position[top].z) top = i;
  ledger::StepRecord r1;
  r1.removed_id = static_cast<std::int64_t>(g.id[top]);
  engine.remove_grain(g.id[top]);
  engine.step(static_cast<std::int64_t>(0.05 / engine.dt()));
  led.append(engine.checkpoint(), r1);
  const auto s0 = std::filesystem::file_size(dir / "steps/000000.h5");
  const auto s1 = std::filesystem::file_size(dir / "steps/000001.h5");
  std::printf("grains %lld, settled %s after %.3f s simulated (%.0f s wall), KE ratio %.2e\n",
              static_cast<long long>(spec.grains), res.settled ? "yes" : "no", res.simulated_time, wall,
              res.certificate.kinetic_ratio);
  std::printf("pair springs %zu, wall springs %zu\n", cp0.pair_springs.size(), cp0.wall_springs.size());
  std::printf("step 0: %ju bytes; step 1: %ju bytes; canonical state %zu bytes\n", static_cast<std::uintmax_t>(s0),
              static_cast<std::uintmax_t>(s1), ledger::canonical_bytes(cp0).size());
  return 0;
}
