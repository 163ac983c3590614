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

double ForceKernel::sphere_pairs_active(GrainState& s, const VelocityPredictor& pred, double dt, bool par,
                                        bool track, std::int64_t& touching_out) {
  const std::size_t nl = live_pairs_.size();
  const std::uint32_t* const live = live_pairs_.data();
  const std::uint8_t* const fz = frozen.data();
  double worst = 0.0;
  std::int64_t touching = 0;
  bool settled = false;
  double closing = 0.0;
#pragma omp parallel if (par)
  {
    const SpherePairView v = sphere_pair_view(s, pred.v_eval, pred.w_eval, pred.im, dt, true);
    // Two frozen grains: zero velocities, so no increment and no event; no
    // update either, so the evaluation is a function of positions and
    // springs alone and repeats bit for bit (the skip is exact).
    SpherePairView at_rest = v;
    at_rest.update = false;
    at_rest.corrections = false;
    // One pair; a pair of two frozen grains closes at zero speed, so it is
    // left out of the closing speed as the engine's scan leaves it out.
    auto one = [&](std::size_t p, auto with_closing, double& delta, double& c, bool& settled_here) {
      const bool rest = fz[v.i[p]] && fz[v.j[p]];
      const bool touches = rest ? sphere_pair<false>(at_rest, p, delta)
                                : sphere_pair<false, decltype(with_closing)::value>(v, p, delta, c);
      if (rest) {
        v.flags[p] |= kSettled;
        settled_here = true;
      }
      return touches;
    };
    if (track) {
#pragma omp for schedule(static) reduction(max : worst, closing) reduction(+ : touching) reduction(|| : settled)
      for (std::size_t e = 0; e < nl; ++e) {
        double delta = 0.0;
        if (!one(live[e], std::true_type{}, delta, closing, settled)) continue;
        ++touching;
        worst = std::max(worst, delta);
      }
    } else {
#pragma omp for schedule(static) reduction(max : worst) reduction(+ : touching) reduction(|| : settled)
      for (std::size_t e = 0; e < nl; ++e) {
        double delta = 0.0, unused = 0.0;
        if (!one(live[e], std::false_type{}, delta, unused, settled)) continue;
        ++touching;
        worst = std::max(worst, delta);
      }
    }
  }
  closing_ = std::max(closing_, closing);
  if (settled) active_stale_ = true;  // the settled pairs leave the lists
  touching_out = touching;
  return worst;
}

double ForceKernel::sphere_gather_active(GrainState& s, const VelocityPredictor& pred, double dt, bool par,
                                         bool track, bool sparse) {
  const std::size_t ng = gathered_.size();
  const std::uint32_t* const list = gathered_.data();
  const std::uint8_t* const fz = frozen.data();
  const Vec3* const ve = pred.v_eval;
  const Vec3* const we = pred.w_eval;
  Vec3* const force = s.force.data();
  Vec3* const torque = s.torque.data();
  double worst = 0.0, closing = 0.0;
#pragma omp parallel if (par)
  {
    const SphereGrainView v = sphere_grain_view(s, ve, we, corrections_ ? pred.im : nullptr, dt, true);
    SphereGrainView at_rest = v;  // a frozen grain's walls: as its pairs at rest
    at_rest.update = false;
    at_rest.corrections = false;
#pragma omp for schedule(static) reduction(max : worst, closing)
    for (std::size_t e = 0; e < ng; ++e) {
      const std::size_t k = list[e];
      const SphereGrainView& g = fz[k] ? at_rest : v;
      GrainSum sum = sphere_body_forces(g, k, ve[k], we[k]);
      sum = sparse ? sphere_pair_sums<true>(pairs, k, g.radius[k], sum)
                   : sphere_pair_sums<false>(pairs, k, g.radius[k], sum);
      force[k] = sum.f;
      torque[k] = sum.tq;
      worst = std::max(worst, sphere_wall_forces(g, k));
      // A frozen grain is at rest: its walls close at zero speed.
      if (track && !fz[k]) walls_closing_speed(v.wall, v.nw, v.pos[k], v.vel[k], v.radius[k], closing);
    }
  }
  closing_ = std::max(closing_, closing);
  return worst;
}

}  // namespace jamlab::core
