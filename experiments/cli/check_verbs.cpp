// replay, verify, inspect: the verbs that read and check ledgers.
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>

#include "core/engine.hpp"
#include "experiments/protocols/campaign.hpp"
#include "experiments/cli/verbs.hpp"
#include "experiments/cli_support.hpp"
#include "experiments/config.hpp"
#include "ledger/frames.hpp"
#include "ledger/ledger.hpp"
#include "ledger/state_hash.hpp"

namespace jamlab::experiments::cli {

namespace {

/// One line comparing a what-if replay (config overrides) with the record.
void print_what_if(std::int64_t k, const std::vector<std::string>& sets, const ledger::StepRecord& got,
                   const ledger::StepRecord& rec, const std::string& hash, const std::string& frames_note) {
  std::string keys;
  for (const auto& a : sets) keys += (keys.empty() ? "" : " ") + a;
  std::printf("step %lld with %s: state hash %s (recorded %s); removed %lld (recorded %lld); "
              "%lld relaxation steps (recorded %lld); phi after %.7f (recorded %.7f); D_avg/R %.4g (recorded %.4g); "
              "certificate %s (recorded %s)%s\n",
              static_cast<long long>(k), keys.c_str(), hash.c_str(), rec.state_hash.hex().c_str(),
              static_cast<long long>(got.removed_id), static_cast<long long>(rec.removed_id),
              static_cast<long long>(got.relaxation_steps), static_cast<long long>(rec.relaxation_steps), got.phi_after,
              rec.phi_after, got.displacement_avg, rec.displacement_avg, got.certificate.passed ? "passed" : "failed",
              rec.certificate.passed ? "passed" : "failed", frames_note.c_str());
}

/// Replay step k of `led` and compare its state with the record; with
/// `frames` > 0, also write that many frames of the relaxation to `out`.
/// With config overrides (`sets`) the replay is a what-if: the same parent
/// and removal under another config (e.g. full dynamics for a step made with
/// the active set), compared with the record measure by measure, not by hash.
/// `threads` > 0 sets the thread count (results do not depend on it).
int replay_one(const ledger::Ledger& led, std::int64_t k, bool force, std::int64_t frames, const std::string& out,
               bool quiet, int threads, const std::vector<std::string>& sets = {}) {
  const Setup s = resolve(config_with(led, sets, threads));
  const ledger::ReplayStart rs = led.replay_start(k, force || !sets.empty());
  if (!rs.same_build) spdlog::warn("{}", rs.build_note);
  if (s.campaign.threads > 0)
    spdlog::info("replaying step {} at {} thread{}", k, s.campaign.threads, s.campaign.threads == 1 ? "" : "s");
  else spdlog::info("replaying step {} at OpenMP's default thread count", k);
  auto engine = std::make_unique<core::Engine>(s.campaign, rs.parent_state);
  std::unique_ptr<ledger::FrameWriter> writer;
  FrameHook hook;
  if (frames > 0) {
    hook.every = std::max<std::int64_t>(1, rs.expected.relaxation_steps / frames);
    hook.record = [&](const core::Engine& e) {
      if (!writer) writer = std::make_unique<ledger::FrameWriter>(out, e.grains());
      writer->append(e.grains(), e.step_count(), e.time());
    };
  }
  const StepResult res = removal_step(*engine, s, k, nullptr, {}, frames > 0 ? &hook : nullptr);
  const std::string hash = ledger::state_hash(engine->checkpoint()).hex();
  if (!sets.empty()) {
    print_what_if(k, sets, res.record, rs.expected, hash,
                  writer ? ", " + std::to_string(writer->frames()) + " frames in " + out : "");
    return kOk;
  }
  const std::string diff = led.check_replay(k, engine->checkpoint());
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

/// The options of `jamlab replay`.
struct ReplayArgs {
  std::string dir, out = "frames.h5";
  std::int64_t step = -1, frames = 0;
  bool force = false;
  std::vector<std::string> sets;
};

int verb_replay(const ReplayArgs& a, int threads, bool quiet) {
  const ledger::Ledger led = open_intact(a.dir);
  if (a.step < 1 || a.step >= led.steps())
    throw Failure{kBadInput, "--step " + std::to_string(a.step) + ": replayable steps are 1.." +
                                 std::to_string(led.steps() - 1)};
  return replay_one(led, a.step, a.force, a.frames, a.out, quiet, threads, a.sets);
}

/// The options of `jamlab verify`.
struct VerifyArgs {
  std::string dir, replay;
  bool force = false, repair = false;
};

int verb_verify(const VerifyArgs& a, int threads, bool quiet) {
  const std::string& dir = a.dir;
  if (a.repair) {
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
  if (!a.replay.empty()) {
    const auto [first, last] = parse_range(a.replay, led.steps());
    if (first < 1 || last >= led.steps() || first > last)
      throw Failure{kBadInput, "--replay " + a.replay + ": steps must lie in 1.." + std::to_string(led.steps() - 1)};
    for (std::int64_t k = first; k <= last; ++k)
      if (replay_one(led, k, a.force, 0, "", quiet, threads) != kOk) rc = kRunFailed;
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
              name_of(c.campaign.selection.rule).c_str(), static_cast<unsigned long long>(c.seed));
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

}  // namespace

void add_check_verbs(CLI::App& app, const Globals& g, Action& chosen) {
  auto r = std::make_shared<ReplayArgs>();
  auto* replay = app.add_subcommand("replay", "re-execute step K from its parent state and compare hashes");
  replay->add_option("ledger", r->dir, "ledger folder")->required();
  replay->add_option("--step", r->step, "step to replay (>= 1)")->required()->check(any_step());
  replay->add_option("--frames", r->frames, "record this many frames of the relaxation")
      ->check(integer_in(0, kMaxFrames));
  replay->add_option("--out", r->out, "frames file (HDF5)")->capture_default_str();
  replay->add_flag("--force", r->force, "replay even if the step was recorded by another build");
  replay->add_option("--set", r->sets,
                     "config override key=value (JSON value): replay the step under it and compare its measures "
                     "with the record (e.g. integration.active_set.enabled=false for full dynamics)");
  replay->callback([r, &g, &chosen] { chosen = [r, &g] { return verb_replay(*r, g.threads, g.quiet); }; });

  auto v = std::make_shared<VerifyArgs>();
  auto* verify = app.add_subcommand("verify", "check integrity and the hash chain; optionally replay steps");
  verify->add_option("ledger", v->dir, "ledger folder")->required();
  verify->add_option("--replay", v->replay, "replay all, K or K-L");
  verify->add_flag("--force", v->force, "replay even across builds");
  verify->add_flag("--repair", v->repair,
                   "first rebuild the derived index.h5 from the step files (takes the writer lock, as resume does)");
  verify->callback([v, &g, &chosen] { chosen = [v, &g] { return verb_verify(*v, g.threads, g.quiet); }; });

  struct InspectArgs {
    std::string dir;
    bool as_json = false;
  };
  auto i = std::make_shared<InspectArgs>();
  auto* inspect = app.add_subcommand("inspect", "lineage, config summary and the per-step table");
  inspect->add_option("ledger", i->dir, "ledger folder")->required();
  inspect->add_flag("--json", i->as_json, "machine-readable output (docs/cli.md)");
  inspect->callback([i, &chosen] { chosen = [i] { return verb_inspect(i->dir, i->as_json); }; });
}

}  // namespace jamlab::experiments::cli
