// Helpers shared by the verb groups, and the one mapping of failures onto exit codes.
#include <spdlog/spdlog.h>

#include <cstdio>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include "core/engine.hpp"
#include "experiments/cli/verbs.hpp"
#include "experiments/cli_support.hpp"

namespace jamlab::experiments::cli {

namespace fs = std::filesystem;

ledger::Ledger open_intact(const std::string& dir) {
  ledger::Ledger led = ledger::Ledger::open(dir, ledger::Mode::Read);
  if (led.config().empty()) {
    std::string why = "ledger.h5 is unreadable";
    for (const auto& n : led.notes())
      if (n.find("ledger.h5") != std::string::npos) {
        why = n;
        break;
      }
    throw ledger::Error(ledger::ErrorKind::Damaged, "ledger " + dir + " is damaged: " + why);
  }
  return led;
}

ledger::Ledger open_at_step(const std::string& dir, std::int64_t k) {
  ledger::Ledger led = open_intact(dir);
  if (k < 0 || k >= led.steps())
    throw Failure{kBadInput, "--step " + std::to_string(k) + ": " + dir + " holds steps 0.." +
                                 std::to_string(led.steps() - 1)};
  return led;
}

Config config_of(const ledger::Ledger& led, int threads) {
  Config c = parse_stored_config(led.config());
  if (threads > 0) c.threads = threads;
  return c;
}

Config config_with(const ledger::Ledger& led, const std::vector<std::string>& sets, int threads) {
  if (sets.empty()) return config_of(led, threads);
  std::string text = led.config();
  for (const auto& a : sets) text = apply_override(text, a);
  Config c = parse_stored_config(text);
  if (threads > 0) c.threads = threads;
  return c;
}

void warn_dt_fraction_ignored(const Config& stored, const Config& c) {
  if (c.integration.dt_fraction != stored.integration.dt_fraction && !(c.integration.dt > 0.0))
    spdlog::warn("integration.dt_fraction does not change the time step of a stored packing (its dt travels with "
                 "the checkpoint); set integration.dt [s] to change it");
}

void check_out_folder(const std::string& out) {
  const fs::path parent = fs::absolute(fs::path(out)).parent_path();
  if (!fs::is_directory(parent))
    throw Failure{kBadInput, "cannot write " + out + ": folder " + parent.string() + " does not exist"};
}

std::pair<std::int64_t, std::int64_t> parse_range(const std::string& s, std::int64_t steps, const std::string& option,
                                                  std::int64_t first) {
  if (s == "all") return {first, steps - 1};
  try {
    const auto dash = s.find('-');
    std::size_t used = 0;
    if (dash == std::string::npos) {
      const long long k = std::stoll(s, &used);
      if (used != s.size()) throw std::invalid_argument(s);
      return {k, k};
    }
    const long long a = std::stoll(s.substr(0, dash), &used);
    if (used != dash) throw std::invalid_argument(s);
    const std::string rest = s.substr(dash + 1);
    const long long b = std::stoll(rest, &used);
    if (used != rest.size()) throw std::invalid_argument(s);
    return {a, b};
  } catch (const std::exception&) {
    throw Failure{kBadInput, option + ": expected all, K or K-L, got \"" + s + "\""};
  }
}

CLI::Validator any_step() {
  return integer_in(std::numeric_limits<std::int64_t>::min(), std::numeric_limits<std::int64_t>::max());
}

int run_guarded(const Action& action) {
  try {
    return action();
  } catch (const Failure& f) {
    std::fprintf(stderr, "jamlab: %s\n", f.message.c_str());
    return f.code;
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "jamlab: %s\n", e.what());
    return kBadInput;
  } catch (const ledger::Error& e) {
    const auto k = e.kind();
    if (k == ledger::ErrorKind::Damaged) {
      // A damaged ledger is bad input (exit 2) for every verb but verify,
      // which reports damage with exit 1: one line naming the file, and where
      // to look further.
      std::string what = e.what();
      for (auto at = what.find("verify()"); at != std::string::npos; at = what.find("verify()"))
        what.replace(at, 8, "`jamlab verify`");
      if (what.find("is damaged") == std::string::npos) what = "damaged ledger: " + what;
      if (what.find("verify") == std::string::npos) what += " (`jamlab verify` lists every problem)";
      std::fprintf(stderr, "jamlab: %s\n", what.c_str());
      return kBadInput;
    }
    std::fprintf(stderr, "jamlab: %s\n", e.what());
    return (k == ledger::ErrorKind::NotALedger || k == ledger::ErrorKind::FormatVersion ||
            k == ledger::ErrorKind::Locked || k == ledger::ErrorKind::Usage || k == ledger::ErrorKind::BuildMismatch)
               ? kBadInput
               : kRunFailed;
  } catch (const core::Error& e) {
    std::fprintf(stderr, "jamlab: %s\n", e.what());
    return (e.kind() == core::ErrorKind::InvalidScene || e.kind() == core::ErrorKind::TimeStepTooLarge) ? kBadInput
                                                                                                          : kRunFailed;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "jamlab: %s\n", e.what());
    return kRunFailed;
  }
}

}  // namespace jamlab::experiments::cli
