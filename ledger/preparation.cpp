#include "ledger/preparation.hpp"

#include <unistd.h>

#include <fstream>
#include <iterator>
#include <sstream>

#include "ledger/error.hpp"
#include "ledger/fs_util.hpp"
#include "ledger/h5_util.hpp"
#include "ledger/ledger_impl.hpp"
#include "ledger/provenance.hpp"
#include "ledger/step_file.hpp"

namespace jamlab::ledger {

namespace stdfs = std::filesystem;

namespace {
constexpr const char* kConfigFile = "config.json";
constexpr const char* kStateFile = "state.h5";
constexpr const char* kRunFile = "run.json";
constexpr const char* kBuildFile = "build.txt";
/// The ledger id written into checkpoint step files: they belong to no ledger yet.
constexpr const char* kCheckpointId = "preparation-checkpoint";

stdfs::path normalised(const stdfs::path& dir) {
  const stdfs::path d = stdfs::absolute(dir).lexically_normal();
  return d.filename().empty() ? d.parent_path() : d;
}

void write_text_synced(const stdfs::path& p, const std::string& text) {
  {
    std::ofstream f(p, std::ios::binary | std::ios::trunc);
    f << text;
    f.flush();
    if (!f) throw Error(ErrorKind::Io, "cannot write " + p.string());
  }
  fs::fsync_file(p);
}

std::string this_build() { return checkpoint_build_line(); }

bool ledger_exists(const stdfs::path& d) {
  std::error_code ec;
  return stdfs::exists(d, ec) && !(stdfs::is_directory(d, ec) && stdfs::is_empty(d, ec));
}

std::string read_text(const stdfs::path& p) {
  std::ifstream f(p, std::ios::binary);
  if (!f) throw Error(ErrorKind::Damaged, "preparation checkpoint " + p.string() + " cannot be read");
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}
}  // namespace

std::string checkpoint_build_line() { return Provenance::code_revision() + "; " + Provenance::build_fingerprint(); }

stdfs::path preparation_folder(const stdfs::path& dir) {
  const stdfs::path d = normalised(dir);
  return d.parent_path() / (d.filename().string() + ".preparing");
}

bool preparation_exists(const stdfs::path& dir) {
  std::error_code ec;
  return stdfs::is_directory(preparation_folder(dir), ec);
}

PreparationJournal::PreparationJournal(PreparationJournal&&) noexcept = default;
PreparationJournal& PreparationJournal::operator=(PreparationJournal&&) noexcept = default;
PreparationJournal::~PreparationJournal() = default;

PreparationJournal PreparationJournal::begin(const stdfs::path& dir, const std::string& config_json,
                                             const std::string& run_json) {
  PreparationJournal j;
  j.dir_ = normalised(dir);
  j.folder_ = preparation_folder(dir);
  if (preparation_exists(dir))
    throw Error(ErrorKind::Usage, "an interrupted preparation of " + j.dir_.string() + " is in " + j.folder_.string() +
                                      "; `jamlab resume " + j.dir_.string() + "` continues it (or delete that folder)");
  detail::remove_stale_build_folders(j.folder_.parent_path(), j.folder_.filename().string());
  j.config_ = detail::canonical_json(config_json);
  j.run_ = run_json;
  return j;
}

PreparationJournal PreparationJournal::resume(const stdfs::path& dir) {
  h5::init();
  PreparationJournal j;
  j.dir_ = normalised(dir);
  j.folder_ = preparation_folder(dir);
  if (!preparation_exists(dir))
    throw Error(ErrorKind::NotALedger, "no preparation checkpoint of " + j.dir_.string() + " (" + j.folder_.string() +
                                           " does not exist)");
  j.lock_ = WriterLock::acquire(j.folder_);
  // A run that committed step 0 and is removing the folder right now.
  if (ledger_exists(j.dir_))
    throw Error(ErrorKind::Usage, "the preparation of " + j.dir_.string() + " has finished: the ledger exists now");
  j.config_ = read_text(j.folder_ / kConfigFile);
  std::error_code ec;
  if (stdfs::exists(j.folder_ / kRunFile, ec)) j.run_ = read_text(j.folder_ / kRunFile);
  if (stdfs::exists(j.folder_ / kBuildFile, ec)) j.build_ = read_text(j.folder_ / kBuildFile);
  const stdfs::path state = j.folder_ / kStateFile;
  detail::StepData d = detail::read_step_file(state, state.string());
  if (d.identity.ledger_id != kCheckpointId)
    throw Error(ErrorKind::Damaged, state.string() + " is not a preparation checkpoint (ledger_id '" +
                                        d.identity.ledger_id + "')");
  PreparationPoint p;
  p.state = std::move(d.state);
  p.wall_time = d.record.wall_time;
  p.narrow_phase = std::move(d.observables.narrow_phase);
  p.sedimented = d.record.certificate.passed || d.record.certificate.hit_step_limit;
  if (p.sedimented) p.certificate = d.record.certificate;
  j.restart_ = std::move(p);
  return j;
}

void PreparationJournal::save(const PreparationPoint& p) {
  h5::init();
  detail::validate_checkpoint(p.state);
  StepRecord rec;
  rec.step = 0;
  rec.removed_id = -1;
  rec.removed_z = -1;
  rec.relaxation_steps = p.state.step;
  rec.simulated_time = p.state.time;
  rec.wall_time = p.wall_time;
  if (p.sedimented) rec.certificate = p.certificate;
  GrainObservables obs;
  obs.narrow_phase = p.narrow_phase;
  const Provenance prov = Provenance::current(0);
  detail::StepMeta meta;
  meta.ledger_id = kCheckpointId;
  meta.author = prov.user;
  meta.creator_version = prov.jamlab_version + " (" + prov.git_describe + ")";
  std::error_code ec;
  if (!lock_.held()) {
    // First save: build the folder beside it and rename it into place, so a
    // folder that exists always holds a config and a complete state.
    const stdfs::path build = folder_.parent_path() / (folder_.filename().string() + ".tmp-" + std::to_string(::getpid()));
    stdfs::remove_all(build, ec);
    if (!stdfs::create_directory(build, ec))
      throw Error(ErrorKind::Io, "cannot create folder " + build.string() + ": " + ec.message());
    // The lock is an flock on the file's inode: taken here, it stays held
    // through the rename, so no other process can take the folder over.
    WriterLock lock = WriterLock::acquire(build);
    write_text_synced(build / kConfigFile, config_);
    write_text_synced(build / kRunFile, run_);
    write_text_synced(build / kBuildFile, this_build());
    detail::write_step_file(build / kStateFile, p.state, rec, obs, meta);
    fs::fsync_dir(build);
    fs::rename(build, folder_);
    fs::fsync_dir(folder_.parent_path());
    lock_ = std::move(lock);
    build_ = this_build();
    return;
  }
  const stdfs::path tmp = folder_ / (std::string(kStateFile) + ".tmp");
  stdfs::remove(tmp, ec);
  detail::write_step_file(tmp, p.state, rec, obs, meta);
  if (build_ != this_build()) {
    // A resumed preparation continued by another build: the checkpoint now says so.
    const stdfs::path b = folder_ / (std::string(kBuildFile) + ".tmp");
    write_text_synced(b, this_build());
    fs::rename(b, folder_ / kBuildFile);
    build_ = this_build();
  }
  fs::rename(tmp, folder_ / kStateFile);
  fs::fsync_dir(folder_);
}

std::string PreparationJournal::discard() {
  if (folder_.empty()) return "";
  // Remove while still holding the lock (a resume that slips in between
  // would find the ledger and stop, but need not get that far).
  std::error_code ec;
  stdfs::remove_all(folder_, ec);
  lock_.release();
  if (ec) return "cannot remove " + folder_.string() + ": " + ec.message();
  fs::fsync_dir(folder_.parent_path());
  return "";
}

}  // namespace jamlab::ledger
