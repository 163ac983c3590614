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
  double max_force_ratio = 1.0e-2;   ///< largest |net force| / (m g) of any constrained grain
  /// Largest |net force| / (m g) of a free grain (fewer than
  /// `constrained_contacts` contacts). Looser, because a grain rolling on two
  /// neighbours or rocking in its pocket keeps an undamped motion whose net
  /// force stays at a few per cent of its weight (0.06 measured in the paper
  /// campaign); a falling grain (1) or one that a removal knocked out of
  /// balance (the lost contact's force, of the order of its weight) is still caught.
  double free_force_ratio = 1.0e-1;
  /// Force-bearing contacts a grain needs to count as constrained in
  /// `kinetic_ratio`. Three, because a frictional grain with only two contacts
  /// keeps a zero-stiffness mode: a rotation about the axis through its two
  /// contact points moves neither contact point, so neither the tangential
  /// spring nor any damping resists it, and without rolling resistance such a
  /// grain can rock or roll in its pocket indefinitely (docs/physics.md).
  int constrained_contacts = 3;
};

/// The measured certificate; all ratios are dimensionless.
struct StabilityCertificate {
  /// Mean (½mv² + ½Iω²) / (m g R) over constrained grains (at least
  /// StabilityThresholds::constrained_contacts force-bearing contacts). Grains
  /// with fewer contacts (a sphere rolling on the floor, a rattler, a grain
  /// rocking on two neighbours) can keep a neutral rolling or spinning mode
  /// forever without any rolling resistance in the model; they are reported apart.
  double kinetic_ratio = 0;
  double unbalanced_force = 0;   ///< mean |F_net| / mean |F_contact|
  double unbalanced_torque = 0;  ///< mean |τ_net| / (mean |F_contact| · mean R)
  double sliding_fraction = 0;   ///< sliding contacts / force-bearing contacts
  double max_force_ratio = 0;    ///< max over constrained grains of |F_net| / (m g): catches what a mean hides
  std::int64_t free_grains = 0;  ///< grains with fewer than `constrained_contacts` force-bearing contacts
  double free_kinetic_ratio = 0; ///< largest kinetic ratio among free grains (informational)
  double free_force_ratio = 0;   ///< max over free grains of |F_net| / (m g): catches a falling grain
  std::int64_t contacts = 0;     ///< force-bearing grain–grain plus grain–wall contacts
  std::int64_t grains = 0;       ///< grains present
  bool passed = false;           ///< every measure within its threshold

  /// Evaluate `passed` against thresholds.
  bool check(const StabilityThresholds& t) const {
    return kinetic_ratio <= t.kinetic_ratio && unbalanced_force <= t.unbalanced_force &&
           unbalanced_torque <= t.unbalanced_torque && sliding_fraction <= t.sliding_fraction &&
           max_force_ratio <= t.max_force_ratio && free_force_ratio <= t.free_force_ratio;
  }
};

}  // namespace jamlab::core
