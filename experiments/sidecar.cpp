#include "experiments/sidecar.hpp"

#include <nlohmann/json.hpp>

#include <bit>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <unistd.h>

#include "analysis/step_measures.hpp"

namespace jamlab::experiments {

namespace fs = std::filesystem;

namespace {
constexpr const char* kCsvHeader =
    "step,grains,removed_id,removed_z,phi_before,phi_after,displacement_avg,mean_z,chi_theta,chi_theta_normalised,s2,"
    "q_eigenvalue_1,q_eigenvalue_2,q_eigenvalue_3,displacement_avg_constrained";
/// The header of format 2 (before displacement_avg_constrained): still read, the missing column is then NaN.
constexpr const char* kCsvHeaderV2 =
    "step,grains,removed_id,removed_z,phi_before,phi_after,displacement_avg,mean_z,chi_theta,chi_theta_normalised,s2,"
    "q_eigenvalue_1,q_eigenvalue_2,q_eigenvalue_3";
/// The header of format 1 (before the orientation columns): still read, the
/// missing columns are then NaN.
constexpr const char* kCsvHeaderV1 =
    "step,grains,removed_id,removed_z,phi_before,phi_after,displacement_avg,mean_z,chi_theta";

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
  m.step = r.step;
  m.grains = r.grains;
  m.removed_id = r.removed_id;
  m.removed_z = r.removed_z;
  m.phi_before = r.phi_before;
  m.phi_after = r.phi_after;
  m.displacement_avg = r.displacement_avg;
  m.displacement_avg_constrained = r.displacement_avg_constrained;
  m.mean_z = r.mean_z;
  m.chi_theta = r.chi_theta;
  m.chi_theta_normalised = r.chi_theta_normalised;
  m.s2 = r.s2;
  m.q_eigenvalues = r.q_eigenvalues;
  return m;
}

std::string measures_difference(const StepMeasures& a, const StepMeasures& b) {
  auto same = [](double x, double y) { return std::bit_cast<std::uint64_t>(x) == std::bit_cast<std::uint64_t>(y); };
  if (a.step != b.step) return "step";
  if (a.grains != b.grains) return "grains";
  if (a.removed_id != b.removed_id) return "removed_id";
  if (a.removed_z != b.removed_z) return "removed_z";
  if (!same(a.phi_before, b.phi_before)) return "phi_before";
  if (!same(a.phi_after, b.phi_after)) return "phi_after";
  if (!same(a.displacement_avg, b.displacement_avg)) return "displacement_avg";
  if (!same(a.mean_z, b.mean_z)) return "mean_z";
  if (!same(a.chi_theta, b.chi_theta)) return "chi_theta";
  if (!same(a.chi_theta_normalised, b.chi_theta_normalised)) return "chi_theta_normalised";
  if (!same(a.s2, b.s2)) return "s2";
  for (int j = 0; j < 3; ++j)
    if (!same(a.q_eigenvalues[j], b.q_eigenvalues[j])) return "q_eigenvalue_" + std::to_string(j + 1);
  if (!same(a.displacement_avg_constrained, b.displacement_avg_constrained)) return "displacement_avg_constrained";
  return {};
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
  if (!std::getline(in, line) || (line != kCsvHeader && line != kCsvHeaderV2 && line != kCsvHeaderV1))
    throw std::runtime_error(csv.string() + " line 1: expected the header \"" + std::string(kCsvHeader) + "\"");
  const std::size_t fields = line == kCsvHeader ? 15 : line == kCsvHeaderV2 ? 14 : 9;
  for (int n = 2; std::getline(in, line); ++n) {
    if (line.empty()) continue;
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) f.push_back(cell);
    StepMeasures m;
    try {
      if (f.size() != fields) throw std::invalid_argument("field count");
      m.step = std::stoll(f[0]);
      m.grains = std::stoll(f[1]);
      m.removed_id = std::stoll(f[2]);
      m.removed_z = std::stoll(f[3]);
      m.phi_before = std::stod(f[4]);
      m.phi_after = std::stod(f[5]);
      m.displacement_avg = std::stod(f[6]);
      m.mean_z = std::stod(f[7]);
      m.chi_theta = std::stod(f[8]);
      if (fields >= 14) {
        m.chi_theta_normalised = std::stod(f[9]);
        m.s2 = std::stod(f[10]);
        for (std::size_t j = 0; j < 3; ++j) m.q_eigenvalues[j] = std::stod(f[11 + j]);
      }
      if (fields >= 15) m.displacement_avg_constrained = std::stod(f[14]);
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
  std::string csv = std::string(kCsvHeader) + "\n";
  for (const auto& m : s.rows)
    csv += std::to_string(m.step) + "," + std::to_string(m.grains) + "," + std::to_string(m.removed_id) + "," +
           std::to_string(m.removed_z) + "," + g17(m.phi_before) + "," + g17(m.phi_after) + "," +
           g17(m.displacement_avg) + "," + g17(m.mean_z) + "," + g17(m.chi_theta) + "," + g17(m.chi_theta_normalised) +
           "," + g17(m.s2) + "," + g17(m.q_eigenvalues[0]) + "," + g17(m.q_eigenvalues[1]) + "," +
           g17(m.q_eigenvalues[2]) + "," + g17(m.displacement_avg_constrained) + "\n";
  nlohmann::json j;
  j["jamlab_sidecar"] = "analysis";
  j["format"] = 3;  // 2: orientation columns after chi_theta; 3: displacement_avg_constrained last
  j["ledger_id"] = s.ledger_id;
  j["code_revision"] = s.code_revision;
  j["computed_at"] = s.computed_at;
  j["columns"] = nlohmann::json::array();
  std::stringstream hs(kCsvHeader);
  for (std::string c; std::getline(hs, c, ',');) j["columns"].push_back(c);
  j["steps"] = nlohmann::json::array();
  for (const auto& m : s.rows) j["steps"].push_back(m.step);
  // The CSV first, the JSON last: a reader needs both, and the JSON's
  // modification time is then never older than the rows it describes.
  write_whole(dir / "measures.csv", csv);
  write_whole(dir / "measures.json", j.dump(2) + "\n");
}

fs::path write_full_measures(const ledger::Ledger& led, const Config& c, std::int64_t a, std::int64_t b,
                             const std::function<void(std::int64_t)>& progress) {
  const core::Scene scene = scene_for(c, c.campaign.medium);
  // The campaign's options, so φ is the recorded one bit for bit.
  analysis::MeasureOptions opt = measure_options(c);
  opt.voronoi = true;
  std::string csv =
      "step,grains,phi,phi_centre_count,bulk_grains,voronoi_bulk_phi,voronoi_bulk_cells_touching_walls,mean_z,"
      "mean_z_all,rattlers,grain_contacts,wall_contacts,z_histogram,removed_z,displacement_avg,"
      "max_displacement_over_r,moved,chi_theta,chi_theta_normalised,s2,q_eigenvalue_1,q_eigenvalue_2,"
      "q_eigenvalue_3,director_x,director_y,director_z\n";
  for (std::int64_t k = a; k <= b; ++k) {
    if (progress) progress(k);
    const analysis::StepMeasures m = analysis::measure_step(led, k, scene, opt);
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

Recomputer::Recomputer(const ledger::Ledger& led, const Config& c) : led_(led), config_(c) {}

Recomputer::Measured Recomputer::measure_step(std::int64_t k, const Measured* parent) const {
  Measured m;
  m.step = k;
  m.state = led_.read_state(k);
  // The campaign measures in the campaign scene; contact numbers count
  // overlaps, which the friction and fluid of the scene do not change.
  const core::Engine e(scene_for(config_, config_.campaign.medium), m.state);
  if (!parent) {
    m.measures = measure(e, config_);
  } else {
    const analysis::Parent from{parent->state.grains, parent->measures, led_.summary(k).removed_id};
    m.measures = measure(e, config_, &from);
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
