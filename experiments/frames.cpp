#include "experiments/frames.hpp"

#include <hdf5.h>

#include <stdexcept>
#include <vector>

namespace jamlab::experiments {

namespace {
void check(herr_t rc, const char* what) {
  if (rc < 0) throw std::runtime_error(std::string("frames file: ") + what + " failed");
}
hid_t checked(hid_t id, const char* what) {
  if (id < 0) throw std::runtime_error(std::string("frames file: ") + what + " failed");
  return id;
}
}  // namespace

struct FrameWriter::Impl {
  hid_t file = -1;
  std::size_t n = 0;
  std::int64_t frames = 0;
  struct Series {
    hid_t value = -1, step = -1, time = -1;
    int width = 3;
  };
  Series pos, vel, ori, omg;

  Series make(hid_t grains, const char* name, int width) {
    Series s;
    s.width = width;
    const hid_t g = checked(H5Gcreate2(grains, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "group");
    const hsize_t dims[3] = {0, n, static_cast<hsize_t>(width)};
    const hsize_t maxd[3] = {H5S_UNLIMITED, n, static_cast<hsize_t>(width)};
    const hsize_t chunk[3] = {1, n, static_cast<hsize_t>(width)};
    hid_t space = checked(H5Screate_simple(3, dims, maxd), "dataspace");
    hid_t dcpl = checked(H5Pcreate(H5P_DATASET_CREATE), "plist");
    check(H5Pset_chunk(dcpl, 3, chunk), "chunk");
    check(H5Pset_deflate(dcpl, 4), "deflate");
    s.value = checked(H5Dcreate2(g, "value", H5T_IEEE_F64LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), "value");
    H5Sclose(space);
    H5Pclose(dcpl);
    const hsize_t d1[1] = {0}, m1[1] = {H5S_UNLIMITED}, c1[1] = {64};
    space = checked(H5Screate_simple(1, d1, m1), "dataspace");
    dcpl = checked(H5Pcreate(H5P_DATASET_CREATE), "plist");
    check(H5Pset_chunk(dcpl, 1, c1), "chunk");
    s.step = checked(H5Dcreate2(g, "step", H5T_STD_I64LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), "step");
    s.time = checked(H5Dcreate2(g, "time", H5T_IEEE_F64LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), "time");
    H5Sclose(space);
    H5Pclose(dcpl);
    H5Gclose(g);
    return s;
  }

  void put(Series& s, const std::vector<double>& v, std::int64_t step, double time) {
    const hsize_t newd[3] = {static_cast<hsize_t>(frames + 1), n, static_cast<hsize_t>(s.width)};
    check(H5Dset_extent(s.value, newd), "extend");
    hid_t fs = H5Dget_space(s.value);
    const hsize_t start[3] = {static_cast<hsize_t>(frames), 0, 0};
    const hsize_t count[3] = {1, n, static_cast<hsize_t>(s.width)};
    check(H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, nullptr, count, nullptr), "select");
    hid_t ms = H5Screate_simple(3, count, nullptr);
    check(H5Dwrite(s.value, H5T_NATIVE_DOUBLE, ms, fs, H5P_DEFAULT, v.data()), "write");
    H5Sclose(ms);
    H5Sclose(fs);
    const hsize_t n1[1] = {static_cast<hsize_t>(frames + 1)}, st1[1] = {static_cast<hsize_t>(frames)}, c1[1] = {1};
    for (int which = 0; which < 2; ++which) {
      const hid_t ds = which == 0 ? s.step : s.time;
      check(H5Dset_extent(ds, n1), "extend");
      hid_t f1 = H5Dget_space(ds);
      check(H5Sselect_hyperslab(f1, H5S_SELECT_SET, st1, nullptr, c1, nullptr), "select");
      hid_t m1 = H5Screate_simple(1, c1, nullptr);
      if (which == 0) check(H5Dwrite(ds, H5T_NATIVE_INT64, m1, f1, H5P_DEFAULT, &step), "write");
      else check(H5Dwrite(ds, H5T_NATIVE_DOUBLE, m1, f1, H5P_DEFAULT, &time), "write");
      H5Sclose(m1);
      H5Sclose(f1);
    }
  }

  ~Impl() {
    for (Series* s : {&pos, &vel, &ori, &omg})
      for (hid_t d : {s->value, s->step, s->time})
        if (d >= 0) H5Dclose(d);
    if (file >= 0) H5Fclose(file);
  }
};

FrameWriter::FrameWriter(const std::string& path, const core::GrainState& first) : impl_(std::make_unique<Impl>()) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  impl_->n = first.size();
  impl_->file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (impl_->file < 0) throw std::runtime_error("frames file: cannot create " + path);
  const hid_t parts = checked(H5Gcreate2(impl_->file, "particles", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "group");
  const hid_t grains = checked(H5Gcreate2(parts, "grains", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "group");
  const hsize_t dims[1] = {impl_->n};
  const hid_t space = H5Screate_simple(1, dims, nullptr);
  const hid_t ids = checked(H5Dcreate2(grains, "id", H5T_STD_U64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "id");
  check(H5Dwrite(ids, H5T_NATIVE_UINT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, first.id.data()), "write id");
  H5Dclose(ids);
  H5Sclose(space);
  impl_->pos = impl_->make(grains, "position", 3);
  impl_->vel = impl_->make(grains, "velocity", 3);
  impl_->ori = impl_->make(grains, "orientation", 4);
  impl_->omg = impl_->make(grains, "angular_velocity", 3);
  H5Gclose(grains);
  H5Gclose(parts);
}

FrameWriter::~FrameWriter() = default;

void FrameWriter::append(const core::GrainState& s, std::int64_t step, double time) {
  if (s.size() != impl_->n) throw std::runtime_error("frames file: grain count changed during the relaxation");
  std::vector<double> v3(3 * impl_->n), v4(4 * impl_->n);
  auto fill = [&](const std::vector<core::Vec3>& a) {
    for (std::size_t k = 0; k < impl_->n; ++k) {
      v3[3 * k] = a[k].x;
      v3[3 * k + 1] = a[k].y;
      v3[3 * k + 2] = a[k].z;
    }
  };
  fill(s.position);
  impl_->put(impl_->pos, v3, step, time);
  fill(s.velocity);
  impl_->put(impl_->vel, v3, step, time);
  fill(s.angular_velocity);
  impl_->put(impl_->omg, v3, step, time);
  for (std::size_t k = 0; k < impl_->n; ++k) {
    const auto& q = s.orientation[k];
    v4[4 * k] = q.w;
    v4[4 * k + 1] = q.x;
    v4[4 * k + 2] = q.y;
    v4[4 * k + 3] = q.z;
  }
  impl_->put(impl_->ori, v4, step, time);
  ++impl_->frames;
  H5Fflush(impl_->file, H5F_SCOPE_LOCAL);
}

std::int64_t FrameWriter::frames() const { return impl_->frames; }

}  // namespace jamlab::experiments
