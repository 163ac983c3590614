// analyse, report, render, export: measures, figures and files made from ledgers.
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>

#include "experiments/cli/verbs.hpp"
#include "experiments/cli_support.hpp"
#include "experiments/config.hpp"
#include "experiments/export.hpp"
#include "experiments/external.hpp"
#include "experiments/render.hpp"
#include "experiments/report.hpp"
#include "experiments/sweep/fig2.hpp"
#include "experiments/sidecar.hpp"
#include "ledger/ledger.hpp"

namespace jamlab::experiments::cli {

namespace {

namespace fs = std::filesystem;

int verb_analyse(const std::string& dir, const std::string& range, bool full, int threads, bool quiet) {
  const ledger::Ledger led = open_intact(dir);
  const Setup setup = resolve(config_of(led, threads));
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
  Recomputer rc(led, setup);
  std::int64_t differ = 0;
  std::string first_diff;
  auto last_report = std::chrono::steady_clock::now();
  for (std::int64_t k = a; k <= b; ++k) {
    if (stop_flag().load()) throw Failure{kRunFailed, "interrupted: no sidecar written"};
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
    const auto path = write_full_measures(led, setup, a, b, [&](std::int64_t k) {
      if (stop_flag().load()) throw Failure{kRunFailed, "interrupted: no full_measures.csv written"};
      if (!quiet) spdlog::info("analyse --full: step {} of {}..{}", k, a, b);
    });
    if (!quiet) std::printf("every measure of steps %lld..%lld: %s\n", static_cast<long long>(a),
                            static_cast<long long>(b), path.c_str());
  }
  return kOk;
}

/// `jamlab report DIR` on a sweep folder: Fig. 2 (experiments/sweep/fig2.hpp).
int report_sweep(const std::string& dir, const std::string& out, bool quiet) {
  if (fs::exists(out) && !fs::is_directory(out)) throw Failure{kBadInput, "--out " + out + " is not a folder"};
  std::vector<std::string> notes;
  try {
    notes = sweep::write_sweep_report(dir, out);
  } catch (const sweep::SpecError& e) {
    throw Failure{kBadInput, e.what()};
  }
  if (!quiet)
    std::printf("report: %s (Fig. 2; %zu notes on what is missing or not certified)\n",
                (fs::path(out) / "report.md").c_str(), notes.size());
  return kOk;
}

int verb_report(const std::vector<std::string>& dirs, const std::string& out, const std::string& paper_csv,
                bool quiet) {
  if (dirs.size() == 1 && fs::exists(fs::path(dirs[0]) / "sweep.json")) return report_sweep(dirs[0], out, quiet);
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

/// The options of `render` and `export` (export has no size: it keeps 800 x 800).
struct PictureArgs {
  std::string dir, out, colour = "z", format;
  std::int64_t step = -1;
  bool cutaway = false;
  int width = 800, height = 800;
};

render::RenderOptions render_options(const PictureArgs& a) {
  render::RenderOptions o;
  try {
    o.colour = render::parse_colour(a.colour);
  } catch (const std::invalid_argument& e) {
    throw Failure{kBadInput, e.what()};
  }
  o.cutaway = a.cutaway;
  o.width = a.width;
  o.height = a.height;
  return o;
}

int verb_render(const PictureArgs& a, int threads, bool quiet) {
  const render::RenderOptions o = render_options(a);
  const std::string& dir = a.dir;
  const std::string& out = a.out;
  const std::int64_t k = a.step;
  const ledger::Ledger led = open_at_step(dir, k);
  check_out_folder(out);
  const auto povray = find_program("povray", "JAMLAB_POVRAY");
  if (!povray) throw Failure{kRunFailed, "povray not found: cannot render (install povray; `export` writes the scene)"};
  const Setup setup = resolve(config_of(led, threads));
  render::SceneInput in;
  try {
    in = render::scene_input(led, k, setup, o.colour);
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

int verb_export(const PictureArgs& a, int threads, bool quiet) {
  const render::RenderOptions o = render_options(a);
  exporting::Format f;
  try {
    f = exporting::parse_format(a.format);
  } catch (const std::invalid_argument& e) {
    throw Failure{kBadInput, e.what()};
  }
  const ledger::Ledger led = open_at_step(a.dir, a.step);
  check_out_folder(a.out);
  try {
    exporting::export_step(led, a.step, resolve(config_of(led, threads)), f, a.out, o);
  } catch (const std::invalid_argument& e) {
    throw Failure{kBadInput, e.what()};
  }
  if (!quiet) std::printf("exported step %lld of %s as %s to %s\n", static_cast<long long>(a.step), a.dir.c_str(),
                          a.format.c_str(), a.out.c_str());
  return kOk;
}

}  // namespace

void add_output_verbs(CLI::App& app, const Globals& g, Action& chosen) {
  struct AnalyseArgs {
    std::string dir, steps;
    bool full = false;
  };
  auto an = std::make_shared<AnalyseArgs>();
  auto* analyse = app.add_subcommand("analyse", "recompute every measure with this build into the analysis sidecar");
  analyse->add_option("ledger", an->dir, "ledger folder")->required();
  analyse->add_option("--steps", an->steps, "all (default), K or K-L");
  analyse->add_flag("--full", an->full, "also write every measure (Voronoi, rattlers, wall contacts, z histogram, S2) to analysis/full_measures.csv");
  analyse->callback([an, &g, &chosen] {
    chosen = [an, &g] { return verb_analyse(an->dir, an->steps, an->full, g.threads, g.quiet); };
  });

  struct ReportArgs {
    std::vector<std::string> dirs;
    std::string out, paper_csv;
  };
  auto rp = std::make_shared<ReportArgs>();
  auto* report = app.add_subcommand("report", "figures (PNG, SVG), their data (CSV) and report.md for ledgers");
  report->add_option("ledgers", rp->dirs, "one or more ledger folders (overlaid)")->required();
  report->add_option("--out", rp->out, "output folder (created)")->required();
  report->add_option("--paper", rp->paper_csv,
                     "also draw the paper's stated values from this CSV (examples/paper/paper-values.csv)");
  report->callback([rp, &g, &chosen] {
    chosen = [rp, &g] { return verb_report(rp->dirs, rp->out, rp->paper_csv, g.quiet); };
  });

  auto rn = std::make_shared<PictureArgs>();
  auto* render = app.add_subcommand("render", "render step K with POV-Ray into a PNG (the paper's Fig. 1)");
  render->add_option("ledger", rn->dir, "ledger folder")->required();
  render->add_option("--step", rn->step, "step to render")->required()->check(any_step());
  render->add_option("--out", rn->out, "PNG file (the scene is kept beside it as .pov)")->required();
  render->add_option("--color", rn->colour, "colour by z (contact number), displacement or height")->capture_default_str();
  render->add_flag("--cutaway", rn->cutaway, "remove the front half (grains with y < 0) to show the interior");
  render->add_option("--width", rn->width, "image width [px]")->capture_default_str()->check(integer_in(16, 16384));
  render->add_option("--height", rn->height, "image height [px]")->capture_default_str()->check(integer_in(16, 16384));
  render->callback([rn, &g, &chosen] { chosen = [rn, &g] { return verb_render(*rn, g.threads, g.quiet); }; });

  auto ex = std::make_shared<PictureArgs>();
  auto* exp = app.add_subcommand("export", "write step K as XDMF, a LAMMPS dump (OVITO) or a POV-Ray scene");
  exp->add_option("ledger", ex->dir, "ledger folder")->required();
  exp->add_option("--step", ex->step, "step to export")->required()->check(any_step());
  exp->add_option("--format", ex->format, "xdmf, lammps-dump or pov")->required();
  exp->add_option("--out", ex->out, "output file")->required();
  exp->add_option("--color", ex->colour, "pov: colour by z, displacement or height")->capture_default_str();
  exp->add_flag("--cutaway", ex->cutaway, "pov: remove the front half (y < 0)");
  exp->callback([ex, &g, &chosen] { chosen = [ex, &g] { return verb_export(*ex, g.threads, g.quiet); }; });
}

}  // namespace jamlab::experiments::cli
