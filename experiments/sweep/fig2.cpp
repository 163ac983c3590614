// Fig. 2 of a sweep: φ of the prepared packings against aspect ratio, per protocol.
#include "experiments/sweep/fig2.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "experiments/external.hpp"
#include "ledger/ledger.hpp"

namespace jamlab::experiments::sweep {

namespace {

std::string num(double v, const char* fmt = "%.6f") {
  if (!std::isfinite(v)) return "nan";
  char b[64];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}

void write_text(const fs::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary);
  out << s;
  if (!out) throw SpecError("cannot write " + p.string());
}

}  // namespace

double aspect_ratio_of(const std::string& config_json) {
  const auto j = nlohmann::json::parse(config_json, nullptr, false);
  if (!j.is_object() || !j.contains("grains")) return NAN;
  const auto& g = j["grains"];
  if (g.value("shape", "sphere") == "sphere") return 1.0;
  const auto& ax = g["semi_axes"];
  if (!ax.is_array() || ax.size() != 3) return NAN;
  const double a = ax[0], b = ax[1], c = ax[2];
  return a == b ? c / a : NAN;
}

std::string fig2_line(const Task& t) {
  std::string line = t.protocol;
  for (auto it = t.values.begin(); it != t.values.end(); ++it) {
    if (it.key() == "grains.aspect_ratio") continue;
    std::string v = it.value().is_string() ? it.value().get<std::string>() : it.value().dump();
    std::replace(v.begin(), v.end(), ',', ';');  // the label is a CSV cell
    std::replace(v.begin(), v.end(), '\'', '"');  // and a quoted gnuplot title
    line += " " + it.key() + "=" + v;
  }
  return line;
}

std::vector<TaskResult> collect(const fs::path& dir) {
  std::vector<TaskResult> out;
  for (const auto& t : read_plan(dir)) {
    TaskResult r;
    r.id = t.id;
    r.protocol = t.protocol;
    r.line = fig2_line(t);
    r.seed = t.seed;
    r.alpha = aspect_ratio_of(t.config);
    r.state = view_task(dir, t.id).state;
    const fs::path led = task_ledger(dir, t.id);
    std::error_code ec;
    if (fs::is_directory(led, ec) && !fs::is_empty(led, ec)) {
      try {
        const auto l = ledger::Ledger::open(led, ledger::Mode::Read);
        if (l.steps() > 0) {
          const auto& s0 = l.summary(0);
          r.phi = s0.phi_after;
          r.certified = s0.certificate.passed && !s0.certificate.hit_step_limit;
        }
      } catch (const std::exception&) {
        // No readable step 0: the task is listed without φ.
      }
    }
    out.push_back(std::move(r));
  }
  return out;
}

std::vector<Fig2Point> fig2_points(const std::vector<TaskResult>& tasks) {
  std::vector<std::string> order;
  std::map<std::pair<std::string, double>, std::vector<double>> groups;
  for (const auto& t : tasks) {
    const std::string& line = t.line.empty() ? t.protocol : t.line;
    if (std::find(order.begin(), order.end(), line) == order.end()) order.push_back(line);
    if (std::isfinite(t.phi) && std::isfinite(t.alpha)) groups[{line, t.alpha}].push_back(t.phi);
  }
  std::vector<Fig2Point> pts;
  for (const auto& p : order)
    for (const auto& [key, phis] : groups) {
      if (key.first != p) continue;
      Fig2Point f;
      f.protocol = p;
      f.alpha = key.second;
      f.phis = phis;
      double s = 0;
      for (double v : phis) s += v;
      f.mean = s / static_cast<double>(phis.size());
      if (phis.size() > 1) {
        double q = 0;
        for (double v : phis) q += (v - f.mean) * (v - f.mean);
        f.sd = std::sqrt(q / static_cast<double>(phis.size() - 1));
      }
      pts.push_back(std::move(f));
    }
  return pts;
}

std::vector<std::string> write_sweep_report(const fs::path& dir, const fs::path& out) {
  const auto tasks = collect(dir);
  const auto pts = fig2_points(tasks);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw SpecError("cannot create " + out.string() + ": " + ec.message());
  std::vector<std::string> notes;

  std::ostringstream csv;
  csv << "protocol,aspect_ratio,seeds,phi_mean,phi_sd,phis\n";
  for (const auto& p : pts) {
    csv << p.protocol << "," << num(p.alpha, "%.6g") << "," << p.phis.size() << "," << num(p.mean) << ","
        << num(p.sd) << ",";
    for (std::size_t i = 0; i < p.phis.size(); ++i) csv << (i ? " " : "") << num(p.phis[i]);
    csv << "\n";
  }
  write_text(out / "fig2_phi_vs_aspect.csv", csv.str());
  std::ostringstream tcsv;
  tcsv << "id,protocol,seed,aspect_ratio,state,phi,certified\n";
  for (const auto& t : tasks)
    tcsv << t.id << "," << t.protocol << "," << t.seed << "," << num(t.alpha, "%.6g") << "," << t.state << ","
         << num(t.phi) << "," << (std::isfinite(t.phi) ? (t.certified ? "yes" : "no") : "") << "\n";
  write_text(out / "tasks.csv", tcsv.str());

  for (const auto& t : tasks) {
    if (!std::isfinite(t.phi))
      notes.push_back(t.id + ": no prepared packing yet (" + t.state + ")");
    else if (!t.certified)
      notes.push_back(t.id + ": step 0 not certified stable (hit its time limit or failed the certificate); drawn");
    else if (t.state != "done")
      notes.push_back(t.id + ": campaign not complete (" + t.state + "); its step 0 is drawn");
  }

  // The figure: one line with error bars per protocol.
  std::ostringstream gp;
  gp << "# jamlab report: Fig. 2, phi of the prepared packing against aspect ratio c/a\n"
     << "set terminal pngcairo size 960,640\nset output 'fig2_phi_vs_aspect.png'\n"
     << "set xlabel 'aspect ratio c/a (>1 prolate, <1 oblate)'\nset ylabel 'packing fraction phi'\n"
     << "set logscale x\nset key top right\nset grid\n";
  std::vector<std::string> protocols;
  for (const auto& p : pts)
    if (std::find(protocols.begin(), protocols.end(), p.protocol) == protocols.end()) protocols.push_back(p.protocol);
  std::ostringstream data, plot;
  for (std::size_t i = 0; i < protocols.size(); ++i) {
    data << "$p" << i << " << EOD\n";
    for (const auto& p : pts)
      if (p.protocol == protocols[i])
        data << num(p.alpha, "%.6g") << " " << num(p.mean) << " " << (std::isfinite(p.sd) ? num(p.sd) : "0") << "\n";
    data << "EOD\n";
    plot << (i ? ", \\\n     " : "plot ") << "$p" << i << " using 1:2:3 with yerrorlines lw 2 pt 7 title '"
         << protocols[i] << "'";
  }
  // The values the paper's text states (Fig. 2 and the ellipsoid scene): spheres
  // 0.64 (dense) and 0.55 (loose), its prolate grain (short/long 0.7, c/a = 1/0.7)
  // 0.71 and 0.545.
  data << "$paper << EOD\n1 0.64\n1 0.55\n" << num(1 / 0.7, "%.6g") << " 0.71\n" << num(1 / 0.7, "%.6g")
       << " 0.545\nEOD\n";
  plot << ", \\\n     $paper using 1:2 with points pt 6 ps 2 lc rgb 'black' title 'paper (text)'";
  gp << data.str() << plot.str() << "\n"
     << "set terminal svg size 960,640\nset output 'fig2_phi_vs_aspect.svg'\nreplot\n";
  bool drawn = false;
  if (!pts.empty()) {
    write_text(out / "fig2_phi_vs_aspect.gp", gp.str());
    if (const auto g = find_program("gnuplot", "JAMLAB_GNUPLOT")) {
      const int rc = run_program(*g, {"fig2_phi_vs_aspect.gp"}, out, out / "gnuplot.log");
      drawn = rc == 0 && fs::exists(out / "fig2_phi_vs_aspect.png");
      if (!drawn) notes.push_back("gnuplot failed (exit " + std::to_string(rc) + "): " + tail_of(out / "gnuplot.log", 3));
    } else {
      notes.push_back("gnuplot not found: Fig. 2 not drawn (its data is in fig2_phi_vs_aspect.csv)");
    }
  } else {
    notes.push_back("no task has a prepared packing yet: Fig. 2 not drawn");
  }

  std::ostringstream md;
  md << "# jamlab report: sweep " << fs::absolute(dir).lexically_normal().string() << "\n\n";
  md << "Fig. 2: packing fraction of each task's prepared packing (step 0, bulk region) against the grains' "
        "aspect ratio c/a, one line per protocol (and per value of any other grid key); points are the mean over seeds, error bars their sample "
        "standard deviation.\n\n";
  if (drawn) md << "![Fig. 2](fig2_phi_vs_aspect.png)\n\n";
  md << "| protocol | c/a | seeds | φ mean | φ sd |\n|---|---|---|---|---|\n";
  for (const auto& p : pts)
    md << "| " << p.protocol << " | " << num(p.alpha, "%.4g") << " | " << p.phis.size() << " | " << num(p.mean, "%.4f")
       << " | " << num(p.sd, "%.4f") << " |\n";
  std::int64_t done = 0;
  for (const auto& t : tasks) done += t.state == "done";
  md << "\n" << tasks.size() << " tasks, " << done << " done (`jamlab sweep status`). Per task: tasks.csv.\n\n";
  md << "## Not certified or missing\n\n";
  if (notes.empty()) md << "None: every task is done and its step 0 certified.\n";
  for (const auto& n : notes) md << "- " << n << "\n";
  write_text(out / "report.md", md.str());
  return notes;
}

}  // namespace jamlab::experiments::sweep
