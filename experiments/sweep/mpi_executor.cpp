// The MPI executor of sweeps (built with -DJAMLAB_MPI=ON): rank 0 hands out
// task ids on request; every rank runs tasks as child processes, so a task
// that fails or crashes costs one attempt, never a rank. Nothing blocks in
// MPI: idle ranks poll with a sleep, leaving the cores to the tasks (OpenMPI
// busy-waits inside blocking calls).
#include <mpi.h>

#include <chrono>
#include <cstdio>
#include <signal.h>
#include <string>
#include <thread>
#include <vector>

#include "experiments/sweep/executor.hpp"

namespace jamlab::experiments::sweep {

namespace {

enum Tag : int { kReady = 1, kResult = 2, kWork = 3, kStop = 4 };

void nap() { std::this_thread::sleep_for(std::chrono::milliseconds(50)); }

/// Wait for a message from rank 0 without spinning; returns its tag and text.
int receive_from_master(std::string& text) {
  while (true) {
    int flag = 0;
    MPI_Status st;
    MPI_Iprobe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
    if (flag) {
      int n = 0;
      MPI_Get_count(&st, MPI_CHAR, &n);
      text.assign(static_cast<std::size_t>(n), '\0');
      MPI_Recv(text.data(), n, MPI_CHAR, 0, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      return st.MPI_TAG;
    }
    nap();
  }
}

void send(const std::string& text, int to, int tag) {
  MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, to, tag, MPI_COMM_WORLD);
}

int worker(const fs::path& dir, const RunOptions& o, std::atomic<bool>& stop) {
  send("", 0, kReady);
  std::string id;
  while (receive_from_master(id) == kWork) {
    const TaskProcess p = spawn_task(dir, id, o);
    int code = 0;
    bool signalled = false;
    while (!poll_task(p, code)) {
      if (stop.load() && !signalled) {
        ::kill(p.pid, SIGTERM);
        signalled = true;
      }
      nap();
    }
    send(std::to_string(code) + " " + std::to_string(now_s() - p.start) + " " + id, 0, kResult);
  }
  return 0;
}

int master(const fs::path& dir, const std::vector<Task>& tasks, const RunOptions& o, int size,
           std::atomic<bool>& stop) {
  Scheduler sched(dir, tasks, o.retries, o.quiet);
  std::vector<int> idle;
  std::vector<TaskProcess> local;
  bool stopping = false;
  int stopped = 0;
  while (true) {
    if (stop.load() && !stopping) {
      stopping = true;
      sched.drain();
      for (const auto& p : local) ::kill(p.pid, SIGTERM);
      std::printf("sweep: stopping; a rerun resumes the running tasks\n");
      std::fflush(stdout);
    }
    // Messages from the workers: a request for work, or a result (which is one too).
    for (int flag = 1; flag;) {
      MPI_Status st;
      MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
      if (!flag) break;
      int n = 0;
      MPI_Get_count(&st, MPI_CHAR, &n);
      std::string text(static_cast<std::size_t>(n), '\0');
      MPI_Recv(text.data(), n, MPI_CHAR, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      if (st.MPI_TAG == kResult) {
        const auto a = text.find(' '), b = text.find(' ', a + 1);
        sched.finished(text.substr(b + 1), std::stoi(text.substr(0, a)), std::stod(text.substr(a + 1, b - a - 1)));
        if (stopping) sched.drain();
      }
      idle.push_back(st.MPI_SOURCE);
    }
    for (std::size_t i = 0; i < local.size();) {
      int code = 0;
      if (poll_task(local[i], code)) {
        sched.finished(local[i].id, code, now_s() - local[i].start);
        if (stopping) sched.drain();
        local.erase(local.begin() + static_cast<std::ptrdiff_t>(i));
      } else {
        ++i;
      }
    }
    while (!idle.empty()) {
      const std::string id = sched.next();
      if (id.empty()) break;
      send(id, idle.back(), kWork);
      idle.pop_back();
    }
    while (!stopping && static_cast<int>(local.size()) < o.jobs) {
      const std::string id = sched.next();
      if (id.empty()) break;
      local.push_back(spawn_task(dir, id, o));
    }
    if (sched.all_finished()) {
      // Every worker is idle now (each outstanding task was accounted for).
      for (int r : idle) send("", r, kStop);
      stopped += static_cast<int>(idle.size());
      idle.clear();
      if (stopped == size - 1) break;
    }
    nap();
  }
  const int code = sched.summary();
  return stopping ? 1 : code;
}

}  // namespace

bool have_mpi() { return true; }

int run_mpi(const fs::path& dir, const std::vector<Task>& tasks, RunOptions o, std::atomic<bool>& stop) {
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (!initialised) MPI_Init(nullptr, nullptr);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (o.jobs < 0) o.jobs = 1;
  int code = 0;
  if (rank == 0) {
    if (!o.quiet) std::printf("sweep: MPI with %d rank(s): rank 0 hands out tasks and runs %d itself\n", size, o.jobs);
    code = master(dir, tasks, o, size, stop);
  } else {
    o.quiet = true;
    code = worker(dir, o, stop);
  }
  MPI_Finalize();
  return code;
}

}  // namespace jamlab::experiments::sweep
