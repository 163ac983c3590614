// The local executor of sweeps: a queue and a pool of `jamlab sweep task` child processes.
#include "experiments/sweep/executor.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <thread>

extern char** environ;

namespace jamlab::experiments::sweep {

Scheduler::Scheduler(const fs::path& dir, const std::vector<Task>& tasks, int retries, bool quiet)
    : dir_(dir), tasks_(tasks), retries_(retries), quiet_(quiet) {
  for (const auto& t : tasks) {
    const TaskView v = view_task(dir, t.id);
    if (v.state == "done")
      ++skipped_done_;
    else if (v.state == "running")
      elsewhere_.push_back(t.id);
    else
      queue_.push_back(t.id);
  }
  if (!quiet_)
    std::printf("sweep: %zu tasks: %lld done already, %zu running elsewhere, %zu to run\n", tasks.size(),
                static_cast<long long>(skipped_done_), elsewhere_.size(), queue_.size());
  std::fflush(stdout);
}

std::string Scheduler::next() {
  if (queue_.empty()) return "";
  std::string id = queue_.front();
  queue_.pop_front();
  ++attempts_[id];
  ++outstanding_;
  return id;
}

void Scheduler::finished(const std::string& id, int code, double seconds) {
  --outstanding_;
  const int a = attempts_[id];
  if (code == 0) {
    ++completed_;
    if (!quiet_) std::printf("sweep: done   %s (%.1f s)\n", id.c_str(), seconds);
  } else if (a < 1 + retries_) {
    queue_.push_back(id);
    if (!quiet_)
      std::printf("sweep: failed %s (exit %d, %.1f s; log %s); retrying (attempt %d of %d)\n", id.c_str(), code,
                  seconds, (task_folder(dir_, id) / "log.txt").c_str(), a + 1, 1 + retries_);
  } else {
    failed_.push_back(id);
    if (!quiet_)
      std::printf("sweep: FAILED %s (exit %d after %d attempts; log %s)\n", id.c_str(), code, a,
                  (task_folder(dir_, id) / "log.txt").c_str());
  }
  std::fflush(stdout);
}

int Scheduler::summary() const {
  std::int64_t done = 0, pending = 0;
  for (const auto& t : tasks_) {
    const auto v = view_task(dir_, t.id);
    done += v.state == "done";
    pending += v.state == "pending";
  }
  std::printf("sweep: %lld of %zu tasks done; %zu failed in this run, %zu running elsewhere, %lld pending\n",
              static_cast<long long>(done), tasks_.size(), failed_.size(), elsewhere_.size(),
              static_cast<long long>(pending));
  for (const auto& id : failed_) std::printf("sweep: failed: %s\n", id.c_str());
  std::fflush(stdout);
  return done == static_cast<std::int64_t>(tasks_.size()) ? 0 : 1;
}

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

TaskProcess spawn_task(const fs::path& dir, const std::string& id, const RunOptions& o) {
  std::vector<std::string> args{o.jamlab, "sweep", "task", dir.string(), id, "--quiet"};
  if (o.threads > 0) {
    args.push_back("--threads");
    args.push_back(std::to_string(o.threads));
  }
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string log = (task_folder(dir, id) / "log.txt").string();
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  TaskProcess p;
  p.id = id;
  p.start = now_s();
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, o.jamlab.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw SpecError("cannot start " + o.jamlab + ": " + std::strerror(rc));
  p.pid = pid;
  return p;
}

bool poll_task(const TaskProcess& p, int& code) {
  int status = 0;
  const pid_t r = ::waitpid(p.pid, &status, WNOHANG);
  if (r != p.pid) return false;
  code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  return true;
}

int run_local(const fs::path& dir, const std::vector<Task>& tasks, const RunOptions& o, std::atomic<bool>& stop) {
  Scheduler sched(dir, tasks, o.retries, o.quiet);
  std::vector<TaskProcess> running;
  bool stopping = false;
  while (!sched.all_finished()) {
    if (stop.load() && !stopping) {
      stopping = true;
      sched.drain();
      for (const auto& p : running) ::kill(p.pid, SIGTERM);
      std::printf("sweep: stopping: %zu running task(s) asked to stop; a rerun resumes them\n", running.size());
      std::fflush(stdout);
    }
    while (!stopping && static_cast<int>(running.size()) < o.jobs) {
      const std::string id = sched.next();
      if (id.empty()) break;
      running.push_back(spawn_task(dir, id, o));
    }
    for (std::size_t i = 0; i < running.size();) {
      int code = 0;
      if (poll_task(running[i], code)) {
        sched.finished(running[i].id, stopping ? 1 : code, now_s() - running[i].start);
        if (stopping) sched.drain();
        running.erase(running.begin() + static_cast<std::ptrdiff_t>(i));
      } else {
        ++i;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  const int code = sched.summary();
  return stopping ? 1 : code;
}

#ifndef JAMLAB_HAVE_MPI
bool have_mpi() { return false; }
int run_mpi(const fs::path&, const std::vector<Task>&, RunOptions, std::atomic<bool>&) {
  throw SpecError("this jamlab was built without MPI: configure with cmake -DJAMLAB_MPI=ON (OpenMPI) for --mpi");
}
#endif

}  // namespace jamlab::experiments::sweep
