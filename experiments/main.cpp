// The jamlab command line. Exit codes: 0 ok, 1 run failed, 2 bad input
// (see experiments/cli_support.hpp and README.md). The verbs are in
// experiments/cli/, one file per group.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <string>

#include "experiments/cli/verbs.hpp"
#include "experiments/cli_support.hpp"
#include "experiments/omp_wait.hpp"

int main(int argc, char** argv) {
  // Before anything else: may re-execute this program with GOMP_SPINCOUNT set.
  jamlab::experiments::apply_default_spin(argv);
  namespace cli = jamlab::experiments::cli;
  CLI::App app{"jamlab: mechanically stable random packings of frictional grains (DEM).\n"
               "Exit codes: 0 ok, 1 run failed, 2 bad input."};
  app.require_subcommand(1);
  app.fallthrough();  // --threads and --quiet also after the verb
  cli::Globals g;
  app.add_option("--threads", g.threads, "OpenMP threads (0: default); never changes a result bit")
      ->check(cli::integer_in(0, cli::kMaxThreads));
  app.add_flag("--quiet,-q", g.quiet, "no progress output");

  // Registration order is the order `jamlab --help` lists the verbs in.
  cli::Action chosen;
  cli::add_campaign_verbs(app, g, chosen);
  cli::add_check_verbs(app, g, chosen);
  cli::add_relax_verb(app, g, chosen);
  cli::add_config_verb(app, chosen);
  cli::add_output_verbs(app, g, chosen);
  cli::add_sediment_verb(app, g, chosen);
  cli::add_sweep_verbs(app, g, chosen);

  // CLI11 lists only a verb's own options under `jamlab VERB --help`; say
  // there that the global ones may follow the verb too.
  for (CLI::App* verb : app.get_subcommands([](CLI::App*) { return true; }))
    verb->footer("Global options, also accepted after the verb: --threads N (OpenMP threads; never changes a "
                 "result bit), -q/--quiet (no progress output). Exit codes: 0 ok, 1 run failed, 2 bad input.");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    // One line, as for every other bad input (CLI11's own exit() adds a second).
    std::string what = e.what();
    for (char& ch : what)
      if (ch == '\n') ch = ' ';
    std::fprintf(stderr, "jamlab: %s (see `jamlab%s --help`)\n", what.c_str(), [&] {
      for (CLI::App* verb : app.get_subcommands()) return " " + verb->get_name();
      return std::string();
    }().c_str());
    return cli::kBadInput;
  }
  spdlog::set_pattern("[%H:%M:%S] %v");
  cli::install_signal_handlers();
  return chosen ? cli::run_guarded(chosen) : cli::kOk;
}
