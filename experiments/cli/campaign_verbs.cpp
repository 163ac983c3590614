// run, resume, branch: the verbs that prepare packings and run removal campaigns into ledgers.
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <optional>

#include "core/engine.hpp"
#include "core/rng.hpp"
#include "experiments/protocols/campaign.hpp"
#include "experiments/cli/verbs.hpp"
#include "experiments/cli_support.hpp"
#include "experiments/config.hpp"
#include "ledger/ledger.hpp"
#include "ledger/preparation.hpp"

namespace jamlab::experiments::cli {

namespace {

namespace fs = std::filesystem;

void print_step(const ledger::StepRecord& r) {
  spdlog::info("step {}: removed {} (z = {}), phi {:.4f} -> {:.4f}, D_avg/R {:.3e}, {} relaxation steps{}", r.step,
               r.removed_id, r.removed_z, r.phi_before, r.phi_after, r.displacement_avg, r.relaxation_steps,
               r.certificate.hit_step_limit ? " (HIT THE LIMIT: not certified stable)" : "");
}

/// A fixed dt above the stability bound of the packing's contact network
/// (Engine::adaptive_limit) is allowed, but say so: between that bound and
/// a blow-up the detector sees, a packing can be shaken silently.
void warn_above_packing_bound(const core::Engine& e) {
  if (e.scene().integration.adaptive.enabled) return;
  const double bound = e.adaptive_limit();
  if (!(e.dt() > bound)) return;
  const double tc = e.limits().contact_time;
  spdlog::warn("dt = t_c/{:.1f} is above t_c/{:.1f}, the stability bound of this packing's contact network: "
               "stability is not guaranteed and an instability may shake the packing without a detected blow-up "
               "(measured at t_c/7 on 2000 spheres; docs/benchmarks.md, \"The adaptive time step against full dynamics\")",
               tc / e.dt(), tc / bound);
}

/// Run the campaign loop on an open ledger, with progress and the final word.
int campaign_loop(ledger::Ledger& led, const Setup& s, bool quiet) {
  auto engine = restore(led, led.steps() - 1, s);
  warn_above_packing_bound(*engine);
  Reporter rep(quiet);
  const CampaignStatus st = run_campaign(
      led, *engine, s, &stop_flag(), [&](const Progress& p) { rep(p); },
      [&](const ledger::StepRecord& stored) {
        rep.finish();
        if (!quiet) print_step(stored);
      });
  rep.finish();
  if (st == CampaignStatus::Interrupted) {
    spdlog::warn("interrupted: the ledger holds steps 0..{}; `jamlab resume {}` continues", led.steps() - 1,
                 led.dir().string());
    return kRunFailed;
  }
  spdlog::info("campaign complete: {} steps in {}", led.steps(), led.dir().string());
  return kOk;
}

/// Run control kept beside a preparation's checkpoints (not in the ledger's
/// config): the checkpoint period.
std::string run_info_json(const Config& c) {
  return nlohmann::json{{"checkpoint_every", c.preparation.checkpoint_every}}.dump();
}

/// Restore what run_info_json kept (keys it does not know are ignored).
void apply_run_info(const std::string& text, Config& c) {
  const auto j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_object() && j.contains("checkpoint_every") && j["checkpoint_every"].is_number())
    c.preparation.checkpoint_every = j["checkpoint_every"].get<double>();
}

/// The preparation of ledger `dir` (afresh, or from the journal's restart
/// point), checkpointed through `journal`; then the ledger with step 0.
ledger::Ledger prepare_into(const std::string& dir, const Setup& s, ledger::PreparationJournal& journal, bool quiet) {
  const Config& c = s.config;
  Reporter rep(quiet);
  StepResult r0;
  bool saved = false;
  PreparationCheckpoints ck;
  ck.restart = journal.restart() ? &*journal.restart() : nullptr;
  ck.every = c.preparation.checkpoint_every;
  ck.save = [&](const ledger::PreparationPoint& p) {
    journal.save(p);
    saved = true;
  };
  auto engine = prepare(s, r0, &stop_flag(), [&](const Progress& p) { rep(p); }, &ck);
  rep.finish();
  const std::string folder = ledger::preparation_folder(dir).string();
  if (r0.interrupted) {
    if (saved || ck.restart)
      throw Failure{kRunFailed, "interrupted during preparation: checkpoint in " + folder + "; `jamlab resume " + dir +
                                    "` continues it"};
    throw Failure{kRunFailed, "interrupted during preparation: no ledger was created"};
  }
  if (const auto& sw = r0.medium_switch; sw.steps >= 0)
    spdlog::info("settled in the campaign's medium: phi {:.4f} -> {:.4f} in {:.3f} s{}", sw.phi_before,
                 r0.record.phi_after, sw.time, sw.hit_limit ? " -- HIT campaign.medium_relaxation: not at rest" : "");
  spdlog::info("prepared: phi {:.4f}, Z {:.2f}, {} steps ({:.3f} s simulated){}", r0.record.phi_after,
               r0.record.mean_z, r0.record.relaxation_steps, r0.record.simulated_time,
               r0.record.certificate.hit_step_limit ? " -- HIT THE TIME LIMIT: not certified stable" : "");
  ledger::Ledger led = ledger::Ledger::create(dir, journal.config(), ledger::Provenance::current(c.threads),
                                              engine->checkpoint(), r0.record, r0.observables, s.box);
  // Step 0 is committed: the checkpoints have served.
  if (const std::string why = journal.discard(); !why.empty()) spdlog::warn("{}", why);
  return led;
}

/// `jamlab run` of a parsed config into a new ledger at `dir`.
int run_config(Config c, const std::string& dir, int threads, bool quiet) {
  if (threads > 0) c.threads = threads;
  if (fs::exists(dir) && !fs::is_directory(dir))
    throw Failure{kBadInput, "--ledger " + dir + " is a file, not a ledger folder (a ledger is a folder jamlab creates)"};
  if (fs::exists(dir) && !fs::is_empty(dir))
    throw Failure{kBadInput, "ledger " + dir + " already exists; use `jamlab resume " + dir + "` to continue it"};
  // Refuse before the preparation, not after it: the folder must be creatable.
  const fs::path parent_dir = fs::absolute(fs::path(dir)).parent_path();
  if (!fs::is_directory(parent_dir))
    throw Failure{kBadInput, "cannot create ledger " + dir + ": folder " + parent_dir.string() + " does not exist"};
  // Build both scenes' engines' checks up front (time step, container) on a
  // single grain, so bad physics is refused before the preparation runs.
  const Setup s = resolve(c);
  {
    core::GrainSpec probe = grain_spec(c.grains);
    probe.position = {0, 0, 10 * bounding_radius(c.grains)};
    core::Engine check_prep(s.preparation, {probe});
    core::Engine check_campaign(s.campaign, {probe});
  }
  ledger::Ledger led = [&] {
    if (c.from) {
      spdlog::info("starting from step {} of {}", c.from->step, c.from->ledger);
      const ledger::RngKey key{c.seed, static_cast<std::uint64_t>(core::RngPurpose::Removal)};
      return ledger::branch(c.from->ledger, c.from->step, dir, ledger_config_json(c),
                            ledger::Provenance::current(c.threads), &key);
    }
    ledger::PreparationJournal journal =
        ledger::PreparationJournal::begin(dir, ledger_config_json(c), run_info_json(c));
    return prepare_into(dir, s, journal, quiet);
  }();
  return campaign_loop(led, s, quiet);
}

int verb_run(const std::string& config_path, const std::string& dir, int threads, bool quiet) {
  return run_config(load_config(config_path), dir, threads, quiet);
}

int verb_resume(const std::string& dir, int threads, bool quiet) {
  std::error_code ec;
  const bool no_ledger = !fs::exists(dir, ec) || (fs::is_directory(dir, ec) && fs::is_empty(dir, ec));
  if (no_ledger && ledger::preparation_exists(dir)) {
    // Killed or stopped during the preparation, after a checkpoint.
    ledger::PreparationJournal journal = ledger::PreparationJournal::resume(dir);
    if (!journal.takeover_note().empty()) spdlog::info("{}", journal.takeover_note());
    const std::string here = ledger::checkpoint_build_line();
    if (!journal.checkpoint_build().empty() && journal.checkpoint_build() != here)
      spdlog::warn("the checkpoint was written by another build ({}); this one is {}: step 0 will be recorded as "
                   "this build's but is not reproducible by either alone",
                   journal.checkpoint_build(), here);
    Config c = parse_stored_config(journal.config());
    apply_run_info(journal.run_info(), c);
    if (threads > 0) c.threads = threads;
    const auto& p = *journal.restart();
    spdlog::info("resuming the preparation of {} at t = {:.4f} s ({} steps, {:.0f} s of wall time so far)", dir,
                 p.state.time, p.state.step, p.wall_time);
    const Setup s = resolve(c);
    ledger::Ledger led = prepare_into(dir, s, journal, quiet);
    return campaign_loop(led, s, quiet);
  }
  ledger::Ledger led = ledger::Ledger::open(dir, ledger::Mode::Write);
  if (ledger::preparation_exists(dir)) {
    // Left by a run that committed step 0 and died before removing it.
    fs::remove_all(ledger::preparation_folder(dir), ec);
    if (ec)
      spdlog::warn("cannot remove {} (step 0 of {} is committed; it is not needed): {}",
                   ledger::preparation_folder(dir).string(), dir, ec.message());
    else
      spdlog::info("removed {}: step 0 of {} is committed", ledger::preparation_folder(dir).string(), dir);
  }
  for (const auto& n : led.notes()) spdlog::info("{}", n);
  const Config c = config_of(led, threads);
  if (led.steps() > c.campaign.removals) {
    spdlog::info("{} is complete ({} steps)", dir, led.steps());
    return kOk;
  }
  spdlog::info("resuming {} at step {}", dir, led.steps());
  return campaign_loop(led, resolve(c), quiet);
}

/// The options of `jamlab branch`.
struct BranchArgs {
  std::string dir, out;
  std::int64_t step = -1;
  std::optional<std::uint64_t> seed;
  std::vector<std::string> sets;
  bool no_run = false;
};

int verb_branch(const BranchArgs& a, int threads, bool quiet) {
  const std::string& dir = a.dir;
  const std::int64_t k = a.step;
  const ledger::Ledger parent = open_intact(dir);
  if (k < 0 || k >= parent.steps())
    throw Failure{kBadInput, "step " + std::to_string(k) + " is not in " + dir + " (steps 0.." +
                                 std::to_string(parent.steps() - 1) + ")"};
  const Config pc = parse_stored_config(parent.config());
  std::string text = parent.config();
  bool removals_set = false;
  for (const auto& s : a.sets) {
    text = apply_override(text, s);
    if (s.rfind("campaign.removals=", 0) == 0) removals_set = true;
  }
  Config c = parse_stored_config(text);
  if (a.seed) c.seed = *a.seed;
  // Continue the parent's numbering of removals: with the same seed the
  // branch's step j draws exactly what the parent's step k + j drew.
  c.campaign.rng_step_offset = pc.campaign.rng_step_offset + k;
  if (!removals_set) c.campaign.removals = std::max<std::int64_t>(0, pc.campaign.removals - k);
  if (threads > 0) c.threads = threads;
  // A stored packing keeps the dt it was made with (core::Engine's restore);
  // only an explicit dt changes it. Say so rather than ignore the key quietly.
  warn_dt_fraction_ignored(pc, c);
  if (fs::exists(a.out) && !fs::is_directory(a.out))
    throw Failure{kBadInput, "branch target " + a.out + " is a file, not a ledger folder"};
  if (fs::exists(a.out)) throw Failure{kBadInput, "branch target " + a.out + " already exists"};
  const ledger::RngKey key{c.seed, static_cast<std::uint64_t>(core::RngPurpose::Removal)};
  ledger::Ledger led =
      ledger::branch(dir, k, a.out, ledger_config_json(c), ledger::Provenance::current(c.threads), &key);
  spdlog::info("branched {} step {} into {} ({} removals to run)", dir, k, a.out, c.campaign.removals);
  if (a.no_run) return kOk;
  return campaign_loop(led, resolve(c), quiet);
}

}  // namespace

void add_campaign_verbs(CLI::App& app, const Globals& g, Action& chosen) {
  struct RunArgs {
    std::string config, dir;
  };
  auto run_args = std::make_shared<RunArgs>();
  auto* run = app.add_subcommand("run", "prepare a packing (or start from a stored one) and run the removal campaign");
  run->add_option("config", run_args->config, "JSON config (see `jamlab config --defaults`)")->required();
  run->add_option("--ledger", run_args->dir, "ledger folder to create")->required();
  run->callback([run_args, &g, &chosen] {
    chosen = [run_args, &g] { return verb_run(run_args->config, run_args->dir, g.threads, g.quiet); };
  });

  auto resume_dir = std::make_shared<std::string>();
  auto* resume = app.add_subcommand("resume", "continue an interrupted campaign to its configured count");
  resume->add_option("ledger", *resume_dir, "ledger folder")->required();
  resume->callback([resume_dir, &g, &chosen] {
    chosen = [resume_dir, &g] { return verb_resume(*resume_dir, g.threads, g.quiet); };
  });

  auto b = std::make_shared<BranchArgs>();
  auto seed = std::make_shared<std::uint64_t>(0);
  auto* branch = app.add_subcommand("branch", "start a new campaign from step K of a ledger");
  branch->add_option("ledger", b->dir, "parent ledger folder")->required();
  branch->add_option("--step", b->step, "parent step to start from")->required()->check(any_step());
  branch->add_option("--out", b->out, "new ledger folder")->required();
  auto* seed_opt = branch->add_option("--seed", *seed, "new campaign seed")->check(unsigned_integer());
  branch->add_option("--set", b->sets, "config override key=value (JSON value), e.g. campaign.friction=0.5");
  branch->add_flag("--no-run", b->no_run, "only create the branch");
  branch->callback([b, seed, seed_opt, &g, &chosen] {
    if (*seed_opt) b->seed = *seed;
    chosen = [b, &g] { return verb_branch(*b, g.threads, g.quiet); };
  });
}

int run_planned_task(const std::string& planned_config, const std::string& dir, int threads, bool quiet) {
  return run_config(parse_stored_config(planned_config), dir, threads, quiet);
}

int resume_ledger(const std::string& dir, int threads, bool quiet) { return verb_resume(dir, threads, quiet); }

}  // namespace jamlab::experiments::cli
