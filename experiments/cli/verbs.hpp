#pragma once
/// \file verbs.hpp
/// The jamlab verbs, registered in groups on one CLI11 app. Each group adds
/// its subcommands with their own option storage and, when parsed, sets the
/// one action main() runs; failures travel as exceptions to main()'s single
/// mapping onto exit codes (cli_support.hpp).
#include <CLI/CLI.hpp>

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "experiments/config.hpp"
#include "ledger/ledger.hpp"

namespace jamlab::experiments::cli {

/// A failure with its exit code, thrown by verbs and caught once in main().
struct Failure {
  int code;             ///< exit code (cli::Exit)
  std::string message;  ///< one line, printed after "jamlab: "
};

/// The options every verb takes, before or after the verb.
struct Globals {
  int threads = 0;     ///< --threads (0: the default)
  bool quiet = false;  ///< --quiet
};

/// What main() runs after a successful parse: the chosen verb, bound to its options.
using Action = std::function<int()>;

/// run, resume, branch: campaigns that write ledgers.
void add_campaign_verbs(CLI::App& app, const Globals& g, Action& chosen);
/// replay, verify, inspect: reading and checking ledgers.
void add_check_verbs(CLI::App& app, const Globals& g, Action& chosen);
/// config: configuration help.
void add_config_verb(CLI::App& app, Action& chosen);
/// analyse, report, render, export: measures, figures and files from ledgers.
void add_output_verbs(CLI::App& app, const Globals& g, Action& chosen);
/// sediment: the stand-alone sedimentation into a cylinder.
void add_sediment_verb(CLI::App& app, const Globals& g, Action& chosen);

/// relax: a control relaxation of a stored packing, no removal (relax_verb.cpp).
void add_relax_verb(CLI::App& app, const Globals& g, Action& chosen);

/// sweep plan|task|run|status|slurm: sweeps of many campaigns (experiments/sweep/).
void add_sweep_verbs(CLI::App& app, const Globals& g, Action& chosen);
/// `jamlab run` of a sweep task's planned config (its resolved JSON) into a
/// new ledger at `dir`, for `sweep task`. The config is read as a ledger's
/// stored config is (parse_stored_config): a key added to jamlab after the
/// plan takes the value that reproduces the code that planned it, as it
/// does for the plan's tasks that had started and resume.
int run_planned_task(const std::string& planned_config, const std::string& dir, int threads, bool quiet);
/// `jamlab resume DIR`, for `sweep task`.
int resume_ledger(const std::string& dir, int threads, bool quiet);

/// Run `action`, mapping every failure it throws onto an exit code and one
/// line on stderr.
int run_guarded(const Action& action);

// Shared by the verb groups.

/// Open a ledger for reading, refusing one whose ledger.h5 (config and
/// provenance) cannot be read: Read mode opens such a ledger so that `verify`
/// can report it, but no other verb can work without its config.
ledger::Ledger open_intact(const std::string& dir);
/// Open a ledger for reading and check that step k is in it (exit 2 otherwise).
ledger::Ledger open_at_step(const std::string& dir, std::int64_t k);
/// The stored config of `led`, with --threads applied when > 0.
Config config_of(const ledger::Ledger& led, int threads);
/// The stored config of `led` with each "key=JSON" of `sets` applied in
/// order (apply_override), then --threads when > 0: what `replay --set` and
/// `relax --set` run under.
Config config_with(const ledger::Ledger& led, const std::vector<std::string>& sets, int threads = 0);
/// Warn when `c` changes integration.dt_fraction of the stored `stored`
/// without an explicit integration.dt: a stored packing keeps its dt (it
/// travels with the checkpoint), so the key alone would be ignored silently.
void warn_dt_fraction_ignored(const Config& stored, const Config& c);
/// The folder a new output file goes into must exist (exit 2 otherwise).
void check_out_folder(const std::string& out);
/// Parse "all", "K" or "K-L" into an inclusive range of steps >= `first`
/// ("all" is first .. steps - 1); `option` names the option in the error.
std::pair<std::int64_t, std::int64_t> parse_range(const std::string& s, std::int64_t steps,
                                                  const std::string& option = "--replay", std::int64_t first = 1);
/// Validator of a --step option: any 64-bit integer; whether the ledger
/// holds that step is checked against it.
CLI::Validator any_step();

}  // namespace jamlab::experiments::cli
