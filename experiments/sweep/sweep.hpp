#pragma once
/// \file sweep.hpp
/// Sweeps: many independent campaigns from one spec (a base config, a grid
/// over config keys, named protocols, seeds), planned into a folder that is
/// the whole state of the sweep. Every executor (local processes, MPI ranks,
/// Slurm array indices) runs tasks through `jamlab sweep task DIR ID` and
/// learns what is done from the folder alone: no database, no daemon.
/// Layout and rules: docs/cli.md, "Sweeps".
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace jamlab::experiments::sweep {

namespace fs = std::filesystem;

/// A bad spec or sweep folder: one complete line (exit 2).
class SpecError : public std::runtime_error {
 public:
  /// Construct with a complete message.
  explicit SpecError(const std::string& msg) : std::runtime_error(msg) {}
};

/// The pseudo-key of the aspect-ratio helper: α = c/a of a spheroid with
/// semi-axes (a, a, c), c along the symmetry axis (docs/physics.md: α > 1
/// prolate, α < 1 oblate), at the spec's fixed volume-equivalent diameter.
inline constexpr const char* kAspectRatioKey = "grains.aspect_ratio";

/// Semi-axes (a, a, c) of the spheroid of aspect ratio `alpha` = c/a whose
/// volume is that of a sphere of diameter `d`: a = (d/2) α^(-1/3), c = (d/2) α^(2/3).
std::vector<double> spheroid_semi_axes(double alpha, double d);

/// One planned task.
struct Task {
  std::int64_t index = 0;      ///< position in sweep.json (the Slurm array index)
  std::string id;              ///< stable id: protocol, grid values, seed (a folder name)
  std::string protocol;        ///< protocol name
  std::uint64_t seed = 0;      ///< campaign seed
  nlohmann::ordered_json values; ///< the grid values of this task, key -> value
  std::string config;          ///< the resolved config (canonical JSON, every key)
  std::string config_hash;     ///< XXH3-128 of `config`, 32 hex digits
};

/// Expand a spec (JSON text; relative "base" paths resolve against
/// `spec_dir`) into its tasks, each config validated by the config parser.
/// Throws SpecError naming the key, value or task.
std::vector<Task> expand(const std::string& spec_text, const fs::path& spec_dir);

/// Write DIR/sweep.json and DIR/tasks/ID/config.json for every task. A DIR
/// already holding the same tasks (ids and hashes) is left as it is (returns
/// false); one holding a different sweep is refused (SpecError).
bool write_plan(const fs::path& dir, const std::string& spec_text, const std::vector<Task>& tasks);

/// Read DIR/sweep.json back. Throws SpecError when it is missing or malformed.
std::vector<Task> read_plan(const fs::path& dir);

/// The folder of task `id`: DIR/tasks/ID.
fs::path task_folder(const fs::path& dir, const std::string& id);
/// The ledger of task `id`: DIR/tasks/ID/ledger.
fs::path task_ledger(const fs::path& dir, const std::string& id);

/// What a task's status.json says (written atomically by `sweep task`).
struct TaskStatus {
  std::string state;           ///< "" (never started), "running", "done", "failed"
  std::int64_t attempts = 0;   ///< attempts started, over every executor and rerun
  int exit_code = -1;          ///< exit code of the last finished attempt (-1: none)
  std::string updated;         ///< UTC time of the last write
  std::string host;            ///< host of the last attempt
};

/// Read DIR/tasks/ID/status.json (a default TaskStatus when absent or unreadable).
TaskStatus read_status(const fs::path& dir, const std::string& id);
/// Replace DIR/tasks/ID/status.json atomically (write, fsync, rename).
void write_status(const fs::path& dir, const std::string& id, const TaskStatus& s);

/// The lock a running `sweep task` holds on DIR/tasks/ID/task.lock (flock:
/// released by the kernel however the process ends). Move-only.
class TaskLock {
 public:
  /// Try to take the lock; held() says whether it was taken.
  TaskLock(const fs::path& dir, const std::string& id);
  ~TaskLock();
  TaskLock(TaskLock&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }
  TaskLock& operator=(TaskLock&&) = delete;
  TaskLock(const TaskLock&) = delete;
  TaskLock& operator=(const TaskLock&) = delete;
  /// True when this object holds the lock.
  bool held() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

/// The state of a task as the folder shows it now: "running" (its lock is
/// held), "done", "failed" (its last attempt failed, or was killed: status
/// says running but nobody holds the lock) or "pending".
struct TaskView {
  std::string state;   ///< running, done, failed, pending
  TaskStatus status;   ///< status.json
  std::string detail;  ///< e.g. "exit 1", "killed or lost during attempt 2"
};

/// The view of task `id` of the sweep in `dir`.
TaskView view_task(const fs::path& dir, const std::string& id);

/// Find a task by id, or by its index when `key` is a number no id matches.
/// Throws SpecError when there is none.
const Task& find_task(const std::vector<Task>& tasks, const std::string& key);

/// Options of the Slurm script.
struct SlurmOptions {
  std::string partition;       ///< --partition ("": the cluster's default)
  std::string time = "1:00:00";///< --time per array index
  int cpus = 1;                ///< --cpus-per-task, also the task's --threads
  int max_parallel = 0;        ///< the array's %K throttle (0: none)
  std::string job_name = "jamlab-sweep"; ///< --job-name
};

/// The sbatch script running the tasks of `indices` as one job array, each
/// index `jamlab sweep task DIR ID` with the binary `jamlab`.
std::string slurm_script(const fs::path& dir, const std::vector<Task>& tasks, const std::vector<std::int64_t>& indices,
                         const SlurmOptions& o, const std::string& jamlab);

/// Slurm's --array list of `indices` ("0-3,7,9-10").
std::string array_ranges(const std::vector<std::int64_t>& indices);

}  // namespace jamlab::experiments::sweep
