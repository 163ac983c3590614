#pragma once
/// \file preparation.hpp
/// Checkpoints of a preparation in progress, so that a long sedimentation
/// (hours for the paper's ellipsoids) survives a crash, a kill or the end of
/// a batch job. They live beside the ledger-to-be, in the folder
/// `<ledger>.preparing/`: `config.json` (the resolved config the ledger will
/// store), `run.json` (run control that is not part of it, and the build that
/// started the preparation) and `state.h5` (a sealed step file holding the exact-restart state,
/// the steps and wall time so far and the narrow-phase counts so far).
/// Layout and rules: docs/ledger-format.md, "Preparation checkpoints".
///
/// Every save replaces `state.h5` atomically (write, fsync, rename), so the
/// folder always holds the last complete checkpoint. A restart from it is
/// bit-for-bit the uninterrupted preparation (determinism contract, rule 5).
#include <filesystem>
#include <optional>
#include <string>

#include "core/checkpoint.hpp"
#include "ledger/lock.hpp"
#include "ledger/record.hpp"

namespace jamlab::ledger {

/// The last saved point of a preparation.
struct PreparationPoint {
  core::Checkpoint state;     ///< exact-restart state (its `step` is the steps taken so far)
  double wall_time = 0;       ///< wall seconds spent on the preparation so far, over all runs [s]
  NarrowPhaseSummary narrow_phase; ///< narrow-phase counts so far (non-spherical grains only)
  /// The sedimentation has ended (the point is its last state, saved when the
  /// relaxation in the campaign's medium that follows it was interrupted): a
  /// resume goes straight to that relaxation. Stored as the point's record
  /// certificate, passed or at its step limit; a point taken during the
  /// sedimentation has neither.
  bool sedimented = false;
  Certificate certificate;  ///< the sedimentation's last certificate (when `sedimented`)
};

/// This build in one line (`Provenance::code_revision()`; `build_fingerprint()`),
/// as a checkpoint records it.
std::string checkpoint_build_line();

/// The folder of the checkpoints of ledger `dir`'s preparation: `<dir>.preparing`.
std::filesystem::path preparation_folder(const std::filesystem::path& dir);

/// True when `dir` has a preparation checkpoint folder.
bool preparation_exists(const std::filesystem::path& dir);

/// Writer of the checkpoints of one preparation; holds the folder's lock from
/// its first save (or from `resume`) until destruction. Move-only.
class PreparationJournal {
 public:
  /// A journal for a new preparation of ledger `dir` with the resolved config
  /// `config_json`; nothing is written until the first save. Throws
  /// Error(Usage) if a checkpoint folder for `dir` already exists.
  /// `run_json` (any JSON text) is kept beside it for the resuming run.
  static PreparationJournal begin(const std::filesystem::path& dir, const std::string& config_json,
                                  const std::string& run_json = "{}");
  /// Take over the checkpoint folder of `dir` to continue its preparation.
  /// Throws Error(NotALedger) if there is none, Error(Locked) if a live
  /// process holds it, Error(Usage) if the ledger `dir` exists by now (its
  /// step 0 was committed), Error(Damaged) if its files do not read back.
  static PreparationJournal resume(const std::filesystem::path& dir);

  PreparationJournal(PreparationJournal&&) noexcept;
  PreparationJournal& operator=(PreparationJournal&&) noexcept;
  ~PreparationJournal();

  /// The resolved config of the preparation (canonical JSON).
  const std::string& config() const { return config_; }
  /// The run-control JSON given to `begin` ("{}" when absent).
  const std::string& run_info() const { return run_; }
  /// The build that wrote the last checkpoint (`Provenance::code_revision()`
  /// and `build_fingerprint()`, one line); empty for a journal from `begin`.
  const std::string& checkpoint_build() const { return build_; }
  /// The point `resume` found (empty for a journal from `begin`).
  const std::optional<PreparationPoint>& restart() const { return restart_; }
  /// Save a point (creating the folder on the first save). Throws Error(Io).
  void save(const PreparationPoint& p);
  /// Remove the folder: call once the ledger with step 0 exists. Returns ""
  /// or why it could not (the ledger is complete either way; a later
  /// `resume` removes a leftover folder).
  std::string discard();
  /// When a stale lock was taken over, the note saying so; else "".
  const std::string& takeover_note() const { return lock_.takeover_note(); }

 private:
  PreparationJournal() = default;
  std::filesystem::path dir_;     ///< the ledger-to-be
  std::filesystem::path folder_;  ///< `<dir>.preparing`
  std::string config_;
  std::string run_ = "{}";
  std::string build_;
  std::optional<PreparationPoint> restart_;
  WriterLock lock_;
};

}  // namespace jamlab::ledger
