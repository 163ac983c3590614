#pragma once
/// \file narrow_phase_outcome.hpp
/// Internal to the narrow phase (narrow_phase.cpp, narrow_phase_walls.cpp):
/// the answer of a call that did not converge, shared by the pair solver and
/// the wall contacts so both count and report a failure the same way.
#include <algorithm>
#include <cstdint>

#include "core/narrow_phase.hpp"

namespace jamlab::core {

/// A failed call: counted, no contact (touching = false, depth 0: no force),
/// with the iterations spent (capped to the field's range).
inline ContactGeometry failed_contact(NarrowPhaseCounters& counters, int iterations) {
  ++counters.failed;
  ContactGeometry g;
  g.status = ContactStatus::Failed;
  g.iterations = static_cast<std::uint16_t>(std::min(iterations, 65535));
  return g;
}

}  // namespace jamlab::core
