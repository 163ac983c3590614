#pragma once
/// \file error.hpp
/// The one exception type the ledger throws.
#include <stdexcept>
#include <string>

namespace jamlab::ledger {

/// Why a ledger operation failed.
enum class ErrorKind {
  NotALedger,     ///< the path is not a jamlab ledger (missing, foreign or non-HDF5 files)
  FormatVersion,  ///< written by a newer (or unknown) ledger format version
  Locked,         ///< another writer holds the ledger
  Damaged,        ///< a committed file is unreadable, truncated or altered
  Usage,          ///< a call that is not valid in this state (read-only, bad step, ...)
  BuildMismatch,  ///< replay refused: the step was recorded by a different build
  Io,             ///< an operating-system call failed (disk full, permissions, ...)
};

/// Exception thrown by every ledger function; `what()` is one complete line
/// naming the ledger, file, step and field involved where known.
class Error : public std::runtime_error {
 public:
  /// Construct with a kind and a complete one-line message.
  Error(ErrorKind kind, const std::string& msg) : std::runtime_error(msg), kind_(kind) {}
  /// The kind of failure.
  ErrorKind kind() const { return kind_; }

 private:
  ErrorKind kind_;
};

/// Throw Error(Io) for a failed system call: "<what>: <strerror(errno)>".
[[noreturn]] void throw_errno(const std::string& what);

}  // namespace jamlab::ledger
