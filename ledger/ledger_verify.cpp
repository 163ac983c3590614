// Ledger::verify: recheck every committed byte and every hash, report, never throw for damage.
#include <map>

#include "ledger/file_error.hpp"
#include "ledger/file_seal.hpp"
#include "ledger/fs_util.hpp"
#include "ledger/h5_util.hpp"
#include "ledger/index.hpp"
#include "ledger/ledger.hpp"
#include "ledger/ledger_impl.hpp"
#include "ledger/step_file.hpp"
#include "ledger/step_hash.hpp"

namespace jamlab::ledger {

namespace stdfs = std::filesystem;

std::vector<Problem> Ledger::verify() const {
  if (!impl_) throw Error(ErrorKind::Usage, "verify on a closed ledger");
  const auto& im = *impl_;
  std::vector<Problem> out;
  auto add = [&](std::int64_t step, std::string file, std::string field, std::string msg) {
    out.push_back({step, std::move(file), std::move(field), std::move(msg)});
  };

  // ledger.h5
  Provenance prov = im.info.provenance;
  try {
    prov = detail::read_ledger_file(im.dir / "ledger.h5").provenance;
  } catch (const detail::FileError& e) {
    add(-1, "ledger.h5", e.field(), e.reason());
  } catch (const Error& e) {
    add(-1, "ledger.h5", "file", e.what());
  }

  // Step files, in order, with the hash chain.
  std::map<std::int64_t, bool> present;
  std::error_code ec;
  std::int64_t n = 0;
  for (const auto& e : stdfs::directory_iterator(im.dir / "steps", ec)) {
    const std::string name = e.path().filename().string();
    if (auto k = fs::parse_step_file_name(name)) {
      present[*k] = true;
      n = std::max(n, *k + 1);
    } else if (name.size() < 4 || name.compare(name.size() - 4, 4, ".tmp") != 0) {
      add(-1, "steps/" + name, "file", "unexpected file in steps/ (not a step file name)");
    }
  }
  if (ec) add(-1, "steps/", "folder", "cannot list: " + ec.message());
  if (n == 0) add(0, Impl::step_display(0), "file", "missing: the ledger holds no steps");
  std::vector<StepRecord> records(static_cast<std::size_t>(n));
  std::vector<bool> readable(static_cast<std::size_t>(n), false);
  for (std::int64_t k = 0; k < n; ++k) {
    const std::string disp = Impl::step_display(k);
    if (!present.count(k)) {
      add(k, disp, "file", "missing (deleted?): the hash chain is broken here");
      continue;
    }
    detail::StepData d;
    try {
      d = detail::read_step_file(im.step_path(k), disp);
    } catch (const detail::FileError& e) {
      add(k, disp, e.field(), e.reason());
      continue;
    } catch (const Error& e) {
      add(k, disp, "file", e.what());
      continue;
    }
    const auto& r = d.record;
    readable[static_cast<std::size_t>(k)] = true;
    if (!prov.ledger_id.empty() && d.identity.ledger_id != prov.ledger_id)
      add(k, disp, "/ attribute ledger_id", "belongs to ledger " + d.identity.ledger_id + ", not " + prov.ledger_id);
    if (d.identity.step != k) add(k, disp, "/ attribute step", "says step " + std::to_string(d.identity.step));
    if (r.step != k) add(k, disp, "/record/step", "says step " + std::to_string(r.step));
    if (r.parent_step != k - 1) add(k, disp, "/record/parent_step", "is " + std::to_string(r.parent_step));
    if (r.grains != static_cast<std::int64_t>(d.state.grains.size()))
      add(k, disp, "/record/grains", "is " + std::to_string(r.grains) + " but the state holds " +
                                         std::to_string(d.state.grains.size()) + " grains");
    const Hash128 sh = state_hash(d.state);
    if (!(sh == r.state_hash))
      add(k, disp, "/record/state_hash", "recorded " + r.state_hash.hex() + ", the stored state hashes to " + sh.hex());
    const Hash128 st = step_hash(r.parent_hash, r.parameters, r.rng, r.code_revision);
    if (!(st == r.step_hash))
      add(k, disp, "/record/step_hash", "recorded " + r.step_hash.hex() + ", its inputs hash to " + st.hex());
    if (k == 0) {
      if (!(r.parent_hash == prov.parent_step_hash))
        add(k, disp, "/record/parent_hash", "is " + r.parent_hash.hex() + ", the lineage in ledger.h5 says " +
                                                prov.parent_step_hash.hex());
    } else if (readable[static_cast<std::size_t>(k - 1)]) {
      const auto& p = records[static_cast<std::size_t>(k - 1)];
      if (!(r.parent_hash == p.step_hash))
        add(k, disp, "/record/parent_hash", "is " + r.parent_hash.hex() + ", step " + std::to_string(k - 1) +
                                                "'s step hash is " + p.step_hash.hex());
    }
    records[static_cast<std::size_t>(k)] = r;
  }

  // The index: present, readable, and equal to the step files.
  const stdfs::path index = im.dir / "index.h5";
  if (!fs::file_size(index)) {
    add(-1, "index.h5", "file", "missing (it is derived: opening the ledger for writing rebuilds it)");
  } else {
    try {
      std::string id;
      const auto rows = detail::read_index(index, "index.h5", id);
      if (!prov.ledger_id.empty() && id != prov.ledger_id)
        add(-1, "index.h5", "/ attribute ledger_id", "belongs to ledger " + id + ", not " + prov.ledger_id);
      if (static_cast<std::int64_t>(rows.size()) != n)
        add(-1, "index.h5", "/steps", "lists " + std::to_string(rows.size()) + " steps, " + std::to_string(n) +
                                          " step files are committed (opening for writing rebuilds it)");
      for (std::size_t k = 0; k < rows.size() && k < records.size(); ++k) {
        if (!readable[k]) continue;
        const std::string diff = first_record_difference(rows[k], records[k], false);
        if (!diff.empty())
          add(static_cast<std::int64_t>(k), "index.h5", "/steps[" + std::to_string(k) + "]." + diff,
              "differs from " + Impl::step_display(static_cast<std::int64_t>(k)));
      }
      const auto links = detail::index_links(index, "index.h5");
      std::map<std::string, std::string> by_name(links.begin(), links.end());
      for (std::size_t k = 0; k < rows.size(); ++k) {
        const std::string stem = fs::step_file_name(static_cast<std::int64_t>(k));
        const std::string name = "states/" + stem.substr(0, stem.size() - 3);
        const std::string want = "steps/" + stem + ":/";
        auto it = by_name.find(name);
        if (it == by_name.end()) add(static_cast<std::int64_t>(k), "index.h5", "/" + name, "external link missing");
        else if (it->second != want)
          add(static_cast<std::int64_t>(k), "index.h5", "/" + name, "links to " + it->second + ", not " + want);
      }
    } catch (const detail::FileError& e) {
      // An index written by a build with other record fields is not damage:
      // it is derived, reading falls back to the step files, and the next
      // commit rewrites it with this build's columns.
      if (e.reason() != h5::kTableColumnsDiffer) add(-1, "index.h5", e.field(), e.reason());
    } catch (const Error& e) {
      add(-1, "index.h5", "file", e.what());
    }
  }
  return out;
}

}  // namespace jamlab::ledger
