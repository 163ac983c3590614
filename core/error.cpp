#include "core/error.hpp"

#include <algorithm>
#include <tuple>

namespace jamlab::core {

void canonicalise(std::vector<ContactFailure>& failures) {
  auto key = [](const ContactFailure& c) { return std::tuple(c.a, c.with_wall, c.b, c.wall); };
  std::sort(failures.begin(), failures.end(),
            [&](const ContactFailure& x, const ContactFailure& y) { return key(x) < key(y); });
  failures.erase(std::unique(failures.begin(), failures.end()), failures.end());
}

}  // namespace jamlab::core
