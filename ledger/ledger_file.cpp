#include "ledger/ledger_file.hpp"

#include "ledger/file_error.hpp"
#include "ledger/file_seal.hpp"
#include "ledger/h5_util.hpp"
#include "ledger/step_hash.hpp"

namespace jamlab::ledger::detail {

void write_ledger_file(const std::filesystem::path& p, const LedgerInfo& info) {
  h5::init();
  const auto& pv = info.provenance;
  try {
    h5::Handle f = h5::create_file(p, seal::kSmallUserblock);
    h5::write_attr(f.get(), "jamlab_format", static_cast<std::int32_t>(seal::kFormatVersion));
    h5::write_attr(f.get(), "jamlab_kind", std::string("ledger"));
    h5::write_attr(f.get(), "ledger_id", pv.ledger_id);
    h5::write_text(f.get(), "config", info.config);
    {
      h5::Handle g = h5::create_group(f.get(), "provenance");
      h5::write_attr(g.get(), "format_version", static_cast<std::int32_t>(pv.format_version));
      h5::write_attr(g.get(), "jamlab_version", pv.jamlab_version);
      h5::write_attr(g.get(), "git_describe", pv.git_describe);
      h5::write_attr_bool(g.get(), "git_dirty", pv.git_dirty);
      h5::write_attr(g.get(), "compiler", pv.compiler);
      h5::write_attr(g.get(), "build_type", pv.build_type);
      h5::write_attr(g.get(), "compiler_flags", pv.compiler_flags);
      h5::write_attr(g.get(), "hdf5_version", pv.hdf5_version);
      h5::write_attr(g.get(), "eigen_version", pv.eigen_version);
      h5::write_attr(g.get(), "xxhash_version", pv.xxhash_version);
      h5::write_attr(g.get(), "json_version", pv.json_version);
      h5::write_attr(g.get(), "host", pv.host);
      h5::write_attr(g.get(), "user", pv.user);
      h5::write_attr(g.get(), "threads", static_cast<std::int32_t>(pv.threads));
      h5::write_attr(g.get(), "start_time", pv.start_time);
    }
    {
      h5::Handle g = h5::create_group(f.get(), "lineage");
      h5::write_attr(g.get(), "parent_ledger_id", pv.parent_ledger_id);
      h5::write_attr(g.get(), "parent_ledger_path", pv.parent_ledger_path);
      h5::write_attr(g.get(), "parent_step", pv.parent_step);
      h5::write_attr(g.get(), "parent_step_hash", pv.parent_step_hash.hex());
      h5::write_attr(g.get(), "parent_state_hash", pv.parent_state_hash.hex());
    }
    {
      h5::Handle g = h5::create_group(f.get(), "box");
      std::vector<std::int32_t> per;
      for (bool b : info.box.periodic) per.push_back(b ? 1 : 0);
      h5::write_attr(g.get(), "periodic", per);
      h5::write_attr(g.get(), "lower", std::vector<double>(info.box.lower.begin(), info.box.lower.end()));
      h5::write_attr(g.get(), "edges", std::vector<double>(info.box.edges.begin(), info.box.edges.end()));
    }
    f.close_checked("/");
  } catch (const h5::Failure& e) {
    throw Error(ErrorKind::Io, "cannot write " + p.string() + " (" + e.object + "): " + e.what());
  }
  seal::write(p, "ledger", seal::kSmallUserblock, {});
}

LedgerInfo read_ledger_file(const std::filesystem::path& p) {
  h5::init();
  const auto chk = seal::check(p, "ledger", true);
  if (!chk.ok) throw FileError(chk.error, p.string(), chk.field, chk.message);
  LedgerInfo info;
  auto& pv = info.provenance;
  try {
    h5::Handle f = h5::open_image(chk.bytes, p.string());
    const std::int32_t fmt = h5::read_attr_i32(f.get(), "jamlab_format", "/");
    if (fmt != chk.header.format)
      throw h5::Failure("/ attribute jamlab_format", "disagrees with the seal's format version");
    pv.ledger_id = h5::read_attr_str(f.get(), "ledger_id", "/");
    info.config = h5::read_text(f.get(), "config", "/config");
    {
      h5::Handle g = h5::open_group(f.get(), "provenance");
      const std::string o = "/provenance";
      pv.format_version = h5::read_attr_i32(g.get(), "format_version", o);
      pv.jamlab_version = h5::read_attr_str(g.get(), "jamlab_version", o);
      pv.git_describe = h5::read_attr_str(g.get(), "git_describe", o);
      pv.git_dirty = h5::read_attr_bool(g.get(), "git_dirty", o);
      pv.compiler = h5::read_attr_str(g.get(), "compiler", o);
      pv.build_type = h5::read_attr_str(g.get(), "build_type", o);
      pv.compiler_flags = h5::read_attr_str(g.get(), "compiler_flags", o);
      pv.hdf5_version = h5::read_attr_str(g.get(), "hdf5_version", o);
      pv.eigen_version = h5::read_attr_str(g.get(), "eigen_version", o);
      pv.xxhash_version = h5::read_attr_str(g.get(), "xxhash_version", o);
      pv.json_version = h5::read_attr_str(g.get(), "json_version", o);
      pv.host = h5::read_attr_str(g.get(), "host", o);
      pv.user = h5::read_attr_str(g.get(), "user", o);
      pv.threads = h5::read_attr_i32(g.get(), "threads", o);
      pv.start_time = h5::read_attr_str(g.get(), "start_time", o);
    }
    {
      h5::Handle g = h5::open_group(f.get(), "lineage");
      const std::string o = "/lineage";
      pv.parent_ledger_id = h5::read_attr_str(g.get(), "parent_ledger_id", o);
      pv.parent_ledger_path = h5::read_attr_str(g.get(), "parent_ledger_path", o);
      pv.parent_step = h5::read_attr_i64(g.get(), "parent_step", o);
      if (!parse_hash(h5::read_attr_str(g.get(), "parent_step_hash", o), pv.parent_step_hash) ||
          !parse_hash(h5::read_attr_str(g.get(), "parent_state_hash", o), pv.parent_state_hash))
        throw h5::Failure(o, "malformed hash");
    }
    {
      h5::Handle g = h5::open_group(f.get(), "box");
      const std::string o = "/box";
      const auto per = h5::read_attr_i32s(g.get(), "periodic", o);
      const auto lo = h5::read_attr_f64s(g.get(), "lower", o);
      const auto ed = h5::read_attr_f64s(g.get(), "edges", o);
      if (per.size() != 3 || lo.size() != 3 || ed.size() != 3) throw h5::Failure(o, "box attributes must have 3 entries");
      for (int i = 0; i < 3; ++i) {
        info.box.periodic[i] = per[i] != 0;
        info.box.lower[i] = lo[i];
        info.box.edges[i] = ed[i];
      }
    }
  } catch (const h5::Failure& e) {
    throw FileError(ErrorKind::Damaged, p.string(), e.object, e.what());
  }
  return info;
}

}  // namespace jamlab::ledger::detail
