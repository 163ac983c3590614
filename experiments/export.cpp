#include "experiments/export.hpp"

#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "analysis/packing.hpp"

namespace jamlab::experiments::exporting {

namespace fs = std::filesystem;

DumpBox dump_box(const core::GrainState& s, const Config& c, const ledger::Box& lb) {
  DumpBox b;
  if (c.container.kind == ContainerKind::PeriodicBox) {
    b.periodic = {true, true, false};
    const bool recorded = lb.periodic[0] && lb.periodic[1];
    // The engine's periodic box is centred on the axis (scene_for); a box
    // recorded in ledger.h5 is the authority when present.
    b.lo[0] = recorded ? lb.lower[0] : -0.5 * c.container.size_x;
    b.lo[1] = recorded ? lb.lower[1] : -0.5 * c.container.size_y;
    b.hi[0] = b.lo[0] + (recorded ? lb.edges[0] : c.container.size_x);
    b.hi[1] = b.lo[1] + (recorded ? lb.edges[1] : c.container.size_y);
  } else {
    b.lo[0] = b.lo[1] = -c.container.radius;
    b.hi[0] = b.hi[1] = c.container.radius;
  }
  b.lo[2] = 0;
  b.hi[2] = std::max(analysis::packing_top(s), 2 * c.grains.radius);
  return b;
}

std::string lammps_dump(const core::GrainState& s, const std::vector<render::GrainShape>& shapes,
                        std::int64_t timestep, const DumpBox& box) {
  std::string o;
  char b[1024];
  std::snprintf(b, sizeof b, "ITEM: TIMESTEP\n%lld\nITEM: NUMBER OF ATOMS\n%zu\nITEM: BOX BOUNDS %s %s %s\n",
                static_cast<long long>(timestep), s.size(), box.periodic[0] ? "pp" : "ff",
                box.periodic[1] ? "pp" : "ff", box.periodic[2] ? "pp" : "ff");
  o += b;
  for (int a = 0; a < 3; ++a) {
    std::snprintf(b, sizeof b, "%.17g %.17g\n", box.lo[a], box.hi[a]);
    o += b;
  }
  o += std::string("ITEM: ATOMS ") + kDumpColumns + "\n";
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto& p = s.position[i];
    const auto& v = s.velocity[i];
    const auto& q = s.orientation[i];
    core::Vec3 shape{0, 0, 0};
    double round_ew = 1, round_ns = 1;
    if (shapes[i].kind != render::GrainShape::Kind::Sphere) {
      shape = {2 * shapes[i].semi_axes.x, 2 * shapes[i].semi_axes.y, 2 * shapes[i].semi_axes.z};
      round_ew = shapes[i].east_west;
      round_ns = shapes[i].north_south;
    }
    std::snprintf(b, sizeof b,
                  "%llu 1 %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g "
                  "%.17g\n",
                  static_cast<unsigned long long>(s.id[i]), p.x, p.y, p.z, s.radius[i], v.x, v.y, v.z, q.w, q.x, q.y,
                  q.z, shape.x, shape.y, shape.z, round_ew, round_ns);
    o += b;
  }
  return o;
}

Format parse_format(const std::string& s) {
  if (s == "xdmf") return Format::Xdmf;
  if (s == "lammps-dump") return Format::LammpsDump;
  if (s == "pov") return Format::Pov;
  throw std::invalid_argument("--format: expected xdmf, lammps-dump or pov, got \"" + s + "\"");
}

void export_step(const ledger::Ledger& led, std::int64_t k, const Config& c, Format format, const fs::path& out,
                 const render::RenderOptions& o) {
  if (format == Format::Xdmf) {
    led.write_xdmf(out, k, k);
    return;
  }
  std::string text;
  if (format == Format::LammpsDump) {
    const core::Checkpoint st = led.read_state(k);
    text = lammps_dump(st.grains, render::grain_shapes(st.grains), st.step, dump_box(st.grains, c, led.box()));
  } else {
    text = render::pov_scene(render::scene_input(led, k, c, o.colour), o);
  }
  const fs::path tmp = out.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f << text;
    f.close();
    if (!f) throw std::runtime_error("cannot write " + tmp.string());
  }
  fs::rename(tmp, out);
}

}  // namespace jamlab::experiments::exporting
