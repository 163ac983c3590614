#pragma once
/// \file lock.hpp
/// Internal: the single-writer lock of a ledger folder (file `lock`).
///
/// The lock is an flock(2) on `lock`, held for the writer's lifetime: the
/// kernel drops it when the process dies, however it dies, so a lock left by
/// a killed writer is never live. The file's content ("pid P\nhost H\nsince T\n")
/// only names the holder in messages; it is emptied on a clean release and
/// left behind by a crash, which is how a stale lock is recognised (and then
/// taken over). On a network file system where another host wrote the content
/// and flock cannot be trusted, the lock is refused rather than guessed.
#include <filesystem>
#include <string>

namespace jamlab::ledger {

/// Holder of the writer lock; releases it on destruction. Move-only.
class WriterLock {
 public:
  /// Take the lock of ledger folder `dir`; throws Error(Locked) naming the
  /// holder's pid, host and start time when another writer holds it.
  static WriterLock acquire(const std::filesystem::path& dir);
  WriterLock() = default;
  ~WriterLock();
  WriterLock(WriterLock&& o) noexcept;
  WriterLock& operator=(WriterLock&& o) noexcept;
  WriterLock(const WriterLock&) = delete;
  WriterLock& operator=(const WriterLock&) = delete;
  /// True while the lock is held.
  bool held() const { return fd_ >= 0; }
  /// When a stale lock was taken over: "took over the stale lock of pid P on host H (since T)", else "".
  const std::string& takeover_note() const { return note_; }
  /// Release now (empties the file, drops the flock).
  void release();

 private:
  void release_fd_only();
  int fd_ = -1;
  std::string note_;
};

}  // namespace jamlab::ledger
