// Config fuzzer (issue 4, "Configs and bad input"): mutated configs give
// exit code 2 with a one-line message, or a valid run; never a signal, never
// an exception of another type.
//
// Two fuzzers share the checks. The structured one mutates the JSON document
// (delete, rename, retype, nest, add keys, rescale numbers); the raw one
// mutates the text (truncation, stray characters, numbers beyond the double
// range). Every mutant is checked in-process (parse_config, resolve, and the
// preparation's set-up with the stop flag already raised: insertion and the
// engines, where core validates the scene, without the settling); a sample of
// them is also run through the jamlab binary, with a campaign small enough to
// finish in a fraction of a second.
#include <gtest/gtest.h>

#include <cstdlib>

#include <atomic>
#include <cctype>
#include <cmath>
#include <functional>
#include <iostream>
#include <map>
#include <typeinfo>

#include "cli_harness.hpp"
#include "experiments/protocols/campaign.hpp"
#include "experiments/config.hpp"

namespace {

using namespace jamlab;
using namespace jamlab::experiments::test;
using json = nlohmann::json;

/// The fuzzers' starting point: every key of the default config (so every
/// key can be mutated), with a campaign small enough to run in well under a
/// second: 20 grains, a 0.01 s preparation, one 5 ms relaxation.
json fuzz_base() {
  json c = json::parse(experiments::to_json(experiments::Config{}));
  c["grains"]["count"] = 20;
  c["container"]["radius"] = 0.02;
  c["preparation"]["max_time"] = 0.01;
  c["campaign"]["removals"] = 1;
  c["campaign"]["max_relax_time"] = 0.005;
  c["measure"]["bulk_margin_diameters"] = 1;
  return c;
}

/// What the in-process path made of a mutant.
enum class Verdict { Valid, ConfigError, CoreError, Unexpected };

struct Judged {
  Verdict verdict = Verdict::Unexpected;
  std::string message;     ///< the exception's message (or what went wrong)
  bool cheap = false;      ///< valid and small enough to run through the binary
  bool has_from = false;   ///< starts from a stored ledger (the binary then needs that ledger)
};

/// Parse and set up a mutant in-process, as `jamlab run` would before settling.
Judged judge(const std::string& text) {
  Judged j;
  try {
    const experiments::Config c = experiments::parse_config(text);
    const experiments::Setup setup = experiments::resolve(c);
    j.has_from = c.from.has_value();
    // The insertion lattice enumerates a whole layer of the container however
    // few grains there are (Robustness.WideContainer... documents
    // it), so the set-up is only run for layers of under ~1e5 sites and at
    // most 3000 grains: the fuzzer stays fast and within memory.
    const double per_side = c.container.kind == experiments::ContainerKind::Cylinder ? 2 * c.container.radius / (2 * c.grains.radius)
                                                            : std::max(c.container.size_x, c.container.size_y) /
                                                                  (2 * c.grains.radius);
    if (!j.has_from && c.grains.count <= 3000 && per_side < 300) {
      const std::atomic<bool> stop{true};  // raised: prepare() builds everything, then stops before settling
      experiments::StepResult r0;
      const auto engine = experiments::prepare(setup, r0, &stop, {});
      const double steps = (c.preparation.max_time + static_cast<double>(c.campaign.removals) *
                                                         c.campaign.max_relax_time) / engine->dt();
      j.cheap = c.grains.count <= 100 && c.campaign.removals <= 3 && steps < 10'000 &&
                c.preparation.check_interval / engine->dt() >= 1 && c.campaign.check_interval / engine->dt() >= 1;
    }
    j.verdict = Verdict::Valid;
  } catch (const experiments::ConfigError& e) {
    j.verdict = Verdict::ConfigError;
    j.message = e.what();
  } catch (const core::Error& e) {
    j.verdict = Verdict::CoreError;
    j.message = e.what();
  } catch (const std::exception& e) {
    j.message = std::string(typeid(e).name()) + ": " + e.what();
  } catch (...) {
    j.message = "a non-standard exception";
  }
  return j;
}

/// The first `n` characters of a mutant, for failure messages.
std::string head(const std::string& s, std::size_t n = 400) { return s.size() <= n ? s : s.substr(0, n) + "..."; }

/// Counters and the checks shared by both fuzzers.
struct Fuzzer {
  XorShift rng;
  TempDir tmp;
  int counts[4] = {0, 0, 0, 0};
  int binary_runs = 0, binary_valid = 0, unexpected = 0;
  std::map<std::string, int> escaped;  ///< unexpected exceptions by type and message (up to a quote)

  Fuzzer(std::uint64_t seed, const std::string& tag) : rng(seed), tmp(tag) {}

  /// In-process checks of one mutant; then, when `run_binary(verdict)`, the jamlab binary on it.
  void check(const std::string& text, int index, const std::function<bool(const Judged&)>& run_binary) {
    const Judged j = judge(text);
    ++counts[static_cast<int>(j.verdict)];
    if (j.verdict == Verdict::Unexpected) {
      // The first few in full; then only the count (summary()), so one bug
      // does not bury the log.
      ++escaped[j.message.substr(0, j.message.find('\''))];
      if (++unexpected <= 5) ADD_FAILURE() << "mutant " << index << ": escaped as " << j.message << "\n" << head(text);
      return;
    }
    if (j.verdict != Verdict::Valid) {
      EXPECT_FALSE(j.message.empty()) << "mutant " << index << ": empty message\n" << head(text);
      EXPECT_EQ(j.message.find('\n'), std::string::npos) << "mutant " << index << ": " << j.message;
    }
    if (!run_binary(j)) return;
    ++binary_runs;
    binary_valid += j.verdict == Verdict::Valid;
    const auto cfg = tmp / "mutant.json";
    const auto dir = tmp / "mutant.ledger";
    write_text(cfg, text);
    const ChildResult r = run_jamlab({"run", cfg.string(), "--ledger", dir.string(), "-q"}, tmp.path(), 60);
    EXPECT_FALSE(r.signaled) << "mutant " << index << ": " << r.describe() << "\n" << head(text);
    EXPECT_TRUE(r.exited && r.code >= 0 && r.code <= 2) << "mutant " << index << ": " << r.describe();
    if (r.exited && r.code == 2) {
      EXPECT_EQ(line_count(r.err), 1u) << "mutant " << index << ": " << r.describe();
      EXPECT_FALSE(fs::exists(dir)) << "mutant " << index << ": exit 2 left a ledger";
    }
    // The binary agrees with the in-process verdict: rejected configs are
    // bad input; accepted ones run (0, or 1 for a blow-up) unless they start
    // from a ledger that does not exist.
    if (j.verdict == Verdict::ConfigError) {
      EXPECT_EQ(r.code, 2) << "mutant " << index << " (" << j.message << "): " << r.describe();
    }
    if (j.verdict == Verdict::CoreError && r.code != 2) {
      EXPECT_EQ(r.code, 1) << "mutant " << index << " (" << j.message << "): " << r.describe();
    }
    if (j.verdict == Verdict::Valid && !j.has_from) {
      EXPECT_NE(r.code, 2) << "mutant " << index << ": accepted in-process, refused by jamlab: " << r.describe()
                           << "\n" << head(text);
    }
    std::error_code ec;
    fs::remove_all(dir, ec);
  }

  void summary(const char* what) const {
    std::cout << what << ": " << counts[0] << " valid, " << counts[1] << " ConfigError, " << counts[2]
              << " core::Error, " << counts[3] << " unexpected; " << binary_runs << " run through jamlab ("
              << binary_valid << " valid)\n";
    for (const auto& [what, n] : escaped) std::cout << "  escaped " << n << "x: " << what << "\n";
  }
};

// ---------------------------------------------------------------- structured

/// JSON pointers to every value in `doc` (the root excluded), depth-first.
void collect(const json& doc, const json::json_pointer& at, std::vector<json::json_pointer>& out) {
  if (doc.is_object()) {
    for (auto it = doc.begin(); it != doc.end(); ++it) {
      out.push_back(at / it.key());
      collect(it.value(), at / it.key(), out);
    }
  } else if (doc.is_array()) {
    for (std::size_t k = 0; k < doc.size(); ++k) {
      out.push_back(at / k);
      collect(doc[k], at / k, out);
    }
  }
}

/// A value of a random JSON type, biased to the awkward ones.
json random_value(XorShift& rng) {
  switch (rng.below(16)) {
    case 0: return "";
    case 1: return std::vector<std::string>{"abc", "1e3", "cylinder", "uniform", "true", "null"}[rng.below(6)];
    case 2: return -1;
    case 3: return -std::ldexp(1.0, -static_cast<int>(rng.below(40)));  // small negative
    case 4: return std::vector<double>{1e308, 1.7976931348623157e308, -1e308, 1e19, 9.3e18}[rng.below(5)];
    case 5: return std::vector<std::uint64_t>{9223372036854775807ull, 9223372036854775808ull,
                                              18446744073709551615ull}[rng.below(3)];
    case 6: return std::vector<double>{5e-324, 1e-300, 0.0, -0.0}[rng.below(4)];
    case 7: return nullptr;
    case 8: return json::array();
    case 9: return json::array({1, 2, 3});
    case 10: return json::object();
    case 11: return json{{"a", 1}};
    case 12: return rng.below(2) == 0;
    case 13: return static_cast<std::int64_t>(rng.below(1004)) - 3;  // small integers, 0 and negatives included
    case 14: return 0.5;
    default: return rng.unit() * 2;  // a fraction that may be in range
  }
}

/// A typo of `key`: swap, drop, double or replace a character, or change case.
std::string typo(XorShift& rng, std::string key) {
  if (key.empty()) return "x";
  const std::size_t i = rng.below(key.size());
  switch (rng.below(5)) {
    case 0:
      if (key.size() > 1) std::swap(key[i], key[(i + 1) % key.size()]);
      else key += "s";
      break;
    case 1: key.erase(i, 1); break;
    case 2: key.insert(i, 1, key[i]); break;
    case 3: key[i] = static_cast<char>('a' + rng.below(26)); break;
    default: key[i] = static_cast<char>(std::toupper(static_cast<unsigned char>(key[i]))); break;
  }
  return key == "" ? "_" : key;
}

/// Apply one random structural mutation to `doc`.
void mutate(XorShift& rng, json& doc) {
  std::vector<json::json_pointer> paths;
  collect(doc, json::json_pointer(), paths);
  if (paths.empty()) {
    doc = random_value(rng);
    return;
  }
  const json::json_pointer p = paths[rng.below(paths.size())];
  const json::json_pointer parent = p.parent_pointer();
  json& holder = doc[parent];
  switch (rng.below(8)) {
    case 0:  // delete a key (or an array element)
      if (holder.is_object()) holder.erase(p.back());
      else holder.erase(static_cast<std::size_t>(std::stoul(p.back())));
      break;
    case 1:  // rename a key: a typo
      if (holder.is_object()) {
        json v = holder[p.back()];
        holder.erase(p.back());
        holder[typo(rng, p.back())] = std::move(v);
      }
      break;
    case 2:
    case 3:  // replace the value with one of a random type
      doc[p] = random_value(rng);
      break;
    case 4: {  // deep nesting: the value wrapped in 10..3000 arrays or objects
      const std::size_t depth = 10 + rng.below(2990);
      const bool arrays = rng.below(2) == 0;
      json v = doc[p];
      for (std::size_t k = 0; k < depth; ++k) v = arrays ? json::array({std::move(v)}) : json{{"a", std::move(v)}};
      doc[p] = std::move(v);
      break;
    }
    case 5:  // add a key nobody knows (or a "from" section, the one optional key)
      if (rng.below(4) == 0) doc["from"] = rng.below(2) ? json{{"ledger", "/nonexistent.ledger"}, {"step", 0}}
                                                        : random_value(rng);
      else if (holder.is_object()) holder["extra_" + std::to_string(rng.below(100))] = random_value(rng);
      break;
    default:  // rescale a number: often still valid, so deeper checks run
      if (doc[p].is_number()) {
        const double v = doc[p].get<double>();
        const double f = std::pow(10.0, static_cast<double>(rng.below(13)) - 6.0) * (rng.below(5) ? 1 : -1);
        doc[p] = doc[p].is_number_integer() && rng.below(2) ? json(static_cast<std::int64_t>(std::llround(v * 3))) : json(v * f);
      } else {
        doc[p] = random_value(rng);
      }
      break;
  }
}

/// JAMLAB_FUZZ_SCALE=N multiplies the structured sample and its binary runs by
/// N: a long run outside CI (docs/cli.md records one); 1 in CI.
int fuzz_scale() {
  const char* s = std::getenv("JAMLAB_FUZZ_SCALE");
  const int v = s ? std::atoi(s) : 1;
  return v >= 1 ? v : 1;
}

TEST(Fuzz, StructuredMutationsGiveAConfigErrorOrAValidRun) {
  const int scale = fuzz_scale();
  const int kCases = 1000 * scale;
  const int kBinaryInvalid = 30 * scale, kBinaryValid = 25 * scale;
  Fuzzer fz(0xF022'0004ull, "fuzz");
  const json base = fuzz_base();
  int invalid_run = 0, valid_run = 0;
  for (int i = 0; i < kCases; ++i) {
    json doc = base;
    const int n = 1 + static_cast<int>(fz.rng.below(3));
    for (int m = 0; m < n; ++m) mutate(fz.rng, doc);
    // The binary sample, deterministic: a stride over the rejected mutants,
    // and the cheap accepted ones (the rarer kind) at a shorter stride.
    fz.check(doc.dump(), i, [&](const Judged& j) {
      if (j.verdict != Verdict::Valid && j.verdict != Verdict::Unexpected && i % 7 == 0 &&
          invalid_run < kBinaryInvalid) {
        ++invalid_run;
        return true;
      }
      if (j.verdict == Verdict::Valid && j.cheap && i % 2 == 0 && valid_run < kBinaryValid) {
        ++valid_run;
        return true;
      }
      return false;
    });
  }
  fz.summary("structured fuzz");
  // The fuzzer must exercise both outcomes, and the binary both kinds.
  EXPECT_GE(fz.counts[0], kCases / 20) << "too few valid mutants: the deeper checks barely ran";
  EXPECT_GE(fz.counts[1], kCases / 4);
  EXPECT_GE(invalid_run, kBinaryInvalid / 2);
  EXPECT_GE(valid_run, kBinaryValid / 2);
}

// ---------------------------------------------------------------- raw text

/// Apply one random textual mutation.
void mutate_text(XorShift& rng, std::string& s) {
  if (s.empty()) {
    s = "{";
    return;
  }
  const std::size_t i = rng.below(s.size());
  static const std::string stray = "{}[]\",:0123456789eE-+. atfn\\/";
  switch (rng.below(8)) {
    case 0: s.resize(i); break;  // truncated file
    case 1: s.erase(i, 1); break;
    case 2: s.insert(i, 1, stray[rng.below(stray.size())]); break;
    case 3: s.insert(i, s.substr(rng.below(s.size()), 1 + rng.below(12))); break;  // a duplicated fragment
    case 4: s.replace(i, 1, 1, stray[rng.below(stray.size())]); break;
    case 5: std::swap(s[i], s[rng.below(s.size())]); break;
    case 6: s.insert(i, 1, std::string("\x01\x7f\xff\xc3\t\0", 6)[rng.below(6)]); break;  // control, non-UTF-8
    default: {
      // A number beyond the double range (JSON allows it, doubles do not):
      // replace the next number in the text by an overflowing literal.
      const std::size_t at = s.find_first_of("0123456789", i);
      if (at == std::string::npos) break;
      std::size_t end = at;
      while (end < s.size() && std::string("0123456789.eE+-").find(s[end]) != std::string::npos) ++end;
      s.replace(at, end - at, std::vector<std::string>{"1e400", "2e308", "1e-400", "123456789e999"}[rng.below(4)]);
      break;
    }
  }
}

// Regression guard for a fixed bug (experiments/config.cpp, parse_config): numbers beyond the double
// range ("1e400", "2e308") make nlohmann::json::parse throw json::out_of_range
// (406), which parse_config did not catch (it caught json::parse_error only);
// jamlab then exited 1 ("run failed") instead of 2. parse_config now catches
// json::exception; this test fails on those mutants if that regresses.
TEST(Fuzz, RawTextMutationsGiveAConfigErrorOrAValidRun) {
  constexpr int kCases = 300;
  Fuzzer fz(0x7E47'0004ull, "fuzz-raw");
  const std::string base = fuzz_base().dump(1);
  for (int i = 0; i < kCases; ++i) {
    std::string text = base;
    const int n = 1 + static_cast<int>(fz.rng.below(3));
    for (int m = 0; m < n; ++m) mutate_text(fz.rng, text);
    fz.check(text, i, [&](const Judged& j) { return i % 30 == 0 && (j.verdict != Verdict::Valid || j.cheap); });
  }
  fz.summary("raw-text fuzz");
  EXPECT_EQ(fz.unexpected, 0) << "mutants escaped parse_config as exceptions of another type (first ones above)";
}

}  // namespace
