#include "core/force_kernel.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "core/narrow_phase.hpp"
#include "core/rigid_body.hpp"

namespace jamlab::core {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

Vec3 VelocityPredictor::tensor_step(std::size_t k) const {
  return angular_velocity_lab(q[k], h * trq[k], principal[k]);
}

ForceKernel::ForceKernel(const Scene& scene, double skin, double dt)
    : scene_(scene), law_(make_law_constants(scene.law)), skin_(skin), dt_(dt),
      zeta_(damping_ratio(scene.law.restitution)) {
  wall_law_ = law_;
  if (scene.law.wall_friction >= 0.0) wall_law_.mu = scene.law.wall_friction;
  if (scene.periodic.x) lx_ = scene.periodic.x_hi - scene.periodic.x_lo;
  if (scene.periodic.y) ly_ = scene.periodic.y_hi - scene.periodic.y_lo;
}

double ForceKernel::contact_damping(double mstar) const {
  const double cn = law_.two_zeta_sqrt_kn * std::sqrt(mstar);
  if (!scene_.integration.contact_corrections || !(dt_ > 0.0)) return cn;
  return cn * damping_calibration(zeta_, std::sqrt(law_.kn / mstar) * dt_);
}

void ForceKernel::refresh_grain_constants(const GrainState& s) {
  const std::size_t n = s.size();
  wall_damping_.resize(n);
  rmin_ = n ? 1e300 : 1.0;
  for (std::size_t k = 0; k < n; ++k) {
    wall_damping_[k] = contact_damping(s.mass[k]);
    rmin_ = std::min(rmin_, s.radius[k]);
  }
  shaped_.assign(n, 0);
  any_shaped_ = false;
  for (std::size_t k = 0; k < n; ++k) {
    if (s.spherical(k)) continue;
    shaped_[k] = 1;
    any_shaped_ = true;
    const Vec3& ax = s.semi_axes[k];
    rmin_ = std::min(rmin_, std::min(ax.x, std::min(ax.y, ax.z)));
  }
  spin_bound_.assign(n, 1.0);
  for (std::size_t k = 0; k < n; ++k) {
    if (!shaped_[k]) continue;
    const Vec3& I = s.principal_inertia[k];
    spin_bound_[k] = std::max({I.x, I.y, I.z}) / std::min({I.x, I.y, I.z});
  }
  drag_.clear();
  if (any_shaped_ && scene_.fluid.viscosity > 0.0) {
    // Spheroids (a = b, m = 2) get the exact Oberbeck/Perrin resistance; other
    // shapes the sphere of equal volume (docs/physics.md).
    drag_.resize(n);
    const double eta = scene_.fluid.viscosity;
    for (std::size_t k = 0; k < n; ++k) {
      if (!shaped_[k]) continue;
      const Vec3& ax = s.semi_axes[k];
      if (s.exponent[k] == 2.0 && ax.x == ax.y) {
        drag_[k] = spheroid_resistance(ax.x, ax.z, eta);
      } else {
        const double req = std::cbrt(volume(Superellipsoid{ax.x, ax.y, ax.z, s.exponent[k]}) * 3.0 / (4.0 * kPi));
        drag_[k] = equal_volume_sphere_resistance(req, req, eta);
      }
    }
  }
  if (any_shaped_) {
    const std::size_t w = scene_.walls.size();
    if (walls.warm.size() != w * walls.n) walls.warm.assign(w * walls.n, ContactWarmStart{});
  }
}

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
        next.flags[p] = pairs.flags[o];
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
    next.damping[p] = contact_damping(ma * mb / (ma + mb));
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
}


namespace {

/// Record a contact-event impulse in the calling thread's list.
void push_impulse(std::vector<std::vector<ContactImpulse>>& lists, std::size_t a, std::int64_t b, const Vec3& on_a) {
  lists[static_cast<std::size_t>(omp_get_thread_num())].push_back(
      ContactImpulse{static_cast<std::uint32_t>(a), b, on_a});
}

/// One sphere–sphere pair of the list: its force, moment, overlap and flags
/// into its own slots (an open pair's slots to exact +0.0 once). Returns true
/// when the pair touches, with its overlap in `delta_out`. With kScatter (one
/// thread, pairs in ascending order), the pair's force and torques are added
/// to its grains' running sums right away instead of its moment being
/// stored for the per-grain gather: each grain then receives its pairs in
/// ascending pair index, the gather's order, with the gather's arithmetic.
template <bool kScatter>
[[gnu::always_inline]] inline bool sphere_pair(const SpherePairView& v, std::size_t p, double& delta_out) {
  const std::uint32_t a = v.i[p], b = v.j[p];
  const Vec3 d = minimum_image(v.pos[b] - v.pos[a], v.lx, v.ly);
  const double ra = v.radius[a], rb = v.radius[b];
  const double dist2 = norm2(d);
  const double sum = ra + rb;
  const std::uint8_t flags = v.flags[p];
  const bool was_touching = flags & kTouching;
  if (dist2 >= sum * sum) {
    // Open contact: reset its history once, then leave the slot untouched.
    // (An open contact has no history even in a pure evaluation.)
    if (flags) {
      if (v.corrections && was_touching && !v.law.clip_tensile) {
        const Vec3 nrm = d * (1.0 / std::sqrt(dist2));
        // Normal velocities only: for spheres ω × n has no normal part.
        const double vn_half = dot(v.vel[b] - v.vel[a], nrm);
        const double vn_pred = dot(v.ve[b] - v.ve[a], nrm);
        const EventConstants ev = EventConstants::make(v.law, v.im[a] + v.im[b], v.damping[p], v.dt);
        const double j = contact_end_impulse(v.law, ev, v.overlap[p], vn_half, vn_pred, v.h);
        if (j != 0.0) push_impulse(*v.impulses, a, b, -j * nrm);
      }
      v.spring[p] = Vec3{};
      v.force[p] = Vec3{};
      v.moment[p] = Vec3{};
      v.flags[p] = 0;
      v.overlap[p] = 0.0;
    }
    return false;
  }
  const double dist = std::sqrt(dist2);
  const Vec3 nrm = d * (1.0 / dist);
  const double delta = sum - dist;
  // Lever arms from each centre to the contact point, half the overlap in.
  const double la = ra - 0.5 * delta, lb = rb - 0.5 * delta;
  const Vec3 vrel_mid = (v.vel[b] - v.vel[a]) - cross(lb * v.omg[b] + la * v.omg[a], nrm);
  const Vec3 vrel = (v.ve[b] - v.ve[a]) - cross(lb * v.we[b] + la * v.we[a], nrm);
  // A contact's first step: the dashpot is fed the exact isolated contact's
  // velocity at this overlap, and an impulse completes the step's momentum.
  double vn_start = 0.0, p_start = 0.0;
  const bool start = v.corrections && !was_touching &&
                     contact_start(EventConstants::make(v.law, v.im[a] + v.im[b], v.damping[p], v.dt), delta,
                                   dot(vrel_mid, nrm), dot(vrel, nrm), vn_start, p_start);
  const ContactForce cf = evaluate_contact(v.law, nrm, delta, vrel_mid, vrel, v.damping[p], v.dt, v.spring[p],
                                           v.update, start, vn_start);
  if (start) push_impulse(*v.impulses, a, b, -contact_start_impulse(p_start, cf.normal, v.h) * nrm);
  v.force[p] = cf.force;
  const Vec3 moment = cross(nrm, cf.tangential);
  if (kScatter) {
    // The gather's lever R - δ/2 from the stored overlap is this la / lb.
    v.gforce[a] += cf.force;
    v.gtorque[a] += la * moment;
    v.gforce[b] -= cf.force;
    v.gtorque[b] += lb * moment;
  } else {
    v.moment[p] = moment;
  }
  v.overlap[p] = delta;
  v.flags[p] = static_cast<std::uint8_t>(kTouching | (cf.sliding ? kSliding : 0));
  delta_out = delta;
  return true;
}

}  // namespace

SpherePairView ForceKernel::sphere_pair_view(GrainState& s, const Vec3* ve, const Vec3* we, const double* im,
                                             double dt, bool update) {
  SpherePairView v;
  v.i = pairs.i.data();
  v.j = pairs.j.data();
  v.pos = s.position.data();
  v.radius = s.radius.data();
  v.vel = s.velocity.data();
  v.omg = s.angular_velocity.data();
  v.ve = ve;
  v.we = we;
  v.im = im;
  v.spring = pairs.spring.data();
  v.damping = pairs.damping.data();
  v.force = pairs.force.data();
  v.moment = pairs.moment.data();
  v.overlap = pairs.overlap.data();
  v.flags = pairs.flags.data();
  v.law = law_;
  v.lx = lx_;
  v.ly = ly_;
  v.dt = dt;
  v.h = 0.5 * dt;
  v.update = update;
  v.corrections = corrections_;
  v.impulses = &pair_impulses_;
  v.gforce = s.force.data();
  v.gtorque = s.torque.data();
  return v;
}


void ForceKernel::apply_impulses(GrainState& s, const double* im) const {
  Vec3* const vel = s.velocity.data();
  for (const auto* lists : {&pair_impulses_, &wall_impulses_})
    for (const auto& list : *lists)
      for (const ContactImpulse& c : list) {
        vel[c.a] += im[c.a] * c.on_a;
        if (c.b >= 0) vel[static_cast<std::size_t>(c.b)] -= im[static_cast<std::size_t>(c.b)] * c.on_a;
      }
}

bool ForceKernel::open_pair_proven_apart(const GrainState& s, std::size_t p, const Vec3& d, double dt,
                                         NarrowPhaseCounters& counters) {
  const std::uint32_t a = pairs.i[p], b = pairs.j[p];
  // Since the last proof the gap along the separating axis can have shrunk by
  // at most the relative drift plus each body's support change under
  // rotation (bounding radius × angle turned; the spin rate of a free body
  // stays within I_max/I_min of its value at the step's end). The 1.25
  // margin covers rounding. While the bound stays positive: a few flops.
  double& gap = pairs.gap[p];
  gap -= 1.25 * dt *
         (norm(s.velocity[a]) + norm(s.velocity[b]) + s.radius[a] * spin_bound_[a] * norm(s.angular_velocity[a]) +
          s.radius[b] * spin_bound_[b] * norm(s.angular_velocity[b]));
  if (gap > 0.0) {
    ++counters.separated;
    return true;
  }
  gap = 0.0;
  // Else: does last step's separating axis still separate them (one
  // support-function evaluation per body)?
  ContactWarmStart& warm = pairs.warm[p];
  const Vec3 axis = warm.normal;
  warm = ContactWarmStart{};
  if (!(norm2(axis) > 0.5)) return false;
  auto h = [&](std::uint32_t k, const Vec3& n) {
    if (!shaped_[k]) return s.radius[k];
    const Vec3& ax = s.semi_axes[k];
    return support(Superellipsoid{ax.x, ax.y, ax.z, s.exponent[k]}, rotate_inverse(s.orientation[k], n)).h;
  };
  const double phi = h(a, axis) + h(b, -axis) - dot(axis, d);
  if (!(phi < 0.0)) return false;
  ++counters.separated;
  gap = -phi * (1.0 - 1e-9);  // a hair less, for rounding in h and d
  warm.normal = axis;         // keep proving it (valid stays 0: not a contact warm start)
  return true;
}

ForceKernel::PairResult ForceKernel::evaluate_shaped_pair(const GrainState& s, const VelocityPredictor& pred,
                                                         double dt, bool update, std::size_t p,
                                                         NarrowPhaseCounters& counters) {
  PairResult r;
  const std::uint32_t a = pairs.i[p], b = pairs.j[p];
  const Vec3 d = min_image(s.position[b] - s.position[a]);
  const Vec3 xa = s.position[a];
  const Vec3 xb = xa + d;  // b's image next to a
  const double sum = s.radius[a] + s.radius[b];
  ContactGeometry g;
  g.status = ContactStatus::Separated;  // unless the narrow phase says otherwise
  if (!(norm2(d) < sum * sum)) {
    pairs.gap[p] = 0.0;  // bounding spheres apart: open, and no gap bound is tracked
  } else if (!(pairs.flags[p] & kTouching) && open_pair_proven_apart(s, p, d, dt, counters)) {
    // An open pair shown to be still apart. Both proofs only ever conclude
    // "apart", which is exact whichever axis or bound proves it: scratch, not state.
  } else {
    // The narrow phase. A warm start only for a contact that touched in the
    // last evaluation: a new contact gets the cold start (open_pair_proven_apart
    // cleared its warm start), so its answer never depends on whether the pair
    // was listed (and searched) while it was still open.
    pairs.gap[p] = 0.0;  // a gap bound only lives from one proof to the next step
    auto placed = [&](std::uint32_t k, const Vec3& x) {
      const Vec3& ax = s.semi_axes[k];
      return PlacedSuperellipsoid{Superellipsoid{ax.x, ax.y, ax.z, s.exponent[k]}, x, s.orientation[k]};
    };
    ContactWarmStart& warm = pairs.warm[p];
    ContactWarmStart trial = warm;
    if (shaped_[a] && shaped_[b]) {
      g = collide(placed(a, xa), placed(b, xb), trial, counters);
    } else if (shaped_[a]) {
      g = collide_sphere(placed(a, xa), xb, s.radius[b], trial, counters);
    } else {
      // b is the shaped one: its normal points from b to a.
      g = collide_sphere(placed(b, xb), xa, s.radius[a], trial, counters);
      g.normal = -g.normal;
      trial.normal = -trial.normal;
    }
    if (g.status == ContactStatus::Failed) {
      note_failure({a, static_cast<std::int64_t>(b), 0});
      g.touching = false;
    }
    // A touching contact keeps its warm start; an open one its separating
    // axis (flagged invalid). In a pure evaluation nothing is kept.
    if (update) {
      if (g.touching) {
        warm = trial;
      } else {
        warm = ContactWarmStart{};
        if (g.status == ContactStatus::Separated) warm.normal = trial.normal;
      }
    }
  }
  if (!g.touching) {
    if (pairs.flags[p]) {
      pairs.spring[p] = Vec3{};
      pairs.force[p] = Vec3{};
      pairs.moment[p] = Vec3{};
      pairs.torque_i[p] = Vec3{};
      pairs.torque_j[p] = Vec3{};
      pairs.flags[p] = 0;
      pairs.overlap[p] = 0.0;
      pairs.warm[p] = ContactWarmStart{};
    }
    return r;
  }
  const Vec3 nrm = g.normal;
  const double delta = g.depth;
  const Vec3 ra = g.point - xa, rb = g.point - xb;  // lever arms to the contact point
  const Vec3 vrel_mid = (s.velocity[b] + cross(s.angular_velocity[b], rb)) -
                        (s.velocity[a] + cross(s.angular_velocity[a], ra));
  const Vec3 vrel = (pred.v(b) + cross(pred.w(b), rb)) - (pred.v(a) + cross(pred.w(a), ra));
  const ContactForce cf = evaluate_contact(law_, nrm, delta, vrel_mid, vrel, pairs.damping[p], dt,
                                           pairs.spring[p], update);
  r.touching = true;
  r.force = cf.force;
  r.overlap = delta;
  pairs.force[p] = cf.force;
  pairs.torque_i[p] = cross(ra, cf.force);
  pairs.torque_j[p] = cross(rb, -cf.force);
  pairs.normal[p] = nrm;
  pairs.overlap[p] = delta;
  pairs.flags[p] = static_cast<std::uint8_t>(kTouching | (cf.sliding ? kSliding : 0));
  return r;
}

void ForceKernel::note_failure(const NarrowPhaseFailure& f) {
  // Rare by contract; a critical section keeps the list well formed. Its
  // order may vary with threads, so callers sort it before storing it.
#pragma omp critical(jamlab_narrow_failures)
  {
    if (failures_.size() < 64) failures_.push_back(f);
  }
}

double ForceKernel::shaped_wall_forces(const GrainState& s, const Vec3& v_eval, const Vec3& w_eval, double dt,
                                       bool update, std::size_t k, Vec3& f, Vec3& tq,
                                       NarrowPhaseCounters& counters) {
  const std::size_t n = s.size();
  const std::size_t nw = scene_.walls.size();
  const Vec3 x = s.position[k];
  const Vec3& ax = s.semi_axes[k];
  const PlacedSuperellipsoid body{Superellipsoid{ax.x, ax.y, ax.z, s.exponent[k]}, x, s.orientation[k]};
  const double rb = s.radius[k];
  double worst = 0.0;
  for (std::size_t w = 0; w < nw; ++w) {
    const Wall& wall = scene_.walls[w];
    const std::size_t slot = w * n + k;
    ContactGeometry g;
    g.status = ContactStatus::Separated;  // unless the narrow phase says otherwise
    if (wall.kind == Wall::Kind::Plane) {
      if (dot(x - wall.point, wall.normal) < rb) g = collide_plane(body, wall.point, wall.normal, counters);
    } else {
      const double dx = x.x - wall.point.x, dy = x.y - wall.point.y;
      const double inner = wall.radius - rb;
      if (!(inner > 0.0 && dx * dx + dy * dy <= inner * inner)) {
        ContactWarmStart& warm = walls.warm[slot];
        if (!(walls.flags[slot] & kTouching)) warm = ContactWarmStart{};
        ContactWarmStart trial = warm;
        g = collide_cylinder_inside(body, wall.point.x, wall.point.y, wall.radius, trial, counters);
        if (update) warm = g.touching ? trial : ContactWarmStart{};
      }
    }
    if (g.status == ContactStatus::Failed) {
      note_failure({k, -1, w});
      g.touching = false;
    }
    if (!g.touching) {
      if (walls.flags[slot]) walls.open(slot);
      continue;
    }
    const double delta = g.depth;
    worst = std::max(worst, delta);
    const Vec3 nrm = g.normal;  // grain to wall
    const Vec3 r = g.point - x;
    // Wall at rest: velocity of the wall relative to the grain's contact point.
    const Vec3 vrel_mid = -(s.velocity[k] + cross(s.angular_velocity[k], r));
    const Vec3 vrel = -(v_eval + cross(w_eval, r));
    const ContactForce cf = evaluate_contact(wall_law_, nrm, delta, vrel_mid, vrel, wall_damping_[k], dt,
                                             walls.spring[slot], update);
    f += cf.force;
    tq += cross(r, cf.force);
    walls.force[slot] = cf.force;
    walls.overlap[slot] = delta;
    walls.normal[slot] = nrm;
    walls.flags[slot] = static_cast<std::uint8_t>(kTouching | (cf.sliding ? kSliding : 0));
  }
  return worst;
}

namespace {

/// Gravity less buoyancy on grain k (any shape).
[[gnu::always_inline]] inline Vec3 grain_weight(const SphereGrainView& v, std::size_t k) {
  const double m = v.mass[k];
  return (v.rho_f > 0.0 ? m * (1.0 - v.rho_f / v.density[k]) : m) * v.gravity;
}

/// Gravity (less buoyancy) and, in a fluid, Stokes drag and torque of sphere
/// k at velocities vk, wk: the start of its sums.
[[gnu::always_inline]] inline GrainSum sphere_body_forces(const SphereGrainView& v, std::size_t k, const Vec3& vk,
                                                          const Vec3& wk) {
  GrainSum g;
  g.f = grain_weight(v, k);
  if (v.eta > 0.0) {
    const double r = v.radius[k];
    g.f -= (6.0 * kPi * v.eta * r) * vk;
    g.tq -= (8.0 * kPi * v.eta * r * r * r) * wk;
  }
  return g;
}

/// A wall contact of sphere k that touches (delta > 0) or has just opened
/// (delta <= 0, flags set), with unit normal (nx, ny, nz) from the grain
/// towards the wall: its force and torque added to the grain's running sums
/// in v.gforce / v.gtorque, or its history dropped. Out of line, and fed
/// scalars only: few grains touch a wall, and the per-grain loop stays in
/// registers (a Vec3 passed by reference or a sum passed by value would go
/// through the stack for every grain).
[[gnu::noinline]] void sphere_wall_contact(const SphereGrainView& v, std::size_t k, std::size_t slot, double delta,
                                           double nx, double ny, double nz) {
  const Vec3 nrm{nx, ny, nz};
  const Vec3 vk = v.ve[k], wk = v.we[k];
  const bool was_touching = v.wflags[slot] & kTouching;
  if (delta <= 0.0) {
    if (v.corrections && was_touching && !v.law.clip_tensile) {
      const EventConstants ev = EventConstants::make(v.law, v.im[k], v.wall_damping[k], v.dt);
      const double j = contact_end_impulse(v.law, ev, v.woverlap[slot], -dot(v.vel[k], nrm), -dot(vk, nrm), v.h);
      if (j != 0.0) push_impulse(*v.impulses, k, -1, -j * nrm);
    }
    // The contact has opened: drop its history (WallContacts::open).
    v.wspring[slot] = Vec3{};
    v.wflags[slot] = 0;
    v.woverlap[slot] = 0.0;
    if (v.wwarm != nullptr) v.wwarm[slot] = ContactWarmStart{};
    return;
  }
  const double lever = v.radius[k] - 0.5 * delta;
  // Wall at rest: velocity of the wall relative to the grain's contact point.
  const Vec3 vrel_mid = -(v.vel[k] + lever * cross(v.omg[k], nrm));
  const Vec3 vrel = -(vk + lever * cross(wk, nrm));
  double vn_start = 0.0, p_start = 0.0;
  const bool start = v.corrections && !was_touching &&
                     contact_start(EventConstants::make(v.law, v.im[k], v.wall_damping[k], v.dt), delta,
                                   dot(vrel_mid, nrm), dot(vrel, nrm), vn_start, p_start);
  const ContactForce cf = evaluate_contact(v.law, nrm, delta, vrel_mid, vrel, v.wall_damping[k], v.dt,
                                           v.wspring[slot], v.update, start, vn_start);
  if (start) push_impulse(*v.impulses, k, -1, -contact_start_impulse(p_start, cf.normal, v.h) * nrm);
  v.gforce[k] += cf.force;
  v.gtorque[k] += lever * cross(nrm, cf.tangential);
  v.wforce[slot] = cf.force;
  v.woverlap[slot] = delta;
  v.wnormal[slot] = nrm;
  v.wflags[slot] = static_cast<std::uint8_t>(kTouching | (cf.sliding ? kSliding : 0));
}

/// The wall contacts of sphere k, added in scene order to its running sums
/// (v.gforce[k], v.gtorque[k]: body force and pairs so far). Returns the
/// largest wall overlap.
[[gnu::always_inline]] inline double sphere_wall_forces(const SphereGrainView& v, std::size_t k) {
  const double r = v.radius[k];
  const Vec3 x = v.pos[k];
  double worst = 0.0;
  for (std::size_t w = 0; w < v.nw; ++w) {
    const Wall& wall = v.wall[w];
    const std::size_t slot = w * v.n + k;
    const std::uint8_t flags = v.wflags[slot];
    if (wall.kind == Wall::Kind::Plane) {
      const double delta = r - dot(x - wall.point, wall.normal);
      if (delta <= 0.0 && !flags) continue;
      worst = std::max(worst, delta);
      sphere_wall_contact(v, k, slot, delta, -wall.normal.x, -wall.normal.y, -wall.normal.z);
      continue;
    }
    const double dx = x.x - wall.point.x, dy = x.y - wall.point.y;
    const double rho2 = dx * dx + dy * dy;
    const double inner = wall.radius - r;
    // Square-root-free rejection of grains clear of the cylinder. The same
    // test decides in every evaluation (a pure one after a restore too), so
    // the touching state never depends on which path ran; a contact that
    // has just ended only needs its normal for the end event.
    if (inner > 0.0 && rho2 <= inner * inner) {
      if (!flags) continue;
      Vec3 nrm;  // read only by the end event
      if (v.corrections && (flags & kTouching)) {
        const double rho = std::sqrt(rho2);
        nrm = rho > 0.0 ? Vec3{dx, dy, 0.0} * (1.0 / rho) : Vec3{1, 0, 0};
      }
      sphere_wall_contact(v, k, slot, 0.0, nrm.x, nrm.y, nrm.z);
      continue;
    }
    const double rho = std::sqrt(rho2);
    const double delta = rho + r - wall.radius;
    if (delta <= 0.0 && !flags) continue;
    worst = std::max(worst, delta);
    const Vec3 nrm = rho > 0.0 ? Vec3{dx, dy, 0.0} * (1.0 / rho) : Vec3{1, 0, 0};
    sphere_wall_contact(v, k, slot, delta, nrm.x, nrm.y, nrm.z);
  }
  return worst;
}

/// Add sphere k's pair contributions to its sums in ascending pair index:
/// the pairs where it is j (all with i < k), then its own run as i. With
/// kSkipOpen, pairs not touching are skipped; without, added as they are. An
/// open pair's slots hold exact +0.0 (force, moment, overlap), and a running
/// sum that starts from +0.0 (the body force; gravity's zero components are
/// normalised to +0.0) is unchanged bit for bit by adding ±0.0: both give
/// the same bits, which do not depend on which open pairs the Verlet list
/// holds. Skipping wins while few listed pairs touch (falling grains: the
/// branch predicts well), adding everything branch-free wins in a packing.
template <bool kSkipOpen>
[[gnu::always_inline]] inline GrainSum sphere_pair_sums(const PairList& pl, std::size_t k, double rk, GrainSum g) {
  const std::uint32_t* const j_pair = pl.j_pair.data();
  const Vec3* const pf = pl.force.data();
  const Vec3* const pm = pl.moment.data();
  const double* const pov = pl.overlap.data();
  const std::uint8_t* const pfl = pl.flags.data();
  Vec3 f = g.f, tq = g.tq;
  for (std::uint32_t e = pl.j_start[k], end = pl.j_start[k + 1]; e < end; ++e) {
    const std::uint32_t p = j_pair[e];
    if (kSkipOpen && !(pfl[p] & kTouching)) continue;
    // Lever arm R - δ/2, recomputed exactly as the pair kernel computes it.
    const double lever = rk - 0.5 * pov[p];
    f -= pf[p];
    tq += lever * pm[p];
  }
  for (std::uint32_t p = pl.i_start[k], end = pl.i_start[k + 1]; p < end; ++p) {
    if (kSkipOpen && !(pfl[p] & kTouching)) continue;
    const double lever = rk - 0.5 * pov[p];
    f += pf[p];
    tq += lever * pm[p];
  }
  g.f = f;
  g.tq = tq;
  return g;
}

}  // namespace

SphereGrainView ForceKernel::sphere_grain_view(GrainState& s, const Vec3* ve, const Vec3* we, const double* im,
                                               double dt, bool update) {
  SphereGrainView v;
  v.pos = s.position.data();
  v.vel = s.velocity.data();
  v.omg = s.angular_velocity.data();
  v.ve = ve;
  v.we = we;
  v.gforce = s.force.data();
  v.gtorque = s.torque.data();
  v.radius = s.radius.data();
  v.mass = s.mass.data();
  v.density = s.density.data();
  v.im = im;
  v.wall_damping = wall_damping_.data();
  v.wall = scene_.walls.data();
  v.nw = scene_.walls.size();
  v.n = walls.n;
  v.wspring = walls.spring.data();
  v.wforce = walls.force.data();
  v.wnormal = walls.normal.data();
  v.woverlap = walls.overlap.data();
  v.wflags = walls.flags.data();
  v.wwarm = walls.warm.empty() ? nullptr : walls.warm.data();
  v.law = wall_law_;
  v.gravity = scene_.gravity;
  v.rho_f = scene_.fluid.density;
  v.eta = scene_.fluid.viscosity;
  v.dt = dt;
  v.h = 0.5 * dt;
  v.update = update;
  v.corrections = corrections_;
  v.impulses = &wall_impulses_;
  return v;
}

void ForceKernel::compute(GrainState& s, const VelocityPredictor& pred_in, double dt, bool update) {
  const std::size_t n = s.size();
  const bool par = n >= scene_.parallel_min_grains;
  VelocityPredictor pred = pred_in;
  // Velocities at the evaluation time as arrays: the caller's, the state's
  // (a pure evaluation), or computed here once per grain (the same values
  // pred.v(k) and pred.w(k) give).
  if (!pred.predict) {
    pred.v_eval = pred.vel;
    pred.w_eval = pred.omg;
  } else if (pred.v_eval == nullptr || pred.w_eval == nullptr) {
    v_eval_.resize(n);
    w_eval_.resize(n);
#pragma omp parallel for schedule(static) if (par)
    for (std::size_t k = 0; k < n; ++k) {
      v_eval_[k] = pred_in.v(k);
      w_eval_[k] = pred_in.w(k);
    }
    pred.v_eval = v_eval_.data();
    pred.w_eval = w_eval_.data();
  }
  const Vec3* const ve = pred.v_eval;
  const Vec3* const we = pred.w_eval;
  const std::size_t np = pairs.size();
  Vec3* const force = s.force.data();
  Vec3* const torque = s.torque.data();
  double worst = 0.0;
  corrections_ = scene_.integration.contact_corrections && update && pred.predict && pred.im != nullptr;
  {
    const std::size_t nt = static_cast<std::size_t>(par ? omp_get_max_threads() : 1);
    if (pair_impulses_.size() < nt) {
      // Room for a layer of grains landing at once; beyond it a list grows
      // (amortised, and kept for later steps).
      pair_impulses_.resize(nt);
      wall_impulses_.resize(nt);
      for (std::size_t t = 0; t < nt; ++t) {
        pair_impulses_[t].reserve(1024);
        wall_impulses_[t].reserve(1024);
      }
    }
    for (auto& l : pair_impulses_) l.clear();
    for (auto& l : wall_impulses_) l.clear();
  }

  // Pass 1 evaluates every pair into its own slot; pass 2 lets each grain
  // gather its sum in a fixed order: body force and drag, its pairs in
  // ascending pair index, then its walls in scene order. No reductions over
  // forces, no atomics: identical bits for any thread count. On one thread
  // the sphere path scatters instead: the body forces first, then the pair
  // pass adds each pair to its grains' sums as it goes (sphere_pair's
  // kScatter), then the walls. The same sums in the same order, without
  // storing and re-reading a moment per pair;
  // tests/validation/determinism_test.cpp compares the two paths bit for bit.
  std::int64_t touching = 0;  // an integer sum: exact in any order
  const bool scatter = !any_shaped_ && (!par || omp_get_max_threads() == 1);
  if (scatter) {
    const SphereGrainView gv = sphere_grain_view(s, ve, we, corrections_ ? pred.im : nullptr, dt, update);
    for (std::size_t k = 0; k < n; ++k) {
      const GrainSum g = sphere_body_forces(gv, k, ve[k], we[k]);
      force[k] = g.f;
      torque[k] = g.tq;
    }
    const SpherePairView v = sphere_pair_view(s, ve, we, pred.im, dt, update);
    for (std::size_t p = 0; p < np; ++p) {
      double delta = 0.0;
      if (!sphere_pair<true>(v, p, delta)) continue;
      ++touching;
      worst = std::max(worst, delta);
    }
    for (std::size_t k = 0; k < n; ++k) worst = std::max(worst, sphere_wall_forces(gv, k));
  } else if (!any_shaped_) {
#pragma omp parallel if (par)
    {
      const SpherePairView v = sphere_pair_view(s, ve, we, pred.im, dt, update);
#pragma omp for schedule(static) reduction(max : worst) reduction(+ : touching)
      for (std::size_t p = 0; p < np; ++p) {
        double delta = 0.0;
        if (!sphere_pair<false>(v, p, delta)) continue;
        ++touching;
        worst = std::max(worst, delta);
      }
    }
  } else {
    // Scenes with non-spherical grains: pairs with a shaped member go through
    // the narrow phase; sphere pairs keep the analytic kernel and write their
    // torques per member like the shaped pairs do.
    const int nt = par ? omp_get_max_threads() : 1;
    thread_counters_.assign(static_cast<std::size_t>(nt), NarrowPhaseCounters{});
#pragma omp parallel if (par)
    {
      const SpherePairView v = sphere_pair_view(s, ve, we, pred.im, dt, update);
#pragma omp for schedule(static) reduction(max : worst) reduction(+ : touching)
      for (std::size_t p = 0; p < np; ++p) {
        const std::uint32_t a = pairs.i[p], b = pairs.j[p];
        double delta = 0.0;
        if (shaped_[a] | shaped_[b]) {
          const PairResult r = evaluate_shaped_pair(
              s, pred, dt, update, p, thread_counters_[static_cast<std::size_t>(omp_get_thread_num())]);
          if (!r.touching) continue;
          delta = r.overlap;
        } else if (sphere_pair<false>(v, p, delta)) {
          pairs.torque_i[p] = (s.radius[a] - 0.5 * delta) * pairs.moment[p];
          pairs.torque_j[p] = (s.radius[b] - 0.5 * delta) * pairs.moment[p];
        } else {
          if (!(pairs.torque_i[p] == Vec3{}) || !(pairs.torque_j[p] == Vec3{})) {
            pairs.torque_i[p] = Vec3{};
            pairs.torque_j[p] = Vec3{};
          }
          continue;
        }
        ++touching;
        worst = std::max(worst, delta);
      }
    }
  }
  // Fewer than 40% of the listed pairs touching: skip open pairs in the gather.
  const bool sparse = 10 * touching < 4 * static_cast<std::int64_t>(np);
#pragma omp parallel if (par && !scatter)
  if (!scatter) {
    const SphereGrainView v = sphere_grain_view(s, ve, we, corrections_ ? pred.im : nullptr, dt, update);
    if (!any_shaped_) {
#pragma omp for schedule(static) reduction(max : worst)
      for (std::size_t k = 0; k < n; ++k) {
        const Vec3 vk = ve[k], wk = we[k];
        GrainSum g = sphere_body_forces(v, k, vk, wk);
        g = sparse ? sphere_pair_sums<true>(pairs, k, v.radius[k], g) : sphere_pair_sums<false>(pairs, k, v.radius[k], g);
        force[k] = g.f;
        torque[k] = g.tq;
        worst = std::max(worst, sphere_wall_forces(v, k));
      }
    } else {
      const Vec3* const pf = pairs.force.data();
      const std::uint8_t* const pfl = pairs.flags.data();
      const Vec3* const ti = pairs.torque_i.data();
      const Vec3* const tj = pairs.torque_j.data();
#pragma omp for schedule(static) reduction(max : worst)
      for (std::size_t k = 0; k < n; ++k) {
        const Vec3 vk = ve[k], wk = we[k];
        GrainSum g;
        if (shaped_[k]) {
          g.f = grain_weight(v, k);
          if (v.eta > 0.0) {
            g.f += drag_force(s.orientation[k], drag_[k], vk);
            g.tq += drag_torque(s.orientation[k], drag_[k], wk);
          }
        } else {
          g = sphere_body_forces(v, k, vk, wk);
        }
        // Ascending pair index, open pairs skipped (see sphere_pair_sums).
        for (std::uint32_t e = pairs.j_start[k]; e < pairs.j_start[k + 1]; ++e) {
          const std::uint32_t p = pairs.j_pair[e];
          if (!(pfl[p] & kTouching)) continue;
          g.f -= pf[p];
          g.tq += tj[p];
        }
        for (std::uint32_t p = pairs.i_start[k]; p < pairs.i_start[k + 1]; ++p) {
          if (!(pfl[p] & kTouching)) continue;
          g.f += pf[p];
          g.tq += ti[p];
        }
        if (shaped_[k]) {
          NarrowPhaseCounters& c = thread_counters_[static_cast<std::size_t>(omp_get_thread_num())];
          Vec3 f = g.f, tq = g.tq;
          worst = std::max(worst, shaped_wall_forces(s, vk, wk, dt, update, k, f, tq, c));
          force[k] = f;
          torque[k] = tq;
        } else {
          force[k] = g.f;
          torque[k] = g.tq;
          worst = std::max(worst, sphere_wall_forces(v, k));
        }
      }
    }
  }
  max_overlap_fraction_ = worst / rmin_;
  if (any_shaped_)
    for (const auto& c : thread_counters_) counters_.add(c);  // thread order: a fixed order
}

ForceKernel::WorstContact ForceKernel::worst_contact(std::size_t n) const {
  WorstContact w;
  for (std::size_t p = 0; p < pairs.size(); ++p)
    if ((pairs.flags[p] & kTouching) && pairs.overlap[p] > w.overlap) {
      w.overlap = pairs.overlap[p];
      w.a = pairs.i[p];
      w.b = pairs.j[p];
    }
  for (std::size_t q = 0; q < walls.flags.size() && n > 0; ++q)
    if ((walls.flags[q] & kTouching) && walls.overlap[q] > w.overlap) {
      w.overlap = walls.overlap[q];
      w.a = q % n;
      w.b = -1;
      w.wall = q / n;
    }
  return w;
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
