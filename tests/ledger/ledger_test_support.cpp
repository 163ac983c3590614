#include "ledger_test_support.hpp"

#include <fcntl.h>
#include <stdlib.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <stdexcept>

namespace jamlab::ledger::test {

namespace {
/// SplitMix64: a fully specified generator, so data are identical in every
/// process and on every standard library (std distributions are not).
struct Mix {
  std::uint64_t s;
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  double unit() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double sym(double scale) { return scale * (2 * unit() - 1); }
};
}  // namespace

core::Checkpoint synthetic_checkpoint(std::size_t n, std::uint64_t seed, std::int64_t step) {
  Mix r{seed * 0x100000001b3ull + static_cast<std::uint64_t>(step) * 7919 + 1};
  core::Checkpoint cp;
  auto& g = cp.grains;
  const double R = 0.005, rho = 2700, m = rho * 4.0 / 3.0 * 3.14159265358979 * R * R * R;
  // Ids with gaps, as after removals: strictly ascending.
  core::GrainId id = 0;
  for (std::size_t i = 0; i < n; ++i) {
    id += 1 + (r.next() % 8 == 0 ? 1 : 0);
    g.id.push_back(id);
    const double a = r.unit() * 6.283185307179586, rr = 0.035 * std::sqrt(r.unit());
    g.position.push_back({rr * std::cos(a), rr * std::sin(a), 0.2 * r.unit()});
    g.velocity.push_back({r.sym(1e-4), r.sym(1e-4), r.sym(1e-4)});
    g.angular_velocity.push_back({r.sym(1e-2), r.sym(1e-2), r.sym(1e-2)});
    g.orientation.push_back({1, 0, 0, 0});
    g.force.push_back({r.sym(m * 9.81), r.sym(m * 9.81), -m * 9.81 * (1 + r.sym(0.5))});
    g.torque.push_back({r.sym(1e-5), r.sym(1e-5), r.sym(1e-5)});
    g.radius.push_back(R);
    g.mass.push_back(m);
    g.inertia.push_back(0.4 * m * R * R);
    g.density.push_back(rho);
    g.image_x.push_back(0);
    g.image_y.push_back(0);
  }
  // ~2.5 pair springs per grain, sorted by (id_a, id_b); ~10% of grains on a wall.
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t last = i;
    for (int c = 0; c < 5; ++c) {
      if (r.unit() > 0.5) continue;
      const std::size_t j = last + 1 + r.next() % 12;
      if (j >= n) break;
      last = j;
      cp.pair_springs.push_back({g.id[i], g.id[j], {r.sym(1e-6), r.sym(1e-6), r.sym(1e-6)}});
    }
    if (r.unit() < 0.1) cp.wall_springs.push_back({g.id[i], static_cast<std::uint32_t>(r.next() % 2),
                                                   {r.sym(1e-6), r.sym(1e-6), r.sym(1e-6)}});
  }
  cp.step = 1000 + step * 250;
  cp.time = 5.41e-6 * static_cast<double>(cp.step);
  cp.dt = 5.41e-6;
  cp.next_id = id + 1;
  return cp;
}

core::Checkpoint awkward_checkpoint(std::size_t n, std::uint64_t seed) {
  core::Checkpoint cp = synthetic_checkpoint(n, seed);
  auto& g = cp.grains;
  auto bits = [](std::uint64_t b) {
    double d;
    std::memcpy(&d, &b, sizeof d);
    return d;
  };
  if (n >= 4) {
    g.position[0] = {-0.0, bits(0x7ff8dead0000beefull), std::numeric_limits<double>::denorm_min()};
    g.velocity[1] = {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                     bits(0xfff0000000000001ull)};  // signalling NaN payload
    g.orientation[2] = {0.5, -0.5, 0.5, -0.5};
    g.image_x[3] = -7;
    g.image_y[3] = 123456;
    g.mass[1] = std::numeric_limits<double>::max();
    g.id[n - 1] = (std::uint64_t{1} << 63) + 5;  // beyond int64: stored bits must survive
  }
  cp.next_id = (std::uint64_t{1} << 63) + 6;
  if (!cp.pair_springs.empty()) cp.pair_springs[0].spring = {-0.0, bits(0x7ff0000000000123ull), 1e-310};
  cp.time = bits(0x7ff8000000000042ull);
  return cp;
}

StepRecord sample_record(std::int64_t k) {
  StepRecord r;
  const double x = static_cast<double>(k);
  r.removed_id = k == 0 ? -1 : 100 + k;
  r.removed_z = k == 0 ? -1 : 4 + k % 3;
  r.phi_before = 0.60 + 0.001 * x;
  r.phi_after = 0.601 + 0.001 * x;
  r.displacement_avg = 0.01 * x;
  r.mean_z = 4.5 + 0.01 * x;
  r.chi_theta = 0.5;
  r.chi_theta_normalised = 0.0;
  r.s2 = 0.02;
  r.q_eigenvalues = {-0.01, -0.01, 0.02};
  r.relaxation_steps = 5000 + k;
  r.simulated_time = 0.027 + 1e-4 * x;
  r.wall_time = 1.5;
  r.certificate.kinetic_ratio = 1e-9;
  r.certificate.unbalanced_force = 2e-4;
  r.certificate.unbalanced_torque = 3e-4;
  r.certificate.sliding_fraction = 0.05;
  r.certificate.contacts = 1200 + k;
  r.certificate.passed = true;
  r.certificate.hit_step_limit = k % 5 == 4;
  r.rng = {7, 2};
  return r;
}

std::string sample_config(std::uint64_t seed) {
  return R"({"protocol": "removal", "seed": )" + std::to_string(seed) +
         R"(, "grains": 500, "friction": 0.5, "radius": 0.005})";
}

TempDir::TempDir(const std::string& tag) {
  const char* t = std::getenv("TMPDIR");
  std::string tmpl = std::string(t && *t ? t : "/tmp") + "/jamlab-" + tag + "-XXXXXX";
  std::vector<char> buf(tmpl.begin(), tmpl.end());
  buf.push_back('\0');
  if (!mkdtemp(buf.data())) throw std::runtime_error("mkdtemp failed");
  path_ = buf.data();
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

void flip_byte(const std::filesystem::path& p, std::uint64_t offset, std::uint8_t mask) {
  const int fd = ::open(p.c_str(), O_RDWR);
  if (fd < 0) throw std::runtime_error("open " + p.string());
  std::uint8_t b = 0;
  if (::pread(fd, &b, 1, static_cast<off_t>(offset)) != 1) {
    ::close(fd);
    throw std::runtime_error("pread " + p.string());
  }
  b ^= mask;
  const bool ok = ::pwrite(fd, &b, 1, static_cast<off_t>(offset)) == 1;
  ::close(fd);
  if (!ok) throw std::runtime_error("pwrite " + p.string());
}

void truncate_file(const std::filesystem::path& p, std::uint64_t size) {
  std::filesystem::resize_file(p, size);
}

void write_file(const std::filesystem::path& p, const std::string& content) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f << content;
}

bool has_problem(const std::vector<Problem>& ps, std::int64_t step, const std::string& field) {
  for (const auto& p : ps)
    if (p.step == step && (field.empty() || p.field.find(field) != std::string::npos)) return true;
  return false;
}

std::string problems_text(const std::vector<Problem>& ps) {
  std::string s;
  for (const auto& p : ps) s += p.str() + "\n";
  return s.empty() ? "(no problems)" : s;
}

}  // namespace jamlab::ledger::test
