#pragma once
/// \file frames.hpp
/// Frames of a replayed relaxation, written as an H5MD-style HDF5 file:
/// particles/grains/{position,velocity,orientation,angular_velocity}/{value,step,time}
/// with value of shape [frame][grain][3 or 4], and particles/grains/id; the
/// same element layout as a step file, with a frame axis that grows.
#include <cstdint>
#include <filesystem>
#include <memory>

#include "core/grain_state.hpp"

namespace jamlab::ledger {

/// Appends frames to an HDF5 file, flushed after each. Not thread-safe.
class FrameWriter {
 public:
  /// Create `path` (replacing it) for grains with these ids (fixed during a
  /// relaxation). Throws ledger::Error(Io) when it cannot.
  FrameWriter(const std::filesystem::path& path, const core::GrainState& first);
  ~FrameWriter();
  FrameWriter(const FrameWriter&) = delete;
  FrameWriter& operator=(const FrameWriter&) = delete;
  /// Append the current state as a frame at integrator step `step`, time
  /// `time`; the grain count must be the first state's.
  void append(const core::GrainState& s, std::int64_t step, double time);
  /// Frames written so far.
  std::int64_t frames() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace jamlab::ledger
