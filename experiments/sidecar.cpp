#include "experiments/sidecar.hpp"

#include <nlohmann/json.hpp>

#include <cstring>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <unistd.h>
#include <utility>

#include "analysis/step_measures.hpp"
#include "ledger/record_fields.hpp"

namespace jamlab::experiments {

namespace fs = std::filesystem;

namespace {
/// The sidecar's columns (ledger::visit_measure_fields), and the counts of
/// them that older formats hold: format 1 ends at chi_theta, format 2 at
/// q_eigenvalue_3; they are still read, the missing columns then NaN / -1.
std::vector<std::string> columns() {
  std::vector<std::string> c;
  ledger::StepRecord r;
  ledger::visit_measure_fields([&](const char* name, const auto&) { c.emplace_back(name); }, r);
  return c;
}
constexpr std::size_t kColumnsV1 = 9, kColumnsV2 = 14;

std::string header(std::size_t n) {
  const auto c = columns();
  std::string h;
  for (std::size_t i = 0; i < n && i < c.size(); ++i) h += (i ? "," : "") + c[i];
  return h;
}

void write_whole(const fs::path& p, const std::string& text) {
  const fs::path tmp = p.string() + ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream o(tmp, std::ios::binary | std::ios::trunc);
    o << text;
    o.close();
    if (!o) throw std::runtime_error("cannot write " + tmp.string());
  }
  fs::rename(tmp, p);
}

/// %.17g: every double is written with enough digits to read back bit for bit.
std::string g17(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}
}  // namespace

StepMeasures measures_of(const ledger::StepRecord& r) {
  StepMeasures m;
  ledger::visit_measure_fields([](const char*, auto& to, const auto& from) { to = from; }, m, r);
  return m;
}

std::string measures_difference(const StepMeasures& a, const StepMeasures& b) {
  std::string first;
  // Bitwise (NaN equals NaN when the bits agree); the fields are int64 or double.
  ledger::visit_measure_fields(
      [&](const char* name, const auto& x, const auto& y) {
        if (first.empty() && std::memcmp(&x, &y, sizeof x) != 0) first = name;
      },
      a, b);
  return first;
}

fs::path sidecar_dir(const fs::path& ledger_dir) { return ledger_dir / "analysis"; }

std::optional<Sidecar> read_sidecar(const fs::path& ledger_dir) {
  const fs::path csv = sidecar_dir(ledger_dir) / "measures.csv";
  const fs::path meta = sidecar_dir(ledger_dir) / "measures.json";
  std::error_code ec;
  if (!fs::exists(csv, ec) || !fs::exists(meta, ec)) return std::nullopt;
  Sidecar s;
  try {
    std::ifstream jm(meta);
    const auto j = nlohmann::json::parse(jm);
    s.ledger_id = j.at("ledger_id").get<std::string>();
    s.code_revision = j.at("code_revision").get<std::string>();
    s.computed_at = j.at("computed_at").get<std::string>();
  } catch (const std::exception& e) {
    throw std::runtime_error(meta.string() + ": not a jamlab analysis sidecar (" + e.what() + ")");
  }
  std::ifstream in(csv);
  std::string line;
  const std::size_t all = columns().size();
  std::size_t fields = 0;
  if (std::getline(in, line))
    for (const std::size_t n : {all, kColumnsV2, kColumnsV1})
      if (line == header(n)) fields = n;
  if (fields == 0)
    throw std::runtime_error(csv.string() + " line 1: expected the header \"" + header(all) + "\"");
  for (int n = 2; std::getline(in, line); ++n) {
    if (line.empty()) continue;
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) f.push_back(cell);
    StepMeasures m;
    try {
      if (f.size() != fields) throw std::invalid_argument("field count");
      std::size_t i = 0;
      ledger::visit_measure_fields(
          [&](const char*, auto& v) {
            if (i < fields) {
              if constexpr (std::is_same_v<std::decay_t<decltype(v)>, double>) v = std::stod(f[i]);
              else v = std::stoll(f[i]);
            }
            ++i;
          },
          m);
    } catch (const std::exception&) {
      throw std::runtime_error(csv.string() + " line " + std::to_string(n) + ": expected " + std::to_string(fields) +
                               " numbers, got \"" + line + "\"");
    }
    s.rows.push_back(m);
  }
  return s;
}

void write_sidecar(const fs::path& ledger_dir, const Sidecar& s) {
  const fs::path dir = sidecar_dir(ledger_dir);
  fs::create_directories(dir);
  std::string csv = header(columns().size()) + "\n";
  for (const auto& m : s.rows) {
    bool first = true;
    ledger::visit_measure_fields(
        [&](const char*, const auto& v) {
          if (!first) csv += ",";
          first = false;
          if constexpr (std::is_same_v<std::decay_t<decltype(v)>, double>) csv += g17(v);
          else csv += std::to_string(v);
        },
        m);
    csv += "\n";
  }
  nlohmann::json j;
  j["jamlab_sidecar"] = "analysis";
  j["format"] = 3;  // 2: orientation columns after chi_theta; 3: displacement_avg_constrained last
  j["ledger_id"] = s.ledger_id;
  j["code_revision"] = s.code_revision;
  j["computed_at"] = s.computed_at;
  j["columns"] = nlohmann::json::array();
  for (const auto& c : columns()) j["columns"].push_back(c);
  j["steps"] = nlohmann::json::array();
  for (const auto& m : s.rows) j["steps"].push_back(m.step);
  // The CSV first, the JSON last: a reader needs both, and the JSON's
  // modification time is then never older than the rows it describes.
  write_whole(dir / "measures.csv", csv);
  write_whole(dir / "measures.json", j.dump(2) + "\n");
}

fs::path write_full_measures(const ledger::Ledger& led, const Setup& s, std::int64_t a, std::int64_t b,
                             const std::function<void(std::int64_t)>& progress) {
  // The campaign's options, so φ is the recorded one bit for bit.
  analysis::MeasureOptions opt = s.measure;
  opt.voronoi = true;
  std::string csv =
      "step,grains,phi,phi_centre_count,bulk_grains,voronoi_bulk_phi,voronoi_bulk_cells_touching_walls,mean_z,"
      "mean_z_all,rattlers,grain_contacts,wall_contacts,z_histogram,removed_z,displacement_avg,"
      "max_displacement_over_r,moved,chi_theta,chi_theta_normalised,s2,q_eigenvalue_1,q_eigenvalue_2,"
      "q_eigenvalue_3,director_x,director_y,director_z\n";
  for (std::int64_t k = a; k <= b; ++k) {
    if (progress) progress(k);
    const analysis::StepMeasures m = analysis::measure_step(led, k, s.campaign, opt);
    std::string hist;  // counts of z = 0, 1, 2, ... separated by ';' (no commas inside a cell)
    for (std::size_t z = 0; z < m.contacts.histogram.size(); ++z)
      hist += (z ? ";" : "") + std::to_string(m.contacts.histogram[z]);
    const auto& cn = m.contacts;
    csv += std::to_string(k) + "," + std::to_string(m.grains) + "," + g17(m.phi) + "," + g17(m.phi_centre_count) +
           "," + std::to_string(m.bulk_grains) + "," + g17(m.voronoi_bulk_phi) + "," +
           std::to_string(m.voronoi_bulk_cells_touching_walls) + "," + g17(cn.mean_z) + "," + g17(cn.mean_z_all) +
           "," + std::to_string(cn.rattlers) + "," + std::to_string(cn.grain_contacts) + "," +
           std::to_string(cn.wall_contacts) + "," + hist + "," + std::to_string(m.removed_z) + "," +
           g17(m.displacement_avg) + "," + g17(m.max_displacement_over_r) + "," + std::to_string(m.moved) + "," +
           g17(m.chi_theta) + "," + g17(m.chi_theta_normalised) + "," + g17(m.s2) + "," + g17(m.q_eigenvalues[0]) +
           "," + g17(m.q_eigenvalues[1]) + "," + g17(m.q_eigenvalues[2]) + "," + g17(m.director.x) + "," +
           g17(m.director.y) + "," + g17(m.director.z) + "\n";
  }
  const fs::path dir = sidecar_dir(led.dir());
  fs::create_directories(dir);
  write_whole(dir / "full_measures.csv", csv);
  return dir / "full_measures.csv";
}

Recomputer::Recomputer(const ledger::Ledger& led, Setup s) : led_(led), setup_(std::move(s)) {}

Recomputer::Measured Recomputer::measure_step(std::int64_t k, const Measured* parent) const {
  Measured m;
  m.step = k;
  m.state = led_.read_state(k);
  // The campaign measures in the campaign scene; contact numbers count
  // overlaps, which the friction and fluid of the scene do not change.
  const core::Engine e(setup_.campaign, m.state);
  if (!parent) {
    m.measures = measure(e, setup_);
  } else {
    const analysis::Parent from{parent->state.grains, parent->measures, led_.summary(k).removed_id};
    m.measures = measure(e, setup_, &from);
  }
  return m;
}

StepMeasures Recomputer::step(std::int64_t k) {
  const ledger::StepRecord& rec = led_.summary(k);
  if (last_.step != k) {
    if (k >= 1) {
      const Measured parent = last_.step == k - 1 ? std::move(last_) : measure_step(k - 1, nullptr);
      last_ = measure_step(k, &parent);
    } else {
      last_ = measure_step(k, nullptr);
    }
  }
  ledger::StepRecord r;
  if (k == 0) {
    // Step 0 has no parent in this ledger (a branch's step 0 carries its
    // parent's removal fields over): keep what the record says.
    r.removed_id = rec.removed_id;
    r.removed_z = rec.removed_z;
    r.phi_before = rec.phi_before;
    r.displacement_avg = rec.displacement_avg;
    r.displacement_avg_constrained = rec.displacement_avg_constrained;
  }
  analysis::record_measures(last_.measures, r);
  r.step = k;
  r.grains = static_cast<std::int64_t>(last_.state.grains.size());
  return measures_of(r);
}

}  // namespace jamlab::experiments
