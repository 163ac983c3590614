#pragma once
/// \file setup.hpp
/// A config resolved once into what the protocols and verbs need of it: the
/// two core scenes, the container the analysis measures in, the measure
/// options and the box the ledger records. Every verb resolves its config
/// here once and passes the Setup on, so no caller re-derives a scene.
#include "analysis/packing.hpp"
#include "analysis/step_measures.hpp"
#include "core/scene.hpp"
#include "experiments/config.hpp"
#include "ledger/record.hpp"

namespace jamlab::experiments {

/// A config and everything derived from it, each derived in one place.
struct Setup {
  Config config;                     ///< the parsed config
  core::Scene preparation;           ///< the sedimentation's scene (preparation medium: μ, fluid)
  core::Scene campaign;              ///< the removals' scene (campaign medium); step 0 is measured in it too
  analysis::Container container;     ///< the container as the analysis sees it (the same for both media)
  analysis::MeasureOptions measure;  ///< bulk margin in metres and diameters, constrained contacts, periods
  ledger::Box box;                   ///< the box the ledger records (periodic x and y, or none)
};

/// Resolve a config: the scenes (walls, the phase's law and fluid, gravity,
/// integration, threads), container, measure options and box.
Setup resolve(Config c);

}  // namespace jamlab::experiments
