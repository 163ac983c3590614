/// \file bench_kernel.cpp
/// jamlab_bench_kernel: Google Benchmark of Engine::step on a settled-ish
/// packing of 1000 spheres (the side-by-side material law, cylinder r = 0.06 m).
///
/// The packing is prepared once per process: a jittered insertion lattice
/// (experiments::insertion_lattice, seed 1, gap 5 %) settled for 0.45 s at
/// dt = 2e-5 s on one thread (a coarse but stable step, to keep the set-up to
/// a few seconds; it ends with about 2200 contacts, kinetic energy ~1e-5 J), then
/// restored from its checkpoint with dt = 5e-6 s and the thread count under
/// test. Arguments: threads (1, 2) and steps per Engine::step call (1, 10; the
/// difference is the per-call overhead). The counter ns_per_grain_step is
/// wall time per grain-step (printed with an SI prefix, e.g. "52.1ns").
#include <benchmark/benchmark.h>

#include "experiments/protocols/sedimentation.hpp"
#include "tests/bench/bench_scene.hpp"

namespace {

using namespace jamlab;

constexpr double kContainer = 0.06;

core::Scene kernel_scene(int threads, double dt) {
  core::Scene sc = bench::side_by_side_scene(threads);
  sc.walls = {core::Wall::floor(0.0), core::Wall::cylinder(kContainer)};
  sc.integration.dt = dt;
  return sc;
}

const core::Checkpoint& settled() {
  static const core::Checkpoint cp = [] {
    experiments::SedimentationSpec spec;
    spec.grains = 1000;
    spec.radius = 0.005;
    spec.density = 2700.0;
    spec.container_radius = kContainer;
    spec.lattice_gap = 0.05;
    spec.seed = 1;
    core::Engine e(kernel_scene(1, 2e-5), experiments::insertion_lattice(spec));
    e.step(22500);  // 0.45 s
    core::Checkpoint c = e.checkpoint();
    c.dt = bench::kDt;
    return c;
  }();
  return cp;
}

void BM_EngineStep(benchmark::State& st) {
  const int threads = static_cast<int>(st.range(0));
  const std::int64_t per_call = st.range(1);
  const core::Checkpoint& cp = settled();
  core::Engine e(kernel_scene(threads, bench::kDt), cp);
  const double n = static_cast<double>(e.grains().size());
  for (auto _ : st) e.step(per_call);
  const double grain_steps = static_cast<double>(st.iterations()) * static_cast<double>(per_call) * n;
  st.SetItemsProcessed(static_cast<std::int64_t>(grain_steps));
  st.counters["ns_per_grain_step"] =
      benchmark::Counter(grain_steps, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  st.counters["contacts"] = static_cast<double>(e.diagnostics().contacts);
}

BENCHMARK(BM_EngineStep)
    ->ArgNames({"threads", "steps_per_call"})
    ->ArgsProduct({{1, 2}, {1, 10}})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
