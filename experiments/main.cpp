// The jamlab command line. Exit codes: 0 ok, 1 run failed, 2 bad input
// (see experiments/cli_support.hpp and README.md).
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <ctime>
#include <iostream>
#include <limits>
#include <algorithm>
#include <map>
#include <optional>
#include <unistd.h>

#include "analysis/packing.hpp"
#include "core/engine.hpp"
#include "core/rng.hpp"
#include "experiments/campaign.hpp"
#include "experiments/cli_support.hpp"
#include "experiments/config.hpp"
#include "experiments/export.hpp"
#include "experiments/external.hpp"
#include "experiments/frames.hpp"
#include "experiments/render.hpp"
#include "experiments/report.hpp"
#include "experiments/sedimentation.hpp"
#include "experiments/sidecar.hpp"
#include "ledger/ledger.hpp"
#include "ledger/preparation.hpp"
#include "ledger/state_hash.hpp"

namespace {

using namespace jamlab;
using namespace jamlab::experiments;
namespace fs = std::filesystem;
using cli::kBadInput;
using cli::kOk;
using cli::kRunFailed;

/// A failure with its exit code, thrown by verbs and caught once in main().
struct Failure {
  int code;
  std::string message;
};

/// Open a ledger for reading, refusing one whose ledger.h5 (config and
/// provenance) cannot be read: Read mode opens such a ledger so that `verify`
/// can report it, but no other verb can work without its config.
ledger::Ledger open_intact(const std::string& dir) {
  ledger::Ledger led = ledger::Ledger::open(dir, ledger::Mode::Read);
  if (led.config().empty()) {
    std::string why = "ledger.h5 is unreadable";
    for (const auto& n : led.notes())
      if (n.find("ledger.h5") != std::string::npos) {
        why = n;
        break;
      }
    throw ledger::Error(ledger::ErrorKind::Damaged, "ledger " + dir + " is damaged: " + why);
  }
  return led;
}

Config config_of(const ledger::Ledger& led, int threads) {
  Config c = parse_stored_config(led.config());
  if (threads > 0) c.threads = threads;
  return c;
}

void print_step(const ledger::StepRecord& r) {
  spdlog::info("step {}: removed {} (z = {}), phi {:.4f} -> {:.4f}, D_avg/R {:.3e}, {} relaxation steps{}", r.step,
               r.removed_id, r.removed_z, r.phi_before, r.phi_after, r.displacement_avg, r.relaxation_steps,
               r.certificate.hit_step_limit ? " (HIT THE LIMIT: not certified stable)" : "");
}

/// Run the campaign loop on an open ledger, with progress and the final word.
int campaign_loop(ledger::Ledger& led, const Config& c, bool quiet) {
  auto engine = restore(led, led.steps() - 1, c);
  cli::Reporter rep(quiet);
  const CampaignStatus st = run_campaign(
      led, *engine, c, &cli::stop_flag(), [&](const Progress& p) { rep(p); },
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
ledger::Ledger prepare_into(const std::string& dir, const Config& c, ledger::PreparationJournal& journal, bool quiet) {
  cli::Reporter rep(quiet);
  StepResult r0;
  bool saved = false;
  PreparationCheckpoints ck;
  ck.restart = journal.restart() ? &*journal.restart() : nullptr;
  ck.every = c.preparation.checkpoint_every;
  ck.save = [&](const ledger::PreparationPoint& p) {
    journal.save(p);
    saved = true;
  };
  auto engine = prepare(c, r0, &cli::stop_flag(), [&](const Progress& p) { rep(p); }, &ck);
  rep.finish();
  const std::string folder = ledger::preparation_folder(dir).string();
  if (r0.interrupted) {
    if (saved || ck.restart)
      throw Failure{kRunFailed, "interrupted during preparation: checkpoint in " + folder + "; `jamlab resume " + dir +
                                    "` continues it"};
    throw Failure{kRunFailed, "interrupted during preparation: no ledger was created"};
  }
  spdlog::info("prepared: phi {:.4f}, Z {:.2f}, {} steps ({:.3f} s simulated){}", r0.record.phi_after,
               r0.record.mean_z, r0.record.relaxation_steps, r0.record.simulated_time,
               r0.record.certificate.hit_step_limit ? " -- HIT THE TIME LIMIT: not certified stable" : "");
  ledger::Ledger led = ledger::Ledger::create(dir, journal.config(), ledger::Provenance::current(c.threads),
                                              engine->checkpoint(), r0.record, r0.observables, ledger_box(c));
  // Step 0 is committed: the checkpoints have served.
  if (const std::string why = journal.discard(); !why.empty()) spdlog::warn("{}", why);
  return led;
}

int verb_run(const std::string& config_path, const std::string& dir, int threads, bool quiet) {
  Config c = load_config(config_path);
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
  {
    core::GrainSpec probe = grain_spec(c.grains);
    probe.position = {0, 0, 10 * bounding_radius(c.grains)};
    core::Engine check_prep(scene_for(c, c.preparation.medium), {probe});
    core::Engine check_campaign(scene_for(c, c.campaign.medium), {probe});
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
    return prepare_into(dir, c, journal, quiet);
  }();
  return campaign_loop(led, c, quiet);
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
    ledger::Ledger led = prepare_into(dir, c, journal, quiet);
    return campaign_loop(led, c, quiet);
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
  return campaign_loop(led, c, quiet);
}

int verb_branch(const std::string& dir, std::int64_t k, const std::string& out, std::optional<std::uint64_t> seed,
                const std::vector<std::string>& sets, int threads, bool no_run, bool quiet) {
  const ledger::Ledger parent = open_intact(dir);
  if (k < 0 || k >= parent.steps())
    throw Failure{kBadInput, "step " + std::to_string(k) + " is not in " + dir + " (steps 0.." +
                                 std::to_string(parent.steps() - 1) + ")"};
  const Config pc = parse_stored_config(parent.config());
  std::string text = parent.config();
  bool removals_set = false;
  for (const auto& s : sets) {
    text = apply_override(text, s);
    if (s.rfind("campaign.removals=", 0) == 0) removals_set = true;
  }
  Config c = parse_stored_config(text);
  if (seed) c.seed = *seed;
  // Continue the parent's numbering of removals: with the same seed the
  // branch's step j draws exactly what the parent's step k + j drew.
  c.campaign.rng_step_offset = pc.campaign.rng_step_offset + k;
  if (!removals_set) c.campaign.removals = std::max<std::int64_t>(0, pc.campaign.removals - k);
  if (threads > 0) c.threads = threads;
  if (fs::exists(out) && !fs::is_directory(out))
    throw Failure{kBadInput, "branch target " + out + " is a file, not a ledger folder"};
  if (fs::exists(out)) throw Failure{kBadInput, "branch target " + out + " already exists"};
  const ledger::RngKey key{c.seed, static_cast<std::uint64_t>(core::RngPurpose::Removal)};
  ledger::Ledger led = ledger::branch(dir, k, out, ledger_config_json(c), ledger::Provenance::current(c.threads), &key);
  spdlog::info("branched {} step {} into {} ({} removals to run)", dir, k, out, c.campaign.removals);
  if (no_run) return kOk;
  return campaign_loop(led, c, quiet);
}

int replay_one(const ledger::Ledger& led, std::int64_t k, bool force, std::int64_t frames, const std::string& out,
               bool quiet) {
  const Config c = config_of(led, 0);
  const ledger::ReplayStart rs = led.replay_start(k, force);
  if (!rs.same_build) spdlog::warn("{}", rs.build_note);
  auto engine = std::make_unique<core::Engine>(scene_for(c, c.campaign.medium), rs.parent_state);
  std::unique_ptr<FrameWriter> writer;
  FrameHook hook;
  if (frames > 0) {
    hook.every = std::max<std::int64_t>(1, rs.expected.relaxation_steps / frames);
    hook.record = [&](const core::Engine& e) {
      if (!writer) writer = std::make_unique<FrameWriter>(out, e.grains());
      writer->append(e.grains(), e.step_count(), e.time());
    };
  }
  const StepResult res = removal_step(*engine, c, k, nullptr, {}, frames > 0 ? &hook : nullptr);
  const std::string diff = led.check_replay(k, engine->checkpoint());
  const std::string hash = ledger::state_hash(engine->checkpoint()).hex();
  if (!diff.empty()) {
    std::printf("step %lld: MISMATCH, %s (recorded %s, replayed %s)\n", static_cast<long long>(k),
                diff.c_str(), rs.expected.state_hash.hex().c_str(), hash.c_str());
    return kRunFailed;
  }
  if (!quiet)
    std::printf("step %lld: replay reproduces state hash %s (removed %lld, %lld relaxation steps)%s\n",
                static_cast<long long>(k), hash.c_str(), static_cast<long long>(res.record.removed_id),
                static_cast<long long>(res.record.relaxation_steps),
                writer ? (", " + std::to_string(writer->frames()) + " frames in " + out).c_str() : "");
  return kOk;
}

/// Parse "all", "K" or "K-L" into an inclusive range of steps >= `first`
/// ("all" is first .. steps - 1); `option` names the option in the error.
std::pair<std::int64_t, std::int64_t> parse_range(const std::string& s, std::int64_t steps,
                                                  const std::string& option = "--replay", std::int64_t first = 1) {
  if (s == "all") return {first, steps - 1};
  try {
    const auto dash = s.find('-');
    std::size_t used = 0;
    if (dash == std::string::npos) {
      const long long k = std::stoll(s, &used);
      if (used != s.size()) throw std::invalid_argument(s);
      return {k, k};
    }
    const long long a = std::stoll(s.substr(0, dash), &used);
    if (used != dash) throw std::invalid_argument(s);
    const std::string rest = s.substr(dash + 1);
    const long long b = std::stoll(rest, &used);
    if (used != rest.size()) throw std::invalid_argument(s);
    return {a, b};
  } catch (const std::exception&) {
    throw Failure{kBadInput, option + ": expected all, K or K-L, got \"" + s + "\""};
  }
}

int verb_verify(const std::string& dir, const std::string& replay, bool force, bool repair, bool quiet) {
  if (repair) {
    // index.h5 is derived: rebuild it from the step files under the writer
    // lock, as `resume` would. Opening for writing refuses damaged step files
    // or ledger.h5 (they are not derived and cannot be rebuilt): then say so
    // and let the verification below list the damage.
    std::optional<ledger::Ledger> w;
    try {
      w.emplace(ledger::Ledger::open(dir, ledger::Mode::Write));
    } catch (const ledger::Error& e) {
      if (e.kind() != ledger::ErrorKind::Damaged) throw;
      std::printf("cannot repair %s: %s\n", dir.c_str(), e.what());
    }
    if (w) {
      const std::int64_t n = w->rebuild_index();
      w->close();
      if (!quiet) std::printf("%s: index.h5 rebuilt from the %lld step files\n", dir.c_str(), static_cast<long long>(n));
    }
  }
  const ledger::Ledger led = ledger::Ledger::open(dir, ledger::Mode::Read);
  const auto problems = led.verify();
  bool index_problem = false;
  for (const auto& p : problems) {
    std::printf("%s\n", p.str().c_str());
    index_problem = index_problem || p.file == "index.h5";
  }
  if (index_problem)
    std::printf("index.h5 is derived data (a table of the step files' records, with links to them): `jamlab verify %s "
                "--repair` rebuilds it from the step files%s\n",
                dir.c_str(),
                std::all_of(problems.begin(), problems.end(), [](const auto& p) { return p.file == "index.h5"; })
                    ? "; the step files, ledger.h5 and the hash chain verified"
                    : "");
  int rc = problems.empty() ? kOk : kRunFailed;
  if (!quiet && problems.empty())
    std::printf("%s: %lld steps, hash chain and states verified\n", dir.c_str(), static_cast<long long>(led.steps()));
  if (!replay.empty()) {
    const auto [a, b] = parse_range(replay, led.steps());
    if (a < 1 || b >= led.steps() || a > b)
      throw Failure{kBadInput, "--replay " + replay + ": steps must lie in 1.." + std::to_string(led.steps() - 1)};
    for (std::int64_t k = a; k <= b; ++k)
      if (replay_one(led, k, force, 0, "", quiet) != kOk) rc = kRunFailed;
  }
  return rc;
}

int verb_inspect(const std::string& dir, bool as_json) {
  const ledger::Ledger led = open_intact(dir);
  const Config c = parse_stored_config(led.config());
  const auto chain = led.lineage();
  if (as_json) {
    nlohmann::json j;
    j["ledger"] = dir;
    j["ledger_id"] = led.provenance().ledger_id;
    j["code_revision"] = led.provenance().git_describe;
    j["config"] = nlohmann::json::parse(led.config());
    j["lineage"] = nlohmann::json::array();
    for (const auto& e : chain)
      j["lineage"].push_back({{"ledger_id", e.ledger_id}, {"path", e.path.string()}, {"steps", e.steps},
                              {"branched_at", e.branched_at}, {"found", e.found}, {"problem", e.problem}});
    j["steps"] = nlohmann::json::array();
    auto num = [](double v) { return std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v); };
    for (std::int64_t k = 0; k < led.steps(); ++k) {
      const auto& r = led.summary(k);
      j["steps"].push_back({{"step", r.step}, {"grains", r.grains}, {"removed_id", r.removed_id},
                            {"removed_z", r.removed_z}, {"phi_before", num(r.phi_before)},
                            {"phi_after", num(r.phi_after)}, {"displacement_avg", num(r.displacement_avg)},
                            {"mean_z", num(r.mean_z)}, {"relaxation_steps", r.relaxation_steps},
                            {"simulated_time", num(r.simulated_time)}, {"wall_time", num(r.wall_time)},
                            {"certified", r.certificate.passed}, {"hit_step_limit", r.certificate.hit_step_limit},
                            {"chi_theta", num(r.chi_theta)}, {"chi_theta_normalised", num(r.chi_theta_normalised)},
                            {"s2", num(r.s2)}, {"state_hash", r.state_hash.hex()}, {"step_hash", r.step_hash.hex()}});
    }
    std::cout << j.dump(2) << "\n";
    return kOk;
  }
  std::printf("ledger %s (id %s), written by %s\n", dir.c_str(), led.provenance().ledger_id.c_str(),
              led.provenance().git_describe.c_str());
  std::printf("%s", ledger::format_lineage(chain).c_str());
  std::printf("config: %lld %s, %s, campaign %lld removals at mu = %g, eta = %g, rule %s, seed %llu\n",
              static_cast<long long>(c.grains.count), describe_grains(c.grains).c_str(),
              describe_container(c.container).c_str(),
              static_cast<long long>(c.campaign.removals), c.campaign.medium.friction, c.campaign.medium.viscosity,
              c.campaign.selection.rule.c_str(), static_cast<unsigned long long>(c.seed));
  std::printf("%5s %6s %8s %3s %8s %8s %10s %6s %9s %4s  %s\n", "step", "grains", "removed", "z", "phi_bef",
              "phi_aft", "D_avg/R", "Z", "relax", "ok", "state hash");
  for (std::int64_t k = 0; k < led.steps(); ++k) {
    const auto& r = led.summary(k);
    std::printf("%5lld %6lld %8lld %3lld %8.4f %8.4f %10.3e %6.3f %9lld %4s  %s\n", static_cast<long long>(r.step),
                static_cast<long long>(r.grains), static_cast<long long>(r.removed_id),
                static_cast<long long>(r.removed_z), r.phi_before, r.phi_after, r.displacement_avg, r.mean_z,
                static_cast<long long>(r.relaxation_steps),
                r.certificate.passed ? "yes" : (r.certificate.hit_step_limit ? "LIM" : "no"),
                r.state_hash.hex().substr(0, 16).c_str());
  }
  return kOk;
}

/// Open a ledger for reading and check that step k is in it (exit 2 otherwise).
ledger::Ledger open_at_step(const std::string& dir, std::int64_t k) {
  ledger::Ledger led = open_intact(dir);
  if (k < 0 || k >= led.steps())
    throw Failure{kBadInput, "--step " + std::to_string(k) + ": " + dir + " holds steps 0.." +
                                 std::to_string(led.steps() - 1)};
  return led;
}

/// The folder a new output file goes into must exist (exit 2 otherwise).
void check_out_folder(const std::string& out) {
  const fs::path parent = fs::absolute(fs::path(out)).parent_path();
  if (!fs::is_directory(parent))
    throw Failure{kBadInput, "cannot write " + out + ": folder " + parent.string() + " does not exist"};
}

int verb_analyse(const std::string& dir, const std::string& range, bool full, bool quiet) {
  const ledger::Ledger led = open_intact(dir);
  const Config c = config_of(led, 0);
  const auto [a, b] = parse_range(range.empty() ? "all" : range, led.steps(), "--steps", 0);
  if (a < 0 || b >= led.steps() || a > b)
    throw Failure{kBadInput, "--steps " + range + ": steps must lie in 0.." + std::to_string(led.steps() - 1)};
  // Rows of an earlier analyse outside the range are kept; a sidecar of
  // another ledger (a folder copied over) is replaced.
  std::map<std::int64_t, StepMeasures> rows;
  try {
    if (auto old = read_sidecar(led.dir()); old && old->ledger_id == led.provenance().ledger_id)
      for (const auto& r : old->rows) rows[r.step] = r;
  } catch (const std::exception& e) {
    spdlog::warn("replacing an unreadable sidecar: {}", e.what());
  }
  Recomputer rc(led, c);
  std::int64_t differ = 0;
  std::string first_diff;
  auto last_report = std::chrono::steady_clock::now();
  for (std::int64_t k = a; k <= b; ++k) {
    if (cli::stop_flag().load()) throw Failure{kRunFailed, "interrupted: no sidecar written"};
    if (!quiet && std::chrono::steady_clock::now() - last_report > std::chrono::seconds(10)) {
      spdlog::info("analyse: step {} of {}..{}", k, a, b);
      last_report = std::chrono::steady_clock::now();
    }
    const StepMeasures m = rc.step(k);
    const std::string d = measures_difference(m, measures_of(led.summary(k)));
    if (!d.empty() && differ++ == 0) first_diff = "step " + std::to_string(k) + " " + d;
    rows[k] = m;
  }
  Sidecar s;
  s.ledger_id = led.provenance().ledger_id;
  s.code_revision = ledger::Provenance::code_revision();
  s.computed_at = [] {
    char buf[32];
    const std::time_t t = std::time(nullptr);
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
    return std::string(buf);
  }();
  for (const auto& [k, r] : rows) s.rows.push_back(r);
  write_sidecar(led.dir(), s);
  if (!quiet)
    std::printf("analysed steps %lld..%lld of %s with %s: %lld of %lld differ from the step records%s%s; sidecar %s\n",
                static_cast<long long>(a), static_cast<long long>(b), dir.c_str(), s.code_revision.c_str(),
                static_cast<long long>(differ), static_cast<long long>(b - a + 1), differ ? " (first: " : "",
                differ ? (first_diff + ")").c_str() : "", (sidecar_dir(led.dir()) / "measures.csv").c_str());
  if (full) {
    const auto path = write_full_measures(led, c, a, b, [&](std::int64_t k) {
      if (cli::stop_flag().load()) throw Failure{kRunFailed, "interrupted: no full_measures.csv written"};
      if (!quiet) spdlog::info("analyse --full: step {} of {}..{}", k, a, b);
    });
    if (!quiet) std::printf("every measure of steps %lld..%lld: %s\n", static_cast<long long>(a),
                            static_cast<long long>(b), path.c_str());
  }
  return kOk;
}

int verb_report(const std::vector<std::string>& dirs, const std::string& out, const std::string& paper_csv,
                bool quiet) {
  std::vector<report::Series> series;
  for (const auto& d : dirs) series.push_back(report::load_series(d));
  if (fs::exists(out) && !fs::is_directory(out)) throw Failure{kBadInput, "--out " + out + " is not a folder"};
  std::vector<report::PaperValue> paper;
  if (!paper_csv.empty()) {
    try {
      paper = report::load_paper_values(paper_csv);
    } catch (const std::exception& e) {
      throw Failure{kBadInput, std::string("--paper: ") + e.what()};
    }
  }
  const report::Outcome o = report::write_report(series, out, paper_csv.empty() ? nullptr : &paper);
  if (!o.gnuplot_found)
    std::fprintf(stderr, "jamlab: gnuplot not found: no figures drawn; CSV and report.md written to %s\n",
                 out.c_str());
  if (!quiet) {
    std::size_t gaps = o.notes.size();
    for (const auto& s : series) gaps += s.missing.size();
    std::printf("report: %s (%zu figures; %zu notes on what is missing)\n", (fs::path(out) / "report.md").c_str(),
                o.figures_drawn.size(), gaps);
  }
  if (o.gnuplot_failed) {
    for (const auto& n : o.notes) spdlog::warn("{}", n);
    return kRunFailed;
  }
  return kOk;
}

render::RenderOptions render_options(const std::string& colour, bool cutaway, int width, int height) {
  render::RenderOptions o;
  try {
    o.colour = render::parse_colour(colour);
  } catch (const std::invalid_argument& e) {
    throw Failure{kBadInput, e.what()};
  }
  o.cutaway = cutaway;
  o.width = width;
  o.height = height;
  return o;
}

int verb_render(const std::string& dir, std::int64_t k, const std::string& out, const render::RenderOptions& o,
                int threads, bool quiet) {
  const ledger::Ledger led = open_at_step(dir, k);
  check_out_folder(out);
  const auto povray = find_program("povray", "JAMLAB_POVRAY");
  if (!povray) throw Failure{kRunFailed, "povray not found: cannot render (install povray; `export` writes the scene)"};
  const Config c = config_of(led, 0);
  render::SceneInput in;
  try {
    in = render::scene_input(led, k, c, o.colour);
  } catch (const std::invalid_argument& e) {
    throw Failure{kBadInput, e.what()};
  }
  render::render_png(*povray, render::pov_scene(in, o), out, o, threads);
  if (!quiet)
    std::printf("rendered step %lld of %s (%zu grains) into %s (%dx%d; scene %s)\n", static_cast<long long>(k),
                dir.c_str(), in.grains.size(), out.c_str(), o.width, o.height,
                fs::path(out).replace_extension(".pov").c_str());
  return kOk;
}

int verb_export(const std::string& dir, std::int64_t k, const std::string& format, const std::string& out,
                const render::RenderOptions& o, bool quiet) {
  exporting::Format f;
  try {
    f = exporting::parse_format(format);
  } catch (const std::invalid_argument& e) {
    throw Failure{kBadInput, e.what()};
  }
  const ledger::Ledger led = open_at_step(dir, k);
  check_out_folder(out);
  try {
    exporting::export_step(led, k, config_of(led, 0), f, out, o);
  } catch (const std::invalid_argument& e) {
    throw Failure{kBadInput, e.what()};
  }
  if (!quiet) std::printf("exported step %lld of %s as %s to %s\n", static_cast<long long>(k), dir.c_str(),
                          format.c_str(), out.c_str());
  return kOk;
}

int run_sediment(const SedimentationSpec& spec, const core::Scene& base, bool quiet) {
  const auto t0 = std::chrono::steady_clock::now();
  const core::Scene scene = cylinder_scene(spec, base);
  core::Engine engine(scene, insertion_lattice(spec));
  const auto lim = engine.limits();
  spdlog::info("sedimentation: {} spheres R = {} m in a cylinder of radius {} m; mu = {}, eta = {} Pa s", spec.grains,
               spec.radius, spec.container_radius, scene.law.friction, scene.fluid.viscosity);
  spdlog::info("dt = {:.3g} s (t_c = {:.3g} s, stability limit {:.3g} s)", engine.dt(), lim.contact_time,
               lim.stability_limit);
  cli::Reporter rep(quiet);
  const auto res = settle(engine, spec, [&](const core::Engine& e) { rep(preparation_progress(e, e.stability())); });
  rep.finish();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto& s = engine.grains();
  const double d = 2 * spec.radius;
  const auto bulk = analysis::bulk_cylinder(s, spec.container_radius, 2 * d);
  const auto phi = analysis::centre_count_fraction(s, bulk);
  const auto cert = res.certificate;
  spdlog::info("{} after {} steps ({:.3f} s simulated, {:.1f} s wall): KE/(mgR) = {:.2e}, unbalanced force {:.2e}, "
               "torque {:.2e}, max force ratio {:.2e}",
               res.settled ? "settled" : "NOT settled (time limit)", res.steps, res.simulated_time, wall,
               cert.kinetic_ratio, cert.unbalanced_force, cert.unbalanced_torque, cert.max_force_ratio);
  std::printf("packing fraction (bulk, centres 2 diameters from wall, floor and free surface; %zu grains): %.4f\n",
              phi.grains, phi.phi);
  std::printf("state hash: %s\n", ledger::state_hash(engine.checkpoint()).hex().c_str());
  return res.settled ? kOk : kRunFailed;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"jamlab: mechanically stable random packings of frictional grains (DEM).\n"
               "Exit codes: 0 ok, 1 run failed, 2 bad input."};
  app.require_subcommand(1);
  app.fallthrough();  // --threads and --quiet also after the verb
  int threads = 0;
  bool quiet = false;
  app.add_option("--threads", threads, "OpenMP threads (0: default); never changes a result bit")
      ->check(cli::integer_in(0, cli::kMaxThreads));
  app.add_flag("--quiet,-q", quiet, "no progress output");

  std::string config_path, ledger_dir, out_dir, replay_range, frames_out = "frames.h5";
  std::int64_t step = -1, frames = 0;
  std::uint64_t seed = 0;
  std::vector<std::string> sets;
  bool as_json = false, defaults = false, force = false, no_run = false, repair = false;

  auto* run = app.add_subcommand("run", "prepare a packing (or start from a stored one) and run the removal campaign");
  run->add_option("config", config_path, "JSON config (see `jamlab config --defaults`)")->required();
  run->add_option("--ledger", ledger_dir, "ledger folder to create")->required();

  auto* resume = app.add_subcommand("resume", "continue an interrupted campaign to its configured count");
  resume->add_option("ledger", ledger_dir, "ledger folder")->required();

  auto* branch = app.add_subcommand("branch", "start a new campaign from step K of a ledger");
  branch->add_option("ledger", ledger_dir, "parent ledger folder")->required();
  // Any 64-bit integer here; whether the ledger holds that step is checked against it.
  const CLI::Validator any_step = cli::integer_in(std::numeric_limits<std::int64_t>::min(),
                                                  std::numeric_limits<std::int64_t>::max());
  branch->add_option("--step", step, "parent step to start from")->required()->check(any_step);
  branch->add_option("--out", out_dir, "new ledger folder")->required();
  auto* seed_opt = branch->add_option("--seed", seed, "new campaign seed")->check(cli::unsigned_integer());
  branch->add_option("--set", sets, "config override key=value (JSON value), e.g. campaign.friction=0.5");
  branch->add_flag("--no-run", no_run, "only create the branch");

  auto* replay = app.add_subcommand("replay", "re-execute step K from its parent state and compare hashes");
  replay->add_option("ledger", ledger_dir, "ledger folder")->required();
  replay->add_option("--step", step, "step to replay (>= 1)")->required()->check(any_step);
  replay->add_option("--frames", frames, "record this many frames of the relaxation")
      ->check(cli::integer_in(0, cli::kMaxFrames));
  replay->add_option("--out", frames_out, "frames file (HDF5)")->capture_default_str();
  replay->add_flag("--force", force, "replay even if the step was recorded by another build");

  auto* verify = app.add_subcommand("verify", "check integrity and the hash chain; optionally replay steps");
  verify->add_option("ledger", ledger_dir, "ledger folder")->required();
  verify->add_option("--replay", replay_range, "replay all, K or K-L");
  verify->add_flag("--force", force, "replay even across builds");
  verify->add_flag("--repair", repair,
                   "first rebuild the derived index.h5 from the step files (takes the writer lock, as resume does)");

  auto* inspect = app.add_subcommand("inspect", "lineage, config summary and the per-step table");
  inspect->add_option("ledger", ledger_dir, "ledger folder")->required();
  inspect->add_flag("--json", as_json, "machine-readable output (docs/cli.md)");

  auto* config = app.add_subcommand("config", "configuration help");
  config->add_flag("--defaults", defaults, "print the full default config with comments")->required();

  std::vector<std::string> report_dirs;
  std::string steps_range, colour = "z", format;
  bool cutaway = false;
  int width = 800, height = 800;
  auto* analyse = app.add_subcommand("analyse", "recompute every measure with this build into the analysis sidecar");
  analyse->add_option("ledger", ledger_dir, "ledger folder")->required();
  analyse->add_option("--steps", steps_range, "all (default), K or K-L");
  bool full = false;
  analyse->add_flag("--full", full, "also write every measure (Voronoi, rattlers, wall contacts, z histogram, S2) to analysis/full_measures.csv");

  auto* report = app.add_subcommand("report", "figures (PNG, SVG), their data (CSV) and report.md for ledgers");
  report->add_option("ledgers", report_dirs, "one or more ledger folders (overlaid)")->required();
  report->add_option("--out", out_dir, "output folder (created)")->required();
  std::string paper_csv;
  report->add_option("--paper", paper_csv,
                     "also draw the paper's stated values from this CSV (examples/paper/paper-values.csv)");

  auto* render = app.add_subcommand("render", "render step K with POV-Ray into a PNG (the paper's Fig. 1)");
  render->add_option("ledger", ledger_dir, "ledger folder")->required();
  render->add_option("--step", step, "step to render")->required()->check(any_step);
  render->add_option("--out", out_dir, "PNG file (the scene is kept beside it as .pov)")->required();
  render->add_option("--color", colour, "colour by z (contact number), displacement or height")->capture_default_str();
  render->add_flag("--cutaway", cutaway, "remove the front half (grains with y < 0) to show the interior");
  render->add_option("--width", width, "image width [px]")->capture_default_str()->check(cli::integer_in(16, 16384));
  render->add_option("--height", height, "image height [px]")->capture_default_str()->check(cli::integer_in(16, 16384));

  auto* exp = app.add_subcommand("export", "write step K as XDMF, a LAMMPS dump (OVITO) or a POV-Ray scene");
  exp->add_option("ledger", ledger_dir, "ledger folder")->required();
  exp->add_option("--step", step, "step to export")->required()->check(any_step);
  exp->add_option("--format", format, "xdmf, lammps-dump or pov")->required();
  exp->add_option("--out", out_dir, "output file")->required();
  exp->add_option("--color", colour, "pov: colour by z, displacement or height")->capture_default_str();
  exp->add_flag("--cutaway", cutaway, "pov: remove the front half (y < 0)");

  SedimentationSpec spec;
  core::Scene base;
  base.law.friction = 0.5;
  auto* sed = app.add_subcommand("sediment", "sediment spheres into a cylinder and print the bulk packing fraction");
  // Every number is checked whole, finite and in range before it reaches the
  // engine (CLI11's own Range lets NaN through); the bounds are in docs/cli.md.
  constexpr double kBig = std::numeric_limits<double>::max();
  sed->add_option("--grains", spec.grains, "number of spheres")->capture_default_str()
      ->check(cli::integer_in(1, cli::kMaxSedimentGrains));
  sed->add_option("--radius", spec.radius, "sphere radius [m]")->capture_default_str()->check(cli::real_in(0, kBig, true));
  sed->add_option("--container-radius", spec.container_radius, "cylinder radius [m]")->capture_default_str()
      ->check(cli::real_in(0, kBig, true));
  sed->add_option("--seed", spec.seed, "insertion seed")->capture_default_str()->check(cli::unsigned_integer());
  sed->add_option("--mu", base.law.friction, "friction coefficient")->capture_default_str()->check(cli::real_in(0, kBig));
  sed->add_option("--restitution", base.law.restitution, "restitution coefficient e in (0,1]")->capture_default_str()
      ->check(cli::real_in(0, 1, true));
  sed->add_option("--kn", base.law.kn, "normal stiffness [N/m]")->capture_default_str()->check(cli::real_in(0, kBig, true));
  sed->add_option("--eta", base.fluid.viscosity, "fluid viscosity [Pa s]")->capture_default_str()
      ->check(cli::real_in(0, kBig));
  sed->add_option("--fluid-density", base.fluid.density, "fluid density [kg/m^3]")->capture_default_str()
      ->check(cli::real_in(0, kBig));
  sed->add_option("--max-time", spec.max_time, "settling time limit [s]")->capture_default_str()
      ->check(cli::real_in(0, cli::kMaxSettleTime, true));

  // CLI11 lists only a verb's own options under `jamlab VERB --help`; say
  // there that the global ones may follow the verb too.
  for (CLI::App* verb : app.get_subcommands([](CLI::App*) { return true; }))
    verb->footer("Global options, also accepted after the verb: --threads N (OpenMP threads; never changes a "
                 "result bit), -q/--quiet (no progress output). Exit codes: 0 ok, 1 run failed, 2 bad input.");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    // One line, as for every other bad input (CLI11's own exit() adds a second).
    std::string what = e.what();
    for (char& ch : what)
      if (ch == '\n') ch = ' ';
    std::fprintf(stderr, "jamlab: %s (see `jamlab%s --help`)\n", what.c_str(), [&] {
      for (CLI::App* verb : app.get_subcommands()) return " " + verb->get_name();
      return std::string();
    }().c_str());
    return kBadInput;
  }
  spdlog::set_pattern("[%H:%M:%S] %v");
  cli::install_signal_handlers();
  base.threads = threads;
  try {
    if (*run) return verb_run(config_path, ledger_dir, threads, quiet);
    if (*resume) return verb_resume(ledger_dir, threads, quiet);
    if (*branch)
      return verb_branch(ledger_dir, step, out_dir, *seed_opt ? std::optional<std::uint64_t>(seed) : std::nullopt,
                         sets, threads, no_run, quiet);
    if (*replay) {
      const ledger::Ledger led = open_intact(ledger_dir);
      if (step < 1 || step >= led.steps())
        throw Failure{kBadInput, "--step " + std::to_string(step) + ": replayable steps are 1.." +
                                     std::to_string(led.steps() - 1)};
      return replay_one(led, step, force, frames, frames_out, quiet);
    }
    if (*verify) return verb_verify(ledger_dir, replay_range, force, repair, quiet);
    if (*inspect) return verb_inspect(ledger_dir, as_json);
    if (*config) {
      std::cout << defaults_documented();
      return kOk;
    }
    if (*sed) return run_sediment(spec, base, quiet);
    if (*analyse) return verb_analyse(ledger_dir, steps_range, full, quiet);
    if (*report) return verb_report(report_dirs, out_dir, paper_csv, quiet);
    if (*render)
      return verb_render(ledger_dir, step, out_dir, render_options(colour, cutaway, width, height), threads, quiet);
    if (*exp) return verb_export(ledger_dir, step, format, out_dir, render_options(colour, cutaway, width, height), quiet);
  } catch (const Failure& f) {
    std::fprintf(stderr, "jamlab: %s\n", f.message.c_str());
    return f.code;
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "jamlab: %s\n", e.what());
    return kBadInput;
  } catch (const ledger::Error& e) {
    const auto k = e.kind();
    if (k == ledger::ErrorKind::Damaged) {
      // A damaged ledger is bad input (exit 2) for every verb but verify,
      // which reports damage with exit 1: one line naming the file, and where
      // to look further.
      std::string what = e.what();
      for (auto at = what.find("verify()"); at != std::string::npos; at = what.find("verify()"))
        what.replace(at, 8, "`jamlab verify`");
      if (what.find("is damaged") == std::string::npos) what = "damaged ledger: " + what;
      if (what.find("verify") == std::string::npos) what += " (`jamlab verify` lists every problem)";
      std::fprintf(stderr, "jamlab: %s\n", what.c_str());
      return kBadInput;
    }
    std::fprintf(stderr, "jamlab: %s\n", e.what());
    return (k == ledger::ErrorKind::NotALedger || k == ledger::ErrorKind::FormatVersion ||
            k == ledger::ErrorKind::Locked || k == ledger::ErrorKind::Usage || k == ledger::ErrorKind::BuildMismatch)
               ? kBadInput
               : kRunFailed;
  } catch (const core::Error& e) {
    std::fprintf(stderr, "jamlab: %s\n", e.what());
    return (e.kind() == core::ErrorKind::InvalidScene || e.kind() == core::ErrorKind::TimeStepTooLarge) ? kBadInput
                                                                                                          : kRunFailed;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "jamlab: %s\n", e.what());
    return kRunFailed;
  }
  return kOk;
}
