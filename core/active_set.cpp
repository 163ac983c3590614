// The active set's passes of ForceKernel (Integration::active_set, sphere
// scenes): which grains move, which pairs are evaluated, which grains gather
// their sums, and the pair and gather passes over those lists.
#include "core/force_kernel.hpp"
#include "core/sphere_contacts.hpp"

namespace jamlab::core {

using namespace kernel;

void ForceKernel::refresh_active_lists(std::size_t n) {
  if (!active_stale_ && needs_gather_.size() == n) return;
  active_stale_ = false;
  const std::uint8_t* const fz = frozen.data();
  moving_.clear();
  for (std::size_t k = 0; k < n; ++k)
    if (!fz[k]) moving_.push_back(static_cast<std::uint32_t>(k));
  // A pair is evaluated unless both grains are frozen and it was evaluated at
  // rest since; a grain gathers when it moves or one of its pairs is evaluated.
  needs_gather_.assign(n, 0);
  live_pairs_.clear();
  const std::size_t np = pairs.size();
  for (std::size_t p = 0; p < np; ++p) {
    const std::uint32_t a = pairs.i[p], b = pairs.j[p];
    if (fz[a] && fz[b] && (pairs.flags[p] & kSettled)) continue;
    live_pairs_.push_back(static_cast<std::uint32_t>(p));
    needs_gather_[a] = 1;
    needs_gather_[b] = 1;
  }
  if (rest_summed_.size() != n) rest_summed_.assign(n, 0);
  gathered_.clear();
  for (std::size_t k = 0; k < n; ++k) {
    if (!fz[k]) rest_summed_[k] = 0;
    if (!fz[k] || needs_gather_[k] || !rest_summed_[k]) gathered_.push_back(static_cast<std::uint32_t>(k));
  }
}

void ForceKernel::note_rest_sums() {
  // Serial, after the gather pass: every frozen grain gathered has its sums at rest.
  const std::uint8_t* const fz = frozen.data();
  for (const std::uint32_t k : gathered_) {
    if (!fz[k] || rest_summed_[k]) continue;
    rest_summed_[k] = 1;
    if (!needs_gather_[k]) active_stale_ = true;  // it leaves the gathered list
  }
}

double ForceKernel::sphere_passes_active(GrainState& s, const VelocityPredictor& pred, double dt, bool par,
                                         bool track) {
  const std::size_t nl = live_pairs_.size(), ng = gathered_.size();
  const std::uint32_t* const live = live_pairs_.data();
  const std::uint32_t* const list = gathered_.data();
  const std::uint8_t* const fz = frozen.data();
  const Vec3* const ve = pred.v_eval;
  const Vec3* const we = pred.w_eval;
  Vec3* const force = s.force.data();
  Vec3* const torque = s.torque.data();
  ThreadPartial* const part = partials(par);
  int team = 1;
  // One parallel region for both passes, as in sphere_passes: per-thread
  // maxima, counts and flags, exact in any order of combination.
#pragma omp parallel if (par)
  {
    const int t = omp_get_thread_num();
    if (t == 0) team = omp_get_num_threads();
    const SpherePairView v = sphere_pair_view(s, ve, we, pred.im, dt, true);
    // Two frozen grains: zero velocities, so no increment and no event; no
    // update either, so the evaluation is a function of positions and
    // springs alone and repeats bit for bit (the skip is exact).
    SpherePairView at_rest = v;
    at_rest.update = false;
    at_rest.corrections = false;
    double worst = 0.0, closing = 0.0;
    std::int64_t touching = 0;
    bool settled = false;
    // One pair; a pair of two frozen grains closes at zero speed, so it is
    // left out of the closing speed as the engine's scan leaves it out.
    auto one = [&](std::size_t p, auto with_closing) {
      const bool rest = fz[v.i[p]] && fz[v.j[p]];
      double delta = 0.0;
      const bool touches = rest ? sphere_pair<false>(at_rest, p, delta)
                                : sphere_pair<false, decltype(with_closing)::value>(v, p, delta, closing);
      if (rest) {
        v.flags[p] |= kSettled;
        settled = true;
      }
      if (!touches) return;
      ++touching;
      worst = std::max(worst, delta);
    };
    if (track) {
#pragma omp for schedule(static) nowait
      for (std::size_t e = 0; e < nl; ++e) one(live[e], std::true_type{});
    } else {
#pragma omp for schedule(static) nowait
      for (std::size_t e = 0; e < nl; ++e) one(live[e], std::false_type{});
    }
    part[t].pair_worst = worst;
    part[t].touching = touching;
    part[t].settled = settled;
    // Every pair's slots are written before any grain sums them.
#pragma omp barrier
    const bool sparse = sparse_gather(part, nl);
    const SphereGrainView g = sphere_grain_view(s, ve, we, corrections_ ? pred.im : nullptr, dt, true);
    SphereGrainView g_rest = g;  // a frozen grain's walls: as its pairs at rest
    g_rest.update = false;
    g_rest.corrections = false;
    double grain_worst = 0.0;
#pragma omp for schedule(static) nowait
    for (std::size_t e = 0; e < ng; ++e) {
      const std::size_t k = list[e];
      const SphereGrainView& gk = fz[k] ? g_rest : g;
      GrainSum sum = sphere_body_forces(gk, k, ve[k], we[k]);
      sum = sparse ? sphere_pair_sums<true>(pairs, k, gk.radius[k], sum)
                   : sphere_pair_sums<false>(pairs, k, gk.radius[k], sum);
      force[k] = sum.f;
      torque[k] = sum.tq;
      grain_worst = std::max(grain_worst, sphere_wall_forces(gk, k));
      // A frozen grain is at rest: its walls close at zero speed.
      if (track && !fz[k]) walls_closing_speed(g.wall, g.nw, g.pos[k], g.vel[k], g.radius[k], closing);
    }
    part[t].grain_worst = grain_worst;
    part[t].closing = closing;
  }
  double worst = 0.0, closing = 0.0;
  bool settled = false;
  for (int u = 0; u < team; ++u) {
    worst = std::max({worst, part[u].pair_worst, part[u].grain_worst});
    closing = std::max(closing, part[u].closing);
    settled = settled || part[u].settled;
  }
  closing_ = closing;
  if (settled) active_stale_ = true;  // the settled pairs leave the lists
  return worst;
}

}  // namespace jamlab::core
