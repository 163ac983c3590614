/// \file shape_steps.cpp
/// jamlab_shape_steps: steps the shape benchmark's prepared packing
/// (tests/bench/shape_scene.hpp) a fixed number of steps and prints the state
/// hash, the time per grain-step (wall and CPU) and the narrow-phase counters
/// ("separated" also counts the open pairs proven apart without a call). For profiles
/// that count instructions (callgrind collects only inside run_steps) and for
/// same-bits checks of narrow-phase changes (the hash after K steps).
///
///   jamlab_shape_steps SHAPE STEPS CACHE_DIR [THREADS]
///
/// SHAPE: 0 sphere, 1 ellipsoid, 2 superellipsoid m = 4. The prepared packing
/// is stored as step 0 of CACHE_DIR/shape-SHAPE.ledger on first use (about a
/// minute) and read from there afterwards, so a profile under valgrind does not
/// pay for the preparation. Exit codes: 0 ok, 2 bad usage.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include <time.h>

#include "core/engine.hpp"
#include "experiments/config.hpp"
#include "experiments/protocols/campaign.hpp"
#include "ledger/ledger.hpp"
#include "tests/bench/shape_scene.hpp"

namespace {

using namespace jamlab;

/// CPU time of this process [s]: on a shared machine it counts what the run
/// itself spent, where wall time also counts the waits for a core.
double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

/// The profiled region: callgrind's --toggle-collect names this function.
[[gnu::noinline]] void run_steps(core::Engine& e, long steps) { e.step(steps); }

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4 || argc > 5) {
    std::fprintf(stderr, "usage: jamlab_shape_steps SHAPE(0|1|2) STEPS CACHE_DIR [THREADS]\n");
    return 2;
  }
  const int shape = std::atoi(argv[1]);
  const long steps = std::atol(argv[2]);
  const int threads = argc == 5 ? std::atoi(argv[4]) : 1;
  if (shape < 0 || shape > 2 || steps < 0 || threads < 1) {
    std::fprintf(stderr, "jamlab_shape_steps: SHAPE must be 0, 1 or 2, STEPS >= 0, THREADS >= 1\n");
    return 2;
  }
  experiments::Config c = bench::shape_config(shape);
  const std::filesystem::path dir = std::filesystem::path(argv[3]) / ("shape-" + std::to_string(shape) + ".ledger");
  if (!std::filesystem::exists(dir)) {
    std::filesystem::create_directories(dir.parent_path());
    experiments::StepResult r;
    const std::atomic<bool> stop{false};
    std::unique_ptr<core::Engine> e = experiments::prepare(experiments::resolve(c), r, &stop, {});
    ledger::Ledger::create(dir, experiments::ledger_config_json(c), ledger::Provenance::current(1), e->checkpoint(),
                           r.record, r.observables);
  }
  const core::Checkpoint cp = ledger::Ledger::open(dir).read_state(0);
  core::Scene scene = experiments::resolve(c).campaign;
  scene.threads = threads;
  core::Engine e(scene, cp);
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = cpu_seconds();
  run_steps(e, steps);
  const double cpu = cpu_seconds() - c0;
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const core::NarrowPhaseCounters k = e.narrow_phase_counters();
  const double n = static_cast<double>(e.grains().size());
  std::printf("%s steps %ld threads %d state_hash %s\n", bench::shape_label(shape), steps, threads,
              ledger::state_hash(e.checkpoint()).hex().c_str());
  const double gs = steps > 0 ? n * static_cast<double>(steps) : 1.0;
  std::printf("ns_per_grain_step wall %.1f cpu %.1f contacts_per_grain %.3f\n", 1e9 * s / gs, 1e9 * cpu / gs,
              2.0 * static_cast<double>(e.diagnostics().contacts) / n);
  std::printf("narrow phase: calls %llu separated %llu warm %llu cold %llu fallback %llu failed %llu "
              "warm_rejected %llu newton_iterations %llu\n",
              (unsigned long long)k.calls, (unsigned long long)k.separated, (unsigned long long)k.converged_warm,
              (unsigned long long)k.converged_cold, (unsigned long long)k.converged_fallback,
              (unsigned long long)k.failed, (unsigned long long)k.warm_rejected,
              (unsigned long long)k.newton_iterations);
  return 0;
}
