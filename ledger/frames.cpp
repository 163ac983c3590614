#include "ledger/frames.hpp"

#include <string>
#include <vector>

#include "ledger/error.hpp"
#include "ledger/h5_util.hpp"

namespace jamlab::ledger {

namespace {

using K = h5::Handle::Kind;

/// One time-dependent element: value[frame][grain][width], step[frame], time[frame].
struct Series {
  h5::Handle value, step, time;
  hsize_t width = 3;
};

h5::Handle chunked(std::size_t rank, const hsize_t* chunk, bool deflate) {
  h5::Handle dcpl = h5::check(H5Pcreate(H5P_DATASET_CREATE), K::Plist, "", "plist");
  h5::check(H5Pset_chunk(dcpl.get(), static_cast<int>(rank), chunk), "", "chunk");
  if (deflate) h5::check(H5Pset_deflate(dcpl.get(), 4), "", "deflate");
  return dcpl;
}

Series make_series(hid_t grains, const std::string& name, hsize_t n, hsize_t width) {
  Series s;
  s.width = width;
  const h5::Handle g = h5::create_group(grains, name);
  const hsize_t dims[3] = {0, n, width}, maxd[3] = {H5S_UNLIMITED, n, width}, chunk[3] = {1, n, width};
  const h5::Handle space = h5::check(H5Screate_simple(3, dims, maxd), K::Dataspace, name, "dataspace");
  const h5::Handle dcpl = chunked(3, chunk, true);
  s.value = h5::check(H5Dcreate2(g.get(), "value", H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                      K::Dataset, name + "/value", "create");
  const hsize_t d1[1] = {0}, m1[1] = {H5S_UNLIMITED}, c1[1] = {64};
  const h5::Handle space1 = h5::check(H5Screate_simple(1, d1, m1), K::Dataspace, name, "dataspace");
  const h5::Handle dcpl1 = chunked(1, c1, false);
  s.step = h5::check(H5Dcreate2(g.get(), "step", H5T_STD_I64LE, space1.get(), H5P_DEFAULT, dcpl1.get(), H5P_DEFAULT),
                     K::Dataset, name + "/step", "create");
  s.time = h5::check(H5Dcreate2(g.get(), "time", H5T_IEEE_F64LE, space1.get(), H5P_DEFAULT, dcpl1.get(), H5P_DEFAULT),
                     K::Dataset, name + "/time", "create");
  return s;
}

/// Grow dataset `ds` of rank `rank` to `frame + 1` frames and write `data` as frame `frame`.
void write_frame(hid_t ds, int rank, const hsize_t* extent, hsize_t frame, hid_t mem_type, const void* data) {
  hsize_t newd[3] = {frame + 1, rank > 1 ? extent[1] : 0, rank > 2 ? extent[2] : 0};
  h5::check(H5Dset_extent(ds, newd), "", "extend");
  const h5::Handle fs = h5::check(H5Dget_space(ds), K::Dataspace, "", "dataspace");
  const hsize_t start[3] = {frame, 0, 0};
  const hsize_t count[3] = {1, newd[1], newd[2]};
  h5::check(H5Sselect_hyperslab(fs.get(), H5S_SELECT_SET, start, nullptr, count, nullptr), "", "select");
  const h5::Handle ms = h5::check(H5Screate_simple(rank, count, nullptr), K::Dataspace, "", "dataspace");
  h5::check(H5Dwrite(ds, mem_type, ms.get(), fs.get(), H5P_DEFAULT, data), "", "write");
}

}  // namespace

struct FrameWriter::Impl {
  h5::Handle file;
  hsize_t n = 0;
  std::int64_t frames = 0;
  Series pos, vel, ori, omg;

  void put(Series& s, const std::vector<double>& v, std::int64_t step, double time) {
    const hsize_t f = static_cast<hsize_t>(frames);
    const hsize_t extent[3] = {0, n, s.width};
    write_frame(s.value.get(), 3, extent, f, H5T_NATIVE_DOUBLE, v.data());
    write_frame(s.step.get(), 1, extent, f, H5T_NATIVE_INT64, &step);
    write_frame(s.time.get(), 1, extent, f, H5T_NATIVE_DOUBLE, &time);
  }
};

FrameWriter::FrameWriter(const std::filesystem::path& path, const core::GrainState& first)
    : impl_(std::make_unique<Impl>()) {
  h5::init();
  impl_->n = first.size();
  try {
    impl_->file = h5::create_file(path, 0);
  } catch (const h5::Failure&) {
    throw Error(ErrorKind::Io, "frames file: cannot create " + path.string());
  }
  try {
    const h5::Handle parts = h5::create_group(impl_->file.get(), "particles");
    const h5::Handle grains = h5::create_group(parts.get(), "grains");
    const hsize_t dims[1] = {impl_->n};
    const h5::Handle space = h5::check(H5Screate_simple(1, dims, nullptr), K::Dataspace, "id", "dataspace");
    const h5::Handle ids = h5::check(
        H5Dcreate2(grains.get(), "id", H5T_STD_U64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
        K::Dataset, "id", "create");
    h5::check(H5Dwrite(ids.get(), H5T_NATIVE_UINT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, first.id.data()), "id", "write");
    impl_->pos = make_series(grains.get(), "position", impl_->n, 3);
    impl_->vel = make_series(grains.get(), "velocity", impl_->n, 3);
    impl_->ori = make_series(grains.get(), "orientation", impl_->n, 4);
    impl_->omg = make_series(grains.get(), "angular_velocity", impl_->n, 3);
  } catch (const h5::Failure& e) {
    throw Error(ErrorKind::Io, std::string("frames file: ") + e.what());
  }
}

FrameWriter::~FrameWriter() = default;

void FrameWriter::append(const core::GrainState& s, std::int64_t step, double time) {
  if (s.size() != impl_->n) throw Error(ErrorKind::Usage, "frames file: grain count changed during the relaxation");
  const std::size_t n = impl_->n;
  std::vector<double> v3(3 * n), v4(4 * n);
  auto fill = [&](const std::vector<core::Vec3>& a) {
    for (std::size_t k = 0; k < n; ++k) {
      v3[3 * k] = a[k].x;
      v3[3 * k + 1] = a[k].y;
      v3[3 * k + 2] = a[k].z;
    }
  };
  try {
    fill(s.position);
    impl_->put(impl_->pos, v3, step, time);
    fill(s.velocity);
    impl_->put(impl_->vel, v3, step, time);
    fill(s.angular_velocity);
    impl_->put(impl_->omg, v3, step, time);
    for (std::size_t k = 0; k < n; ++k) {
      const auto& q = s.orientation[k];
      v4[4 * k] = q.w;
      v4[4 * k + 1] = q.x;
      v4[4 * k + 2] = q.y;
      v4[4 * k + 3] = q.z;
    }
    impl_->put(impl_->ori, v4, step, time);
    h5::check(H5Fflush(impl_->file.get(), H5F_SCOPE_LOCAL), "", "flush");
  } catch (const h5::Failure& e) {
    throw Error(ErrorKind::Io, std::string("frames file: ") + e.what());
  }
  ++impl_->frames;
}

std::int64_t FrameWriter::frames() const { return impl_->frames; }

}  // namespace jamlab::ledger
