#include "ledger/fs_util.hpp"

#include <fcntl.h>
#include <pwd.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>

#include "ledger/error.hpp"

namespace jamlab::ledger::fs {

namespace {
/// Owns a file descriptor.
struct Fd {
  int fd = -1;
  explicit Fd(int f) : fd(f) {}
  ~Fd() { if (fd >= 0) ::close(fd); }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
};
}  // namespace

void fsync_file(const std::filesystem::path& p) {
  Fd f(::open(p.c_str(), O_RDONLY | O_CLOEXEC));
  if (f.fd < 0) throw_errno("cannot open " + p.string() + " to fsync it");
  if (::fsync(f.fd) != 0) throw_errno("fsync of " + p.string() + " failed");
}

void fsync_dir(const std::filesystem::path& p) {
  Fd f(::open(p.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  if (f.fd < 0) throw_errno("cannot open folder " + p.string() + " to fsync it");
  // Some file systems reject fsync on folders (EINVAL); their renames are
  // then as durable as the file system makes them, and there is nothing more to do.
  if (::fsync(f.fd) != 0 && errno != EINVAL) throw_errno("fsync of folder " + p.string() + " failed");
}

void rename(const std::filesystem::path& from, const std::filesystem::path& to) {
  if (::rename(from.c_str(), to.c_str()) != 0) throw_errno("cannot rename " + from.string() + " to " + to.string());
}

std::vector<std::uint8_t> read_prefix(const std::filesystem::path& p, std::size_t n) {
  Fd f(::open(p.c_str(), O_RDONLY | O_CLOEXEC));
  if (f.fd < 0) throw_errno("cannot open " + p.string());
  std::vector<std::uint8_t> out(n);
  std::size_t got = 0;
  while (got < n) {
    const ssize_t r = ::read(f.fd, out.data() + got, n - got);
    if (r < 0) {
      if (errno == EINTR) continue;
      throw_errno("cannot read " + p.string());
    }
    if (r == 0) break;
    got += static_cast<std::size_t>(r);
  }
  out.resize(got);
  return out;
}

std::vector<std::uint8_t> read_all(const std::filesystem::path& p) {
  const auto size = fs::file_size(p);
  if (!size) throw Error(ErrorKind::Io, "cannot read " + p.string() + ": not a regular file");
  auto out = read_prefix(p, static_cast<std::size_t>(*size));
  return out;
}

void pwrite_and_sync(const std::filesystem::path& p, std::uint64_t offset, const std::vector<std::uint8_t>& bytes) {
  Fd f(::open(p.c_str(), O_WRONLY | O_CLOEXEC));
  if (f.fd < 0) throw_errno("cannot open " + p.string() + " for writing");
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t r = ::pwrite(f.fd, bytes.data() + done, bytes.size() - done, static_cast<off_t>(offset + done));
    if (r < 0) {
      if (errno == EINTR) continue;
      throw_errno("cannot write " + p.string());
    }
    done += static_cast<std::size_t>(r);
  }
  if (::fsync(f.fd) != 0) throw_errno("fsync of " + p.string() + " failed");
}

std::optional<std::uint64_t> file_size(const std::filesystem::path& p) {
  struct stat st;
  if (::stat(p.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return std::nullopt;
  return static_cast<std::uint64_t>(st.st_size);
}

std::string step_file_name(std::int64_t k) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06lld.h5", static_cast<long long>(k));
  return buf;
}

std::optional<std::int64_t> parse_step_file_name(const std::string& name) {
  if (name.size() < 4 || name.compare(name.size() - 3, 3, ".h5") != 0) return std::nullopt;
  const std::string digits = name.substr(0, name.size() - 3);
  if (digits.size() < 6 || digits.size() > 18) return std::nullopt;
  std::int64_t k = 0;
  for (char c : digits) {
    if (c < '0' || c > '9') return std::nullopt;
    k = k * 10 + (c - '0');
  }
  if (step_file_name(k) != name) return std::nullopt;  // one spelling per step: no "0000001.h5"
  return k;
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string host_name() {
  char buf[256] = {0};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

std::string user_name() {
  if (const passwd* pw = ::getpwuid(::getuid()); pw && pw->pw_name) return pw->pw_name;
  if (const char* u = std::getenv("USER")) return u;
  return "unknown";
}

bool process_alive(long pid) {
  if (pid <= 0) return false;
  if (::kill(static_cast<pid_t>(pid), 0) == 0) return true;
  return errno == EPERM;  // exists, owned by someone else
}

}  // namespace jamlab::ledger::fs
