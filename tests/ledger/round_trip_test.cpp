// Round trip: every array of a checkpoint, the springs, the RNG key and the
// record come back bit for bit (memcmp, so NaN payloads and -0.0 count).
#include <gtest/gtest.h>

#include <hdf5.h>

#include <cmath>
#include <cstring>
#include <fstream>

#include "ledger/ledger.hpp"
#include "ledger/file_seal.hpp"
#include "ledger/preparation.hpp"
#include "ledger/step_hash.hpp"
#include "ledger_test_support.hpp"

namespace jamlab::ledger::test {
namespace {

template <class T>
::testing::AssertionResult same_bytes(const std::vector<T>& a, const std::vector<T>& b, const char* name) {
  if (a.size() != b.size())
    return ::testing::AssertionFailure() << name << ": " << a.size() << " vs " << b.size() << " entries";
  if (!a.empty() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) != 0)
    return ::testing::AssertionFailure() << name << ": bytes differ";
  return ::testing::AssertionSuccess();
}

void expect_bitwise_equal(const core::Checkpoint& a, const core::Checkpoint& b) {
  const auto& x = a.grains;
  const auto& y = b.grains;
  EXPECT_TRUE(same_bytes(x.id, y.id, "id"));
  EXPECT_TRUE(same_bytes(x.position, y.position, "position"));
  EXPECT_TRUE(same_bytes(x.velocity, y.velocity, "velocity"));
  EXPECT_TRUE(same_bytes(x.angular_velocity, y.angular_velocity, "angular_velocity"));
  EXPECT_TRUE(same_bytes(x.orientation, y.orientation, "orientation"));
  EXPECT_TRUE(same_bytes(x.force, y.force, "force"));
  EXPECT_TRUE(same_bytes(x.torque, y.torque, "torque"));
  EXPECT_TRUE(same_bytes(x.radius, y.radius, "radius"));
  EXPECT_TRUE(same_bytes(x.mass, y.mass, "mass"));
  EXPECT_TRUE(same_bytes(x.inertia, y.inertia, "inertia"));
  EXPECT_TRUE(same_bytes(x.density, y.density, "density"));
  EXPECT_TRUE(same_bytes(x.image_x, y.image_x, "image_x"));
  EXPECT_TRUE(same_bytes(x.image_y, y.image_y, "image_y"));
  // PairSpring/WallSpring have padding-free layouts except WallSpring (u64,
  // u32, pad, Vec3): compare member by member there.
  EXPECT_TRUE(same_bytes(a.pair_springs, b.pair_springs, "pair_springs"));
  ASSERT_EQ(a.wall_springs.size(), b.wall_springs.size());
  for (std::size_t i = 0; i < a.wall_springs.size(); ++i) {
    EXPECT_EQ(a.wall_springs[i].id, b.wall_springs[i].id);
    EXPECT_EQ(a.wall_springs[i].wall, b.wall_springs[i].wall);
    EXPECT_EQ(std::memcmp(&a.wall_springs[i].spring, &b.wall_springs[i].spring, sizeof(core::Vec3)), 0);
  }
  EXPECT_EQ(std::memcmp(&a.step, &b.step, sizeof a.step), 0);
  EXPECT_EQ(std::memcmp(&a.time, &b.time, sizeof a.time), 0);
  EXPECT_EQ(std::memcmp(&a.dt, &b.dt, sizeof a.dt), 0);
  EXPECT_EQ(a.next_id, b.next_id);
  EXPECT_EQ(canonical_bytes(a), canonical_bytes(b));
  EXPECT_EQ(first_difference(a, b), "");
}

TEST(RoundTrip, StateAndRecordAreBitwiseEqual) {
  TempDir tmp;
  const auto cp0 = synthetic_checkpoint(300, 1);
  StepRecord r0 = sample_record(0);
  r0.rng = {0xfeedfacecafebeefull, 2};
  auto led = Ledger::create(tmp / "a.ledger", sample_config(), Provenance::current(1), cp0, r0);
  std::vector<core::Checkpoint> states{cp0};
  std::vector<StepRecord> stored{led.read_record(0)};
  for (int k = 1; k <= 3; ++k) {
    states.push_back(synthetic_checkpoint(300 - k, 1, k));
    StepRecord r = sample_record(k);
    r.rng = {0xfeedfacecafebeefull + k, 2};
    stored.push_back(led.append(states.back(), r));
  }
  led.close();
  const auto back = Ledger::open(tmp / "a.ledger");
  ASSERT_EQ(back.steps(), 4);
  for (int k = 0; k <= 3; ++k) {
    SCOPED_TRACE("step " + std::to_string(k));
    expect_bitwise_equal(states[k], back.read_state(k));
    const StepRecord r = back.read_record(k);
    EXPECT_EQ(first_record_difference(r, stored[k]), "");
    EXPECT_EQ(r.rng, stored[k].rng);
    EXPECT_EQ(r.rng.seed, 0xfeedfacecafebeefull + k);
    EXPECT_EQ(first_record_difference(back.summary(k), r, false), "");
  }
  EXPECT_TRUE(back.verify().empty()) << problems_text(back.verify());
}

TEST(RoundTrip, AwkwardBitPatternsSurvive) {
  TempDir tmp;
  const auto cp = awkward_checkpoint(50, 3);
  StepRecord r = sample_record(0);
  r.phi_before = std::numeric_limits<double>::quiet_NaN();
  r.mean_z = -0.0;
  auto led = Ledger::create(tmp / "b.ledger", "{}", Provenance::current(1), cp, r);
  expect_bitwise_equal(cp, led.read_state(0));
  const auto back = led.read_record(0);
  EXPECT_TRUE(std::isnan(back.phi_before));
  EXPECT_TRUE(std::signbit(back.mean_z));
  EXPECT_TRUE(led.verify().empty()) << problems_text(led.verify());
}

TEST(RoundTrip, EmptyStateAndObservables) {
  TempDir tmp;
  auto cp = synthetic_checkpoint(20, 4);
  GrainObservables obs;
  for (std::size_t i = 0; i < cp.grains.size(); ++i) {
    obs.contact_number.push_back(static_cast<std::int32_t>(i % 7));
    obs.displacement.push_back({1e-6 * i, -2e-6 * i, 3e-6});
  }
  auto led = Ledger::create(tmp / "c.ledger", sample_config(), Provenance::current(1), cp, sample_record(0), obs);
  const auto o = led.read_observables(0);
  EXPECT_EQ(o.contact_number, obs.contact_number);
  ASSERT_EQ(o.displacement.size(), obs.displacement.size());
  EXPECT_EQ(std::memcmp(o.displacement.data(), obs.displacement.data(), obs.displacement.size() * 24), 0);
  core::Checkpoint empty;  // every grain removed
  empty.step = 99;
  empty.next_id = 21;
  led.append(empty, sample_record(1));
  expect_bitwise_equal(empty, led.read_state(1));
  EXPECT_TRUE(led.read_observables(1).contact_number.empty());
  EXPECT_TRUE(led.verify().empty()) << problems_text(led.verify());
  GrainObservables wrong;
  wrong.contact_number = {1, 2};
  EXPECT_THROW(led.append(cp, sample_record(2), wrong), Error);
}

TEST(RoundTrip, DerivedRecordFieldsFormAHashChain) {
  TempDir tmp;
  const auto cp = synthetic_checkpoint(40, 5);
  auto led = Ledger::create(tmp / "d.ledger", R"({"b": 2, "a": [1, 2]})", Provenance::current(1), cp, sample_record(0));
  EXPECT_EQ(led.config(), R"({"a":[1,2],"b":2})");  // canonical: sorted, no spaces
  const auto r1 = led.append(synthetic_checkpoint(39, 5, 1), sample_record(1));
  const auto r0 = led.read_record(0);
  EXPECT_EQ(r0.step, 0);
  EXPECT_EQ(r0.parent_step, -1);
  EXPECT_EQ(r0.parent_hash, Hash128{});
  EXPECT_EQ(r0.removed_id, -1);
  EXPECT_EQ(r0.parameters, led.config());
  EXPECT_FALSE(r0.code_revision.empty());
  EXPECT_FALSE(r0.build.empty());
  EXPECT_EQ(r1.step, 1);
  EXPECT_EQ(r1.parent_step, 0);
  EXPECT_EQ(r1.parent_hash, r0.step_hash);
  EXPECT_EQ(r1.step_hash, step_hash(r0.step_hash, led.config(), r1.rng, r1.code_revision));
  EXPECT_EQ(r1.state_hash, state_hash(synthetic_checkpoint(39, 5, 1)));
  EXPECT_EQ(r1.grains, 39);
  EXPECT_NE(r1.step_hash, r0.step_hash);
  // Invalid inputs are refused with a message, nothing is written.
  EXPECT_THROW(Ledger::create(tmp / "e.ledger", "{not json", Provenance::current(1), cp, sample_record(0)), Error);
  EXPECT_FALSE(std::filesystem::exists(tmp / "e.ledger"));
  try {
    Ledger::create(tmp / "d.ledger", "{}", Provenance::current(1), cp, sample_record(0));
    FAIL() << "create over an existing ledger must fail";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("already exists"), std::string::npos) << e.what();
  }
  auto bad = cp;
  bad.grains.mass.pop_back();
  EXPECT_THROW(led.append(bad, sample_record(2)), Error);
  EXPECT_EQ(led.steps(), 2);
}

TEST(RoundTrip, ProvenanceIsRecorded) {
  TempDir tmp;
  auto led = Ledger::create(tmp / "p.ledger", sample_config(), Provenance::current(3), synthetic_checkpoint(10, 1),
                            sample_record(0));
  const auto back = Ledger::open(tmp / "p.ledger");
  const auto& p = back.provenance();
  EXPECT_EQ(p.format_version, 1);
  EXPECT_EQ(p.ledger_id.size(), 32u);
  EXPECT_FALSE(p.git_describe.empty());
  EXPECT_NE(p.compiler_flags.find("-ffp-contract=off"), std::string::npos) << p.compiler_flags;
  EXPECT_EQ(p.hdf5_version.rfind("1.", 0), 0u) << p.hdf5_version;
  EXPECT_FALSE(p.eigen_version.empty());
  EXPECT_FALSE(p.xxhash_version.empty());
  EXPECT_FALSE(p.host.empty());
  EXPECT_EQ(p.threads, 3);
  EXPECT_EQ(p.start_time.size(), 20u) << p.start_time;
  EXPECT_TRUE(p.parent_ledger_id.empty());
  EXPECT_EQ(back.config(), led.config());
}

}  // namespace
}  // namespace jamlab::ledger::test

namespace jamlab::ledger::test {
namespace {

/// A step file written before `free_force_ratio` existed (the field is simply
/// absent from /record) is read as an older file, not a damaged one: the field
/// comes back not computed and every other field as written. The old file is
/// made by deleting the attribute from a fresh step file and sealing it again.
TEST(RoundTrip, StepFileWithoutALaterFieldReadsAsNotComputed) {
  TempDir tmp;
  auto rec = sample_record(0);
  rec.certificate.free_force_ratio = 0.25;
  auto led = Ledger::create(tmp / "o.ledger", "{}", Provenance::current(1), synthetic_checkpoint(30, 5), rec);
  auto rec1 = sample_record(1);
  rec1.certificate.free_force_ratio = 0.5;
  led.append(synthetic_checkpoint(29, 5, 1), rec1);
  EXPECT_EQ(led.read_record(1).certificate.free_force_ratio, 0.5);
  const auto written = led.read_record(1);
  const auto p = tmp / "o.ledger/steps/000001.h5";
  {
    const hid_t f = H5Fopen(p.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    const hid_t g = H5Gopen2(f, "record", H5P_DEFAULT);
    ASSERT_GE(g, 0);
    ASSERT_GE(H5Adelete(g, "free_force_ratio"), 0);
    H5Gclose(g);
    H5Fclose(f);
  }
  {  // clear the old seal (seal::write refuses to overwrite one), then reseal
    std::fstream io(p, std::ios::in | std::ios::out | std::ios::binary);
    const std::vector<char> zeros(seal::kStepUserblock, 0);
    io.write(zeros.data(), static_cast<std::streamsize>(zeros.size()));
  }
  seal::write(p, "step", seal::kStepUserblock, {});
  const auto old = Ledger::open(tmp / "o.ledger").read_record(1);
  EXPECT_TRUE(std::isnan(old.certificate.free_force_ratio));
  auto expect = written;
  expect.certificate.free_force_ratio = kNotComputed;
  EXPECT_EQ(first_record_difference(old, expect, true), "");
  EXPECT_EQ(Ledger::open(tmp / "o.ledger").read_record(0).certificate.free_force_ratio, 0.25);
}

TEST(PreparationJournal, APointKeepsWhetherItsSedimentationHadEnded) {
  TempDir tmp("prep-point");
  const auto dir = tmp / "p.ledger";
  {
    PreparationJournal j = PreparationJournal::begin(dir, sample_config());
    const PreparationPoint mid{synthetic_checkpoint(12, 3), 5.0, {}, false, {}};
    ASSERT_GT(mid.state.step, 0);
    j.save(mid);
  }
  {
    const PreparationJournal j = PreparationJournal::resume(dir);
    ASSERT_TRUE(j.restart().has_value());
    EXPECT_FALSE(j.restart()->sedimented);  // a point taken during the sedimentation
    EXPECT_EQ(j.restart()->state.step, synthetic_checkpoint(12, 3).step);
  }
  for (const bool passed : {true, false}) {
    {
      PreparationJournal j = PreparationJournal::resume(dir);
      Certificate cert;
      cert.kinetic_ratio = 1.25e-9;
      cert.passed = passed;
      cert.hit_step_limit = !passed;
      j.save({synthetic_checkpoint(12, 4), 7.5, {}, true, cert});
    }
    const PreparationJournal j = PreparationJournal::resume(dir);
    ASSERT_TRUE(j.restart().has_value());
    EXPECT_TRUE(j.restart()->sedimented) << passed;
    EXPECT_EQ(j.restart()->certificate.passed, passed);
    EXPECT_EQ(j.restart()->certificate.hit_step_limit, !passed);
    EXPECT_EQ(j.restart()->certificate.kinetic_ratio, 1.25e-9);
    EXPECT_EQ(j.restart()->state.step, synthetic_checkpoint(12, 4).step);
    EXPECT_EQ(j.restart()->wall_time, 7.5);
  }
}

}  // namespace
}  // namespace jamlab::ledger::test
