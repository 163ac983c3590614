// Ledger: creation, the append commit, reads, replay and accessors.
// Opening and recovery are in ledger_open.cpp, verify() in ledger_verify.cpp,
// branch() and lineage() in ledger_branch.cpp.
#include "ledger/ledger.hpp"

#include <unistd.h>

#include <nlohmann/json.hpp>

#include <random>

#include "ledger/file_seal.hpp"
#include "ledger/fs_util.hpp"
#include "ledger/h5_util.hpp"
#include "ledger/index.hpp"
#include "ledger/ledger_impl.hpp"
#include "ledger/step_file.hpp"
#include "ledger/step_hash.hpp"
#include "ledger/testing_hooks.hpp"

namespace jamlab::ledger {

namespace stdfs = std::filesystem;

// ---- helpers ------------------------------------------------------------------

std::filesystem::path Ledger::Impl::step_path(std::int64_t k) const { return dir / "steps" / fs::step_file_name(k); }

std::string Ledger::Impl::step_display(std::int64_t k) { return "steps/" + fs::step_file_name(k); }

void Ledger::Impl::check_step(std::int64_t k) const {
  if (k < 0 || k >= static_cast<std::int64_t>(summaries.size()))
    throw Error(ErrorKind::Usage, "ledger " + dir.string() + " has steps 0.." +
                                      std::to_string(static_cast<std::int64_t>(summaries.size()) - 1) + "; there is no step " +
                                      std::to_string(k));
}

void Ledger::Impl::write_index() const {
  const auto tmp = dir / "index.h5.tmp";
  detail::write_index(tmp, info.provenance.ledger_id, summaries);
  testing::reach(testing::Point::IndexWritten);
  fs::rename(tmp, dir / "index.h5");
  testing::reach(testing::Point::IndexRenamed);
}

namespace detail {

void validate_checkpoint(const core::Checkpoint& cp) {
  const auto& g = cp.grains;
  const std::size_t n = g.id.size();
  auto same = [&](std::size_t m, const char* name) {
    if (m != n)
      throw Error(ErrorKind::Usage, std::string("checkpoint field ") + name + " has " + std::to_string(m) +
                                        " entries, id has " + std::to_string(n));
  };
  core::for_each_grain_array(g, [&](const core::GrainField& field, const auto& v) {
    if (g.carries(field.presence)) same(v.size(), field.name);
    else if (!v.empty()) throw Error(ErrorKind::Usage, "checkpoint: shape arrays must be all empty or all filled");
  });
  if (!cp.activity.empty()) {
    same(cp.activity.size(), "activity");
    same(cp.rest_anchor.size(), "rest_anchor");
    if (!cp.rest_orientation.empty()) same(cp.rest_orientation.size(), "rest_orientation");
  } else if (!cp.rest_orientation.empty()) {
    throw Error(ErrorKind::Usage, "checkpoint field rest_orientation is filled without activity");
  }
}

StepRecord fill_record(StepRecord rec, const core::Checkpoint& cp, std::int64_t k, const Hash128& parent_hash,
                       const std::string& config) {
  rec.step = k;
  rec.parent_step = k - 1;
  rec.parent_hash = parent_hash;
  if (k == 0) rec.removed_id = -1;
  rec.grains = static_cast<std::int64_t>(cp.grains.size());
  rec.integrator_step = cp.step;
  rec.time = cp.time;
  if (rec.parameters.empty()) rec.parameters = config;
  rec.code_revision = Provenance::code_revision();
  rec.build = Provenance::build_fingerprint();
  rec.committed_at = fs::utc_now();
  rec.state_hash = state_hash(cp);
  rec.step_hash = step_hash(rec.parent_hash, rec.parameters, rec.rng, rec.code_revision);
  return rec;
}

StepRecord summary_of(const StepRecord& rec) {
  StepRecord s = rec;
  s.parameters.clear();
  s.code_revision.clear();
  s.build.clear();
  s.committed_at.clear();
  return s;
}

std::string canonical_json(const std::string& text) {
  try {
    return nlohmann::json::parse(text).dump();
  } catch (const nlohmann::json::exception& e) {
    throw Error(ErrorKind::Usage, std::string("config is not valid JSON: ") + e.what());
  }
}

}  // namespace detail

namespace {
std::string random_id() {
  std::random_device rd;  // /dev/urandom: ids must differ across processes started at the same instant
  std::uint64_t a = (std::uint64_t{rd()} << 32) ^ rd(), b = (std::uint64_t{rd()} << 32) ^ rd();
  return Hash128{a, b}.hex();
}

void check_observables(const GrainObservables& obs, std::size_t n) {
  if (!obs.contact_number.empty() && obs.contact_number.size() != n)
    throw Error(ErrorKind::Usage, "contact_number has " + std::to_string(obs.contact_number.size()) +
                                      " entries for " + std::to_string(n) + " grains");
  if (!obs.displacement.empty() && obs.displacement.size() != n)
    throw Error(ErrorKind::Usage, "displacement has " + std::to_string(obs.displacement.size()) + " entries for " +
                                      std::to_string(n) + " grains");
}

detail::StepMeta meta_of(const detail::LedgerInfo& info) {
  detail::StepMeta m;
  m.ledger_id = info.provenance.ledger_id;
  m.author = info.provenance.user;
  m.creator_version = info.provenance.jamlab_version + " (" + info.provenance.git_describe + ")";
  m.box = info.box;
  return m;
}

}  // namespace

namespace detail {
/// Remove sibling build folders "NAME.tmp-PID" of dead creators.
void remove_stale_build_folders(const stdfs::path& parent, const std::string& name) {
  std::error_code ec;
  for (const auto& e : stdfs::directory_iterator(parent, ec)) {
    const std::string f = e.path().filename().string();
    const std::string prefix = name + ".tmp-";
    if (f.rfind(prefix, 0) != 0) continue;
    const std::string pid = f.substr(prefix.size());
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
    if (fs::process_alive(std::stol(pid)) && std::stol(pid) != ::getpid()) continue;
    stdfs::remove_all(e.path(), ec);
  }
}
}  // namespace detail

// ---- Ledger -------------------------------------------------------------------

Ledger::Ledger(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Ledger::Ledger(Ledger&&) noexcept = default;
Ledger& Ledger::operator=(Ledger&&) noexcept = default;
Ledger::~Ledger() = default;

Ledger Ledger::create(const std::filesystem::path& dir_in, const std::string& config_json, Provenance prov,
                      const core::Checkpoint& step0, StepRecord record, const GrainObservables& obs, const Box& box) {
  h5::init();
  detail::validate_checkpoint(step0);
  check_observables(obs, step0.grains.size());
  const std::string config = detail::canonical_json(config_json);
  const stdfs::path dir = stdfs::absolute(dir_in).lexically_normal();
  const stdfs::path target = dir.filename().empty() ? dir.parent_path() : dir;
  std::error_code ec;
  if (stdfs::exists(target, ec)) {
    if (!stdfs::is_directory(target, ec) || !stdfs::is_empty(target, ec))
      throw Error(ErrorKind::Usage, "cannot create ledger " + target.string() + ": it already exists");
  }
  const stdfs::path parent = target.parent_path();
  if (!stdfs::is_directory(parent, ec))
    throw Error(ErrorKind::Usage, "cannot create ledger " + target.string() + ": folder " + parent.string() +
                                      " does not exist");
  detail::remove_stale_build_folders(parent, target.filename().string());
  // Build everything in a sibling folder and rename it into place: the
  // rename commits step 0 and ledger.h5 together.
  const stdfs::path build = parent / (target.filename().string() + ".tmp-" + std::to_string(::getpid()));
  stdfs::remove_all(build, ec);
  if (!stdfs::create_directory(build, ec) || !stdfs::create_directory(build / "steps", ec))
    throw Error(ErrorKind::Io, "cannot create folder " + build.string() + ": " + ec.message());

  auto impl = std::make_unique<Impl>();
  impl->mode = Mode::Write;
  try {
    impl->lock = WriterLock::acquire(build);
    prov.format_version = seal::kFormatVersion;
    if (prov.ledger_id.empty()) prov.ledger_id = random_id();
    if (prov.start_time.empty()) prov.start_time = fs::utc_now();
    impl->info.provenance = prov;
    impl->info.config = config;
    impl->info.box = box;
    detail::write_ledger_file(build / "ledger.h5", impl->info);
    StepRecord rec = detail::fill_record(std::move(record), step0, 0, prov.parent_step_hash, config);
    detail::write_step_file(build / "steps" / fs::step_file_name(0), step0, rec, obs, meta_of(impl->info));
    impl->summaries.push_back(detail::summary_of(rec));
    impl->last_appended = rec;
    impl->dir = build;
    impl->write_index();
    fs::fsync_dir(build / "steps");
    fs::fsync_dir(build);
    testing::reach(testing::Point::CreateFolderReady);
    fs::rename(build, target);
    impl->dir = target;
    testing::reach(testing::Point::CreateRenamed);
    fs::fsync_dir(parent);
  } catch (...) {
    impl->lock.release();
    stdfs::remove_all(build, ec);
    throw;
  }
  return Ledger(std::move(impl));
}

const StepRecord& Ledger::append(const core::Checkpoint& state, StepRecord record, const GrainObservables& obs) {
  if (!impl_) throw Error(ErrorKind::Usage, "append on a closed ledger");
  auto& im = *impl_;
  if (im.mode != Mode::Write || !im.lock.held())
    throw Error(ErrorKind::Usage, "ledger " + im.dir.string() + " is open read-only; open it with Mode::Write to append");
  detail::validate_checkpoint(state);
  check_observables(obs, state.grains.size());
  const std::int64_t k = static_cast<std::int64_t>(im.summaries.size());
  StepRecord rec = detail::fill_record(std::move(record), state, k, im.summaries.back().step_hash, im.info.config);
  const stdfs::path final_path = im.step_path(k);
  const stdfs::path tmp = final_path.string() + ".tmp";
  if (fs::file_size(final_path))
    throw Error(ErrorKind::Damaged, "ledger " + im.dir.string() + ": " + Impl::step_display(k) +
                                        " already exists although the ledger has " + std::to_string(k) +
                                        " steps (written behind the lock?)");
  // The commit: complete file under a temporary name, fsynced (inside
  // seal::write), renamed into place, folder fsynced.
  detail::write_step_file(tmp, state, rec, obs, meta_of(im.info));
  testing::reach(testing::Point::StepWritten);
  fs::rename(tmp, final_path);
  testing::reach(testing::Point::StepRenamed);
  fs::fsync_dir(im.dir / "steps");
  testing::reach(testing::Point::StepSynced);
  im.summaries.push_back(detail::summary_of(rec));
  im.last_appended = std::move(rec);
  // The index is derived: if rewriting it fails the step is still committed
  // (and the index is rebuilt on the next open), so this does not throw.
  try {
    im.write_index();
  } catch (const Error& e) {
    im.notes.push_back(std::string("index not updated after step ") + std::to_string(k) + ": " + e.what());
  }
  return im.last_appended;
}

std::int64_t Ledger::steps() const { return impl_ ? static_cast<std::int64_t>(impl_->summaries.size()) : 0; }

core::Checkpoint Ledger::read_state(std::int64_t k) const {
  if (!impl_) throw Error(ErrorKind::Usage, "read_state on a closed ledger");
  impl_->check_step(k);
  const std::string disp = impl_->dir.string() + "/" + Impl::step_display(k);
  auto data = detail::read_step_file(impl_->step_path(k), disp);
  const Hash128 h = state_hash(data.state);
  if (!(h == data.record.state_hash))
    throw Error(ErrorKind::Damaged, disp + ", field /record/state_hash: recorded " + data.record.state_hash.hex() +
                                        " but the stored state hashes to " + h.hex());
  return std::move(data.state);
}

StepRecord Ledger::read_record(std::int64_t k) const {
  if (!impl_) throw Error(ErrorKind::Usage, "read_record on a closed ledger");
  impl_->check_step(k);
  detail::StepIdentity id;
  return detail::read_step_record(impl_->step_path(k), impl_->dir.string() + "/" + Impl::step_display(k), id);
}

StepLayout Ledger::step_layout(std::int64_t k) const {
  if (!impl_) throw Error(ErrorKind::Usage, "step_layout on a closed ledger");
  impl_->check_step(k);
  detail::StepIdentity id;
  const StepRecord r =
      detail::read_step_record(impl_->step_path(k), impl_->dir.string() + "/" + Impl::step_display(k), id);
  return {impl_->step_path(k), r.grains, r.time, id.has_contact_number, id.has_displacement};
}

const StepRecord& Ledger::summary(std::int64_t k) const {
  if (!impl_) throw Error(ErrorKind::Usage, "summary on a closed ledger");
  impl_->check_step(k);
  return impl_->summaries[static_cast<std::size_t>(k)];
}

GrainObservables Ledger::read_observables(std::int64_t k) const {
  if (!impl_) throw Error(ErrorKind::Usage, "read_observables on a closed ledger");
  impl_->check_step(k);
  return detail::read_step_file(impl_->step_path(k), impl_->dir.string() + "/" + Impl::step_display(k)).observables;
}

ReplayStart Ledger::replay_start(std::int64_t k, bool force) const {
  if (!impl_) throw Error(ErrorKind::Usage, "replay_start on a closed ledger");
  impl_->check_step(k);
  if (k == 0)
    throw Error(ErrorKind::Usage, "step 0 of " + impl_->dir.string() +
                                      " has no parent in this ledger (it is the prepared packing or a branch point)");
  ReplayStart r;
  r.step = k;
  r.expected = read_record(k);
  const std::string rev = Provenance::code_revision(), build = Provenance::build_fingerprint();
  r.same_build = r.expected.code_revision == rev && r.expected.build == build;
  if (!r.same_build) {
    r.build_note = "step " + std::to_string(k) + " was recorded by revision " + r.expected.code_revision + ", build " +
                   r.expected.build + "; this is revision " + rev + ", build " + build;
    if (!force)
      throw Error(ErrorKind::BuildMismatch,
                  "replay of " + impl_->dir.string() + " step " + std::to_string(k) + " refused: " + r.build_note +
                      " (bits may differ; force the replay to run it anyway)");
  }
  r.parent_state = read_state(k - 1);
  r.parent_record = read_record(k - 1);
  return r;
}

std::string Ledger::check_replay(std::int64_t k, const core::Checkpoint& replayed) const {
  const core::Checkpoint stored = read_state(k);
  const Hash128 a = state_hash(stored), b = state_hash(replayed);
  if (a == b) return {};
  std::string where = first_difference(stored, replayed);
  return "step " + std::to_string(k) + ": recorded state hash " + a.hex() + ", replay gives " + b.hex() +
         (where.empty() ? std::string() : "; first difference: " + where);
}

const std::filesystem::path& Ledger::dir() const { return impl_->dir; }
Mode Ledger::mode() const { return impl_->mode; }
const std::string& Ledger::config() const { return impl_->info.config; }
const Provenance& Ledger::provenance() const { return impl_->info.provenance; }
const Box& Ledger::box() const { return impl_->info.box; }
const std::vector<std::string>& Ledger::notes() const { return impl_->notes; }
void Ledger::close() { impl_.reset(); }

}  // namespace jamlab::ledger
