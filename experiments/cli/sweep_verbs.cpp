// sweep plan|task|run|status|slurm: many campaigns from one spec, on this
// machine, over MPI or as a Slurm job array (experiments/sweep/).
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include "experiments/cli/verbs.hpp"
#include "experiments/cli_support.hpp"
#include "experiments/config.hpp"
#include "experiments/sweep/executor.hpp"
#include "experiments/sweep/sweep.hpp"
#include "ledger/ledger.hpp"
#include "ledger/preparation.hpp"

namespace jamlab::experiments::cli {

namespace {

namespace fs = std::filesystem;
namespace sw = sweep;

/// Run `f`, turning a sweep's bad input into exit 2.
template <class F>
int guarded(F&& f) {
  try {
    return f();
  } catch (const sw::SpecError& e) {
    throw Failure{kBadInput, e.what()};
  }
}

std::string self_binary() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw Failure{kRunFailed, "cannot find the jamlab binary (/proc/self/exe): " + ec.message()};
  return p.string();
}

int verb_plan(const std::string& spec_path, const std::string& out, bool quiet) {
  std::ifstream in(spec_path, std::ios::binary);
  if (!in) throw Failure{kBadInput, "cannot read sweep spec " + spec_path};
  std::ostringstream text;
  text << in.rdbuf();
  const auto tasks = sw::expand(text.str(), fs::absolute(spec_path).parent_path());
  const bool wrote = sw::write_plan(out, text.str(), tasks);
  if (!quiet)
    std::printf("%s %s: %zu tasks (`jamlab sweep run %s --jobs K`, `jamlab sweep slurm %s`)\n",
                wrote ? "planned" : "unchanged", (fs::path(out) / "sweep.json").c_str(), tasks.size(), out.c_str(),
                out.c_str());
  return kOk;
}

/// True when the ledger at `led` holds every configured step.
bool ledger_complete(const fs::path& led) {
  std::error_code ec;
  if (!fs::is_directory(led, ec) || fs::is_empty(led, ec)) return false;
  try {
    const auto l = ledger::Ledger::open(led, ledger::Mode::Read);
    if (l.config().empty()) return false;
    return l.steps() > parse_stored_config(l.config()).campaign.removals;
  } catch (const std::exception&) {
    return false;
  }
}

int verb_task(const std::string& dir, const std::string& key, int threads, bool quiet) {
  const auto tasks = sw::read_plan(dir);
  const sw::Task& t = sw::find_task(tasks, key);
  const sw::TaskLock lock(dir, t.id);
  if (!lock.held())
    throw Failure{kBadInput, "task " + t.id + " is running in another process (it holds " +
                                 (sw::task_folder(dir, t.id) / "task.lock").string() + ")"};
  const fs::path led = sw::task_ledger(dir, t.id);
  sw::TaskStatus st = sw::read_status(dir, t.id);
  if (ledger_complete(led)) {
    if (st.state != "done") {
      st.state = "done";
      st.exit_code = 0;
      sw::write_status(dir, t.id, st);
    }
    if (!quiet) spdlog::info("task {} is complete; skipped", t.id);
    return kOk;
  }
  st.state = "running";
  st.attempts += 1;
  st.exit_code = -1;
  sw::write_status(dir, t.id, st);
  spdlog::info("task {} (index {}), attempt {}", t.id, t.index, st.attempts);
  std::error_code ec;
  const bool started = (fs::exists(led, ec) && !fs::is_empty(led, ec)) || ledger::preparation_exists(led);
  const int code = run_guarded([&] {
    return started ? resume_ledger(led.string(), threads, quiet)
                   : run_planned_task(t.config, led.string(), threads, quiet);
  });
  st.state = code == kOk ? "done" : "failed";
  st.exit_code = code;
  sw::write_status(dir, t.id, st);
  return code;
}

int verb_status(const std::string& dir, bool json) {
  const auto tasks = sw::read_plan(dir);
  std::map<std::string, int> count;
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (const auto& t : tasks) {
    const auto v = sw::view_task(dir, t.id);
    ++count[v.state];
    if (json)
      out.push_back({{"index", t.index},
                     {"id", t.id},
                     {"state", v.state},
                     {"attempts", v.status.attempts},
                     {"exit_code", v.status.exit_code},
                     {"detail", v.detail}});
    else
      std::printf("%4lld  %-8s %s%s\n", static_cast<long long>(t.index), v.state.c_str(), t.id.c_str(),
                  v.detail.empty() ? "" : ("  (" + v.detail + ")").c_str());
  }
  if (json)
    std::printf("%s\n", out.dump(1).c_str());
  else
    std::printf("%zu tasks: %d done, %d running, %d failed, %d pending\n", tasks.size(), count["done"],
                count["running"], count["failed"], count["pending"]);
  return kOk;
}

struct RunArgs {
  std::string dir;
  int jobs = -1;
  int retries = 2;
  bool mpi = false;
};

int verb_sweep_run(const RunArgs& a, int threads, bool quiet) {
  const auto tasks = sw::read_plan(a.dir);
  sw::RunOptions o;
  o.jobs = a.jobs;
  o.retries = a.retries;
  // One thread per task unless --threads says otherwise: K tasks then keep
  // K cores busy without spinning against each other (OpenMP's default
  // would start a thread per core in every task). Results do not depend on it.
  o.threads = threads > 0 ? threads : 1;
  o.quiet = quiet;
  o.jamlab = self_binary();
  if (a.mpi) return sw::run_mpi(a.dir, tasks, o, stop_flag());
  if (o.jobs < 1) o.jobs = 1;
  return sw::run_local(a.dir, tasks, o, stop_flag());
}

struct SlurmArgs {
  std::string dir;
  sw::SlurmOptions o;
  bool all = false;
};

/// An sbatch option value must not break the script it goes into.
void check_word(const std::string& option, const std::string& v) {
  for (char ch : v)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == ':' || ch == '-' || ch == '_' || ch == '.' || ch == ','))
      throw Failure{kBadInput, option + " \"" + v + "\": only letters, digits and :-_., are allowed"};
}

int verb_slurm(const SlurmArgs& a) {
  check_word("--partition", a.o.partition);
  check_word("--time", a.o.time);
  check_word("--job-name", a.o.job_name);
  if (a.o.time.empty() || a.o.job_name.empty()) throw Failure{kBadInput, "--time and --job-name must not be empty"};
  // The folder and binary go into #SBATCH lines and a shell command unquoted.
  for (const std::string& path : {fs::absolute(a.dir).string(), self_binary()})
    if (path.find_first_of(" \t\n'\"$`\\;&|<>*?()[]{}#%") != std::string::npos)
      throw Failure{kBadInput, "path " + path + " has a space or shell character; a Slurm script needs a plain path"};
  const auto tasks = sw::read_plan(a.dir);
  std::vector<std::int64_t> indices;
  for (const auto& t : tasks)
    if (a.all || sw::view_task(a.dir, t.id).state != "done") indices.push_back(t.index);
  if (indices.empty()) {
    std::printf("every task of %s is done; no script written\n", a.dir.c_str());
    return kOk;
  }
  std::error_code ec;
  fs::create_directories(fs::path(a.dir) / "slurm", ec);
  const fs::path p = fs::path(a.dir) / "sweep.sbatch";
  {
    std::ofstream out(p);
    out << sw::slurm_script(a.dir, tasks, indices, a.o, self_binary());
    if (!out) throw Failure{kBadInput, "cannot write " + p.string()};
  }
  fs::permissions(p, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add, ec);
  std::printf("wrote %s: %zu of %zu tasks as array %s; submit with `sbatch %s`\n", p.c_str(), indices.size(),
              tasks.size(), sw::array_ranges(indices).c_str(), p.c_str());
  return kOk;
}

}  // namespace

void add_sweep_verbs(CLI::App& app, const Globals& g, Action& chosen) {
  auto* sweep = app.add_subcommand("sweep", "many campaigns from one spec: plan, run (local, MPI), Slurm, status");
  sweep->require_subcommand(1);

  struct PlanArgs {
    std::string spec, out;
  };
  auto pa = std::make_shared<PlanArgs>();
  auto* plan = sweep->add_subcommand("plan", "expand a sweep spec into DIR/sweep.json and one task folder per task");
  plan->add_option("spec", pa->spec, "sweep spec (JSON: base, grid, protocols, seeds; docs/cli.md)")->required();
  plan->add_option("--out", pa->out, "sweep folder to create")->required();
  plan->callback([pa, &g, &chosen] {
    chosen = [pa, &g] { return guarded([&] { return verb_plan(pa->spec, pa->out, g.quiet); }); };
  });

  struct TaskArgs {
    std::string dir, id;
  };
  auto ta = std::make_shared<TaskArgs>();
  auto* task = sweep->add_subcommand("task", "run or resume one task's ledger (a complete one is skipped)");
  task->add_option("dir", ta->dir, "sweep folder")->required();
  task->add_option("id", ta->id, "task id (or its index in sweep.json)")->required();
  task->callback([ta, &g, &chosen] {
    chosen = [ta, &g] { return guarded([&] { return verb_task(ta->dir, ta->id, g.threads, g.quiet); }); };
  });

  auto ra = std::make_shared<RunArgs>();
  auto* run = sweep->add_subcommand("run", "run every task not done, K local processes (or over MPI ranks)");
  run->add_option("dir", ra->dir, "sweep folder")->required();
  run->add_option("--jobs,-j", ra->jobs, "concurrent task processes (default 1; with --mpi, those of rank 0, each other rank runs one)")
      ->check(integer_in(0, 4096));
  run->add_option("--retries", ra->retries, "further attempts of a failed task (default 2)")->check(integer_in(0, 100));
  run->add_flag("--mpi", ra->mpi, "under mpirun: rank 0 hands out tasks to the ranks (build with -DJAMLAB_MPI=ON)");
  run->callback([ra, &g, &chosen] {
    chosen = [ra, &g] { return guarded([&] { return verb_sweep_run(*ra, g.threads, g.quiet); }); };
  });

  auto status_dir = std::make_shared<std::string>();
  auto status_json = std::make_shared<bool>(false);
  auto* status = sweep->add_subcommand("status", "list the tasks: done, running, failed, pending");
  status->add_option("dir", *status_dir, "sweep folder")->required();
  status->add_flag("--json", *status_json, "one JSON array on stdout");
  status->callback([status_dir, status_json, &chosen] {
    chosen = [status_dir, status_json] { return guarded([&] { return verb_status(*status_dir, *status_json); }); };
  });

  auto sa = std::make_shared<SlurmArgs>();
  auto* slurm = sweep->add_subcommand("slurm", "write DIR/sweep.sbatch: a job array, one index per task not done");
  slurm->add_option("dir", sa->dir, "sweep folder")->required();
  slurm->add_option("--partition", sa->o.partition, "Slurm partition (default: the cluster's)");
  slurm->add_option("--time", sa->o.time, "time limit per task (Slurm format, default 1:00:00)");
  slurm->add_option("--cpus", sa->o.cpus, "cpus per task, also its --threads (default 1)")->check(integer_in(1, 4096));
  slurm->add_option("--max-parallel", sa->o.max_parallel, "array throttle %K (default: none)")
      ->check(integer_in(0, 1000000));
  slurm->add_option("--job-name", sa->o.job_name, "job name (default jamlab-sweep)");
  slurm->add_flag("--all", sa->all, "every task, done ones too (they are skipped at run time)");
  slurm->callback([sa, &chosen] {
    chosen = [sa] { return guarded([&] { return verb_slurm(*sa); }); };
  });
}

}  // namespace jamlab::experiments::cli
