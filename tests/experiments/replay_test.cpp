// Replay: replaying a recorded step reproduces its recorded hash; a
// deliberately altered state is caught and the differing field named; frames
// of a replayed relaxation land in an HDF5 file (issue 4, "Tests").
#include <gtest/gtest.h>
#include <hdf5.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <functional>

#include "cli_harness.hpp"
#include "experiments/protocols/campaign.hpp"
#include "experiments/config.hpp"
#include "ledger/ledger.hpp"

namespace {

using namespace jamlab;
using namespace jamlab::experiments::test;

TEST(Replay, EveryRecordedStepReproducesItsRecordedHash) {
  TempDir tmp("replay");
  const auto cfg = tmp / "tiny.json";
  write_text(cfg, tiny_config(70, 4).dump(2));
  const auto dir = tmp / "run.ledger";
  const ChildResult p = run_jamlab({"run", cfg.string(), "--ledger", dir.string(), "-q"}, tmp.path());
  ASSERT_TRUE(p.exited && p.code == 0) << p.describe();
  const auto table = read_table(dir);
  ASSERT_EQ(table.size(), 5u);
  for (std::size_t k = 1; k < table.size(); ++k) {
    const ChildResult r = run_jamlab({"replay", dir.string(), "--step", std::to_string(k)}, tmp.path(), 60);
    EXPECT_TRUE(r.exited && r.code == 0) << "step " << k << ": " << r.describe();
    // The replay prints the hash it reproduced: it must be the recorded one.
    EXPECT_NE(r.out.find(table[k].state_hash.hex()), std::string::npos) << "step " << k << ": " << r.out;
  }
  const ChildResult all = run_jamlab({"verify", dir.string(), "--replay", "all"}, tmp.path(), 60);
  EXPECT_TRUE(all.exited && all.code == 0) << all.describe();
  const ChildResult some = run_jamlab({"verify", dir.string(), "--replay", "2-3", "-q"}, tmp.path(), 60);
  EXPECT_TRUE(some.exited && some.code == 0) << some.describe();

  // Steps outside 1..4 and malformed ranges are bad input.
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"replay", dir.string(), "--step", "0"},
        std::vector<std::string>{"replay", dir.string(), "--step", "5"},
        std::vector<std::string>{"verify", dir.string(), "--replay", "0-9"},
        std::vector<std::string>{"verify", dir.string(), "--replay", "3-2"},
        std::vector<std::string>{"verify", dir.string(), "--replay", "two"}}) {
    const ChildResult r = run_jamlab(args, tmp.path(), 60);
    EXPECT_TRUE(r.exited && r.code == 2) << args[2] << " " << args[3] << ": " << r.describe();
    EXPECT_EQ(line_count(r.err), 1u) << r.describe();
  }
}

// A what-if replay (`replay --set`): step 2 of a campaign made with the
// active set, replayed in full dynamics. The independent expectation is the
// same removal run by `branch` from step 1 under the same override: the
// replay must print that run's state hash, next to the recorded one.
TEST(Replay, WithAnOverrideReplaysTheStepUnderItAndReportsTheRecord) {
  TempDir tmp("replay-set");
  auto c = tiny_config(70, 2);
  c["integration"] = {{"active_set", {{"enabled", true}}}};
  const auto cfg = tmp / "tiny.json";
  write_text(cfg, c.dump(2));
  const auto dir = tmp / "run.ledger";
  const ChildResult p = run_jamlab({"run", cfg.string(), "--ledger", dir.string(), "-q"}, tmp.path());
  ASSERT_TRUE(p.exited && p.code == 0) << p.describe();
  const auto table = read_table(dir);
  ASSERT_EQ(table.size(), 3u);

  const std::string off = "integration.active_set.enabled=false";
  const auto full = tmp / "full.ledger";
  const ChildResult b = run_jamlab({"branch", dir.string(), "--step", "1", "--out", full.string(), "--set", off,
                                    "--set", "campaign.removals=1", "-q"},
                                   tmp.path(), 60);
  ASSERT_TRUE(b.exited && b.code == 0) << b.describe();
  const auto branched = read_table(full);
  ASSERT_EQ(branched.size(), 2u);
  ASSERT_EQ(branched[1].removed_id, table[2].removed_id);  // the same draw
  // Full dynamics ends elsewhere than the active set, so a replay that
  // ignored the override could not print the branch's hash.
  ASSERT_NE(branched[1].state_hash.hex(), table[2].state_hash.hex());

  const ChildResult r = run_jamlab({"replay", dir.string(), "--step", "2", "--set", off}, tmp.path(), 60);
  ASSERT_TRUE(r.exited && r.code == 0) << r.describe();
  EXPECT_NE(r.out.find("state hash " + branched[1].state_hash.hex()), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(recorded " + table[2].state_hash.hex() + ")"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("removed " + std::to_string(table[2].removed_id)), std::string::npos) << r.out;

  // An unknown key is bad input: exit 2, one line, and nothing is replayed.
  const ChildResult bad = run_jamlab({"replay", dir.string(), "--step", "2", "--set", "integration.nope=1"},
                                     tmp.path(), 60);
  EXPECT_TRUE(bad.exited && bad.code == 2) << bad.describe();
  EXPECT_EQ(line_count(bad.err), 1u) << bad.describe();
  EXPECT_EQ(bad.out.find("state hash"), std::string::npos) << bad.out;
}

/// Dimensions of an HDF5 dataset ({} when it is missing).
std::vector<hsize_t> dims_of(hid_t file, const char* path) {
  const hid_t ds = H5Dopen2(file, path, H5P_DEFAULT);
  if (ds < 0) return {};
  const hid_t sp = H5Dget_space(ds);
  std::vector<hsize_t> d(static_cast<std::size_t>(std::max(0, H5Sget_simple_extent_ndims(sp))));
  H5Sget_simple_extent_dims(sp, d.data(), nullptr);
  H5Sclose(sp);
  H5Dclose(ds);
  return d;
}

/// A whole dataset read as T (native type `mem`).
template <class T>
std::vector<T> read_all(hid_t file, const char* path, hid_t mem) {
  const hid_t ds = H5Dopen2(file, path, H5P_DEFAULT);
  if (ds < 0) return {};
  const hid_t sp = H5Dget_space(ds);
  std::vector<T> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(sp)));
  H5Dread(ds, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Sclose(sp);
  H5Dclose(ds);
  return v;
}

TEST(Replay, FramesFileHoldsTheRelaxationAsFramesByGrainsBy3) {
  TempDir tmp("frames");
  const auto cfg = tmp / "tiny.json";
  write_text(cfg, tiny_config(60, 4).dump(2));
  const auto dir = tmp / "run.ledger";
  const ChildResult p = run_jamlab({"run", cfg.string(), "--ledger", dir.string(), "-q"}, tmp.path());
  ASSERT_TRUE(p.exited && p.code == 0) << p.describe();
  const auto led = ledger::Ledger::open(dir);
  // The first removal that relaxed long enough for 5 frames (a removal that
  // moves nothing is certified at once and relaxes for 0 steps).
  std::int64_t step = 1;
  while (step < 4 && led.summary(step).relaxation_steps < 5) ++step;
  const auto& rec = led.summary(step);
  ASSERT_GE(rec.relaxation_steps, 5) << "no removal of 4 relaxed long enough for 5 frames";

  const auto h5 = tmp / "frames.h5";
  const ChildResult r = run_jamlab(
      {"replay", dir.string(), "--step", std::to_string(step), "--frames", "5", "--out", h5.string()}, tmp.path(), 60);
  ASSERT_TRUE(r.exited && r.code == 0) << r.describe();
  const hid_t f = H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0) << "cannot open " << h5;
  const auto d = dims_of(f, "/particles/grains/position/value");
  ASSERT_EQ(d.size(), 3u);
  const std::size_t n = static_cast<std::size_t>(rec.grains);
  // The first frame (before any step) and at least the 5 asked for.
  EXPECT_GE(d[0], 6u);
  EXPECT_LE(d[0], 11u);
  EXPECT_EQ(d[1], n);
  EXPECT_EQ(d[2], 3u);
  EXPECT_NE(r.out.find(std::to_string(d[0]) + " frames"), std::string::npos) << r.out;
  for (const char* other : {"/particles/grains/velocity/value", "/particles/grains/angular_velocity/value"})
    EXPECT_EQ(dims_of(f, other), (std::vector<hsize_t>{d[0], n, 3})) << other;
  EXPECT_EQ(dims_of(f, "/particles/grains/orientation/value"), (std::vector<hsize_t>{d[0], n, 4}));

  // Independent expectations from the ledger: the grains are the replayed
  // step's, the first frame is its parent's state without the removed grain,
  // integrator steps rise, and a frame taken at the step's integrator step is
  // the step's state.
  const auto s0 = led.read_state(step - 1), s1 = led.read_state(step);
  const auto ids = read_all<std::uint64_t>(f, "/particles/grains/id", H5T_NATIVE_UINT64);
  ASSERT_EQ(ids.size(), n);
  for (std::size_t k = 0; k < n; ++k) ASSERT_EQ(ids[k], s1.grains.id[k]) << "grain " << k;
  const auto pos = read_all<double>(f, "/particles/grains/position/value", H5T_NATIVE_DOUBLE);
  const auto steps = read_all<std::int64_t>(f, "/particles/grains/position/step", H5T_NATIVE_INT64);
  H5Fclose(f);
  ASSERT_EQ(pos.size(), d[0] * n * 3);
  ASSERT_EQ(steps.size(), d[0]);
  EXPECT_EQ(steps.front(), s0.step);
  EXPECT_TRUE(std::is_sorted(steps.begin(), steps.end()) && steps.front() < steps.back());
  EXPECT_LE(steps.back(), s1.step);
  std::size_t j = 0, mismatches = 0;
  for (std::size_t k = 0; k < n; ++k) {
    while (s0.grains.id[j] != ids[k]) ++j;
    const auto& p0 = s0.grains.position[j];
    mismatches += pos[3 * k] != p0.x || pos[3 * k + 1] != p0.y || pos[3 * k + 2] != p0.z;
  }
  EXPECT_EQ(mismatches, 0u) << "first frame is not the parent step's state";
  if (steps.back() == s1.step) {
    const std::size_t last = (d[0] - 1) * n * 3;
    mismatches = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const auto& p1 = s1.grains.position[k];
      mismatches += pos[last + 3 * k] != p1.x || pos[last + 3 * k + 1] != p1.y || pos[last + 3 * k + 2] != p1.z;
    }
    EXPECT_EQ(mismatches, 0u) << "last frame is not the replayed step's state";
  }
}

/// True when `text` names `field` as a whole ("grain 4" must not match "grain 45").
bool names_field(const std::string& text, const std::string& field) {
  for (auto at = text.find(field); at != std::string::npos; at = text.find(field, at + 1)) {
    const std::size_t end = at + field.size();
    if (end == text.size() || !std::isdigit(static_cast<unsigned char>(text[end]))) return true;
  }
  return false;
}

/// One deliberate alteration of step 1's true state and the field replay must name.
struct Alteration {
  const char* what;
  std::function<std::string(core::Checkpoint&)> apply;  ///< alters the state, returns the expected field text
};

TEST(Replay, AlteredStateIsCaughtAndTheDifferingFieldNamed) {
  TempDir tmp("replay-altered");
  // A real campaign step made in this process with the library jamlab uses:
  // step 0 from the preparation, step 1 from one removal.
  const auto s = experiments::resolve(experiments::parse_config(tiny_config(50, 1).dump()));
  experiments::StepResult r0;
  auto engine = experiments::prepare(s, r0, nullptr, {});
  const core::Checkpoint cp0 = engine->checkpoint();
  const experiments::StepResult r1 = experiments::removal_step(*engine, s, 1, nullptr, {});
  ASSERT_FALSE(r1.interrupted);
  const core::Checkpoint cp1 = engine->checkpoint();
  ASSERT_FALSE(cp1.pair_springs.empty()) << "a settled packing has tangential springs";

  /// A ledger holding step 0 and `state` as step 1 with step 1's true record.
  auto make = [&](const fs::path& dir, const core::Checkpoint& state) {
    auto led = ledger::Ledger::create(dir, experiments::ledger_config_json(s.config), ledger::Provenance::current(0), cp0,
                                      r0.record, r0.observables);
    led.append(state, r1.record, r1.observables);
  };

  // The honest ledger: jamlab, in another process, reproduces it exactly.
  make(tmp / "honest.ledger", cp1);
  const ChildResult h = run_jamlab({"replay", (tmp / "honest.ledger").string(), "--step", "1"}, tmp.path(), 60);
  EXPECT_TRUE(h.exited && h.code == 0) << h.describe();

  const std::size_t mid = cp1.grains.size() / 2;
  const std::vector<Alteration> alterations = {
      {"velocity x + 1e-12",
       [mid](core::Checkpoint& cp) {
         cp.grains.velocity[mid].x += 1e-12;
         return "velocity of grain " + std::to_string(cp.grains.id[mid]);
       }},
      {"position z one ulp up",
       [](core::Checkpoint& cp) {
         const std::size_t k = cp.grains.size() - 1;
         cp.grains.position[k].z = std::nextafter(cp.grains.position[k].z, 1.0);
         return "position of grain " + std::to_string(cp.grains.id[k]);
       }},
      {"a tangential spring",
       [](core::Checkpoint& cp) {
         const std::size_t k = cp.pair_springs.size() / 2;
         cp.pair_springs[k].spring.y *= 1.0 + 1e-9;
         if (cp.pair_springs[k].spring.y == 0) cp.pair_springs[k].spring.y = 1e-300;
         return "pair_springs entry " + std::to_string(k);
       }},
  };
  int n = 0;
  for (const auto& a : alterations) {
    SCOPED_TRACE(a.what);
    core::Checkpoint altered = cp1;
    const std::string field = a.apply(altered);
    ASSERT_NE(ledger::state_hash(altered), ledger::state_hash(cp1));
    const auto dir = tmp / ("altered-" + std::to_string(n++) + ".ledger");
    make(dir, altered);
    // The ledger itself is sound (sealed, hashes match its bytes): only a
    // replay can tell that step 1 is not what step 1's physics produces.
    const ChildResult v = run_jamlab({"verify", dir.string()}, tmp.path(), 60);
    EXPECT_TRUE(v.exited && v.code == 0) << v.describe();
    const ChildResult r = run_jamlab({"replay", dir.string(), "--step", "1"}, tmp.path(), 60);
    EXPECT_TRUE(r.exited && r.code == 1) << r.describe();
    EXPECT_NE(r.out.find("MISMATCH"), std::string::npos) << r.out;
    EXPECT_TRUE(names_field(r.out, field)) << "expected \"" << field << "\" in: " << r.out;
    const ChildResult vr = run_jamlab({"verify", dir.string(), "--replay", "1"}, tmp.path(), 60);
    EXPECT_TRUE(vr.exited && vr.code == 1) << vr.describe();
    EXPECT_TRUE(names_field(vr.out, field)) << "expected \"" << field << "\" in: " << vr.out;
  }
}

}  // namespace
