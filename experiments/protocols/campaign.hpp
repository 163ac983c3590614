#pragma once
/// \file campaign.hpp
/// The paper's protocols as ledger transactions: preparation (step 0) and
/// removal steps (choose a grain with the counter-based RNG, remove it, relax,
/// measure), and the campaign loop that commits each step.
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "core/engine.hpp"
#include "analysis/step_measures.hpp"
#include "experiments/config.hpp"
#include "experiments/setup.hpp"
#include "experiments/protocols/relaxation.hpp"
#include "ledger/ledger.hpp"
#include "ledger/preparation.hpp"

namespace jamlab::experiments {

/// Progress of a running protocol, for the terminal or the log.
struct Progress {
  std::string phase;               ///< "preparation" or "removal"
  std::int64_t step = 0;           ///< ledger step being produced
  std::int64_t total = 0;          ///< last step of the campaign
  double time = 0;                 ///< simulated time in this relaxation [s]
  double kinetic_ratio = 0;        ///< current certificate values
  double unbalanced_force = 0;
  double phi = -1;                 ///< last committed φ (-1: none yet)
};

/// The progress report of a settling engine with its latest certificate.
Progress preparation_progress(const core::Engine& e, const core::StabilityCertificate& cert);

/// Callback for progress reports (may be empty).
using ProgressFn = std::function<void(const Progress&)>;

/// One produced step, ready to commit.
struct StepResult {
  ledger::StepRecord record;        ///< record (the ledger fills hashes and build fields)
  ledger::GrainObservables observables; ///< per-grain contact numbers and displacements
  bool interrupted = false;         ///< abandoned by a stop request: do not commit
  /// Step 0 only: the relaxation in the campaign's medium that ended the
  /// preparation (steps -1: none ran, campaign.medium_relaxation = 0).
  struct MediumSwitch {
    std::int64_t steps = -1;        ///< steps it took
    double time = 0;                ///< simulated time [s]
    double phi_before = 0;          ///< bulk φ at its start (the preparation's last state)
    bool hit_limit = false;         ///< ran to campaign.medium_relaxation without passing
  } medium_switch;
};

/// The resolved config as stored in a ledger: canonical JSON without the
/// thread count and preparation.checkpoint_every (they change no bit of the
/// result; threads are provenance).
std::string ledger_config_json(const Config& c);

/// analysis::measure_state of the engine's state with the setup's options
/// (against `parent` when given): what the campaign records.
analysis::StepMeasures measure(const core::Engine& e, const Setup& s, const analysis::Parent* parent = nullptr);

/// The rest window of a removal's relaxation: the config's tolerances
/// (`stability.window`), its length in steps of `dt` (0 when the config's
/// window time is 0), and the bulk φ measured in the region that the window's
/// first state fixes, so that grains moving, not the region, change it.
RestWindow rest_window(const Setup& s, double dt);

/// Checkpoints of a preparation in progress (ledger/preparation.hpp).
struct PreparationCheckpoints {
  /// Continue from this point instead of inserting afresh (null: fresh).
  const ledger::PreparationPoint* restart = nullptr;
  /// Wall seconds between saves, taken at certificate checks (0: never).
  double every = 0;
  /// Save on an interruption (SIGINT/SIGTERM) too, when `every` > 0.
  bool on_interrupt = true;
  /// Writes one point (empty: no saves).
  std::function<void(const ledger::PreparationPoint&)> save;
};

/// Preparation: seeded insertion and sedimentation with the preparation
/// medium, then (campaign.medium_relaxation > 0) a relaxation in the
/// campaign's medium ended like a removal's. Returns an engine in the
/// *campaign* scene holding the step-0 state, and fills `result` with step 0's
/// record: its certificate is the last relaxation's, `hit_step_limit` set when
/// either ran to its limit. With `checkpoints`, saves points of the
/// sedimentation as it goes and may start from one; the result is bit-for-bit
/// that of an uninterrupted preparation (an interruption during the medium
/// relaxation resumes from the last point). `result.record.simulated_time`
/// and `relaxation_steps` count both relaxations, `wall_time` all the runs.
std::unique_ptr<core::Engine> prepare(const Setup& s, StepResult& result, const std::atomic<bool>* stop,
                                      const ProgressFn& progress, const PreparationCheckpoints* checkpoints = nullptr);

/// Removal step k (k >= 1) on an engine holding the state of step k - 1:
/// choose, remove, relax, measure. Throws core::Error or std::runtime_error
/// ("no grain matches the selection rule").
StepResult removal_step(core::Engine& e, const Setup& s, std::int64_t k, const std::atomic<bool>* stop,
                        const ProgressFn& progress, const FrameHook* frames = nullptr);

/// Which grain (storage index) step k removes, by the config's rule.
std::size_t choose_grain(const core::Engine& e, const Setup& s, std::int64_t k, const std::vector<std::int32_t>& z);

/// Outcome of running a campaign loop.
enum class CampaignStatus { Complete, Interrupted };

/// Called after each commit with the record as stored (may be empty).
using CommittedFn = std::function<void(const ledger::StepRecord&)>;

/// Commit removal steps ledger.steps() .. c.campaign.removals into `led`,
/// starting from `e` holding the state of the last committed step.
CampaignStatus run_campaign(ledger::Ledger& led, core::Engine& e, const Setup& s, const std::atomic<bool>* stop,
                            const ProgressFn& progress, const CommittedFn& committed = {});

/// An engine in the campaign scene restored from a committed step.
std::unique_ptr<core::Engine> restore(const ledger::Ledger& led, std::int64_t k, const Setup& s);

}  // namespace jamlab::experiments
