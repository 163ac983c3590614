/// \file bench_shapes.cpp
/// jamlab_bench_shapes: Google Benchmark of Engine::step at equal N for three
/// grain shapes in the same scene, so their costs per grain-step compare side
/// by side (docs/benchmarks.md, "Cost per step by shape"; issue 6 asks for the
/// ellipsoid/sphere ratio).
///
/// The scene: 400 grains of equal volume (the paper's prolate ellipsoid,
/// a = b = 3.5 mm, c = 5 mm; the sphere of the same volume, R = 3.94 mm; a
/// superellipsoid m = 4 with the ellipsoid's semi-axes, 1.55 times the volume) in a
/// 5 cm periodic box with a floor, the paper's contact law, sedimented in air
/// with μ = 0.5 for 0.3 s from a staggered lattice (a shorter column; the
/// structure does not matter here) by the campaign's own preparation code.
/// Every shape steps at the same dt, 3e-6 s (below the default t_c/50 of all
/// three), so the cost per step differs by shape alone: narrow phase, contact
/// count, rotation. The packed state is prepared once per process and each
/// benchmark restores it from its checkpoint. The counter ns_per_grain_step is
/// wall time per grain-step; contacts_per_grain is the mean force-bearing
/// contacts per grain (2 × contacts / N, walls counted once).
///
/// Run through tests/bench/shape_cost.sh, which repeats the benchmarks and
/// prints the medians and their ratios to the sphere.
#include <benchmark/benchmark.h>

#include <atomic>
#include <map>
#include <memory>
#include <string>

#include "core/engine.hpp"
#include "experiments/protocols/campaign.hpp"
#include "experiments/config.hpp"
#include "tests/bench/shape_scene.hpp"

namespace {

using namespace jamlab;
using bench::shape_config;

/// The prepared state of a shape (prepared on first use, then cached).
const core::Checkpoint& prepared(int shape) {
  static std::map<int, core::Checkpoint> cache;
  auto it = cache.find(shape);
  if (it != cache.end()) return it->second;
  const experiments::Config c = shape_config(shape);
  experiments::StepResult result;
  const std::atomic<bool> stop{false};
  std::unique_ptr<core::Engine> e = experiments::prepare(experiments::resolve(c), result, &stop, {});
  return cache.emplace(shape, e->checkpoint()).first->second;
}

void BM_StepByShape(benchmark::State& st) {
  const int shape = static_cast<int>(st.range(0));
  const experiments::Config c = shape_config(shape);
  core::Engine e(experiments::resolve(c).campaign, prepared(shape));
  const double n = static_cast<double>(e.grains().size());
  constexpr std::int64_t kPerCall = 10;
  for (auto _ : st) e.step(kPerCall);
  const double grain_steps = static_cast<double>(st.iterations()) * static_cast<double>(kPerCall) * n;
  st.SetItemsProcessed(static_cast<std::int64_t>(grain_steps));
  st.counters["ns_per_grain_step"] =
      benchmark::Counter(grain_steps, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  st.counters["contacts_per_grain"] = 2.0 * static_cast<double>(e.diagnostics().contacts) / n;
  st.SetLabel(bench::shape_label(shape));
}

BENCHMARK(BM_StepByShape)->ArgName("shape")->DenseRange(0, 2)->UseRealTime()->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
