#include "ledger/lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <sstream>

#include "ledger/error.hpp"
#include "ledger/fs_util.hpp"

namespace jamlab::ledger {

namespace {
struct Holder {
  long pid = 0;
  std::string host, since;
  bool empty() const { return pid == 0 && host.empty(); }
  std::string str() const {
    return "pid " + std::to_string(pid) + " on host " + (host.empty() ? "?" : host) +
           (since.empty() ? "" : " (since " + since + ")");
  }
};

Holder read_holder(int fd) {
  std::string text;
  char buf[512];
  ssize_t n;
  off_t off = 0;
  while ((n = ::pread(fd, buf, sizeof buf, off)) > 0 && text.size() < 4096) {
    text.append(buf, static_cast<std::size_t>(n));
    off += n;
  }
  Holder h;
  std::istringstream in(text);
  std::string key;
  while (in >> key) {
    if (key == "pid") in >> h.pid;
    else if (key == "host") in >> h.host;
    else if (key == "since") in >> h.since;
    else in.ignore(4096, '\n');
  }
  return h;
}
}  // namespace

WriterLock WriterLock::acquire(const std::filesystem::path& dir) {
  const auto path = dir / "lock";
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw_errno("cannot open the lock file " + path.string());
  WriterLock lock;
  lock.fd_ = fd;
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int e = errno;
    const Holder h = read_holder(fd);
    lock.release_fd_only();
    if (e == EWOULDBLOCK)
      throw Error(ErrorKind::Locked, "ledger " + dir.string() + " is locked by another writer: " +
                                         (h.empty() ? std::string("holder unknown") : h.str()));
    errno = e;
    throw_errno("cannot lock " + path.string());
  }
  const Holder prev = read_holder(fd);
  const std::string me = fs::host_name();
  if (!prev.empty()) {
    // Content left behind: its writer did not release cleanly. On this host
    // the flock we now hold proves it is gone (flock is dropped at exit, and
    // a live pid here would be a reused one). From another host we cannot
    // tell, since flock may not reach across a network file system.
    if (!prev.host.empty() && prev.host != me) {
      lock.release_fd_only();
      throw Error(ErrorKind::Locked,
                  "ledger " + dir.string() + " is locked by " + prev.str() +
                      ", another host: cannot check whether that writer is alive; if it is not running, delete " +
                      path.string());
    }
    lock.note_ = "took over the stale lock of " + prev.str();
  }
  std::ostringstream c;
  c << "pid " << ::getpid() << "\nhost " << me << "\nsince " << fs::utc_now() << "\n";
  const std::string content = c.str();
  if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, content.data(), content.size(), 0) != static_cast<ssize_t>(content.size()) ||
      ::fsync(fd) != 0) {
    const int e = errno;
    lock.release_fd_only();
    errno = e;
    throw_errno("cannot write the lock file " + path.string());
  }
  return lock;
}

WriterLock::~WriterLock() { release(); }

WriterLock::WriterLock(WriterLock&& o) noexcept : fd_(o.fd_), note_(std::move(o.note_)) { o.fd_ = -1; }

WriterLock& WriterLock::operator=(WriterLock&& o) noexcept {
  if (this != &o) {
    release();
    fd_ = o.fd_;
    note_ = std::move(o.note_);
    o.fd_ = -1;
  }
  return *this;
}

void WriterLock::release() {
  if (fd_ < 0) return;
  // Empty content = released cleanly; the file itself stays (unlinking a
  // locked file lets a third process lock a new inode while a second one
  // still waits on the old).
  if (::ftruncate(fd_, 0) == 0) ::fsync(fd_);
  release_fd_only();
}

void WriterLock::release_fd_only() {
  if (fd_ >= 0) ::close(fd_);  // closing drops the flock
  fd_ = -1;
}

}  // namespace jamlab::ledger
