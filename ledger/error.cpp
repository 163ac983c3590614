#include "ledger/error.hpp"

#include <cerrno>
#include <cstring>

namespace jamlab::ledger {

void throw_errno(const std::string& what) {
  const int e = errno;
  throw Error(ErrorKind::Io, what + ": " + std::strerror(e));
}

}  // namespace jamlab::ledger
