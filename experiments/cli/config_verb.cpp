// config: configuration help.
#include <iostream>
#include <memory>

#include "experiments/cli/verbs.hpp"
#include "experiments/cli_support.hpp"
#include "experiments/config.hpp"

namespace jamlab::experiments::cli {

void add_config_verb(CLI::App& app, Action& chosen) {
  auto defaults = std::make_shared<bool>(false);
  auto* config = app.add_subcommand("config", "configuration help");
  config->add_flag("--defaults", *defaults, "print the full default config with comments")->required();
  config->callback([defaults, &chosen] {
    chosen = [] {
      std::cout << defaults_documented();
      return static_cast<int>(kOk);
    };
  });
}

}  // namespace jamlab::experiments::cli
