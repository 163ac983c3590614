// The writer lock: one writer at a time, readers never blocked, stale locks
// of dead writers taken over, a lock from another host never guessed away.
#include <gtest/gtest.h>

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

#include "ledger/ledger.hpp"
#include "ledger_test_support.hpp"

extern char** environ;

namespace jamlab::ledger::test {
namespace {

std::string read_text(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string host() {
  char b[256] = {0};
  ::gethostname(b, sizeof b - 1);
  return b;
}

TEST(Lock, SecondWriterInThisProcessIsRefused) {
  TempDir tmp;
  auto w = Ledger::create(tmp / "l.ledger", "{}", Provenance::current(1), synthetic_checkpoint(20, 1), sample_record(0));
  try {
    Ledger::open(tmp / "l.ledger", Mode::Write);
    FAIL() << "second writer accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Locked);
    const std::string m = e.what();
    EXPECT_NE(m.find("pid " + std::to_string(::getpid())), std::string::npos) << m;
    EXPECT_NE(m.find(host()), std::string::npos) << m;
  }
  // Readers need no lock, and see the writer's commits.
  auto r = Ledger::open(tmp / "l.ledger", Mode::Read);
  w.append(synthetic_checkpoint(19, 1, 1), sample_record(1));
  EXPECT_EQ(Ledger::open(tmp / "l.ledger").steps(), 2);
  EXPECT_THROW(r.append(synthetic_checkpoint(19, 1, 1), sample_record(1)), Error);
  // Released cleanly: the next writer needs no takeover.
  w.close();
  EXPECT_EQ(read_text(tmp / "l.ledger/lock"), "");
  const auto w2 = Ledger::open(tmp / "l.ledger", Mode::Write);
  EXPECT_TRUE(w2.notes().empty()) << w2.notes().front();
}

TEST(Lock, WriterInAnotherProcessIsRefusedThenTakenOverWhenKilled) {
  TempDir tmp;
  const auto dir = tmp / "p.ledger";
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fds[1], 1);
  posix_spawn_file_actions_addclose(&fa, fds[0]);
  const std::string exe = JAMLAB_LEDGER_CRASH_HARNESS, d = dir.string();
  std::vector<char*> argv = {const_cast<char*>(exe.c_str()), const_cast<char*>("writer"), const_cast<char*>(d.c_str()),
                             const_cast<char*>("50"), const_cast<char*>("3"), const_cast<char*>("1000000"),
                             const_cast<char*>("-1"), const_cast<char*>("0"), nullptr};
  pid_t pid = -1;
  ASSERT_EQ(posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&fa);
  ::close(fds[1]);
  // Wait for the child's first commit report.
  char c = 0;
  std::string line;
  while (::read(fds[0], &c, 1) == 1 && c != '\n') line += c;
  ASSERT_EQ(line, "0");
  try {
    Ledger::open(dir, Mode::Write);
    ADD_FAILURE() << "second writer accepted while pid " << pid << " writes";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Locked);
    EXPECT_NE(std::string(e.what()).find("pid " + std::to_string(pid) + " on host " + host()), std::string::npos)
        << e.what();
  }
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ::close(fds[0]);
  const auto w = Ledger::open(dir, Mode::Write);
  bool took_over = false;
  for (const auto& n : w.notes()) took_over = took_over || n.find("stale lock of pid " + std::to_string(pid)) != std::string::npos;
  EXPECT_TRUE(took_over);
  EXPECT_NE(read_text(dir / "lock").find("pid " + std::to_string(::getpid())), std::string::npos);
  EXPECT_TRUE(w.verify().empty()) << problems_text(w.verify());
}

TEST(Lock, StaleLockOfADeadPidIsTakenOver) {
  TempDir tmp;
  const auto dir = tmp / "s.ledger";
  { Ledger::create(dir, "{}", Provenance::current(1), synthetic_checkpoint(20, 1), sample_record(0)); }
  write_file(dir / "lock", "pid 999999999\nhost " + host() + "\nsince 2026-01-01T00:00:00Z\n");
  const auto w = Ledger::open(dir, Mode::Write);
  ASSERT_EQ(w.notes().size(), 1u);
  EXPECT_NE(w.notes()[0].find("took over the stale lock of pid 999999999 on host " + host()), std::string::npos)
      << w.notes()[0];
  EXPECT_NE(read_text(dir / "lock").find("pid " + std::to_string(::getpid())), std::string::npos);
}

TEST(Lock, LockWrittenOnAnotherHostIsNotGuessedAway) {
  TempDir tmp;
  const auto dir = tmp / "h.ledger";
  { Ledger::create(dir, "{}", Provenance::current(1), synthetic_checkpoint(20, 1), sample_record(0)); }
  write_file(dir / "lock", "pid 4242\nhost elsewhere.example\nsince 2026-01-01T00:00:00Z\n");
  try {
    Ledger::open(dir, Mode::Write);
    FAIL() << "lock of another host taken over";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Locked);
    const std::string m = e.what();
    EXPECT_NE(m.find("pid 4242 on host elsewhere.example"), std::string::npos) << m;
    EXPECT_NE(m.find("delete"), std::string::npos) << m;
  }
  EXPECT_NO_THROW(Ledger::open(dir, Mode::Read));
}

}  // namespace
}  // namespace jamlab::ledger::test
