#include "experiments/export.hpp"

#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "analysis/packing.hpp"

namespace jamlab::experiments::exporting {

namespace fs = std::filesystem;

namespace {
/// Write `text` to `out` whole, then rename it into place, like every ledger output.
void write_whole(const fs::path& out, const std::string& text) {
  const fs::path tmp = out.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f << text;
    f.close();
    if (!f) throw std::runtime_error("cannot write " + tmp.string());
  }
  fs::rename(tmp, out);
}

/// An XDMF HyperSlab selecting frame 0 of an H5MD time-dependent element
/// (value[1][N](x width)) as an N(x width) array.
std::string slab(const std::string& file, const std::string& element, std::int64_t n, int width,
                 const char* number_type, int precision) {
  std::ostringstream o;
  const std::string out_dims = width > 1 ? std::to_string(n) + " " + std::to_string(width) : std::to_string(n);
  const std::string in_dims = "1 " + out_dims;
  o << "        <DataItem ItemType=\"HyperSlab\" Dimensions=\"" << out_dims << "\" Type=\"HyperSlab\">\n";
  if (width > 1)
    o << "          <DataItem Dimensions=\"3 3\" Format=\"XML\">0 0 0  1 1 1  1 " << n << " " << width
      << "</DataItem>\n";
  else
    o << "          <DataItem Dimensions=\"3 2\" Format=\"XML\">0 0  1 1  1 " << n << "</DataItem>\n";
  o << "          <DataItem Dimensions=\"" << in_dims << "\" NumberType=\"" << number_type << "\" Precision=\""
    << precision << "\" Format=\"HDF\">" << file << ":/particles/grains/" << element << "/value</DataItem>\n";
  o << "        </DataItem>\n";
  return o.str();
}

std::string attribute(const std::string& name, const char* type, const std::string& data) {
  return "      <Attribute Name=\"" + name + "\" AttributeType=\"" + type + "\" Center=\"Node\">\n" + data +
         "      </Attribute>\n";
}

std::string xml_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '&') o += "&amp;";
    else if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}
}  // namespace

void write_xdmf(const ledger::Ledger& led, const fs::path& out, std::int64_t first, std::int64_t last) {
  if (first < 0 || last >= led.steps() || last < first)
    throw std::invalid_argument("xdmf: steps " + std::to_string(first) + ".." + std::to_string(last) +
                                " are not within the ledger's 0.." + std::to_string(led.steps() - 1));
  const fs::path base = fs::absolute(out).parent_path();
  std::ostringstream x;
  x.precision(17);
  x << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"2.0\">\n  <Domain>\n"
    << "    <Grid Name=\"" << xml_escape(led.dir().filename().string())
    << "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::int64_t k = first; k <= last; ++k) {
    const ledger::StepLayout l = led.step_layout(k);
    const std::string file = xml_escape(fs::proximate(fs::absolute(l.file), base).string());
    const std::int64_t n = l.grains;
    x << "    <Grid Name=\"step_" << k << "\" GridType=\"Uniform\">\n"
      << "      <Time Value=\"" << l.time << "\"/>\n"
      << "      <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\" NodesPerElement=\"1\"/>\n"
      << "      <Geometry GeometryType=\"XYZ\">\n"
      << slab(file, "position", n, 3, "Float", 8) << "      </Geometry>\n";
    x << attribute("id", "Scalar", slab(file, "id", n, 1, "Int", 8));
    x << attribute("radius", "Scalar", slab(file, "radius", n, 1, "Float", 8));
    x << attribute("orientation", "Matrix", slab(file, "orientation", n, 4, "Float", 8));
    x << attribute("velocity", "Vector", slab(file, "velocity", n, 3, "Float", 8));
    x << attribute("angular_velocity", "Vector", slab(file, "angular_velocity", n, 3, "Float", 8));
    if (l.has_contact_number) x << attribute("contact_number", "Scalar", slab(file, "contact_number", n, 1, "Int", 4));
    if (l.has_displacement) x << attribute("displacement", "Vector", slab(file, "displacement", n, 3, "Float", 8));
    x << "    </Grid>\n";
  }
  x << "    </Grid>\n  </Domain>\n</Xdmf>\n";
  write_whole(out, x.str());
}

DumpBox dump_box(const core::GrainState& s, const Config& c, const ledger::Box& lb) {
  DumpBox b;
  if (c.container.kind == ContainerKind::PeriodicBox) {
    b.periodic = {true, true, false};
    const bool recorded = lb.periodic[0] && lb.periodic[1];
    // The engine's periodic box is centred on the axis (experiments::resolve); a box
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

void export_step(const ledger::Ledger& led, std::int64_t k, const Setup& s, Format format, const fs::path& out,
                 const render::RenderOptions& o) {
  if (format == Format::Xdmf) {
    write_xdmf(led, out, k, k);
    return;
  }
  std::string text;
  if (format == Format::LammpsDump) {
    const core::Checkpoint st = led.read_state(k);
    text = lammps_dump(st.grains, render::grain_shapes(st.grains), st.step, dump_box(st.grains, s.config, led.box()));
  } else {
    text = render::pov_scene(render::scene_input(led, k, s, o.colour), o);
  }
  write_whole(out, text);
}

}  // namespace jamlab::experiments::exporting
