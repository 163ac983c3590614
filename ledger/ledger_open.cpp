// Ledger::open: recognise a ledger, take the lock, recover after a crash.
//
// Recovery needs no log: a step exists exactly when its final name does (the
// rename is the commit), so recovery only deletes *.tmp leftovers of
// uncommitted work and brings the derived index up to date with the step
// files.
#include <algorithm>
#include <map>

#include "ledger/file_seal.hpp"
#include "ledger/fs_util.hpp"
#include "ledger/h5_util.hpp"
#include "ledger/index.hpp"
#include "ledger/ledger.hpp"
#include "ledger/ledger_impl.hpp"
#include "ledger/preparation.hpp"
#include "ledger/step_file.hpp"

namespace jamlab::ledger {

namespace stdfs = std::filesystem;

namespace {
/// Step files present: index -> name; also collects leftovers.
std::map<std::int64_t, stdfs::path> list_steps(const stdfs::path& steps, std::vector<stdfs::path>* tmp_leftovers) {
  std::map<std::int64_t, stdfs::path> out;
  std::error_code ec;
  if (!stdfs::is_directory(steps, ec)) return out;  // reported as "no step files" by the caller
  for (const auto& e : stdfs::directory_iterator(steps, ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() > 4 && name.compare(name.size() - 4, 4, ".tmp") == 0) {
      if (tmp_leftovers) tmp_leftovers->push_back(e.path());
      continue;
    }
    if (auto k = fs::parse_step_file_name(name)) out[*k] = e.path();
  }
  if (ec) throw Error(ErrorKind::Io, "cannot list " + steps.string() + ": " + ec.message());
  return out;
}
}  // namespace

Ledger Ledger::open(const std::filesystem::path& dir_in, Mode mode) {
  h5::init();
  const stdfs::path dir = stdfs::absolute(dir_in).lexically_normal();
  std::error_code ec;
  // A preparation that has not committed step 0 yet (running or interrupted).
  const std::string preparing =
      preparation_exists(dir) ? "; its preparation is under way or was interrupted (checkpoint in " +
                                    preparation_folder(dir).string() + "; `jamlab resume " + dir.string() +
                                    "` continues an interrupted one)"
                              : "";
  if (!stdfs::exists(dir, ec))
    throw Error(ErrorKind::NotALedger, "no ledger at " + dir.string() + ": it does not exist" + preparing);
  if (!stdfs::is_directory(dir, ec)) {
    const bool hdf5 = h5::is_hdf5(dir);
    throw Error(ErrorKind::NotALedger, dir.string() + " is a file, not a ledger folder" +
                                           (hdf5 ? " (an HDF5 file; a ledger is a NAME.ledger/ folder)" : ""));
  }
  const bool has_ledger_file = stdfs::exists(dir / "ledger.h5", ec);
  if (!has_ledger_file && !stdfs::is_directory(dir / "steps", ec))
    throw Error(ErrorKind::NotALedger,
                dir.string() + " is not a jamlab ledger (no ledger.h5 and no steps/ folder)" + preparing);

  auto impl = std::make_unique<Impl>();
  impl->dir = dir;
  impl->mode = mode;
  auto& im = *impl;

  // ledger.h5: a newer format or a foreign file ends here in either mode; a
  // damaged one only in Write mode (Read mode keeps going so verify() can report).
  if (!has_ledger_file) {
    if (mode == Mode::Write)
      throw Error(ErrorKind::Damaged, "ledger " + dir.string() + " is damaged: ledger.h5 is missing");
    im.notes.push_back("ledger.h5 is missing");
  } else {
    try {
      im.info = detail::read_ledger_file(dir / "ledger.h5");
    } catch (const Error& e) {
      if (e.kind() == ErrorKind::FormatVersion)
        throw Error(ErrorKind::FormatVersion, "cannot open ledger " + dir.string() + ": " + e.what());
      if (e.kind() == ErrorKind::NotALedger)
        throw Error(ErrorKind::NotALedger, dir.string() + " is not a jamlab ledger: " + e.what());
      if (mode == Mode::Write) throw Error(ErrorKind::Damaged, "ledger " + dir.string() + " is damaged: " + e.what());
      im.notes.push_back(e.what());
    }
  }

  std::vector<stdfs::path> leftovers;
  if (mode == Mode::Write) {
    im.lock = WriterLock::acquire(dir);
    if (!im.lock.takeover_note().empty()) im.notes.push_back(im.lock.takeover_note());
    // Leftovers of uncommitted work: a step file that was never renamed, an
    // index that was never renamed. Only the lock holder may delete them (a
    // reader's view of a .tmp may be a live writer's work in progress).
    list_steps(dir / "steps", &leftovers);
    if (stdfs::exists(dir / "index.h5.tmp", ec)) leftovers.push_back(dir / "index.h5.tmp");
    for (const auto& p : leftovers) {
      stdfs::remove(p, ec);
      if (ec) throw Error(ErrorKind::Io, "cannot delete leftover " + p.string() + ": " + ec.message());
      im.notes.push_back("deleted " + stdfs::relative(p, dir).string() + " (uncommitted work of an interrupted writer)");
    }
    if (!leftovers.empty()) fs::fsync_dir(dir / "steps");
  }

  const auto files = list_steps(dir / "steps", nullptr);
  const std::int64_t n = files.empty() ? 0 : files.rbegin()->first + 1;
  if (n == 0 || static_cast<std::int64_t>(files.size()) != n) {
    std::string what = n == 0 ? std::string("it holds no step files")
                              : std::to_string(n - static_cast<std::int64_t>(files.size())) +
                                    " step file(s) missing below step " + std::to_string(n - 1);
    if (mode == Mode::Write)
      throw Error(ErrorKind::Damaged, "ledger " + dir.string() + " is damaged: " + what +
                                          " (verify() lists them; branch from the last good step)");
    im.notes.push_back(what);
  }

  // The index, when it agrees with the step files, saves reading every record.
  std::vector<StepRecord> rows;
  bool index_current = false;
  std::string index_ahead;
  try {
    std::string id;
    rows = detail::read_index(dir / "index.h5", dir.string() + "/index.h5", id);
    // The index is rewritten only after a step's rename is fsynced, so an
    // index of this ledger listing more steps than there are files means
    // committed step files were deleted: refuse to write over that.
    if (id == im.info.provenance.ledger_id && static_cast<std::int64_t>(rows.size()) > n) {
      const std::string what = "index.h5 lists " + std::to_string(rows.size()) + " steps but only " +
                               std::to_string(n) + " step files exist (committed step files deleted?)";
      if (mode == Mode::Write) index_ahead = what;
      else im.notes.push_back(what);
    }
    bool agrees = id == im.info.provenance.ledger_id && static_cast<std::int64_t>(rows.size()) <= n;
    for (std::size_t k = 0; agrees && k < rows.size(); ++k)
      agrees = rows[k].step == static_cast<std::int64_t>(k) && files.count(static_cast<std::int64_t>(k));
    if (!agrees) rows.clear();
    else index_current = static_cast<std::int64_t>(rows.size()) == n;
  } catch (const Error& e) {
    rows.clear();
    im.notes.push_back(std::string("index.h5 unusable: ") + e.what());
  }
  if (!index_ahead.empty()) throw Error(ErrorKind::Damaged, "ledger " + dir.string() + " is damaged: " + index_ahead);
  // The newest indexed step must match its file (an index from another
  // ledger folder copied in, or a step file replaced, would not).
  // When that step file is itself unreadable, the newest readable one below
  // it decides (a reader then still has the damaged step's numbers from the
  // index; a writer refuses the damaged file below, and verify() reports it).
  if (!rows.empty()) {
    bool matched = false;
    for (std::int64_t k = static_cast<std::int64_t>(rows.size()) - 1; k >= 0; --k) {
      try {
        detail::StepIdentity sid;
        const auto rec = detail::read_step_record(im.step_path(k), Impl::step_display(k), sid);
        matched = rec.step_hash == rows[static_cast<std::size_t>(k)].step_hash;
        break;
      } catch (const Error&) {
        continue;  // unreadable: try the step below
      }
    }
    if (!matched) {
      rows.clear();
      index_current = false;
    }
  }
  const bool rebuilt = rows.empty() && n > 0;
  im.summaries = std::move(rows);
  for (std::int64_t k = static_cast<std::int64_t>(im.summaries.size()); k < n; ++k) {
    try {
      detail::StepIdentity sid;
      auto rec = detail::read_step_record(im.step_path(k), Impl::step_display(k), sid);
      if (sid.ledger_id != im.info.provenance.ledger_id && !im.info.provenance.ledger_id.empty())
        throw Error(ErrorKind::Damaged, Impl::step_display(k) + " belongs to ledger " + sid.ledger_id);
      if (sid.step != k || rec.step != k)
        throw Error(ErrorKind::Damaged, Impl::step_display(k) + " holds step " + std::to_string(rec.step));
      im.summaries.push_back(detail::summary_of(rec));
    } catch (const Error& e) {
      if (mode == Mode::Write)
        throw Error(ErrorKind::Damaged, "ledger " + dir.string() + " is damaged: " + e.what() +
                                            " (verify() lists every problem; branch from the last good step)");
      StepRecord placeholder;  // keeps step numbering; verify() reports the file
      placeholder.step = k;
      placeholder.parent_step = k - 1;
      im.summaries.push_back(placeholder);
      im.notes.push_back(e.what());
    }
  }
  // A writer appends only to an intact chain: every committed file must at
  // least still carry its seal and its committed size (cheap: no body hash;
  // verify() does the full check). This catches truncated, replaced, foreign
  // and non-HDF5 step files that the index alone would not show.
  if (mode == Mode::Write) {
    for (std::int64_t k = 0; k < n; ++k) {
      const auto chk = seal::check(im.step_path(k), "step", false);
      if (!chk.ok)
        throw Error(ErrorKind::Damaged, "ledger " + dir.string() + " is damaged: " + Impl::step_display(k) +
                                            ", field " + chk.field + ": " + chk.message +
                                            " (verify() lists every problem; branch from the last good step)");
    }
  }
  if (!index_current) {
    if (rebuilt) im.notes.push_back("index rebuilt from the step files");
    else if (n > 0) im.notes.push_back("index brought up to date with the step files");
    if (mode == Mode::Write) im.write_index();
  }
  return Ledger(std::move(impl));
}

std::string Ledger::step_file_problem(std::int64_t k) const {
  if (!impl_) throw Error(ErrorKind::Usage, "step_file_problem on a closed ledger");
  impl_->check_step(k);
  const auto chk = seal::check(impl_->step_path(k), "step", false);
  return chk.ok ? std::string() : Impl::step_display(k) + ", field " + chk.field + ": " + chk.message;
}

std::int64_t Ledger::rebuild_index() {
  if (!impl_) throw Error(ErrorKind::Usage, "rebuild_index on a closed ledger");
  auto& im = *impl_;
  if (im.mode != Mode::Write)
    throw Error(ErrorKind::Usage, "rebuild_index needs the ledger " + im.dir.string() + " open for writing");
  std::vector<StepRecord> rows;
  const auto n = static_cast<std::int64_t>(im.summaries.size());
  for (std::int64_t k = 0; k < n; ++k) {
    detail::StepIdentity sid;
    const auto rec = detail::read_step_record(im.step_path(k), Impl::step_display(k), sid);
    if (sid.step != k || rec.step != k)
      throw Error(ErrorKind::Damaged, "ledger " + im.dir.string() + " is damaged: " + Impl::step_display(k) +
                                          " holds step " + std::to_string(rec.step));
    rows.push_back(detail::summary_of(rec));
  }
  im.summaries = std::move(rows);
  im.write_index();
  return n;
}

}  // namespace jamlab::ledger
