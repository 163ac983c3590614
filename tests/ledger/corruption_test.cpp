// Corruption: damaged, deleted, foreign and non-HDF5 files are each reported
// by verify() naming the step and field, and never crash the process (this
// suite also runs under AddressSanitizer in build-asan/).
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cstring>

#include "ledger/file_seal.hpp"
#include "ledger/ledger.hpp"
#include "ledger_test_support.hpp"

namespace jamlab::ledger::test {
namespace {

namespace stdfs = std::filesystem;

class Corruption : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = tmp / "c.ledger";
    auto led = Ledger::create(dir, sample_config(), Provenance::current(1), synthetic_checkpoint(150, 2, 0),
                              sample_record(0));
    for (int k = 1; k < 4; ++k) led.append(synthetic_checkpoint(150 - k, 2, k), sample_record(k));
  }
  stdfs::path step(int k) const {
    char b[32];
    std::snprintf(b, sizeof b, "steps/%06d.h5", k);
    return dir / b;
  }
  std::vector<Problem> verify_read() const { return Ledger::open(dir, Mode::Read).verify(); }
  static std::string expect_error(const std::function<void()>& f, ErrorKind kind) {
    try {
      f();
    } catch (const Error& e) {
      EXPECT_EQ(static_cast<int>(e.kind()), static_cast<int>(kind)) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "one-line messages: " << e.what();
      return e.what();
    }
    ADD_FAILURE() << "no error thrown";
    return {};
  }
  static void write_foreign_hdf5(const stdfs::path& p) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    const hid_t f = H5Fcreate(p.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    const hsize_t n = 10;
    const hid_t s = H5Screate_simple(1, &n, nullptr);
    const hid_t d = H5Dcreate2(f, "data", H5T_IEEE_F64LE, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    double v[10] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
    H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v);
    H5Dclose(d);
    H5Sclose(s);
    H5Fclose(f);
  }
  TempDir tmp{"corrupt"};
  stdfs::path dir;
};

TEST_F(Corruption, TruncatedStepFile) {
  const auto size = stdfs::file_size(step(2));
  truncate_file(step(2), size / 2);
  const auto ps = verify_read();
  ASSERT_TRUE(has_problem(ps, 2, "file size")) << problems_text(ps);
  EXPECT_NE(problems_text(ps).find("truncated"), std::string::npos) << problems_text(ps);
  const auto led = Ledger::open(dir, Mode::Read);
  const std::string m = expect_error([&] { led.read_state(2); }, ErrorKind::Damaged);
  EXPECT_NE(m.find("000002.h5"), std::string::npos) << m;
  EXPECT_NO_THROW(led.read_state(1));
  // A damaged ledger is not appended to.
  expect_error([&] { Ledger::open(dir, Mode::Write); }, ErrorKind::Damaged);
  // Truncated inside the seal, and to zero bytes.
  truncate_file(step(2), 100);
  EXPECT_TRUE(has_problem(verify_read(), 2)) << problems_text(verify_read());
  truncate_file(step(2), 0);
  EXPECT_TRUE(has_problem(verify_read(), 2, "file")) << problems_text(verify_read());
}

TEST_F(Corruption, FlippedBytesNameTheDamagedDataset) {
  const auto seal = seal::check(step(1), "step", true);
  ASSERT_TRUE(seal.ok) << seal.message;
  int named = 0;
  for (const auto& r : seal.header.ranges) {
    const std::uint64_t at = r.offset + r.length / 2;
    flip_byte(step(1), at);
    const auto ps = verify_read();
    EXPECT_TRUE(has_problem(ps, 1, r.name)) << "flip at " << at << " in " << r.name << ":\n" << problems_text(ps);
    EXPECT_FALSE(has_problem(ps, 0) || has_problem(ps, 2)) << problems_text(ps);
    flip_byte(step(1), at);  // undo
    named += r.name.find("(object header)") == std::string::npos;
  }
  EXPECT_GE(named, 20) << "every dataset should have a range in the seal";
  EXPECT_TRUE(verify_read().empty()) << problems_text(verify_read());
}

TEST_F(Corruption, SealRangesPointAtTheRealBytes) {
  // The text dataset /record/parameters is stored contiguously: its range
  // must hold exactly the parameters text.
  const auto seal = seal::check(step(1), "step", true);
  ASSERT_TRUE(seal.ok);
  const auto params = Ledger::open(dir).read_record(1).parameters;
  bool found = false;
  for (const auto& r : seal.header.ranges)
    if (r.name == "/record/parameters") {
      found = true;
      ASSERT_LE(r.offset + r.length, seal.bytes.size());
      EXPECT_EQ(std::string(reinterpret_cast<const char*>(seal.bytes.data() + r.offset), params.size()), params);
    }
  EXPECT_TRUE(found);
  // A chunked dataset: its range holds the raw (compressed) chunk.
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = H5Fopen(step(1).c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t d = H5Dopen2(f, "/particles/grains/position/value", H5P_DEFAULT);
  ASSERT_GE(d, 0);
  hsize_t chunk_bytes = 0;
  const hsize_t origin[3] = {0, 0, 0};
  ASSERT_GE(H5Dget_chunk_storage_size(d, origin, &chunk_bytes), 0);
  std::vector<std::uint8_t> raw(chunk_bytes);
  std::uint32_t filters = 0;
  ASSERT_GE(H5Dread_chunk(d, H5P_DEFAULT, origin, &filters, raw.data()), 0);
  H5Dclose(d);
  H5Fclose(f);
  for (const auto& r : seal.header.ranges)
    if (r.name == "/particles/grains/position/value") {
      ASSERT_EQ(r.length, chunk_bytes);
      EXPECT_EQ(std::memcmp(seal.bytes.data() + r.offset, raw.data(), raw.size()), 0);
    }
}

TEST_F(Corruption, FlippedBytesAnywhereAreReported) {
  const auto size = stdfs::file_size(step(3));
  for (int i = 0; i < 40; ++i) {
    const std::uint64_t at = (size * static_cast<std::uint64_t>(i)) / 40 + 7;
    flip_byte(step(3), at, 0x10);
    const auto ps = verify_read();
    EXPECT_TRUE(has_problem(ps, 3)) << "flip at " << at << ":\n" << problems_text(ps);
    const auto led = Ledger::open(dir, Mode::Read);
    EXPECT_THROW(led.read_state(3), Error) << "flip at " << at;
    flip_byte(step(3), at, 0x10);
  }
  EXPECT_TRUE(verify_read().empty());
}

TEST_F(Corruption, DeletedStep) {
  stdfs::remove(step(1));
  auto ps = verify_read();
  EXPECT_TRUE(has_problem(ps, 1, "file")) << problems_text(ps);
  EXPECT_NE(problems_text(ps).find("missing"), std::string::npos);
  const std::string m = expect_error([&] { Ledger::open(dir, Mode::Write); }, ErrorKind::Damaged);
  EXPECT_NE(m.find("missing"), std::string::npos) << m;
  // Deleting the newest step leaves files 0..n-2, which only the index can
  // tell from a ledger that never had step n-1: it must not pass silently.
  TempDir t2("corrupt2");
  {
    auto led = Ledger::create(t2 / "d.ledger", "{}", Provenance::current(1), synthetic_checkpoint(30, 1), sample_record(0));
    led.append(synthetic_checkpoint(29, 1, 1), sample_record(1));
    led.append(synthetic_checkpoint(28, 1, 2), sample_record(2));
  }
  stdfs::remove(t2 / "d.ledger/steps/000002.h5");
  ps = Ledger::open(t2 / "d.ledger", Mode::Read).verify();
  EXPECT_TRUE(has_problem(ps, -1, "/steps")) << problems_text(ps);
  const std::string m2 = expect_error([&] { Ledger::open(t2 / "d.ledger", Mode::Write); }, ErrorKind::Damaged);
  EXPECT_NE(m2.find("index.h5 lists 3 steps"), std::string::npos) << m2;
}

TEST_F(Corruption, MissingIndexIsReportedAndRebuilt) {
  stdfs::remove(dir / "index.h5");
  {
    const auto led = Ledger::open(dir, Mode::Read);
    EXPECT_EQ(led.steps(), 4);  // rebuilt in memory from the step files
    const auto ps = led.verify();
    EXPECT_TRUE(has_problem(ps, -1, "file")) << problems_text(ps);
    EXPECT_NE(problems_text(ps).find("index.h5"), std::string::npos);
    EXPECT_FALSE(stdfs::exists(dir / "index.h5")) << "a reader must not write";
  }
  {
    const auto led = Ledger::open(dir, Mode::Write);
    EXPECT_EQ(led.steps(), 4);
    EXPECT_TRUE(led.verify().empty()) << problems_text(led.verify());
  }
  // A damaged index (flipped byte) is rebuilt too.
  flip_byte(dir / "index.h5", stdfs::file_size(dir / "index.h5") / 2);
  EXPECT_TRUE(has_problem(verify_read(), -1)) << problems_text(verify_read());
  EXPECT_TRUE(Ledger::open(dir, Mode::Write).verify().empty());
}

TEST_F(Corruption, ForeignHdf5Files) {
  write_foreign_hdf5(step(2));
  auto ps = verify_read();
  ASSERT_TRUE(has_problem(ps, 2, "seal")) << problems_text(ps);
  EXPECT_NE(problems_text(ps).find("not one written by the jamlab ledger"), std::string::npos) << problems_text(ps);
  expect_error([&] { Ledger::open(dir, Mode::Write); }, ErrorKind::Damaged);
  // A foreign index is only a derived file: reported, then rebuilt.
  TempDir t2("corrupt2");
  auto d2 = t2 / "f.ledger";
  { Ledger::create(d2, "{}", Provenance::current(1), synthetic_checkpoint(30, 1), sample_record(0)); }
  write_foreign_hdf5(d2 / "index.h5");
  EXPECT_TRUE(has_problem(Ledger::open(d2).verify(), -1, "seal"));
  EXPECT_TRUE(Ledger::open(d2, Mode::Write).verify().empty());
  // A foreign ledger.h5, or a foreign file where a ledger folder belongs.
  write_foreign_hdf5(d2 / "ledger.h5");
  std::string m = expect_error([&] { Ledger::open(d2); }, ErrorKind::NotALedger);
  EXPECT_NE(m.find("ledger.h5"), std::string::npos) << m;
  write_foreign_hdf5(t2 / "plain.h5");
  m = expect_error([&] { Ledger::open(t2 / "plain.h5"); }, ErrorKind::NotALedger);
  EXPECT_NE(m.find("HDF5 file"), std::string::npos) << m;
  m = expect_error([&] { Ledger::open(t2 / "nothing-here"); }, ErrorKind::NotALedger);
  stdfs::create_directory(t2 / "empty");
  m = expect_error([&] { Ledger::open(t2 / "empty"); }, ErrorKind::NotALedger);
}

TEST_F(Corruption, NonHdf5Files) {
  write_file(step(3), "this is not an HDF5 file\n");
  const auto ps = verify_read();
  ASSERT_TRUE(has_problem(ps, 3, "file")) << problems_text(ps);
  EXPECT_NE(problems_text(ps).find("not an HDF5 file"), std::string::npos) << problems_text(ps);
  write_file(dir / "ledger.h5", std::string(5000, 'x'));
  const std::string m = expect_error([&] { Ledger::open(dir); }, ErrorKind::NotALedger);
  EXPECT_NE(m.find("not an HDF5 file"), std::string::npos) << m;
}

TEST_F(Corruption, NewerFormatVersionIsRefusedClearly) {
  auto patch = [](const stdfs::path& p) {
    const std::string from = "format 1 ";
    auto bytes = seal::check(p, p.filename() == "ledger.h5" ? "ledger" : "step", true).bytes;
    ASSERT_FALSE(bytes.empty());
    ASSERT_EQ(std::memcmp(bytes.data() + 14, from.data(), from.size()), 0);
    flip_byte(p, 14 + 7, '1' ^ '2');  // "format 1" -> "format 2"
  };
  patch(step(2));
  const auto ps = verify_read();
  ASSERT_TRUE(has_problem(ps, 2, "seal")) << problems_text(ps);
  EXPECT_NE(problems_text(ps).find("format version 2"), std::string::npos) << problems_text(ps);
  patch(dir / "ledger.h5");
  const std::string m = expect_error([&] { Ledger::open(dir); }, ErrorKind::FormatVersion);
  EXPECT_NE(m.find("format version 2"), std::string::npos) << m;
  EXPECT_NE(m.find("newer jamlab"), std::string::npos) << m;
}

TEST_F(Corruption, StepFromAnotherLedger) {
  TempDir t2("corrupt2");
  {
    auto other = Ledger::create(t2 / "o.ledger", "{}", Provenance::current(1), synthetic_checkpoint(30, 9), sample_record(0));
    other.append(synthetic_checkpoint(29, 9, 1), sample_record(1));
  }
  stdfs::copy_file(t2 / "o.ledger/steps/000001.h5", step(1), stdfs::copy_options::overwrite_existing);
  const auto ps = verify_read();
  EXPECT_TRUE(has_problem(ps, 1, "ledger_id")) << problems_text(ps);
  EXPECT_TRUE(has_problem(ps, 1, "parent_hash")) << problems_text(ps);
  EXPECT_TRUE(has_problem(ps, 2, "parent_hash")) << problems_text(ps);
}

}  // namespace
}  // namespace jamlab::ledger::test
