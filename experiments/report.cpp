#include "experiments/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "analysis/displacement.hpp"
#include "experiments/external.hpp"
#include "ledger/provenance.hpp"

namespace jamlab::experiments::report {

namespace fs = std::filesystem;

namespace {

std::string num(double v, const char* fmt = "%.9g") {
  if (std::isnan(v)) return "nan";
  char b[48];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}

std::string step_file(const fs::path& dir, std::int64_t k) {
  char b[32];
  std::snprintf(b, sizeof b, "%06lld.h5", static_cast<long long>(k));
  return (dir / "steps" / b).string();
}

std::vector<std::string> split_lines(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string l; std::getline(ss, l);)
    if (!l.empty()) out.push_back(l);
  return out;
}

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream o(p, std::ios::binary | std::ios::trunc);
  o << text;
  o.close();
  if (!o) throw std::runtime_error("cannot write " + p.string());
}

/// Apply the sidecar to `s` where it is valid: same ledger, and not older
/// than the step file of the row (a step rewritten after `analyse` — a
/// ledger deleted and rerun under the same name — keeps its record).
void apply_sidecar(Series& s, const std::string& ledger_id) {
  std::optional<Sidecar> sc;
  try {
    sc = read_sidecar(s.dir);
  } catch (const std::exception& e) {
    s.missing.push_back(std::string("the analysis sidecar is unreadable (") + e.what() + "); measures from the step records");
    return;
  }
  if (!sc) {
    s.sidecar_note = "measures from the step records (no analysis sidecar; `jamlab analyse` writes one)";
    return;
  }
  if (sc->ledger_id != ledger_id) {
    s.missing.push_back("the analysis sidecar belongs to ledger " + sc->ledger_id + ", not this one: ignored");
    s.sidecar_note = "measures from the step records";
    return;
  }
  std::error_code ec;
  const auto sc_time = fs::last_write_time(sidecar_dir(s.dir) / "measures.json", ec);
  std::int64_t stale = 0;
  for (const auto& row : sc->rows) {
    if (row.step < 0 || row.step >= static_cast<std::int64_t>(s.steps.size())) continue;
    const auto t = fs::last_write_time(step_file(s.dir, row.step), ec);
    if (ec || t > sc_time) {
      ++stale;
      continue;
    }
    s.steps[static_cast<std::size_t>(row.step)] = row;
    ++s.from_sidecar;
  }
  s.sidecar_note = "measures of " + std::to_string(s.from_sidecar) + " of " + std::to_string(s.steps.size()) +
                   " steps from the analysis sidecar (computed " + sc->computed_at + " by " + sc->code_revision + ")" +
                   (s.from_sidecar < static_cast<std::int64_t>(s.steps.size()) ? ", the others from the step records"
                                                                                : "");
  if (stale)
    s.missing.push_back(std::to_string(stale) + " sidecar rows are older than their step files: records used");
}

std::string q(const std::string& s) {  // a double-quoted gnuplot string
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}

/// One figure: its name, labels, and one data block per series.
struct Figure {
  std::string name, title, xlabel, ylabel;
  std::string style;  ///< "lines", "boxes", "errorbars"
  std::vector<std::string> titles;  ///< series titles
  std::vector<bool> reference;      ///< per series: a reference (the paper's values), drawn as black circles
  std::vector<std::vector<std::vector<double>>> data;  ///< per series: rows of x, y (, err)
  bool empty() const {
    for (const auto& d : data)
      if (!d.empty()) return false;
    return true;
  }
};

std::string gnuplot_script(const Figure& f) {
  std::ostringstream o;
  o << "# jamlab report: " << f.title << "\n# Generated; edit and rerun with `gnuplot " << f.name
    << ".gp` in this folder. The data are also in " << f.name << ".csv.\n";
  o << "set encoding utf8\n";
  for (std::size_t i = 0; i < f.data.size(); ++i) {
    o << "$d" << i << " << EOD\n";
    for (const auto& r : f.data[i]) {
      for (std::size_t c = 0; c < r.size(); ++c) o << (c ? " " : "") << num(r[c], "%.12g");
      o << "\n";
    }
    o << "EOD\n";
  }
  o << "set title " << q(f.title) << " noenhanced\nset xlabel " << q(f.xlabel) << " noenhanced\nset ylabel "
    << q(f.ylabel) << " noenhanced\n";
  o << "set grid\nset key outside bottom center horizontal noenhanced\nset datafile missing 'nan'\n";
  const std::size_t n = f.data.size();
  if (f.style == "boxes") {
    // Bars of several ledgers side by side within each integer z.
    o << "set style fill solid 0.6 border -1\nset boxwidth " << num(0.8 / static_cast<double>(n)) << " absolute\n"
      << "set xtics 1\nset yrange [0:*]\n";
  }
  // Integer z on the x axis: half a unit of room on either side, so the
  // outermost bars are not cut by the frame.
  if (f.style != "lines") o << "set offsets 0.5, 0.5, 0, 0\nset xtics 1\n";
  if (f.style == "errorbars") o << "set yrange [0:*]\n";
  std::string plot = "plot ";
  bool first = true;
  for (std::size_t i = 0; i < n; ++i) {
    if (f.data[i].empty()) continue;
    plot += first ? "" : ", ";
    first = false;
    const double shift = (static_cast<double>(i) - 0.5 * static_cast<double>(n - 1));
    const std::string block = "$d" + std::to_string(i);
    if (i < f.reference.size() && f.reference[i]) {
      plot += block + " using 1:2 with points pt 6 ps 1.8 lw 2 lc rgb 'black' title " + q(f.titles[i]);
      continue;
    }
    if (f.style == "boxes")
      plot += block + " using ($1+(" + num(shift * 0.8 / static_cast<double>(n)) + ")):2 with boxes";
    else if (f.style == "errorbars")
      plot += block + " using ($1+(" + num(shift * 0.06) + ")):2:3 with yerrorbars pt 7 ps 0.9";
    else
      plot += block + " using 1:2 with linespoints pt 7 ps 0.4";
    plot += " lc " + std::to_string(i + 1) + " title " + q(f.titles[i]);
  }
  o << "set terminal pngcairo size 960,640 enhanced font 'Sans,12'\nset output '" << f.name << ".png'\n"
    << plot << "\n";
  o << "set terminal svg size 960,640 enhanced font 'Sans,12'\nset output '" << f.name << ".svg'\nreplot\n"
    << "unset output\n";
  return o.str();
}

/// Columns `cols` of the rows of `t` whose ledger column is `name`, as numbers ("nan" as NaN).
std::vector<std::vector<double>> columns(const Table& t, const std::string& name, std::vector<std::size_t> cols) {
  std::vector<std::vector<double>> out;
  for (const auto& r : t.rows) {
    if (r[0] != name) continue;
    std::vector<double> v;
    for (auto c : cols) v.push_back(r[c] == "nan" ? std::nan("") : std::stod(r[c]));
    out.push_back(v);
  }
  return out;
}

}  // namespace

bool Series::has_chi_theta() const {
  return std::any_of(steps.begin(), steps.end(), [](const StepMeasures& m) { return !std::isnan(m.chi_theta); });
}

Series load_series(const fs::path& dir) {
  const auto led = ledger::Ledger::open(dir, ledger::Mode::Read);
  Series s;
  s.dir = dir;
  s.name = fs::absolute(dir).lexically_normal().filename().string();
  if (s.name.empty()) s.name = fs::absolute(dir).lexically_normal().parent_path().filename().string();
  const std::int64_t n = led.steps();
  // Damage that leaves every step's numbers readable (a damaged step file
  // whose row index.h5 still holds, a damaged index whose step files are
  // intact) is listed in report.md below. Damage that loses numbers or the
  // config is bad input, one line: a figure must not plot a placeholder.
  if (led.config().empty())
    throw ledger::Error(ledger::ErrorKind::Damaged,
                        "ledger " + dir.string() + " is damaged: ledger.h5 (config, provenance) is unreadable");
  for (std::int64_t k = 0; k < n; ++k)
    if (led.summary(k).step_hash == ledger::Hash128{})  // a placeholder: no committed record hashes to zero
      throw ledger::Error(ledger::ErrorKind::Damaged, "ledger " + dir.string() + " is damaged: step " +
                                                          std::to_string(k) + " is unreadable and index.h5 does not "
                                                          "hold its numbers");
  std::int64_t damaged = 0;
  for (std::int64_t k = 0; k < n; ++k) {
    const std::string why = led.step_file_problem(k);
    if (why.empty()) continue;
    if (damaged++ < 10) s.missing.push_back("damaged step file " + why + " (its numbers come from index.h5; `jamlab verify` says more)");
  }
  if (damaged > 10) s.missing.push_back(std::to_string(damaged - 10) + " more damaged step files (`jamlab verify` lists them)");
  for (std::int64_t k = 0; k < n; ++k) {
    const auto& r = led.summary(k);
    s.steps.push_back(measures_of(r));
    s.certified.push_back(r.certificate.passed);
    s.hit_limit.push_back(r.certificate.hit_step_limit);
  }
  const auto& p = led.provenance();
  s.provenance.push_back("folder: " + fs::absolute(dir).lexically_normal().string());
  s.provenance.push_back("ledger id: " + p.ledger_id);
  s.provenance.push_back("created: " + p.start_time + " by jamlab " + p.jamlab_version + " (" + p.git_describe +
                         (p.git_dirty ? ", uncommitted changes" : "") + "), " + p.compiler + " " + p.build_type +
                         ", on " + p.host + " by " + p.user);
  try {
    if (n < 1) throw std::runtime_error("no step readable");
    const auto first = led.read_record(0), last = led.read_record(n - 1);
    s.provenance.push_back("steps committed: 0.." + std::to_string(n - 1) + " (first " + first.committed_at +
                           ", last " + last.committed_at + ")");
    if (first.code_revision != last.code_revision)
      s.provenance.push_back("code revision: step 0 by " + first.code_revision + ", step " + std::to_string(n - 1) +
                             " by " + last.code_revision);
    else
      s.provenance.push_back("code revision of every step: " + last.code_revision);
  } catch (const std::exception& e) {
    // A damaged step file: the index still has every record's numbers.
    s.missing.push_back(std::string("commit dates and code revisions unreadable (") + e.what() +
                        "; `jamlab verify` says more)");
  }
  std::int64_t planned = -1;
  double config_lx = 0, config_ly = 0;  // periodic edges from the config (the campaign records no ledger Box)
  try {
    const Config c = parse_stored_config(led.config());
    if (c.container.kind == ContainerKind::PeriodicBox) {
      config_lx = c.container.size_x;
      config_ly = c.container.size_y;
    }
    s.removed_offset = c.campaign.rng_step_offset;
    planned = c.campaign.removals;
    char b[512];
    std::snprintf(b, sizeof b,
                  "config: %lld %s, density %g kg/m3, %s, preparation mu = %g eta = %g, "
                  "campaign %lld removals at mu = %g eta = %g, rule %s, kn = %g N/m, e = %g",
                  static_cast<long long>(c.grains.count), describe_grains(c.grains).c_str(), c.grains.density,
                  describe_container(c.container).c_str(), c.preparation.medium.friction, c.preparation.medium.viscosity,
                  static_cast<long long>(c.campaign.removals), c.campaign.medium.friction,
                  c.campaign.medium.viscosity, name_of(c.campaign.selection.rule).c_str(), c.contact.kn, c.contact.restitution);
    s.provenance.push_back(b);
    s.provenance.push_back("seed: " + std::to_string(c.seed) + " (insertion and removal streams; removal counter offset " +
                           std::to_string(c.campaign.rng_step_offset) + ")");
    if (c.from) s.provenance.push_back("started from step " + std::to_string(c.from->step) + " of " + c.from->ledger);
  } catch (const std::exception& e) {
    s.missing.push_back(std::string("the stored config cannot be read by this build (") + e.what() + ")");
  }
  const auto chain = led.lineage();
  s.lineage = split_lines(ledger::format_lineage(chain));
  for (const auto& e : chain)
    if (!e.problem.empty()) s.missing.push_back("lineage: " + e.problem);
  for (const auto& note : led.notes()) s.missing.push_back("on open: " + note);

  apply_sidecar(s, p.ledger_id);

  // Avalanches, from the measures as loaded (so a sidecar's φ counts) and
  // the displacements stored with each step (size, largest move, extents).
  // Periodic edges for the extents' minimum images: the ledger's Box when
  // it records one, else the config's periodic box.
  const auto& box = led.box();
  const double lx = box.periodic[0] ? box.edges[0] : config_lx, ly = box.periodic[1] ? box.edges[1] : config_ly;
  const analysis::AvalancheThresholds thresholds;
  std::int64_t no_disp = 0;
  for (std::int64_t k = 1; k < n; ++k) {
    ledger::StepRecord r = led.summary(k);
    const auto& m = s.steps[static_cast<std::size_t>(k)];
    r.phi_before = m.phi_before;
    r.phi_after = m.phi_after;
    r.displacement_avg = m.displacement_avg;
    r.removed_z = m.removed_z;
    ledger::GrainObservables obs;
    core::Checkpoint state;
    try {
      obs = led.read_observables(k);
      if (!obs.displacement.empty()) state = led.read_state(k);
    } catch (const std::exception&) {
      obs.displacement.clear();  // a damaged step: already noted on open
    }
    no_disp += obs.displacement.empty();
    s.avalanche.push_back(obs.displacement.empty()
                              ? analysis::classify_step(r, {}, core::GrainState{}, thresholds, lx, ly)
                              : analysis::classify_step(r, obs.displacement, state.grains, thresholds, lx, ly));
  }
  if (no_disp)
    s.missing.push_back(std::to_string(no_disp) + " removal steps store no per-grain displacements: their avalanche "
                        "size, largest move and extent are unknown");

  if (n == 1) s.missing.push_back("only step 0 (the prepared packing): no removals yet, so Fig. 4, Fig. 5 and the "
                                  "avalanche table are empty");
  if (planned >= 0 && n - 1 < planned)
    s.missing.push_back("campaign at removal " + std::to_string(n - 1) + " of " + std::to_string(planned) +
                        " (still running, or interrupted: `jamlab resume` continues it)");
  std::int64_t no_phi = 0, no_z = 0, no_d = 0, no_zz = 0, limit = 0;
  for (std::size_t k = 0; k < s.steps.size(); ++k) {
    const auto& m = s.steps[k];
    no_phi += std::isnan(m.phi_after);
    no_zz += std::isnan(m.mean_z);
    limit += s.hit_limit[k];
    if (k == 0) continue;
    no_z += m.removed_z < 0;
    no_d += std::isnan(m.displacement_avg);
  }
  auto say = [&](std::int64_t c, const std::string& what) {
    if (c) s.missing.push_back(std::to_string(c) + " steps have no " + what);
  };
  say(no_phi, "packing fraction (phi_after)");
  say(no_zz, "mean contact number Z");
  say(no_z, "removed-grain contact number z (left out of Fig. 4 and 5)");
  say(no_d, "D_avg/R (left out of Fig. 5)");
  if (limit)
    s.missing.push_back(std::to_string(limit) + " relaxations stopped at their time limit: those states are not "
                        "certified stable");
  if (!s.has_chi_theta()) s.missing.push_back("no χ_θ (spherical grains): Fig. 7 is not drawn");
  return s;
}

std::string Table::csv() const {
  std::string o;
  for (std::size_t i = 0; i < header.size(); ++i) o += (i ? "," : "") + header[i];
  o += "\n";
  for (const auto& r : rows) {
    for (std::size_t i = 0; i < r.size(); ++i) o += (i ? "," : "") + r[i];
    o += "\n";
  }
  return o;
}

namespace {
Table per_step(const std::vector<Series>& series, const std::string& col, double StepMeasures::*field,
               bool skip_nan) {
  Table t{{"ledger", "removed", "step", col}, {}};
  for (const auto& s : series)
    for (std::size_t k = 0; k < s.steps.size(); ++k) {
      const double v = s.steps[k].*field;
      if (skip_nan && std::isnan(v)) continue;
      t.rows.push_back({s.name, std::to_string(s.removed(k)), std::to_string(s.steps[k].step), num(v)});
    }
  return t;
}

/// Removals (k >= 1) with a recorded z, counted by z.
std::map<std::int64_t, std::size_t> by_removed_z(const Series& s) {
  std::map<std::int64_t, std::size_t> out;
  for (std::size_t k = 1; k < s.steps.size(); ++k)
    if (s.steps[k].removed_z >= 0) ++out[s.steps[k].removed_z];
  return out;
}
}  // namespace

Table phi_vs_removed(const std::vector<Series>& s) { return per_step(s, "phi", &StepMeasures::phi_after, false); }
Table z_vs_removed(const std::vector<Series>& s) { return per_step(s, "mean_z", &StepMeasures::mean_z, false); }
Table chi_theta_vs_removed(const std::vector<Series>& s) {
  // Both forms of eq. 3 (docs/analysis.md): as printed, and normalised,
  // 2 χ_θ − 1, the one whose values match the paper's Fig. 7 (which the
  // figure draws). Derived here from the printed form, so a sidecar that
  // predates the normalised column gives it too.
  Table t{{"ledger", "removed", "step", "chi_theta", "chi_theta_normalised"}, {}};
  for (const auto& series : s)
    for (std::size_t k = 0; k < series.steps.size(); ++k) {
      const double chi = series.steps[k].chi_theta;
      if (std::isnan(chi)) continue;
      t.rows.push_back({series.name, std::to_string(series.removed(k)), std::to_string(series.steps[k].step), num(chi),
                        num(2.0 * chi - 1.0)});
    }
  return t;
}

Table removed_z_histogram(const std::vector<Series>& series) {
  Table t{{"ledger", "z", "count", "fraction"}, {}};
  for (const auto& s : series) {
    const auto g = by_removed_z(s);
    std::size_t total = 0;
    for (const auto& [z, count] : g) total += count;
    for (const auto& [z, count] : g)
      t.rows.push_back({s.name, std::to_string(z), std::to_string(count),
                        num(static_cast<double>(count) / static_cast<double>(total))});
  }
  return t;
}

Table displacement_by_z(const std::vector<Series>& series) {
  Table t{{"ledger", "z", "count", "mean_D_over_R", "standard_error"}, {}};
  for (const auto& s : series) {
    std::vector<std::pair<std::int64_t, double>> pairs;  // removals k >= 1
    for (std::size_t k = 1; k < s.steps.size(); ++k) pairs.emplace_back(s.steps[k].removed_z, s.steps[k].displacement_avg);
    // The paper's Fig. 5 warns that rare z have few events: one event has no
    // error estimate at all, which nan says instead of a fake zero.
    for (const analysis::ZBin& b : analysis::displacement_by_removed_z(pairs))
      t.rows.push_back({s.name, std::to_string(b.z), std::to_string(b.count), num(b.mean), num(b.sem)});
  }
  return t;
}

Table avalanches(const std::vector<Series>& series) {
  Table t{{"ledger", "step", "removed", "delta_phi", "phi_after", "removed_z", "D_over_R", "max_over_R", "moved",
           "vertical_extent", "horizontal_extent", "triggers"},
          {}};
  for (const auto& s : series)
    for (std::size_t i = 0; i < s.avalanche.size(); ++i) {
      const auto& a = s.avalanche[i];
      if (!a.avalanche) continue;
      const std::size_t k = i + 1;
      std::string why;
      for (auto [on, name] : {std::pair{a.by_phi, "phi"}, {a.by_mean, "mean"}, {a.by_max, "max"}})
        if (on) why += (why.empty() ? "" : "+") + std::string(name);
      t.rows.push_back({s.name, std::to_string(s.steps[k].step), std::to_string(s.removed(k)), num(a.dphi),
                        num(s.steps[k].phi_after), std::to_string(a.removed_z), num(a.mean_over_r),
                        num(a.max_over_r), std::to_string(a.size), num(a.vertical_extent),
                        num(a.horizontal_extent), why});
    }
  return t;
}

std::vector<PaperValue> load_paper_values(const fs::path& csv) {
  std::ifstream in(csv);
  if (!in) throw std::runtime_error("paper values: cannot read " + csv.string());
  // Split one CSV line; a double-quoted cell may hold commas.
  auto cells = [](const std::string& line) {
    std::vector<std::string> out(1);
    bool quoted = false;
    for (char ch : line) {
      if (ch == '"') quoted = !quoted;
      else if (ch == ',' && !quoted) out.emplace_back();
      else out.back() += ch;
    }
    return out;
  };
  auto number = [](const std::string& c) { return c.empty() ? NAN : std::stod(c); };
  std::vector<PaperValue> v;
  std::string line;
  int no = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++no;
    if (line.empty() || line[0] == '#') continue;
    if (!header) {
      header = true;  // figure,scene,quantity,x,x_end,value,kind,note
      continue;
    }
    const auto c = cells(line);
    try {
      if (c.size() < 7) throw std::invalid_argument("fewer than 7 columns");
      PaperValue p;
      p.figure = std::stoi(c[0]);
      p.scene = c[1];
      p.quantity = c[2];
      p.x = number(c[3]);
      p.x_end = number(c[4]);
      p.value = number(c[5]);
      p.kind = c[6];
      v.push_back(p);
    } catch (const std::exception& e) {
      throw std::runtime_error("paper values: " + csv.string() + " line " + std::to_string(no) + ": " + e.what());
    }
  }
  return v;
}

Outcome write_report(const std::vector<Series>& series_in, const fs::path& out, const std::vector<PaperValue>* paper) {
  fs::create_directories(out);
  // Legend titles must tell the ledgers apart: two folders of the same name
  // (a/x.ledger, b/x.ledger) are titled with their parent folder too.
  std::vector<Series> series = series_in;
  for (auto& s : series) {
    const auto same = std::count_if(series_in.begin(), series_in.end(), [&](const Series& o) { return o.name == s.name; });
    if (same > 1) {
      const fs::path abs = fs::absolute(s.dir).lexically_normal();
      s.name = (abs.parent_path().filename() / s.name).string();
    }
  }
  Outcome res;
  const Table phi = phi_vs_removed(series), zz = z_vs_removed(series), hist = removed_z_histogram(series),
              disp = displacement_by_z(series), chi = chi_theta_vs_removed(series), av = avalanches(series);
  const bool any_chi = std::any_of(series.begin(), series.end(), [](const Series& s) { return s.has_chi_theta(); });

  struct Item {
    Figure fig;
    const Table* table;
    std::string caption;
  };
  std::vector<Item> items;
  auto make = [&](const std::string& name, const std::string& title, const std::string& xl, const std::string& yl,
                  const std::string& style, const Table& t, std::vector<std::size_t> cols, const std::string& cap) {
    Figure f{name, title, xl, yl, style, {}, {}, {}};
    for (const auto& s : series) {
      f.titles.push_back(s.name);
      auto d = columns(t, s.name, cols);
      if (style == "errorbars")
        for (auto& r : d)
          if (std::isnan(r[2])) r[2] = 0;  // a single removal: a point without a bar
      f.data.push_back(d);
    }
    items.push_back({f, &t, cap});
  };
  make("phi_vs_removed", "Packing fraction against grains removed (paper Fig. 3/6)", "grains removed",
       "packing fraction φ", "lines", phi, {1, 3},
       "Bulk packing fraction after each step's relaxation; step 0 is the prepared packing.");
  make("removed_z", "Contact number z of the removed grains (paper Fig. 4)", "contact number z of the removed grain",
       "removals", "boxes", hist, {1, 2}, "Number of removals by the contact number the grain had before removal.");
  make("displacement_vs_z", "Mean displacement D_avg/R against the removed grain's z (paper Fig. 5)",
       "contact number z of the removed grain", "D_avg / R", "errorbars", disp, {1, 3, 4},
       "Mean over removals of D_avg/R (mean displacement of all grains since the parent step over R); bars: "
       "standard error of the mean (none for a z removed once).");
  make("z_vs_removed", "Mean contact number Z against grains removed", "grains removed", "mean contact number Z",
       "lines", zz, {1, 3}, "Mean force-bearing contact number of the non-rattlers after each step.");
  if (any_chi)
    make("chi_theta_vs_removed", "Orientational order χ_θ (normalised) against grains removed (paper Fig. 7)",
         "grains removed", "χ_θ normalised = 2 χ_θ − 1", "lines", chi, {1, 4},
         "Orientational order after each step: the paper's eq. 3 normalised, 2 χ_θ − 1 = 1 − 3⟨cos² θ⟩ (0 for random "
         "orientations, 1 all lying flat), the form whose values match the paper's Fig. 7 (docs/analysis.md); the "
         "CSV also has eq. 3 as printed (0.5 for random orientations).");

  if (paper) {
    // The paper's stated values as one more, reference series.
    const std::string scene = any_chi ? "ellipsoids" : "spheres";
    double last = 0;
    for (const auto& s : series)
      for (std::size_t k = 0; k < s.steps.size(); ++k) last = std::max(last, static_cast<double>(s.removed(k)));
    auto rows = [&](const std::string& quantity) {
      std::vector<std::vector<double>> d;
      for (const auto& p : *paper)
        if (p.scene == scene && p.quantity == quantity && std::isfinite(p.value)) {
          if (std::isfinite(p.x)) {
            d.push_back({p.x, p.value, 0.0});
          } else {  // a whole-campaign value: drawn at both ends
            d.push_back({0.0, p.value, 0.0});
            d.push_back({last, p.value, 0.0});
          }
        }
      return d;
    };
    const std::pair<const char*, const char*> overlays[] = {{"phi_vs_removed", "phi"},
                                                            {"displacement_vs_z", "D_avg_over_R"},
                                                            {"z_vs_removed", "mean_Z"},
                                                            {"chi_theta_vs_removed", "chi_theta"}};
    for (auto& it : items) {
      it.fig.reference.assign(it.fig.data.size(), false);
      for (const auto& [fig, quantity] : overlays)
        if (it.fig.name == fig) {
          auto d = rows(quantity);
          if (d.empty()) continue;
          it.fig.titles.push_back("paper (text)");
          it.fig.data.push_back(std::move(d));
          it.fig.reference.push_back(true);
        }
    }
    std::ostringstream pv;
    pv << "figure,scene,quantity,x,x_end,value,kind\n";
    for (const auto& p : *paper)
      pv << p.figure << "," << p.scene << "," << p.quantity << "," << num(p.x) << "," << num(p.x_end) << ","
         << num(p.value) << "," << p.kind << "\n";
    write_text(out / "paper_values.csv", pv.str());
  }
  for (const auto& it : items) write_text(out / (it.fig.name + ".csv"), it.table->csv());
  write_text(out / "avalanches.csv", av.csv());

  const auto gp = find_program("gnuplot", "JAMLAB_GNUPLOT");
  res.gnuplot_found = gp.has_value();
  if (!gp) res.notes.push_back("gnuplot not found: no figures drawn (the data of each figure is in its CSV)");
  const fs::path log = out / "gnuplot.log";
  if (gp) fs::remove(log);
  for (const auto& it : items) {
    if (it.fig.empty()) {
      res.notes.push_back(it.fig.name + ": no data, figure not drawn");
      continue;
    }
    write_text(out / (it.fig.name + ".gp"), gnuplot_script(it.fig));
    if (!gp) continue;
    for (const char* ext : {".png", ".svg"}) fs::remove(out / (it.fig.name + ext));
    const int rc = run_program(*gp, {it.fig.name + ".gp"}, out, log);
    std::error_code ec;
    const bool ok = rc == 0 && fs::file_size(out / (it.fig.name + ".png"), ec) > 0 &&
                    fs::file_size(out / (it.fig.name + ".svg"), ec) > 0;
    if (ok) {
      res.figures_drawn.push_back(it.fig.name);
    } else {
      res.gnuplot_failed = true;
      res.notes.push_back(it.fig.name + ": gnuplot failed (exit " + std::to_string(rc) + "): " + tail_of(log, 3));
    }
  }

  // report.md
  std::ostringstream md;
  md << "# jamlab report\n\n";
  md << "Generated " << [] {
    char b[32];
    const std::time_t t = std::time(nullptr);
    std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
    return std::string(b);
  }() << " by jamlab " << ledger::Provenance::code_revision() << " for " << series.size()
     << (series.size() == 1 ? " ledger" : " ledgers") << ". Every figure has its data beside it (`NAME.csv`) and "
     << "its gnuplot script (`NAME.gp`); PNG for viewing, SVG for print.\n\n";
  md << "| ledger | steps | removals | φ first → last | Z first → last | measures |\n|---|---|---|---|---|---|\n";
  for (const auto& s : series) {
    if (s.steps.empty()) {
      md << "| " << s.name << " | 0 | 0 | – | – | – |\n";
      continue;
    }
    const auto& a = s.steps.front();
    const auto& b = s.steps.back();
    md << "| " << s.name << " | " << s.steps.size() << " | " << s.steps.size() - 1 << " | " << num(a.phi_after, "%.4f")
       << " → " << num(b.phi_after, "%.4f") << " | " << num(a.mean_z, "%.3f") << " → " << num(b.mean_z, "%.3f")
       << " | " << (s.from_sidecar ? "sidecar + records" : "records") << " |\n";
  }
  md << "\n## What is missing\n\n";
  bool none = res.notes.empty();
  for (const auto& n : res.notes) md << "- " << n << "\n";
  for (const auto& s : series) {
    for (const auto& m : s.missing) md << "- " << s.name << ": " << m << "\n";
    none = none && s.missing.empty();
  }
  if (none) md << "Nothing: every step has every measure and every figure was drawn.\n";
  md << "\n## Figures\n\n";
  if (paper)
    md << "Black circles: the values the paper states in its text ([paper_values.csv](paper_values.csv); read from "
          "its sentences, not digitised from its figures). Its Z (≈ 4.3) is a whole-system mean whose definition it "
          "does not give; the Z plotted here counts force-bearing contacts of non-rattlers, walls included.\n\n";
  for (const auto& it : items) {
    md << "### " << it.fig.title << "\n\n";
    const bool drawn = std::find(res.figures_drawn.begin(), res.figures_drawn.end(), it.fig.name) !=
                       res.figures_drawn.end();
    if (drawn) md << "![" << it.fig.title << "](" << it.fig.name << ".png)\n\n";
    else md << "(not drawn: " << (it.fig.empty() ? "no data" : gp ? "gnuplot failed" : "gnuplot not installed")
            << ")\n\n";
    md << it.caption << " Data: [" << it.fig.name << ".csv](" << it.fig.name << ".csv)";
    if (drawn) md << ", vector: [" << it.fig.name << ".svg](" << it.fig.name << ".svg)";
    md << ".\n\n";
  }
  md << "## Avalanches\n\nRemovals after which the packing rearranged more than local settling does "
        "(docs/analysis.md §6): φ rose by more than 1e-4 although a grain was taken away (`phi`; the paper's "
        "\"avalanche like events\"), or D_avg/R > 0.05 (`mean`), or some grain moved more than R/2 while at "
        "least 6 grains moved (`max`; one or a few grains dropping into the vacancy is local settling). "
        "Moved: grains displaced by more than R/10. "
     << av.rows.size() << " in all";
  std::vector<const std::vector<std::string>*> rows;
  for (const auto& r : av.rows) rows.push_back(&r);
  constexpr std::size_t kShown = 40;
  if (rows.size() > kShown) {
    // Largest Δφ first; NaN (a φ not computed) last, so the order stays strict.
    auto key = [](const std::vector<std::string>* r) {
      const double d = std::stod((*r)[3]);
      return std::isnan(d) ? -HUGE_VAL : d;
    };
    std::stable_sort(rows.begin(), rows.end(), [&](auto* a, auto* b) { return key(a) > key(b); });
    rows.resize(kShown);
    md << "; the " << kShown << " largest Δφ below, all in [avalanches.csv](avalanches.csv)";
  } else {
    md << " ([avalanches.csv](avalanches.csv))";
  }
  md << ".\n\n";
  if (!rows.empty()) {
    md << "| ledger | step | grains removed | Δφ | φ after | removed z | D_avg/R | max/R | moved | extent z [m] | "
          "extent xy [m] | trigger |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    auto e3 = [](const std::string& c) { return c == "nan" ? c : num(std::stod(c), "%.3e"); };
    for (const auto* r : rows)
      md << "| " << (*r)[0] << " | " << (*r)[1] << " | " << (*r)[2] << " | " << e3((*r)[3]) << " | "
         << ((*r)[4] == "nan" ? "nan" : num(std::stod((*r)[4]), "%.4f")) << " | " << (*r)[5] << " | " << e3((*r)[6])
         << " | " << e3((*r)[7]) << " | " << (*r)[8] << " | " << e3((*r)[9]) << " | " << e3((*r)[10]) << " | "
         << (*r)[11] << " |\n";
    md << "\nExtents are those of the moved grains' centres (vertical span; twice the largest horizontal distance "
          "from their centroid). The time course of one: `jamlab replay LEDGER --step K --frames N --out FILE.h5` "
          "re-runs step K from its parent and records N frames of its relaxation.\n\n";
  }
  md << "## Provenance\n\n";
  for (const auto& s : series) {
    md << "### " << s.name << "\n\n";
    for (const auto& p : s.provenance) md << "- " << p << "\n";
    md << "- " << s.sidecar_note << "\n- lineage:\n\n```\n";
    for (const auto& l : s.lineage) md << l << "\n";
    md << "```\n\n";
  }
  write_text(out / "report.md", md.str());
  std::error_code ec;
  if (fs::exists(log, ec) && fs::file_size(log, ec) == 0) fs::remove(log, ec);
  return res;
}

}  // namespace jamlab::experiments::report
