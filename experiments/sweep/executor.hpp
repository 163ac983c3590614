#pragma once
/// \file executor.hpp
/// Executors of a planned sweep: each task runs as a child process
/// `jamlab sweep task DIR ID` (its output appended to DIR/tasks/ID/log.txt),
/// so a task that fails or crashes never takes the others with it. What is
/// done is read from the folder (sweep.hpp), so any executor resumes another's work.
#include <atomic>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "experiments/sweep/sweep.hpp"

namespace jamlab::experiments::sweep {

/// How `sweep run` runs its tasks.
struct RunOptions {
  int jobs = 1;          ///< concurrent local child processes
  int retries = 2;       ///< further attempts of a failed task in this run
  int threads = 0;       ///< --threads passed to each task (0: none)
  std::string jamlab;    ///< the jamlab binary the children run
  bool quiet = false;    ///< no per-task lines
};

/// The queue of one run: the tasks not done when it starts, each attempted
/// up to 1 + retries times; tasks another process is running are skipped.
class Scheduler {
 public:
  /// Queue the tasks of `dir` that are neither done nor running elsewhere.
  Scheduler(const fs::path& dir, const std::vector<Task>& tasks, int retries, bool quiet);
  /// The next task to start, or "" when none is queued now.
  std::string next();
  /// Record that an attempt of `id` ended with `code` (requeued if it failed and attempts remain).
  void finished(const std::string& id, int code, double seconds);
  /// True when nothing is queued and nothing is outstanding.
  bool all_finished() const { return queue_.empty() && outstanding_ == 0; }
  /// Drop the queue (after a stop request); outstanding tasks still report.
  void drain() { queue_.clear(); }
  /// The final line and exit code: 0 when every task of the sweep is done.
  int summary() const;

 private:
  fs::path dir_;
  const std::vector<Task>& tasks_;
  int retries_;
  bool quiet_;
  std::deque<std::string> queue_;
  std::map<std::string, int> attempts_;
  std::vector<std::string> failed_, elsewhere_;
  std::int64_t outstanding_ = 0, skipped_done_ = 0, completed_ = 0;
};

/// A `jamlab sweep task` child process.
struct TaskProcess {
  int pid = -1;      ///< its process id
  std::string id;    ///< the task
  double start = 0;  ///< monotonic start time [s]
};

/// Start `jamlab sweep task DIR ID` with output appended to DIR/tasks/ID/log.txt.
TaskProcess spawn_task(const fs::path& dir, const std::string& id, const RunOptions& o);
/// If `p` has exited, its exit code (128 + signal for a signal) and true.
bool poll_task(const TaskProcess& p, int& code);
/// Monotonic seconds.
double now_s();

/// Run the sweep with `o.jobs` local processes until every queued task has
/// finished or `stop` is raised (then the children get SIGTERM, which they
/// record as an interruption). Returns the Scheduler's exit code.
int run_local(const fs::path& dir, const std::vector<Task>& tasks, const RunOptions& o, std::atomic<bool>& stop);

/// True when this build has MPI (cmake -DJAMLAB_MPI=ON).
bool have_mpi();
/// Run the sweep over MPI ranks: rank 0 hands out task ids as ranks ask for
/// them (and runs `o.jobs` local processes itself, default 1), each
/// other rank runs one task process at a time. Returns on every rank; the
/// code is rank 0's summary, 0 on the others. Throws SpecError without MPI.
int run_mpi(const fs::path& dir, const std::vector<Task>& tasks, RunOptions o, std::atomic<bool>& stop);

}  // namespace jamlab::experiments::sweep
