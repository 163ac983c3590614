#include "ledger/step_hash.hpp"

#include <xxhash.h>

#include <cstdint>
#include <cstring>
#include <vector>

namespace jamlab::ledger {

namespace {
void put_u64(std::vector<std::uint8_t>& out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));  // little-endian
}
void put_text(std::vector<std::uint8_t>& out, std::string_view s) {
  put_u64(out, s.size());  // length prefix: ("ab","c") and ("a","bc") must differ
  out.insert(out.end(), s.begin(), s.end());
}
}  // namespace

Hash128 step_hash(const Hash128& parent, std::string_view parameters, const RngKey& rng,
                  std::string_view code_revision) {
  std::vector<std::uint8_t> b;
  b.reserve(64 + parameters.size() + code_revision.size());
  const char tag[] = "jamlab-step-hash-v1";  // domain separation from state hashes
  b.insert(b.end(), tag, tag + sizeof tag - 1);
  put_u64(b, parent.high);
  put_u64(b, parent.low);
  put_text(b, parameters);
  put_u64(b, rng.seed);
  put_u64(b, rng.purpose);
  put_text(b, code_revision);
  const XXH128_hash_t h = XXH3_128bits(b.data(), b.size());
  return {h.high64, h.low64};
}

bool parse_hash(std::string_view hex, Hash128& out) {
  if (hex.size() != 32) return false;
  std::uint64_t w[2] = {0, 0};
  for (std::size_t i = 0; i < 32; ++i) {
    const char c = hex[i];
    int d;
    if (c >= '0' && c <= '9') d = c - '0';
    else if (c >= 'a' && c <= 'f') d = c - 'a' + 10;
    else if (c >= 'A' && c <= 'F') d = c - 'A' + 10;
    else return false;
    w[i / 16] = (w[i / 16] << 4) | static_cast<std::uint64_t>(d);
  }
  out = {w[0], w[1]};
  return true;
}

}  // namespace jamlab::ledger
