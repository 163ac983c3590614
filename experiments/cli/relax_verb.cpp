// relax: a control relaxation (issue 16, experiment e). A stored packing is
// integrated for a fixed simulated time with no removal and no end
// criterion, and phi(t), D(t), the kinetic mean and Z go to a CSV file, to
// show whether a packing at rest by the certificate still creeps when
// nothing is taken away. The ledger is only read.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>

#include "core/engine.hpp"
#include "experiments/cli/verbs.hpp"
#include "experiments/cli_support.hpp"
#include "experiments/config.hpp"
#include "experiments/protocols/campaign.hpp"
#include "experiments/protocols/timed_relaxation.hpp"
#include "ledger/ledger.hpp"

namespace jamlab::experiments::cli {

namespace {

namespace fs = std::filesystem;

/// The options of `jamlab relax`.
struct RelaxArgs {
  std::string dir, out;
  std::int64_t step = -1;
  double time = 0;
  std::optional<double> every;  ///< unset: time / 200
  std::vector<std::string> sets;
};

/// Rows that can land in no ledger: the file must not lie inside the ledger
/// folder, which only jamlab's ledger code writes (a stray file there would
/// be taken for damage by `verify`).
void refuse_inside_ledger(const std::string& out, const ledger::Ledger& led) {
  std::error_code ec;
  const fs::path file = fs::weakly_canonical(fs::absolute(out), ec);
  const fs::path dir = fs::weakly_canonical(led.dir(), ec);
  if (ec) return;
  const auto [d, f] = std::mismatch(dir.begin(), dir.end(), file.begin(), file.end());
  if (d == dir.end())
    throw Failure{kBadInput, "--out " + out + " lies inside the ledger " + led.dir().string() +
                                 ", which relax never writes to; choose a file outside it"};
}

/// The CSV file of a control relaxation: one header line, then one row per
/// sample, flushed as it is written so that an interrupted run keeps its rows.
class SampleFile {
 public:
  /// Create (or truncate) `path` and write the header; exit 2 when it cannot be written.
  explicit SampleFile(const std::string& path) : path_(path), f_(std::fopen(path.c_str(), "w")) {
    if (!f_) throw Failure{kBadInput, "cannot write " + path + ": " + std::strerror(errno)};
    put("t [s],phi,D_avg/R,D_max/R,KE/(m g R),Z\n");
  }
  ~SampleFile() {
    if (f_) std::fclose(f_);
  }
  SampleFile(const SampleFile&) = delete;
  SampleFile& operator=(const SampleFile&) = delete;

  /// Append one row. %.17g keeps every bit of the measures, so the file is a
  /// faithful record (and the same bytes for any thread count); the time
  /// needs no more than 12 digits.
  void append(const RelaxSample& r) {
    char line[256];
    std::snprintf(line, sizeof line, "%.12g,%.17g,%.17g,%.17g,%.17g,%.17g\n", r.time, r.phi, r.displacement_avg,
                  r.max_displacement, r.kinetic_ratio, r.mean_z);
    put(line);
    ++rows_;
  }
  /// Rows written (the header not counted).
  std::int64_t rows() const { return rows_; }

 private:
  void put(const char* text) {
    if (std::fputs(text, f_) < 0 || std::fflush(f_) != 0)
      throw Failure{kRunFailed, "writing " + path_ + ": " + std::strerror(errno)};
  }
  std::string path_;
  std::FILE* f_;
  std::int64_t rows_ = 0;
};

int verb_relax(const RelaxArgs& a, int threads, bool quiet) {
  const double every = a.every ? *a.every : a.time / 200.0;
  if (every > a.time)
    throw Failure{kBadInput, fmt::format("--every {:g} s is longer than --time {:g} s (rows come at t = 0, every DT "
                                         "and at t = T)", every, a.time)};
  if (a.time / every > kMaxTimedSamples)
    throw Failure{kBadInput, fmt::format("--every {:g} s gives {:.3g} rows over --time {:g} s, more than the {:g} "
                                         "a run may write", every, a.time / every, a.time, kMaxTimedSamples)};
  const ledger::Ledger led = open_at_step(a.dir, a.step);
  const Config c = config_with(led, a.sets, threads);
  warn_dt_fraction_ignored(parse_stored_config(led.config()), c);
  const Setup s = resolve(c);
  // The engine of step K + 1's removal, before its removal: the campaign
  // scene (friction, medium, levers) restored from step K's checkpoint, as
  // `resume` builds it (campaign_verbs.cpp).
  auto engine = restore(led, a.step, s);
  check_out_folder(a.out);
  refuse_inside_ledger(a.out, led);
  SampleFile file(a.out);
  if (!quiet) {
    const auto& in = s.campaign.integration;
    spdlog::info("relaxing step {} of {} for {} s with no removal: dt = {:.3g} s{}, active set {}; rows every {} s in {}",
                 a.step, a.dir, a.time, engine->dt(), in.adaptive.enabled ? " (adaptive)" : "",
                 in.active_set.enabled ? "on" : "off", every, a.out);
    // Grains the active set freezes do not move at all: a creep slower than
    // its rest_distance over a rest check is invisible with it on.
    if (in.active_set.enabled)
      spdlog::info("the active set freezes grains at rest, so creep below its rest_distance is not seen; "
                   "--set integration.active_set.enabled=false relaxes in full dynamics");
  }
  Reporter rep(quiet);
  bool started = false;
  RelaxSample start, last;
  const TimedOutcome out = relax_for(*engine, s, {a.time, every}, &stop_flag(), [&](const RelaxSample& r) {
    file.append(r);
    if (!started) start = r;
    started = true;
    last = r;
    Progress p;
    p.phase = "control relaxation";
    p.time = r.time;
    p.kinetic_ratio = r.kinetic_ratio;
    p.unbalanced_force = r.unbalanced_force;
    rep(p);
  });
  rep.finish();
  if (out.interrupted)
    throw Failure{kRunFailed, fmt::format("interrupted at t = {:g} s of {:g} s: the {} rows written are kept in {}",
                                          out.time, a.time, file.rows(), a.out)};
  if (!quiet)
    spdlog::info("relaxed {} s in {} steps: phi {:.7f} -> {:.7f}, D_avg/R {:.4g}, max {:.4g}, KE/(mgR) {:.3g}; {} rows "
                 "in {}",
                 out.time, out.steps, start.phi, last.phi, last.displacement_avg, last.max_displacement,
                 last.kinetic_ratio, file.rows(), a.out);
  return kOk;
}

}  // namespace

void add_relax_verb(CLI::App& app, const Globals& g, Action& chosen) {
  auto a = std::make_shared<RelaxArgs>();
  auto every = std::make_shared<double>(0);
  constexpr double kBig = std::numeric_limits<double>::max();
  auto* relax = app.add_subcommand(
      "relax", "control relaxation: integrate the packing of step K for T seconds with no removal and no end "
               "criterion, writing phi(t), D(t), KE and Z to a CSV file (the ledger is only read)");
  relax->add_option("ledger", a->dir, "ledger folder (read only)")->required();
  relax->add_option("--step", a->step,
                    "step whose committed packing to relax (0: the prepared packing); the engine is built as the "
                    "removal of step K + 1 builds it")
      ->required()
      ->check(any_step());
  relax->add_option("--time", a->time, "simulated time T to integrate [s] (> 0)")->required()->check(real_in(0, kBig, true));
  auto* every_opt = relax->add_option("--every", *every, "sample period DT [s], 0 < DT <= T (default: T / 200)")
                        ->check(real_in(0, kBig, true));
  relax->add_option("--out", a->out,
                    "CSV file to create: one row at t = 0, every DT and at t = T (t [s], phi, D_avg/R, D_max/R, "
                    "KE/(m g R), Z), flushed row by row")
      ->required();
  relax->add_option("--set", a->sets,
                    "config override key=value (JSON value), applied as replay --set and branch --set apply it "
                    "(e.g. integration.active_set.enabled=false for full dynamics)");
  relax->callback([a, every, every_opt, &g, &chosen] {
    if (*every_opt) a->every = *every;
    chosen = [a, &g] { return verb_relax(*a, g.threads, g.quiet); };
  });
}

}  // namespace jamlab::experiments::cli
