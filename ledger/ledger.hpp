#pragma once
/// \file ledger.hpp
/// The reproducibility ledger: a folder NAME.ledger/ holding one sealed,
/// immutable HDF5 file per committed step, a derived index, and provenance.
///
///     auto led = ledger::Ledger::create("run.ledger", config_json,
///                                       ledger::Provenance::current(), engine.checkpoint(), rec0);
///     ... relax ...
///     led.append(engine.checkpoint(), rec);          // atomic commit
///     auto again = ledger::Ledger::open("run.ledger", ledger::Mode::Write); // recovers after a crash
///
/// A Ledger object is not thread-safe; use one per thread. Readers need no
/// lock and may run while a writer appends. The file layout, the commit
/// protocol and the crash-safety argument are in docs/ledger-format.md.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/checkpoint.hpp"
#include "ledger/error.hpp"
#include "ledger/provenance.hpp"
#include "ledger/record.hpp"
#include "ledger/state_hash.hpp"


namespace jamlab::ledger {

/// How a ledger is opened.
enum class Mode {
  Read,   ///< no lock; nothing on disk is changed (a stale index is rebuilt in memory only)
  Write,  ///< takes the writer lock; recovers: deletes *.tmp leftovers, rebuilds the index
};

/// One ledger of a lineage chain (Ledger::lineage()).
struct LineageEntry {
  std::string ledger_id;          ///< ledger id ("" when the ledger could not be opened)
  std::filesystem::path path;     ///< folder (as recorded by the child when not found)
  std::int64_t steps = 0;         ///< committed steps (0 when not found)
  std::int64_t branched_at = -1;  ///< step of this ledger that the previous entry was branched from (-1 for the first)
  Hash128 branched_hash;          ///< the step hash the previous entry recorded for that step
  bool found = true;              ///< the ledger was found at `path` with the recorded id
  std::string problem;            ///< "" or why the chain stops or disagrees here
};

/// What replaying step k starts from (Ledger::replay_start).
struct ReplayStart {
  std::int64_t step = 0;            ///< the step to replay
  core::Checkpoint parent_state;    ///< state of step k - 1: restore it with core::Engine(scene, parent_state)
  StepRecord parent_record;         ///< record of step k - 1
  StepRecord expected;              ///< record of step k: what the replay must reproduce
  bool same_build = true;           ///< step k was recorded by this build (revision and fingerprint)
  std::string build_note;           ///< when !same_build: which build recorded it, one line
};

/// A ledger opened for reading or writing. Move-only; the destructor releases the lock.
/// A step file and what it holds, for formats that reference its datasets
/// (ledger-format.md: each per-grain array is particles/grains/NAME/value,
/// one frame of `grains` rows).
struct StepLayout {
  std::filesystem::path file;       ///< the step file
  std::int64_t grains = 0;          ///< rows of every per-grain array
  double time = 0;                  ///< simulated time of the state [s]
  bool has_contact_number = false;  ///< particles/grains/contact_number is stored
  bool has_displacement = false;    ///< particles/grains/displacement is stored
};

class Ledger {
 public:
  /// Create a new ledger folder `dir` (it must not exist, or be an empty
  /// folder) holding step 0 = `step0` with `record`. Atomic: the folder is
  /// built as a sibling `DIR.tmp-PID` and renamed into place, so after a crash
  /// `dir` either does not exist or holds a committed step 0. `config_json`
  /// must be valid JSON; it is stored canonicalised (sorted keys, no spaces).
  /// The returned ledger is open for writing.
  static Ledger create(const std::filesystem::path& dir, const std::string& config_json, Provenance provenance,
                       const core::Checkpoint& step0, StepRecord record, const GrainObservables& observables = {},
                       const Box& box = {});

  /// Open an existing ledger. Throws Error(NotALedger) for anything that is
  /// not a jamlab ledger, Error(FormatVersion) for a newer format, and in
  /// Write mode Error(Locked) when another writer holds it and Error(Damaged)
  /// when a committed step is damaged (Read mode opens damaged ledgers, so
  /// verify() can report them).
  static Ledger open(const std::filesystem::path& dir, Mode mode = Mode::Read);

  /// Move (the lock moves with the object).
  Ledger(Ledger&&) noexcept;
  /// Move-assign (releases this object's lock first).
  Ledger& operator=(Ledger&&) noexcept;
  /// Releases the writer lock, if held.
  ~Ledger();

  /// Commit the next step (k = steps()): writes steps/k.h5 atomically, then
  /// the index. Fills the record's derived fields (see StepRecord) and
  /// returns the record as stored. Needs Write mode.
  const StepRecord& append(const core::Checkpoint& state, StepRecord record, const GrainObservables& observables = {});

  /// Number of committed steps (steps 0 .. steps()-1).
  std::int64_t steps() const;
  /// The state of step k, checked against its seal and its recorded state hash.
  core::Checkpoint read_state(std::int64_t k) const;
  /// The full record of step k, from its step file.
  StepRecord read_record(std::int64_t k) const;
  /// The fixed-size fields of step k's record, from memory (strings empty);
  /// the reference is valid until the next append().
  const StepRecord& summary(std::int64_t k) const;
  /// Per-grain observables stored with step k (empty vectors when none).
  GrainObservables read_observables(std::int64_t k) const;

  /// Everything needed to replay step k (k >= 1) from its parent state.
  /// Throws Error(BuildMismatch) when step k was recorded by another build,
  /// unless `force` (bits may then differ).
  ReplayStart replay_start(std::int64_t k, bool force = false) const;
  /// Compare a replayed state with step k: "" when bitwise equal, else the
  /// first differing field and grain (ledger::first_difference).
  std::string check_replay(std::int64_t k, const core::Checkpoint& replayed) const;

  /// Check everything: each step file's seal, readability, root attributes,
  /// recorded vs recomputed state hash and step hash, the hash chain, the
  /// index against the step files, ledger.h5. Never throws for damage;
  /// returns one Problem per finding (empty: clean).
  std::vector<Problem> verify() const;

  /// The cheap check a writer runs on open, for step k alone: the file is
  /// there and carries its seal and its committed size (no body hash; verify()
  /// does the full check). "" when it holds, else one line naming the file and
  /// field. Never throws for damage.
  std::string step_file_problem(std::int64_t k) const;

  /// Rewrite index.h5 from the step files alone: every step's record is
  /// re-read from its file (nothing is taken from the old index) and the
  /// index is written atomically, as open() in Write mode does when the index
  /// is behind or unreadable. What `jamlab verify --repair` runs. Needs Write
  /// mode (the lock); throws Error(Damaged) when a step file cannot be read.
  /// Returns the number of steps indexed.
  std::int64_t rebuild_index();

  /// This ledger, then its parent, grandparent, ... back to the root.
  std::vector<LineageEntry> lineage() const;

  /// Where step k's arrays lie, for export formats that point into the step
  /// file instead of copying it (XDMF). Reads the record only, after the
  /// file's seal check.
  StepLayout step_layout(std::int64_t k) const;

  /// The ledger folder.
  const std::filesystem::path& dir() const;
  /// The mode it was opened in.
  Mode mode() const;
  /// Resolved config, canonical JSON.
  const std::string& config() const;
  /// Provenance from ledger.h5.
  const Provenance& provenance() const;
  /// The box given at creation.
  const Box& box() const;
  /// What open() repaired or noticed (stale lock taken over, index rebuilt, leftovers deleted).
  const std::vector<std::string>& notes() const;
  /// Release the lock and forget the ledger (the object is then empty).
  void close();

  /// Internal state (pimpl keeps HDF5 and POSIX types out of this header).
  struct Impl;

 private:
  explicit Ledger(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// Create `dst` as a new ledger whose step 0 is a copy of step k of the
/// ledger at `src` (the branch is self-contained), with a new config and,
/// when `rng` is given, a new RNG key. Its provenance records the parent
/// ledger id, path, step, step hash and state hash; its step 0's parent hash
/// is the source step's step hash. Returns the new ledger open for writing.
Ledger branch(const std::filesystem::path& src, std::int64_t k, const std::filesystem::path& dst,
              const std::string& config_json, Provenance provenance, const RngKey* rng = nullptr);

/// Human-readable lineage, one line per ledger ("inspect").
std::string format_lineage(const std::vector<LineageEntry>& chain);

}  // namespace jamlab::ledger
