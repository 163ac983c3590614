// Ledger::write_xdmf: an XDMF 2 sidecar so ParaView (Xdmf reader) opens step
// files directly: points at particles/grains/position with per-point arrays.
//
// The H5MD arrays are time-dependent elements with one frame, value[1][N](...);
// a HyperSlab DataItem selects frame 0 as an N(x d) array.
#include <fstream>
#include <sstream>

#include "ledger/fs_util.hpp"
#include "ledger/ledger.hpp"
#include "ledger/ledger_impl.hpp"
#include "ledger/step_file.hpp"

namespace jamlab::ledger {

namespace stdfs = std::filesystem;

namespace {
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

void Ledger::write_xdmf(const std::filesystem::path& out, std::int64_t first, std::int64_t last) const {
  if (!impl_) throw Error(ErrorKind::Usage, "write_xdmf on a closed ledger");
  impl_->check_step(first);
  impl_->check_step(last);
  if (last < first) throw Error(ErrorKind::Usage, "write_xdmf: last step " + std::to_string(last) + " < first " +
                                                      std::to_string(first));
  const stdfs::path base = stdfs::absolute(out).parent_path();
  std::ostringstream x;
  x.precision(17);
  x << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"2.0\">\n  <Domain>\n"
    << "    <Grid Name=\"" << xml_escape(impl_->dir.filename().string())
    << "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::int64_t k = first; k <= last; ++k) {
    detail::StepIdentity id;
    const auto rec = detail::read_step_record(impl_->step_path(k), Impl::step_display(k), id);
    const std::string file = xml_escape(stdfs::proximate(impl_->step_path(k), base).string());
    const std::int64_t n = rec.grains;
    x << "    <Grid Name=\"step_" << k << "\" GridType=\"Uniform\">\n"
      << "      <Time Value=\"" << rec.time << "\"/>\n"
      << "      <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\" NodesPerElement=\"1\"/>\n"
      << "      <Geometry GeometryType=\"XYZ\">\n"
      << slab(file, "position", n, 3, "Float", 8) << "      </Geometry>\n";
    x << attribute("id", "Scalar", slab(file, "id", n, 1, "Int", 8));
    x << attribute("radius", "Scalar", slab(file, "radius", n, 1, "Float", 8));
    x << attribute("orientation", "Matrix", slab(file, "orientation", n, 4, "Float", 8));
    x << attribute("velocity", "Vector", slab(file, "velocity", n, 3, "Float", 8));
    x << attribute("angular_velocity", "Vector", slab(file, "angular_velocity", n, 3, "Float", 8));
    if (id.has_contact_number) x << attribute("contact_number", "Scalar", slab(file, "contact_number", n, 1, "Int", 4));
    if (id.has_displacement) x << attribute("displacement", "Vector", slab(file, "displacement", n, 3, "Float", 8));
    x << "    </Grid>\n";
  }
  x << "    </Grid>\n  </Domain>\n</Xdmf>\n";
  // Written whole then renamed, like every other ledger output.
  const stdfs::path tmp = out.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f << x.str();
    f.close();
    if (!f) throw Error(ErrorKind::Io, "cannot write " + tmp.string());
  }
  fs::rename(tmp, out);
}

}  // namespace jamlab::ledger
