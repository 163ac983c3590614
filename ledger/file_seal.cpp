#include "ledger/file_seal.hpp"

#include <xxhash.h>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <sstream>

#include "ledger/fs_util.hpp"
#include "ledger/h5_util.hpp"
#include "ledger/step_hash.hpp"

namespace jamlab::ledger::seal {

namespace {
constexpr char kMagic[] = "JAMLAB-LEDGER ";

std::string hex64(std::uint64_t v) {
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(v));
  return b;
}

bool parse_u64(std::string_view s, std::uint64_t& v, int base = 10) {
  if (s.empty()) return false;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v, base);
  return ec == std::errc() && p == s.data() + s.size();
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && line[i] == ' ') ++i;
    std::size_t j = i;
    // The object name is the rest of the line (it may contain spaces).
    if (out.size() == 4 && line.substr(0, 2) == "r ") j = line.size();
    else while (j < line.size() && line[j] != ' ') ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

Hash128 body_hash(const std::vector<std::uint8_t>& b, std::uint64_t from) {
  const XXH128_hash_t h = XXH3_128bits(b.data() + from, b.size() - from);
  return {h.high64, h.low64};
}
}  // namespace

void write(const std::filesystem::path& p, const std::string& kind, std::uint64_t userblock,
           std::vector<Range> ranges) {
  const auto bytes = fs::read_all(p);
  if (bytes.size() < userblock)
    throw Error(ErrorKind::Io, p.string() + ": file shorter than its user block after HDF5 closed it");
  for (std::uint64_t i = 0; i < userblock; ++i)
    if (bytes[i] != 0) throw Error(ErrorKind::Io, p.string() + ": user block is not empty; refusing to seal");
  std::ostringstream h;
  h << kMagic << "format " << kFormatVersion << ' ' << kind << '\n'
    << "userblock " << userblock << '\n'
    << "size " << bytes.size() << '\n'
    << "body-xxh3-128 " << body_hash(bytes, userblock).hex() << '\n';
  std::string head = h.str();
  // Data ranges first, object headers last: when space runs out, headers go.
  std::stable_sort(ranges.begin(), ranges.end(), [](const Range& a, const Range& b) {
    const bool ha = a.name.find("(object header)") != std::string::npos;
    const bool hb = b.name.find("(object header)") != std::string::npos;
    return ha < hb;
  });
  constexpr std::size_t kEndLine = 4 + 16 + 1;  // "end " + hex + "\n"
  for (auto& r : ranges) {
    if (r.offset < userblock || r.length == 0 || r.length > bytes.size() || r.offset > bytes.size() - r.length)
      continue;
    r.hash = XXH3_64bits(bytes.data() + r.offset, r.length);
    std::string line = "r " + hex64(r.hash) + ' ' + std::to_string(r.offset) + ' ' + std::to_string(r.length) + ' ' +
                       r.name + '\n';
    if (head.size() + line.size() + kEndLine > userblock) break;
    head += line;
  }
  head += "end " + hex64(XXH3_64bits(head.data(), head.size())) + '\n';
  std::vector<std::uint8_t> block(userblock, 0);
  std::copy(head.begin(), head.end(), block.begin());
  fs::pwrite_and_sync(p, 0, block);
}

Check check(const std::filesystem::path& p, const std::string& expected_kind, bool full) {
  Check c;
  auto bad = [&](ErrorKind k, std::string field, std::string msg) {
    c.ok = false;
    c.error = k;
    c.field = std::move(field);
    c.message = std::move(msg);
    return c;
  };
  const auto size = fs::file_size(p);
  if (!size) return bad(ErrorKind::Damaged, "file", "file missing");
  if (*size == 0) return bad(ErrorKind::Damaged, "file", "empty file (0 bytes)");
  std::vector<std::uint8_t> b;
  try {
    b = full ? fs::read_all(p) : fs::read_prefix(p, kStepUserblock);
  } catch (const Error& e) {
    return bad(ErrorKind::Damaged, "file", e.what());
  }
  const std::string_view text(reinterpret_cast<const char*>(b.data()), b.size());
  if (text.substr(0, sizeof kMagic - 1) != kMagic) {
    if (h5::is_hdf5(p))
      return bad(ErrorKind::NotALedger, "user block seal",
                 "an HDF5 file, but not one written by the jamlab ledger (no seal in its user block)");
    return bad(ErrorKind::NotALedger, "file", "not an HDF5 file (no HDF5 signature) and not a jamlab ledger file");
  }
  // Line 1: "JAMLAB-LEDGER format N kind". The version is checked before the
  // rest, whose layout a newer format may change.
  const std::size_t eol = text.find('\n');
  const auto first = split(text.substr(0, eol == std::string_view::npos ? 0 : eol));
  std::uint64_t fmt = 0;
  if (first.size() != 4 || first[1] != "format" || !parse_u64(first[2], fmt))
    return bad(ErrorKind::Damaged, "user block seal", "seal damaged (first line unreadable)");
  c.header.format = static_cast<int>(fmt);
  c.header.kind = std::string(first[3]);
  if (fmt > static_cast<std::uint64_t>(kFormatVersion) || fmt == 0)
    return bad(ErrorKind::FormatVersion, "user block seal",
               "written in ledger format version " + std::to_string(fmt) + "; this build reads format versions 1.." +
                   std::to_string(kFormatVersion) + " (use a newer jamlab)");
  // Remaining lines up to "end <xxh3-64 of everything before it>".
  std::size_t pos = eol + 1;
  bool ended = false;
  while (pos < text.size()) {
    const std::size_t e = text.find('\n', pos);
    if (e == std::string_view::npos) break;
    const std::string_view line = text.substr(pos, e - pos);
    const auto f = split(line);
    if (f.size() == 2 && f[0] == "end") {
      std::uint64_t hh = 0;
      if (!parse_u64(f[1], hh, 16) || hh != XXH3_64bits(text.data(), pos))
        return bad(ErrorKind::Damaged, "user block seal", "seal damaged (its own checksum does not match)");
      ended = true;
      pos = e + 1;
      break;
    }
    if (f.size() == 2 && f[0] == "userblock" && parse_u64(f[1], c.header.userblock)) {
    } else if (f.size() == 2 && f[0] == "size" && parse_u64(f[1], c.header.size)) {
    } else if (f.size() == 2 && f[0] == "body-xxh3-128" && parse_hash(f[1], c.header.body)) {
    } else if (f.size() == 5 && f[0] == "r") {
      Range r;
      r.name = std::string(f[4]);
      if (!parse_u64(f[1], r.hash, 16) || !parse_u64(f[2], r.offset) || !parse_u64(f[3], r.length))
        return bad(ErrorKind::Damaged, "user block seal", "seal damaged (bad range line)");
      c.header.ranges.push_back(std::move(r));
    } else {
      return bad(ErrorKind::Damaged, "user block seal", "seal damaged (unreadable line)");
    }
    pos = e + 1;
  }
  if (!ended) return bad(ErrorKind::Damaged, "user block seal", "seal damaged or truncated (no end line)");
  const std::uint64_t ub = c.header.userblock;
  if (ub < 512 || (ub & (ub - 1)) != 0 || ub > (1u << 20))
    return bad(ErrorKind::Damaged, "user block seal", "seal damaged (bad user block size)");
  if (c.header.kind != expected_kind)
    return bad(ErrorKind::NotALedger, "user block seal",
               "a jamlab " + c.header.kind + " file where a " + expected_kind + " file belongs");
  if (*size != c.header.size) {
    if (*size < c.header.size)
      return bad(ErrorKind::Damaged, "file size",
                 "truncated: " + std::to_string(*size) + " bytes of the " + std::to_string(c.header.size) +
                     " committed");
    return bad(ErrorKind::Damaged, "file size",
               std::to_string(*size) + " bytes, " + std::to_string(c.header.size) +
                   " committed (data appended after the commit)");
  }
  // The rest of the user block must be zeros (a flip there is a change too).
  const std::uint64_t scan_end = std::min<std::uint64_t>(ub, b.size());
  for (std::uint64_t i = pos; i < scan_end; ++i)
    if (b[i] != 0) return bad(ErrorKind::Damaged, "user block seal", "seal damaged (bytes after its end line)");
  if (!full) {
    c.ok = true;
    return c;
  }
  if (b.size() != c.header.size)
    return bad(ErrorKind::Damaged, "file size", "changed size while being read");
  if (body_hash(b, ub) == c.header.body) {
    c.ok = true;
    c.bytes = std::move(b);
    return c;
  }
  // Name the damaged objects: every range whose own hash fails.
  std::string fields;
  for (const auto& r : c.header.ranges) {
    if (r.length > b.size() || r.offset > b.size() - r.length) continue;  // overflow-safe
    if (XXH3_64bits(b.data() + r.offset, r.length) != r.hash) fields += (fields.empty() ? "" : ", ") + r.name;
  }
  if (fields.empty()) fields = "HDF5 metadata (superblock, B-trees or heaps: outside every dataset and object header)";
  return bad(ErrorKind::Damaged, fields, "content differs from its seal (bytes altered after the commit)");
}

}  // namespace jamlab::ledger::seal
