#pragma once
/// \file stability.hpp
/// The mechanical-stability certificate recorded with every relaxation.
#include <cstdint>

namespace jamlab::core {

/// Thresholds a certificate must meet; defaults documented in docs/physics.md.
struct StabilityThresholds {
  double kinetic_ratio = 1.0e-8;     ///< mean kinetic energy per grain / (m g R)
  double unbalanced_force = 1.0e-3;  ///< mean |net force| / mean |contact force|
  double unbalanced_torque = 1.0e-3; ///< mean |net torque| / (mean |contact force| · mean R)
  double sliding_fraction = 1.0;     ///< largest admissible fraction of contacts at the Coulomb limit
};

/// The measured certificate; all ratios are dimensionless.
struct StabilityCertificate {
  double kinetic_ratio = 0;      ///< mean (½mv² + ½Iω²) / (m g R) over grains
  double unbalanced_force = 0;   ///< mean |F_net| / mean |F_contact|
  double unbalanced_torque = 0;  ///< mean |τ_net| / (mean |F_contact| · mean R)
  double sliding_fraction = 0;   ///< sliding contacts / force-bearing contacts
  std::int64_t contacts = 0;     ///< force-bearing grain–grain plus grain–wall contacts
  std::int64_t grains = 0;       ///< grains present
  bool passed = false;           ///< all four below their thresholds

  /// Evaluate `passed` against thresholds.
  bool check(const StabilityThresholds& t) const {
    return kinetic_ratio <= t.kinetic_ratio && unbalanced_force <= t.unbalanced_force &&
           unbalanced_torque <= t.unbalanced_torque && sliding_fraction <= t.sliding_fraction;
  }
};

}  // namespace jamlab::core
