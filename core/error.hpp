#pragma once
/// \file error.hpp
/// What core reports when it refuses or stops: the one exception type, and
/// the record of a contact whose narrow phase failed. Apart from the engine
/// so the kernel and the ledger need not include the engine's facade.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/grain_state.hpp"

namespace jamlab::core {

/// Why the engine refused or stopped.
enum class ErrorKind {
  InvalidScene,    ///< a scene or grain value out of range
  TimeStepTooLarge,///< dt above the stability limit and not forced
  BlowUp,          ///< non-finite values, runaway overlap or energy growth
  UnknownGrain,    ///< an id that is not present
};

/// The one exception type core throws; `what()` is a complete one-line message.
class Error : public std::runtime_error {
 public:
  /// Construct with a kind and a complete message.
  Error(ErrorKind kind, const std::string& msg) : std::runtime_error(msg), kind_(kind) {}
  /// The kind of failure.
  ErrorKind kind() const { return kind_; }

 private:
  ErrorKind kind_;
};

/// A contact whose narrow phase did not converge in some step (it carried no
/// force then), by stable ids, for replay.
struct ContactFailure {
  GrainId a = 0;           ///< grain (the smaller id of a pair)
  GrainId b = 0;           ///< other grain of a pair (unused for a wall)
  std::uint32_t wall = 0;  ///< wall index (when `with_wall`)
  bool with_wall = false;  ///< a grain–wall contact
  bool operator==(const ContactFailure&) const = default;
};

/// Sort failures into their canonical order (grain a, then walls after
/// pairs, then partner) and drop repeats: the order a ledger stores, whatever
/// order threads or merged runs found them in.
void canonicalise(std::vector<ContactFailure>& failures);

}  // namespace jamlab::core
