/// \file determinism_probe.cpp
/// Runs the determinism scene in a fresh process and prints the 32-digit state
/// hash of the final checkpoint: `determinism_probe --threads N [--split]`.
/// With --split the run checkpoints at kDeterminismSplit, drops the engine,
/// restores from the checkpoint and continues (restart in the same process
/// as the probe, a different one from the test).
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "ledger/state_hash.hpp"
#include "tests/validation/determinism_scene.hpp"

int main(int argc, char** argv) {
  using namespace jamlab;
  int threads = 1;
  bool split = false;
  for (int k = 1; k < argc; ++k) {
    if (std::strcmp(argv[k], "--threads") == 0 && k + 1 < argc) {
      threads = std::atoi(argv[++k]);
    } else if (std::strcmp(argv[k], "--split") == 0) {
      split = true;
    } else {
      std::fprintf(stderr, "usage: %s --threads N [--split]\n", argv[0]);
      return 2;
    }
  }
  try {
    const core::Scene sc = validation::determinism_scene(threads);
    auto en = std::make_unique<core::Engine>(sc, validation::determinism_grains());
    if (split) {
      en->step(validation::kDeterminismSplit);
      const core::Checkpoint cp = en->checkpoint();
      en.reset();
      en = std::make_unique<core::Engine>(sc, cp);
      en->step(validation::kDeterminismSteps - validation::kDeterminismSplit);
    } else {
      en->step(validation::kDeterminismSteps);
    }
    std::printf("%s\n", ledger::state_hash(en->checkpoint()).hex().c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "determinism_probe: %s\n", e.what());
    return 1;
  }
  return 0;
}
