#include <omp.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.hpp"
#include "core/force_kernel.hpp"

namespace jamlab::core {

void ForceKernel::update_neighbours(const GrainState& s, bool force, double max_displacement2) {
  if (force || !list_valid(s.size()) || max_displacement2 > 0.25 * skin_ * skin_) rebuild(s);
}

void ForceKernel::rebuild(const GrainState& s) {
  const std::size_t n = s.size();
  if (wall_damping_.size() != n) refresh_grain_constants(s);
  if (walls.n != n) {
    // First use: size the wall rows.
    const std::size_t w = scene_.walls.size();
    walls.n = n;
    walls.spring.assign(w * n, Vec3{});
    walls.force.assign(w * n, Vec3{});
    walls.overlap.assign(w * n, 0.0);
    walls.normal.assign(w * n, Vec3{});
    walls.flags.assign(w * n, 0);
    walls.warm.assign(any_shaped_ ? w * n : 0, ContactWarmStart{});
  }
  build(s);
}

void ForceKernel::build(const GrainState& s) {
  ++builds_;
  const std::size_t n = s.size();
  pairs.reference = s.position;
  double rmax = 0.0;
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (std::size_t k = 0; k < n; ++k) {
    rmax = std::max(rmax, s.radius[k]);
    const Vec3& p = s.position[k];
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  const double cell = std::max(2.0 * rmax + skin_, 1e-300);
  // Grid: periodic directions span the box exactly with an integer number of
  // cells (>= 3 so the 27 neighbours are distinct); others span the grains.
  int nc[3];
  double org[3], cs[3];
  const double los[3] = {lo.x, lo.y, lo.z}, his[3] = {hi.x, hi.y, hi.z};
  const bool per[3] = {lx_ > 0, ly_ > 0, false};
  const double plo[3] = {scene_.periodic.x_lo, scene_.periodic.y_lo, 0};
  const double plen[3] = {lx_, ly_, 0};
  for (int d = 0; d < 3; ++d) {
    if (per[d]) {
      nc[d] = std::max(1, static_cast<int>(std::floor(plen[d] / cell)));
      org[d] = plo[d];
      cs[d] = plen[d] / nc[d];
    } else {
      const double span = (n == 0) ? 0.0 : his[d] - los[d];
      nc[d] = std::clamp(static_cast<int>(span / cell) + 1, 1, 1 << 10);
      org[d] = los[d];
      cs[d] = std::max(cell, span / nc[d] * (1.0 + 1e-12));
    }
  }
  if ((per[0] && nc[0] < 3) || (per[1] && nc[1] < 3)) {
    throw Error(ErrorKind::InvalidScene,
                "periodic box too small: each periodic side must hold at least 3 cells of "
                "(largest diameter + skin) = " + std::to_string(3 * cell) + " m");
  }
  const std::size_t ncell = static_cast<std::size_t>(nc[0]) * nc[1] * nc[2];
  cell_start_.assign(ncell + 1, 0);
  cell_of_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double p[3] = {s.position[k].x, s.position[k].y, s.position[k].z};
    std::size_t c[3];
    for (int d = 0; d < 3; ++d)
      c[d] = static_cast<std::size_t>(std::clamp(static_cast<int>(std::floor((p[d] - org[d]) / cs[d])), 0, nc[d] - 1));
    cell_of_[k] = static_cast<std::uint32_t>((c[2] * nc[1] + c[1]) * nc[0] + c[0]);
    ++cell_start_[cell_of_[k] + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_items_.resize(n);
  {
    std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t k = 0; k < n; ++k) cell_items_[fill[cell_of_[k]]++] = static_cast<std::uint32_t>(k);
  }

  // Candidate pairs; each thread takes a contiguous block of i (static
  // schedule) and the blocks are concatenated in thread order, so the list is
  // sorted by (i, j) whatever the thread count.
  const int nthreads = n >= scene_.parallel_min_grains ? omp_get_max_threads() : 1;
  thread_i_.resize(nthreads);
  thread_j_.resize(nthreads);
#pragma omp parallel num_threads(nthreads)
  {
    const int t = omp_get_thread_num();
    auto& ti = thread_i_[t];
    auto& tj = thread_j_[t];
    ti.clear();
    tj.clear();
    std::vector<std::uint32_t> cand;
#pragma omp for schedule(static)
    for (std::size_t a = 0; a < n; ++a) {
      cand.clear();
      const std::uint32_t ca = cell_of_[a];
      const int cx = ca % nc[0], cy = (ca / nc[0]) % nc[1], cz = ca / (nc[0] * nc[1]);
      for (int dz = -1; dz <= 1; ++dz) {
        const int z = cz + dz;
        if (z < 0 || z >= nc[2]) continue;
        for (int dy = -1; dy <= 1; ++dy) {
          int y = cy + dy;
          if (y < 0 || y >= nc[1]) {
            if (!per[1]) continue;
            y = (y + nc[1]) % nc[1];
          }
          for (int dx = -1; dx <= 1; ++dx) {
            int x = cx + dx;
            if (x < 0 || x >= nc[0]) {
              if (!per[0]) continue;
              x = (x + nc[0]) % nc[0];
            }
            const std::size_t c = (static_cast<std::size_t>(z) * nc[1] + y) * nc[0] + x;
            for (std::uint32_t q = cell_start_[c]; q < cell_start_[c + 1]; ++q) {
              const std::uint32_t b = cell_items_[q];
              if (b <= a) continue;
              const double cut = s.radius[a] + s.radius[b] + skin_;
              if (norm2(min_image(s.position[b] - s.position[a])) < cut * cut) cand.push_back(b);
            }
          }
        }
      }
      std::sort(cand.begin(), cand.end());
      for (std::uint32_t b : cand) {
        ti.push_back(static_cast<std::uint32_t>(a));
        tj.push_back(b);
      }
    }
  }

  // Merge the new list with the old one to carry the springs of surviving pairs.
  PairList next;
  std::size_t total = 0;
  for (int t = 0; t < nthreads; ++t) total += thread_i_[t].size();
  next.i.reserve(total);
  next.j.reserve(total);
  for (int t = 0; t < nthreads; ++t) {
    next.i.insert(next.i.end(), thread_i_[t].begin(), thread_i_[t].end());
    next.j.insert(next.j.end(), thread_j_[t].begin(), thread_j_[t].end());
  }
  // Carry spring, flags and overlap: an open contact is recognised by its
  // flags, so they must travel with the spring.
  next.spring.assign(total, Vec3{});
  next.overlap.assign(total, 0.0);
  next.flags.assign(total, 0);
  if (any_shaped_) {
    next.warm.assign(total, ContactWarmStart{});
    next.torque_i.assign(total, Vec3{});
    next.torque_j.assign(total, Vec3{});
    next.normal.assign(total, Vec3{});
    next.gap.assign(total, 0.0);
  }
  const bool have_flags = pairs.flags.size() == pairs.size();  // false only before the first build
  std::size_t o = 0;
  for (std::size_t p = 0; p < total && o < pairs.size(); ++p) {
    while (o < pairs.size() && (pairs.i[o] < next.i[p] || (pairs.i[o] == next.i[p] && pairs.j[o] < next.j[p]))) ++o;
    if (o < pairs.size() && pairs.i[o] == next.i[p] && pairs.j[o] == next.j[p]) {
      next.spring[p] = pairs.spring[o];
      if (have_flags) {
        // Not kSettled: the slots' outputs are not carried, so a settled pair
        // is evaluated once more (the same bits, which is why it may be skipped).
        next.flags[p] = static_cast<std::uint8_t>(pairs.flags[o] & ~kSettled);
        next.overlap[p] = pairs.overlap[o];
      } else if (!(pairs.spring[o] == Vec3{})) {
        next.flags[p] = kTouching;  // after an erase: a non-zero spring means a live contact
      }
      if (any_shaped_ && o < pairs.warm.size()) {
        next.warm[p] = pairs.warm[o];
        if (pairs.warm[o].valid) next.flags[p] |= kTouching;  // a warm start only exists for a live contact
      }
    }
  }
  next.damping.resize(total);
  for (std::size_t p = 0; p < total; ++p) {
    const double ma = s.mass[next.i[p]], mb = s.mass[next.j[p]];
    next.damping[p] = contact_damping(law_, zeta_, ma * mb / (ma + mb), dt_, scene_.integration.contact_corrections);
  }
  next.force.assign(total, Vec3{});
  next.moment.assign(total, Vec3{});
  next.reference = std::move(pairs.reference);

  // Per-grain index: the i-side runs (the list is sorted by i) and the
  // j-side CSR in ascending pair order.
  next.i_start.assign(n + 1, 0);
  next.j_start.assign(n + 1, 0);
  for (std::size_t p = 0; p < total; ++p) {
    ++next.i_start[next.i[p] + 1];
    ++next.j_start[next.j[p] + 1];
  }
  for (std::size_t k = 0; k < n; ++k) {
    next.i_start[k + 1] += next.i_start[k];
    next.j_start[k + 1] += next.j_start[k];
  }
  next.j_pair.resize(total);
  {
    std::vector<std::uint32_t> fill(next.j_start.begin(), next.j_start.end() - 1);
    for (std::size_t p = 0; p < total; ++p) next.j_pair[fill[next.j[p]]++] = static_cast<std::uint32_t>(p);
  }
  pairs = std::move(next);
  active_stale_ = true;  // pair indices changed
}

void ForceKernel::erase_grain(std::size_t r, std::size_t n_before) {
  // Pairs: drop those with r, shift indices above r; order is preserved.
  PairList next;
  const std::size_t np = pairs.size();
  for (std::size_t p = 0; p < np; ++p) {
    if (pairs.i[p] == r || pairs.j[p] == r) continue;
    next.i.push_back(pairs.i[p] - (pairs.i[p] > r ? 1 : 0));
    next.j.push_back(pairs.j[p] - (pairs.j[p] > r ? 1 : 0));
    next.spring.push_back(pairs.spring[p]);
    next.flags.push_back(pairs.flags[p]);
    next.overlap.push_back(pairs.overlap[p]);
    if (p < pairs.warm.size()) next.warm.push_back(pairs.warm[p]);
  }
  pairs = std::move(next);  // reference cleared: the next update rebuilds
  wall_damping_.clear();    // refreshed at the next update
  // Walls: remove column r of every row.
  const std::size_t nw = scene_.walls.size();
  WallContacts wc;
  wc.n = n_before - 1;
  for (std::size_t w = 0; w < nw; ++w) {
    for (std::size_t k = 0; k < n_before; ++k) {
      if (k == r) continue;
      const std::size_t slot = w * n_before + k;
      wc.spring.push_back(walls.spring[slot]);
      wc.force.push_back(walls.force[slot]);
      wc.overlap.push_back(walls.overlap[slot]);
      wc.normal.push_back(walls.normal[slot]);
      wc.flags.push_back(walls.flags[slot]);
      if (!walls.warm.empty()) wc.warm.push_back(walls.warm[slot]);
    }
  }
  walls = std::move(wc);
}

void ForceKernel::append_grain(std::size_t n_before) {
  const std::size_t nw = scene_.walls.size();
  WallContacts wc;
  wc.n = n_before + 1;
  for (std::size_t w = 0; w < nw; ++w) {
    for (std::size_t k = 0; k <= n_before; ++k) {
      const bool old = k < n_before;
      const std::size_t slot = w * n_before + k;
      wc.spring.push_back(old ? walls.spring[slot] : Vec3{});
      wc.force.push_back(old ? walls.force[slot] : Vec3{});
      wc.overlap.push_back(old ? walls.overlap[slot] : 0.0);
      wc.normal.push_back(old ? walls.normal[slot] : Vec3{});
      wc.flags.push_back(old ? walls.flags[slot] : 0);
      if (!walls.warm.empty() || any_shaped_) wc.warm.push_back(old && !walls.warm.empty() ? walls.warm[slot] : ContactWarmStart{});
    }
  }
  walls = std::move(wc);
  pairs.reference.clear();  // force a rebuild
  wall_damping_.clear();
}

}  // namespace jamlab::core
