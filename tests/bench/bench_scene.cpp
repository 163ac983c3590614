/// \file bench_scene.cpp
/// jamlab_bench_scene: the jamlab half of the LAMMPS side-by-side benchmark
/// (see tests/bench/lammps_side_by_side.sh and docs/benchmarks.md).
///
///   jamlab_bench_scene [--steps N] [--threads T] [--jitter M] [--init-dump FILE]
///                      [--dump FILE] [--write-lammps-data FILE]
///
/// Builds the scene of bench_scene.hpp through core::Engine, times only the
/// stepping (one Engine::step(N) call), and prints key value lines:
/// wall time, ns per grain-step and the centre-count packing fraction of the
/// bulk region. --dump writes the final state in LAMMPS text-dump form
/// (id x y z radius) so the same script can read both codes' outputs.
/// --write-lammps-data writes the initial lattice as a LAMMPS data file
/// (atom_style sphere) and exits when --steps is 0. --jitter offsets every
/// initial centre by a seeded uniform amount in [-M, M] m per axis (default 0,
/// the exact lattice of the brief). --init-dump starts instead from the
/// positions of a dump written by --dump (e.g. a settled packing), at rest,
/// with no contact history; the same positions go to --write-lammps-data.
/// Times: wall_s (steady clock) and cpu_s (process CPU time, less sensitive
/// to other load on a shared machine).
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "tests/bench/bench_scene.hpp"

namespace {

using namespace jamlab;

void usage(const char* argv0) {
  std::fprintf(stderr,
               "usage: %s [--steps N] [--threads T] [--jitter M] [--init-dump FILE] [--dump FILE] "
               "[--write-lammps-data FILE]\n",
               argv0);
}

double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

/// Grains at rest at the positions of a text dump with columns id x y z radius
/// (as written by write_dump below or by LAMMPS), in id order.
std::vector<core::GrainSpec> read_dump(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::string line;
  std::size_t count = 0;
  std::vector<std::pair<long long, core::GrainSpec>> rows;
  while (std::getline(in, line)) {
    if (line.rfind("ITEM: NUMBER OF ATOMS", 0) == 0) {
      std::getline(in, line);
      count = std::stoull(line);
    } else if (line.rfind("ITEM: ATOMS id x y z radius", 0) == 0) {
      rows.clear();
      for (std::size_t k = 0; k < count && std::getline(in, line); ++k) {
        std::istringstream row(line);
        long long id = 0;
        core::GrainSpec g;
        row >> id >> g.position.x >> g.position.y >> g.position.z >> g.radius;
        if (!row) throw std::runtime_error("bad dump line in " + path + ": " + line);
        g.density = bench::kDensity;
        rows.emplace_back(id, g);
      }
    }
  }
  if (rows.empty() || rows.size() != count)
    throw std::runtime_error(path + ": no complete 'ITEM: ATOMS id x y z radius' snapshot");
  std::sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<core::GrainSpec> out;
  for (auto& r : rows) out.push_back(r.second);
  return out;
}

bool write_lammps_data(const std::string& path, const std::vector<core::GrainSpec>& g) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) return false;
  std::fprintf(f, "LAMMPS data file: jamlab side-by-side lattice (tests/bench/bench_scene.hpp)\n\n");
  std::fprintf(f, "%zu atoms\n1 atom types\n\n", g.size());
  // Box: wider than the wall, floor inside; grains never reach the faces.
  std::fprintf(f, "-0.08 0.08 xlo xhi\n-0.08 0.08 ylo yhi\n-0.01 0.4 zlo zhi\n\n");
  std::fprintf(f, "Atoms # sphere\n\n");
  for (std::size_t k = 0; k < g.size(); ++k)
    std::fprintf(f, "%zu 1 %.17g %.17g %.17g %.17g %.17g\n", k + 1, 2.0 * g[k].radius, g[k].density,
                 g[k].position.x, g[k].position.y, g[k].position.z);
  std::fprintf(f, "\nVelocities\n\n");
  for (std::size_t k = 0; k < g.size(); ++k)
    std::fprintf(f, "%zu %.17g %.17g %.17g 0 0 0\n", k + 1, g[k].velocity.x, g[k].velocity.y,
                 g[k].velocity.z);
  return std::fclose(f) == 0;
}

bool write_dump(const std::string& path, const core::Engine& e) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) return false;
  const core::GrainState& s = e.grains();
  std::fprintf(f, "ITEM: TIMESTEP\n%lld\nITEM: NUMBER OF ATOMS\n%zu\n",
               static_cast<long long>(e.step_count()), s.size());
  std::fprintf(f, "ITEM: BOX BOUNDS ff ff ff\n-0.08 0.08\n-0.08 0.08\n-0.01 0.4\n");
  std::fprintf(f, "ITEM: ATOMS id x y z radius\n");
  for (std::size_t k = 0; k < s.size(); ++k)
    std::fprintf(f, "%llu %.17g %.17g %.17g %.17g\n", static_cast<unsigned long long>(s.id[k] + 1),
                 s.position[k].x, s.position[k].y, s.position[k].z, s.radius[k]);
  return std::fclose(f) == 0;
}

}  // namespace

int main(int argc, char** argv) {
  long long steps = 20000;
  int threads = 1;
  double jitter = 0.0;
  std::string dump, data, init;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    auto value = [&]() -> const char* {
      if (a + 1 >= argc) {
        usage(argv[0]);
        std::exit(2);
      }
      return argv[++a];
    };
    if (arg == "--steps") steps = std::atoll(value());
    else if (arg == "--threads") threads = std::atoi(value());
    else if (arg == "--jitter") jitter = std::atof(value());
    else if (arg == "--dump") dump = value();
    else if (arg == "--init-dump") init = value();
    else if (arg == "--write-lammps-data") data = value();
    else if (arg == "-h" || arg == "--help") { usage(argv[0]); return 0; }
    else { usage(argv[0]); return 2; }
  }
  if (steps < 0 || threads < 0 || !(jitter >= 0.0 && jitter < 2.5e-4)) { usage(argv[0]); return 2; }

  try {
    const std::vector<core::GrainSpec> grains =
        init.empty() ? bench::lattice_grains(jitter) : read_dump(init);
    if (!data.empty()) {
      if (!write_lammps_data(data, grains)) {
        std::fprintf(stderr, "cannot write %s\n", data.c_str());
        return 1;
      }
      if (steps == 0) return 0;
    }
    core::Engine engine(bench::side_by_side_scene(threads), grains);
    const double c0 = cpu_seconds();
    const auto t0 = std::chrono::steady_clock::now();
    engine.step(steps);
    const auto t1 = std::chrono::steady_clock::now();
    const double cpu = cpu_seconds() - c0;
    const double wall = std::chrono::duration<double>(t1 - t0).count();

    const double top = analysis::packing_top(engine.grains());
    const analysis::PackingFraction pf =
        analysis::centre_count_fraction(engine.grains(), bench::bulk_region(top));
    const core::EngineDiagnostics d = engine.diagnostics();
    const double grain_steps = static_cast<double>(grains.size()) * static_cast<double>(steps);
    std::printf("grains %zu\n", grains.size());
    std::printf("steps %lld\n", steps);
    std::printf("threads %d\n", threads);
    std::printf("dt %.17g\n", engine.dt());
    std::printf("jitter %.17g\n", jitter);
    std::printf("wall_s %.6f\n", wall);
    std::printf("cpu_s %.6f\n", cpu);
    std::printf("ns_per_grain_step %.3f\n", grain_steps > 0 ? wall * 1e9 / grain_steps : 0.0);
    std::printf("top %.17g\n", top);
    std::printf("region_grains %zu\n", pf.grains);
    std::printf("phi %.6f\n", pf.phi);
    std::printf("contacts %lld\n", static_cast<long long>(d.contacts));
    std::printf("wall_contacts %lld\n", static_cast<long long>(d.wall_contacts));
    std::printf("neighbour_pairs %lld\n", static_cast<long long>(d.neighbour_pairs));
    std::printf("list_builds %lld\n", static_cast<long long>(d.list_builds));
    std::printf("kinetic_energy %.6g\n", d.kinetic_energy);
    if (!dump.empty() && !write_dump(dump, engine)) {
      std::fprintf(stderr, "cannot write %s\n", dump.c_str());
      return 1;
    }
  } catch (const std::exception& ex) {
    std::fprintf(stderr, "jamlab_bench_scene: %s\n", ex.what());
    return 1;
  }
  return 0;
}
