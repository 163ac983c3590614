// index.h5: the derived table and links, kept current, rebuilt, readable by
// plain HDF5 (external links resolve relative to the index).
#include <gtest/gtest.h>
#include <hdf5.h>

#include "ledger/ledger.hpp"
#include "ledger_test_support.hpp"

namespace jamlab::ledger::test {
namespace {

namespace stdfs = std::filesystem;

TEST(Index, TableAndLinksReadWithPlainHdf5) {
  TempDir tmp;
  const auto dir = tmp / "i.ledger";
  {
    auto led = Ledger::create(dir, sample_config(), Provenance::current(1), synthetic_checkpoint(60, 3, 0), sample_record(0));
    for (int k = 1; k < 5; ++k) led.append(synthetic_checkpoint(60 - k, 3, k), sample_record(k));
  }
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  // Open from another working directory: links must resolve relative to the index file.
  const auto cwd = stdfs::current_path();
  stdfs::current_path(tmp.path().parent_path());
  const hid_t f = H5Fopen((dir / "index.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t d = H5Dopen2(f, "steps", H5P_DEFAULT);
  ASSERT_GE(d, 0);
  const hid_t s = H5Dget_space(d);
  hsize_t n = 0;
  H5Sget_simple_extent_dims(s, &n, nullptr);
  EXPECT_EQ(n, 5u);
  // One column by name, as h5py does: f['steps']['phi_after'].
  const hid_t col = H5Tcreate(H5T_COMPOUND, sizeof(double));
  H5Tinsert(col, "phi_after", 0, H5T_NATIVE_DOUBLE);
  std::vector<double> phi(n);
  ASSERT_GE(H5Dread(d, col, H5S_ALL, H5S_ALL, H5P_DEFAULT, phi.data()), 0);
  for (hsize_t k = 0; k < n; ++k) EXPECT_EQ(phi[k], sample_record(static_cast<std::int64_t>(k)).phi_after);
  H5Tclose(col);
  H5Sclose(s);
  H5Dclose(d);
  // The external link to step 3's state.
  const hid_t pos = H5Dopen2(f, "states/000003/particles/grains/position/value", H5P_DEFAULT);
  ASSERT_GE(pos, 0) << "external link did not resolve";
  const hid_t ps = H5Dget_space(pos);
  hsize_t dims[3] = {0, 0, 0};
  H5Sget_simple_extent_dims(ps, dims, nullptr);
  EXPECT_EQ(dims[0], 1u);
  EXPECT_EQ(dims[1], 57u);
  EXPECT_EQ(dims[2], 3u);
  H5Sclose(ps);
  H5Dclose(pos);
  const hid_t cfg = H5Dopen2(f, "ledger/config", H5P_DEFAULT);
  EXPECT_GE(cfg, 0);
  if (cfg >= 0) H5Dclose(cfg);
  H5Fclose(f);
  stdfs::current_path(cwd);
}

TEST(Index, StaleIndexIsBroughtUpToDate) {
  TempDir tmp;
  const auto dir = tmp / "s.ledger";
  auto led = Ledger::create(dir, "{}", Provenance::current(1), synthetic_checkpoint(30, 1, 0), sample_record(0));
  led.append(synthetic_checkpoint(29, 1, 1), sample_record(1));
  stdfs::copy_file(dir / "index.h5", tmp / "old-index.h5");
  led.append(synthetic_checkpoint(28, 1, 2), sample_record(2));
  led.close();
  // As after a crash between a step's commit and the index rewrite.
  stdfs::copy_file(tmp / "old-index.h5", dir / "index.h5", stdfs::copy_options::overwrite_existing);
  {
    const auto r = Ledger::open(dir);
    EXPECT_EQ(r.steps(), 3);
    EXPECT_EQ(r.summary(2).step_hash, r.read_record(2).step_hash);
    EXPECT_TRUE(has_problem(r.verify(), -1, "/steps")) << problems_text(r.verify());
  }
  const auto w = Ledger::open(dir, Mode::Write);
  EXPECT_EQ(w.steps(), 3);
  EXPECT_TRUE(w.verify().empty()) << problems_text(w.verify());
}

TEST(Index, LeftoversAreDeletedOnlyByTheWriter) {
  TempDir tmp;
  const auto dir = tmp / "t.ledger";
  { Ledger::create(dir, "{}", Provenance::current(1), synthetic_checkpoint(30, 1, 0), sample_record(0)); }
  write_file(dir / "steps/000001.h5.tmp", "half a step");
  write_file(dir / "index.h5.tmp", "half an index");
  {
    const auto r = Ledger::open(dir);
    EXPECT_EQ(r.steps(), 1);
    EXPECT_TRUE(r.verify().empty()) << problems_text(r.verify());
    EXPECT_TRUE(stdfs::exists(dir / "steps/000001.h5.tmp")) << "a reader must not delete a writer's work in progress";
  }
  const auto w = Ledger::open(dir, Mode::Write);
  EXPECT_FALSE(stdfs::exists(dir / "steps/000001.h5.tmp"));
  EXPECT_FALSE(stdfs::exists(dir / "index.h5.tmp"));
  EXPECT_EQ(w.notes().size(), 2u);
  write_file(dir / "steps/notes.txt", "hello");
  EXPECT_TRUE(has_problem(w.verify(), -1, "file")) << problems_text(w.verify());
}

}  // namespace
}  // namespace jamlab::ledger::test
