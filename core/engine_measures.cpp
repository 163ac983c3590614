// Engine's read-only measures of the current state: diagnostics, the
// contact list and the stability certificate.
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/engine.hpp"
#include "core/force_kernel.hpp"
#include "core/rigid_body.hpp"

namespace jamlab::core {

namespace {
/// ½ ω·L of grain k: ½ I ω² for a sphere, ½ ω·(I_lab ω) for a shaped grain.
double rotational_energy(const GrainState& s, std::size_t k) {
  if (s.spherical(k)) return 0.5 * s.inertia[k] * norm2(s.angular_velocity[k]);
  const Vec3& w = s.angular_velocity[k];
  return 0.5 * dot(w, angular_momentum_lab(s.orientation[k], w, s.principal_inertia[k]));
}
}  // namespace

double Engine::kinetic_ratio(std::size_t k) const {
  const GrainState& s = state_;
  double g = norm(effective_gravity(s.density[k]));
  if (!(g > 0.0)) g = 9.81;  // zero gravity: use standard g as the scale
  const double e = 0.5 * s.mass[k] * norm2(s.velocity[k]) + rotational_energy(s, k);
  return e / (s.mass[k] * g * s.radius[k]);
}

EngineDiagnostics Engine::diagnostics() const {
  EngineDiagnostics d;
  const GrainState& s = state_;
  const std::size_t n = s.size();
  for (std::size_t k = 0; k < n; ++k) {
    d.kinetic_energy += 0.5 * s.mass[k] * norm2(s.velocity[k]) + rotational_energy(s, k);
    d.potential_energy -= s.mass[k] * dot(effective_gravity(s.density[k]), s.position[k]);
  }
  const LawConstants law = make_law_constants(scene_.law);
  const double kn = law.kn, kt = law.kt;
  const auto& pl = kernel_->pairs;
  for (std::size_t p = 0; p < pl.size(); ++p) {
    if (!(pl.flags[p] & kTouching)) continue;
    ++d.contacts;
    d.elastic_energy += 0.5 * kn * pl.overlap[p] * pl.overlap[p] + 0.5 * kt * norm2(pl.spring[p]);
  }
  const auto& wc = kernel_->walls;
  for (std::size_t q = 0; q < wc.flags.size(); ++q) {
    if (!(wc.flags[q] & kTouching)) continue;
    ++d.contacts;
    ++d.wall_contacts;
    d.elastic_energy += 0.5 * kn * wc.overlap[q] * wc.overlap[q] + 0.5 * kt * norm2(wc.spring[q]);
  }
  d.neighbour_pairs = static_cast<std::int64_t>(pl.size());
  d.list_builds = kernel_->builds();
  d.max_overlap_fraction = kernel_->max_overlap_fraction();
  return d;
}

std::vector<ContactRecord> Engine::contacts() const {
  std::vector<ContactRecord> out;
  const auto& pl = kernel_->pairs;
  for (std::size_t p = 0; p < pl.size(); ++p) {
    if (!(pl.flags[p] & kTouching)) continue;
    ContactRecord c;
    c.i = pl.i[p];
    c.j = pl.j[p];
    c.overlap = pl.overlap[p];
    if (state_.spherical(pl.i[p]) && state_.spherical(pl.j[p])) {
      const Vec3 d = kernel_->min_image(state_.position[pl.j[p]] - state_.position[pl.i[p]]);
      c.normal = d / norm(d);
    } else {
      c.normal = pl.normal[p];  // the narrow phase's common normal, not the centre line
    }
    c.force = pl.force[p];
    c.sliding = pl.flags[p] & kSliding;
    out.push_back(c);
  }
  const auto& wc = kernel_->walls;
  const std::size_t n = state_.size();
  for (std::size_t k = 0; k < n; ++k) {
    for (std::size_t w = 0; w < scene_.walls.size(); ++w) {
      const std::size_t slot = w * n + k;
      if (!(wc.flags[slot] & kTouching)) continue;
      ContactRecord c;
      c.i = k;
      c.j = -1;
      c.wall = static_cast<std::uint32_t>(w);
      c.overlap = wc.overlap[slot];
      c.normal = wc.normal[slot];
      c.force = wc.force[slot];
      c.sliding = wc.flags[slot] & kSliding;
      out.push_back(c);
    }
  }
  return out;
}

StabilityCertificate Engine::stability(const StabilityThresholds& t) const {
  StabilityCertificate c;
  const GrainState& s = state_;
  const std::size_t n = s.size();
  c.grains = static_cast<std::int64_t>(n);
  if (n == 0) return c;
  // Force-bearing contacts per grain, and contact-force statistics.
  std::vector<std::int32_t> z(n, 0);
  double fc = 0;
  std::int64_t nc = 0, nslide = 0;
  const auto& pl = kernel_->pairs;
  for (std::size_t p = 0; p < pl.size(); ++p) {
    if (!(pl.flags[p] & kTouching)) continue;
    ++nc;
    ++z[pl.i[p]];
    ++z[pl.j[p]];
    fc += norm(pl.force[p]);
    if (pl.flags[p] & kSliding) ++nslide;
  }
  const auto& wc = kernel_->walls;
  for (std::size_t q = 0; q < wc.flags.size(); ++q) {
    if (!(wc.flags[q] & kTouching)) continue;
    ++nc;
    ++z[q % n];
    fc += norm(wc.force[q]);
    if (wc.flags[q] & kSliding) ++nslide;
  }
  double ke_all = 0, ke_con = 0, fnet = 0, tnet = 0, rsum = 0;
  std::int64_t ncon = 0;
  for (std::size_t k = 0; k < n; ++k) {
    double g = norm(effective_gravity(s.density[k]));
    if (!(g > 0.0)) g = 9.81;  // zero gravity: use standard g as the scale
    const double ratio = kinetic_ratio(k);
    ke_all += ratio;
    // A frozen grain within its wake bounds counts as balanced: its
    // unbalance is the sub-nanometre motion freezing denies it.
    const bool held = held_frozen(k, z[k]);
    const double f = held ? 0.0 : norm(s.force[k]);
    if (z[k] >= t.constrained_contacts) {
      ke_con += ratio;
      ++ncon;
      c.max_force_ratio = std::max(c.max_force_ratio, f / (s.mass[k] * g));
    } else {
      ++c.free_grains;
      c.free_kinetic_ratio = std::max(c.free_kinetic_ratio, ratio);
      c.free_force_ratio = std::max(c.free_force_ratio, f / (s.mass[k] * g));
    }
    fnet += f;
    tnet += held ? 0.0 : norm(s.torque[k]);
    rsum += s.radius[k];
  }
  const double dn = static_cast<double>(n);
  c.contacts = nc;
  c.kinetic_ratio = ncon > 0 ? ke_con / static_cast<double>(ncon) : ke_all / dn;
  if (nc == 0) {
    c.unbalanced_force = c.unbalanced_torque = std::numeric_limits<double>::infinity();
    c.sliding_fraction = 0;
  } else {
    const double mean_fc = fc / static_cast<double>(nc);
    c.unbalanced_force = (fnet / dn) / mean_fc;
    c.unbalanced_torque = (tnet / dn) / (mean_fc * rsum / dn);
    c.sliding_fraction = static_cast<double>(nslide) / static_cast<double>(nc);
  }
  c.passed = c.check(t);
  return c;
}

}  // namespace jamlab::core
