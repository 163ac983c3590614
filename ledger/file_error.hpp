#pragma once
/// \file file_error.hpp
/// Internal: a problem with one ledger file — an Error whose message is the
/// usual one line, that also carries the damaged field and the bare reason
/// separately (verify() turns them into a Problem).
#include <string>

#include "ledger/error.hpp"

namespace jamlab::ledger::detail {

/// An Error about one field of one file.
class FileError : public Error {
 public:
  /// `display`: file as shown in messages; `field`: HDF5 path or seal part.
  FileError(ErrorKind kind, const std::string& display, std::string field, std::string reason)
      : Error(kind, display + ", field " + field + ": " + reason), field_(std::move(field)), reason_(std::move(reason)) {}
  /// The damaged field.
  const std::string& field() const { return field_; }
  /// What is wrong with it.
  const std::string& reason() const { return reason_; }

 private:
  std::string field_, reason_;
};

}  // namespace jamlab::ledger::detail
