/// \file restitution_scope_test.cpp
/// The scope of README's restitution claim, case by case, each against its
/// own analytic (or reference-integrator) expectation:
///
/// - low restitution (e = 0.05, 0.01), head-on, every onset phase: the
///   corrections' series lose accuracy as ζ grows (docs/physics.md gives the
///   bounds this file holds);
/// - a sphere bouncing on the floor under gravity, where the isolated
///   oscillator's e is not the answer: the contact oscillates about the
///   static overlap δ_s = m g / k_n and ends at δ = 0, not at δ = δ_s;
/// - unequal spheres (radius ratio 2, density ratio 1/2) at the engine's
///   default dt, whose t_c/dt is then not an integer;
/// - a grain in several contacts at once, where the start and end events
///   assume an isolated pair that does not exist: three spheres in a line hit
///   symmetrically (closed form) and a sphere resting on the floor hit from
///   above (a fine-step reference integrator with located events).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "tests/validation/validation_support.hpp"

namespace jamlab::validation {
namespace {

/// Approach speed of the head-on collisions [m/s] (δ/R ~ 1e-3).
constexpr double kSpeed = 0.1;
/// Onset phases swept (a packing samples every phase).
constexpr int kPhases = 40;

/// Restitution of a head-on pair collision of spheres (radius, density) a and
/// b approaching at kSpeed, no gravity, contact starting `phase` of a step after
/// three steps; dt = t_c(m*)/ratio, or the engine's default when ratio == 0.
double pair_restitution(double e, double phase, double ratio, double ra = kRadius, double rb = kRadius,
                        double rho_a = kDensity, double rho_b = kDensity) {
  Scene sc = zero_gravity_scene(e, 0.5);
  const double ma = sphere_mass(ra, rho_a), mb = sphere_mass(rb, rho_b);
  const double mstar = ma * mb / (ma + mb);
  if (ratio > 0) sc.integration.dt = analytic_contact_time(e, mstar) / ratio;
  GrainSpec a, b;
  a.radius = ra;
  a.density = rho_a;
  b.radius = rb;
  b.density = rho_b;
  // Momentum zero: v_a = +v m_b/(m_a+m_b), v_b = -v m_a/(m_a+m_b).
  a.velocity = {kSpeed * mb / (ma + mb), 0, 0};
  b.velocity = {-kSpeed * ma / (ma + mb), 0, 0};
  // dt is known before the engine is built only when given; build once to read the default.
  double dt = sc.integration.dt;
  if (!(dt > 0)) {
    a.position = {-ra - 1.0, 0, 0};
    b.position = {rb + 1.0, 0, 0};
    dt = Engine(sc, {a, b}).dt();
  }
  const double gap = kSpeed * dt * (3.0 + phase);
  a.position = {-ra - gap * mb / (ma + mb), 0, 0};
  b.position = {rb + gap * ma / (ma + mb), 0, 0};
  Engine en(sc, {a, b});
  EXPECT_TRUE(run_through_contact(en, [&] { return pair_overlap(en); }, 2000));
  const auto& g = en.grains();
  return (g.velocity[1].x - g.velocity[0].x) / kSpeed;
}

/// Restitution of a sphere hitting the floor head-on at kSpeed, no gravity.
double wall_restitution(double e, double phase, double ratio) {
  Scene sc = zero_gravity_scene(e, 0.5);
  sc.walls = {Wall::floor(0.0)};
  sc.integration.dt = analytic_contact_time(e, sphere_mass()) / ratio;
  GrainSpec g;
  g.position = {0, 0, kRadius + kSpeed * sc.integration.dt * (3.0 + phase)};
  g.velocity = {0, 0, -kSpeed};
  Engine en(sc, {g});
  EXPECT_TRUE(run_through_contact(en, [&] { return floor_overlap(en); }, 2000));
  return en.grains().velocity[0].z / kSpeed;
}

/// Onset phase i of kPhases.
double phase_of(int i) { return (i + 0.5) / kPhases; }

// ---------------------------------------------------------------------------
// Low restitution.

/// Bounds at t_c/50 over every onset phase (docs/physics.md, "Accuracy of the
/// restitution"): measured 2026-12-20 on the engine, worst over 40 phases,
/// pair and wall alike, 3.0e-4 (e = 0.05) and 1.6e-3 (e = 0.01), where the
/// 1-D model of scripts/restitution-model.py gives 1.4e-3 and 7.4e-3. The
/// brief's 1e-3 therefore holds down to e = 0.05 and not at e = 0.01, held
/// to 2e-3.
constexpr double kLowBound005 = 1.0e-3;
constexpr double kLowBound001 = 2.0e-3;

TEST(RestitutionScope, LowRestitutionAtEveryOnsetPhase) {
  for (double e : {0.05, 0.01}) {
    double worst_pair = 0, worst_wall = 0;
    for (int i = 0; i < kPhases; ++i) {
      worst_pair = std::max(worst_pair, rel_err(pair_restitution(e, phase_of(i), 50.0), e));
      worst_wall = std::max(worst_wall, rel_err(wall_restitution(e, phase_of(i), 50.0), e));
    }
    std::printf("[measure] low restitution e=%.2f t_c/50 worst rel_err over %d phases: pair %.3e wall %.3e\n",
                e, kPhases, worst_pair, worst_wall);
    const double bound = e >= 0.05 ? kLowBound005 : kLowBound001;
    EXPECT_LT(worst_pair, bound) << "e = " << e;
    EXPECT_LT(worst_wall, bound) << "e = " << e;
  }
}

// ---------------------------------------------------------------------------
// Under gravity.

/// Rebound/impact speed of a sphere on the floor under gravity g, from the
/// closed form: with δ = R - z, m δ'' = -k δ - C δ' + m g, i.e. x = δ - δ_s
/// (δ_s = m g / k) is a damped oscillator x = e^{-ζω t}(A cos ω_d t + B sin ω_d t)
/// with x(0) = -δ_s, x'(0) = v_in. The contact ends at the first t > 0 where
/// δ = 0 while opening (bracketed after the peak, bisected to round-off);
/// the rebound speed is -δ'(t_end). For g = 0 this is e.
double gravity_bounce_restitution(double e, double v_in, double g, double m = sphere_mass()) {
  const double zeta = zeta_of(e);
  const double w = std::sqrt(kStiffness / m), wd = w * std::sqrt(1.0 - zeta * zeta);
  const double ds = m * g / kStiffness;
  const double A = -ds, B = (v_in + zeta * w * A) / wd;
  auto x = [&](double t) { return std::exp(-zeta * w * t) * (A * std::cos(wd * t) + B * std::sin(wd * t)); };
  auto xd = [&](double t) {
    const double c = std::cos(wd * t), s = std::sin(wd * t);
    return std::exp(-zeta * w * t) * (-zeta * w * (A * c + B * s) + wd * (-A * s + B * c));
  };
  auto delta = [&](double t) { return x(t) + ds; };
  // δ > 0 from t = 0+ until the end; scan at 1/1000 of the half period for the sign change.
  const double half = kPi / wd;
  double lo = 1e-3 * half, hi = lo;
  while (delta(hi) > 0.0) {
    lo = hi;
    hi += 1e-3 * half;
    if (hi > 10.0 * half) return std::nan("");  // it never leaves: no rebound
  }
  for (int k = 0; k < 200 && hi - lo > 0; ++k) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    (delta(mid) > 0.0 ? lo : hi) = mid;
  }
  return -xd(0.5 * (lo + hi)) / v_in;
}

/// A sphere released above the floor with speed v0 downward under gravity:
/// rebound/impact speed at δ = 0, from the free-flight invariant v² + 2 g z
/// (velocity Verlet integrates a constant force exactly).
double engine_gravity_bounce(double e, double v_in, double phase) {
  Scene sc;
  sc.gravity = {0, 0, -kG};
  sc.law.kn = kStiffness;
  sc.law.restitution = e;
  sc.law.friction = 0.5;
  sc.threads = 1;
  sc.walls = {Wall::floor(0.0)};
  GrainSpec g;
  g.position = {0, 0, 1.0};
  const double dt = Engine(sc, {g}).dt();  // the default dt
  const double t_touch = dt * (3.0 + phase);
  const double v0 = v_in - kG * t_touch;  // speed at release, so that it is v_in at the touch
  g.position = {0, 0, kRadius + v0 * t_touch + 0.5 * kG * t_touch * t_touch};
  g.velocity = {0, 0, -v0};
  Engine en(sc, {g});
  EXPECT_TRUE(run_through_contact(en, [&] { return floor_overlap(en); }, 2000));
  const double vz = en.grains().velocity[0].z, z = en.grains().position[0].z;
  return std::sqrt(vz * vz + 2.0 * kG * (z - kRadius)) / v_in;
}

/// Under gravity the rebound differs from e by O(g / (ω v)): 16 % at e = 0.1
/// and 0.1 m/s, 64 % at 0.03 m/s (the grain barely leaves: below about
/// 0.025 m/s at e = 0.1 it does not), 1.5 % and 5.3 % at e = 0.5, 0.17 % and
/// 0.57 % at e = 0.9; the expectation is the closed form with gravity.
/// Measured 2026-12-20, worst relative error of the rebound over 20 onset
/// phases at the default dt (t_c(wall)/70.7): 1.5e-4 and 2.0e-3 (e = 0.1 at
/// 0.1 and 0.03 m/s), 1.6e-5 and 3.8e-5 (e = 0.5), 2.9e-6 and 4.1e-6
/// (e = 0.9). Held to the brief's 1e-3, except the near-sticking e = 0.1 at
/// 0.03 m/s (rebound 3.6 % of the impact speed; the events' series ignore
/// gravity), held to kNearStickingBound; and every case to 1e-4 of the
/// impact speed.
constexpr double kNearStickingBound = 2.5e-3;

TEST(RestitutionScope, BounceOnTheFloorUnderGravity) {
  constexpr int kGravityPhases = 20;
  for (double e : {0.1, 0.5, 0.9}) {
    for (double v : {0.1, 0.03}) {
      const double expected = gravity_bounce_restitution(e, v, kG);
      ASSERT_TRUE(std::isfinite(expected)) << "no rebound at e = " << e << " v = " << v;
      EXPECT_LT(rel_err(gravity_bounce_restitution(e, v, 0.0), e), 1e-12) << "the closed form without gravity is e";
      double worst = 0;
      for (int i = 0; i < kGravityPhases; ++i)
        worst = std::max(worst, rel_err(engine_gravity_bounce(e, v, (i + 0.5) / kGravityPhases), expected));
      std::printf("[measure] gravity bounce e=%.1f v=%.2f: expected %.6f (e itself off by %.2e), worst rel_err "
                  "over %d phases %.3e\n",
                  e, v, expected, rel_err(expected, e), kGravityPhases, worst);
      // The test tells gravity's effect from none: e itself would fail it.
      EXPECT_GT(rel_err(expected, e), 10.0 * worst) << "e = " << e << " v = " << v;
      EXPECT_LT(worst, e <= 0.1 && v < 0.05 ? kNearStickingBound : 1e-3) << "e = " << e << " v = " << v;
      EXPECT_LT(worst * expected, 1e-4) << "error relative to the impact speed, e = " << e << " v = " << v;
    }
  }
}

// ---------------------------------------------------------------------------
// Unequal spheres.

/// Radius ratio 2 and density ratio 1/2 (mass ratio 4), at the engine's
/// default dt (t_c/dt = 63.2 for this pair: t_c of the lightest pair, two
/// small spheres, over 50) and at t_c/50 of the pair itself: e exactly (the
/// relative coordinate of an isolated pair is the oscillator with m*).
TEST(RestitutionScope, UnequalSpheresAtEveryOnsetPhase) {
  for (double e : {0.1, 0.5, 0.9}) {
    for (double ratio : {0.0, 50.0}) {
      double worst = 0;
      for (int i = 0; i < kPhases; ++i)
        worst = std::max(worst, rel_err(pair_restitution(e, phase_of(i), ratio, kRadius, 2.0 * kRadius, kDensity,
                                                         0.5 * kDensity),
                                        e));
      std::printf("[measure] unequal spheres (R, 2R; rho, rho/2) e=%.1f %s worst rel_err over %d phases %.3e\n", e,
                  ratio > 0 ? "t_c/50" : "default dt", kPhases, worst);
      EXPECT_LT(worst, 1e-3) << "e = " << e << " ratio " << ratio;
    }
  }
}

// ---------------------------------------------------------------------------
// A grain in several contacts.

/// Three equal spheres in a line, the middle one at rest, the outer two
/// closing on it at v from both sides, touching in the same step. By symmetry
/// the middle sphere never moves, so each outer sphere meets a fixed body:
/// mass m, not the pair's m* = m/2 the contact's C_n = 2ζ sqrt(m* k) and the
/// events are built for. Its continuous answer is the oscillator with
/// ζ' = C_n / (2 sqrt(m k)) = ζ/√2: e' = exp(-π ζ'/sqrt(1 - ζ'²)) (0.215
/// for e = 0.1, 0.613 for 0.5, 0.928 for 0.9). The events, built for m*, are
/// then off, and the error is first order in dt (multi_contact_bound).
double symmetric_three_expected(double e) {
  const double z = zeta_of(e) / std::sqrt(2.0);
  return std::exp(-kPi * z / std::sqrt(1.0 - z * z));
}

/// Relative error bounds for a grain in several contacts at the default dt:
/// the events assume an isolated pair (docs/physics.md). Measured 2026-12-20,
/// worst over 20 phases: 1.25e-3 (e = 0.1), 5.3e-4 (0.5), 7.2e-5 (0.9);
/// the plain scheme 3.5e-2, 1.2e-2, 1.6e-3.
double multi_contact_bound(double e) { return e <= 0.1 ? 1.6e-3 : 1.0e-3; }

TEST(RestitutionScope, SymmetricThreeSphereLine) {
  constexpr int kMultiPhases = 20;
  for (double e : {0.1, 0.5, 0.9}) {
    const double expected = symmetric_three_expected(e);
    double worst = 0, worst_plain = 0, middle = 0;
    for (bool corrections : {true, false}) {
      for (int i = 0; i < kMultiPhases; ++i) {
        const double phase = (i + 0.5) / kMultiPhases;
        Scene sc = zero_gravity_scene(e, 0.5);
        sc.integration.contact_corrections = corrections;
        GrainSpec a, b, c;
        a.position = {-3 * kRadius, 0, 0};
        c.position = {3 * kRadius, 0, 0};
        const double dt = Engine(sc, {a, b, c}).dt();
        const double gap = kSpeed * dt * (3.0 + phase);
        a.position = {-2 * kRadius - gap, 0, 0};
        a.velocity = {kSpeed, 0, 0};
        c.position = {2 * kRadius + gap, 0, 0};
        c.velocity = {-kSpeed, 0, 0};
        Engine en(sc, {a, b, c});
        EXPECT_TRUE(run_through_contact(en, [&] { return pair_overlap(en, 0, 1); }, 2000));
        en.step(5);
        const auto& g = en.grains();
        ASSERT_EQ(en.diagnostics().contacts, 0) << "still touching";
        const double r = 0.5 * (g.velocity[2].x - g.velocity[0].x) / kSpeed;
        (corrections ? worst : worst_plain) = std::max(corrections ? worst : worst_plain, rel_err(r, expected));
        if (corrections) middle = std::max(middle, std::abs(g.velocity[1].x) / kSpeed);
      }
    }
    std::printf("[measure] symmetric three-sphere line e=%.1f: expected %.6f, worst rel_err over %d phases "
                "%.3e (plain scheme %.3e), |v_middle|/v %.1e\n",
                e, expected, kMultiPhases, worst, worst_plain, middle);
    EXPECT_LT(worst, multi_contact_bound(e)) << "e = " << e;
    EXPECT_GT(worst_plain, 10.0 * worst) << "the corrections do not act here";
    EXPECT_LT(middle, 1e-12) << "the middle sphere moved";
  }
}

/// 1-D reference for spheres on a line above a floor at z = 0 (no gravity):
/// linear spring-dashpot contacts with the law's C_n = 2ζ sqrt(m* k),
/// classical RK4 at h = t_c/4000 with the active contacts frozen over a step
/// and every opening or closing located by bisection of the step (so each
/// step integrates a smooth linear ODE; SphereOnTheFloorHitFromAbove checks
/// that h = t_c/1000 gives the same answer to 1e-9 of v; measured 4e-12).
struct LineReference {
  std::vector<double> z, v, m, r;
  double e = 0.5;

  /// Contacts: 0 = floor–sphere 0, k = sphere k-1 – sphere k. Overlap and rate.
  double overlap(const std::vector<double>& zz, std::size_t k) const {
    return k == 0 ? r[0] - zz[0] : r[k - 1] + r[k] - (zz[k] - zz[k - 1]);
  }
  double damping(std::size_t k) const {
    const double ms = k == 0 ? m[0] : m[k - 1] * m[k] / (m[k - 1] + m[k]);
    return 2.0 * zeta_of(e) * std::sqrt(ms * kStiffness);
  }
  void accel(const std::vector<double>& zz, const std::vector<double>& vv, const std::vector<char>& on,
             std::vector<double>& a) const {
    const std::size_t n = zz.size();
    std::fill(a.begin(), a.end(), 0.0);
    for (std::size_t k = 0; k < n; ++k) {
      if (!on[k]) continue;
      const double d = overlap(zz, k);
      const double dd = k == 0 ? -vv[0] : -(vv[k] - vv[k - 1]);
      const double f = kStiffness * d + damping(k) * dd;  // repulsive > 0
      if (k == 0) {
        a[0] += f / m[0];
      } else {
        a[k] += f / m[k];
        a[k - 1] -= f / m[k - 1];
      }
    }
  }
  /// One RK4 step of length h with the active set `on`.
  void rk4(std::vector<double>& zz, std::vector<double>& vv, const std::vector<char>& on, double h) const {
    const std::size_t n = zz.size();
    std::vector<double> a1(n), a2(n), a3(n), a4(n), z2(n), v2(n), z3(n), v3(n), z4(n), v4(n);
    accel(zz, vv, on, a1);
    for (std::size_t i = 0; i < n; ++i) z2[i] = zz[i] + 0.5 * h * vv[i], v2[i] = vv[i] + 0.5 * h * a1[i];
    accel(z2, v2, on, a2);
    for (std::size_t i = 0; i < n; ++i) z3[i] = zz[i] + 0.5 * h * v2[i], v3[i] = vv[i] + 0.5 * h * a2[i];
    accel(z3, v3, on, a3);
    for (std::size_t i = 0; i < n; ++i) z4[i] = zz[i] + h * v3[i], v4[i] = vv[i] + h * a3[i];
    accel(z4, v4, on, a4);
    for (std::size_t i = 0; i < n; ++i) {
      zz[i] += h / 6.0 * (vv[i] + 2 * v2[i] + 2 * v3[i] + v4[i]);
      vv[i] += h / 6.0 * (a1[i] + 2 * a2[i] + 2 * a3[i] + a4[i]);
    }
  }
  /// Run for time T.
  void run(double T, double h) {
    const std::size_t n = z.size();
    std::vector<char> on(n);
    for (std::size_t k = 0; k < n; ++k) on[k] = overlap(z, k) > 0.0;
    double t = 0;
    while (t < T) {
      std::vector<double> z1 = z, v1 = v;
      rk4(z1, v1, on, h);
      // First contact whose state flips within the step.
      double step = h;
      bool flipped = false;
      for (std::size_t k = 0; k < n; ++k)
        if ((overlap(z1, k) > 0.0) != static_cast<bool>(on[k])) flipped = true;
      if (flipped) {
        double lo = 0, hi = h;
        for (int it = 0; it < 80; ++it) {
          const double mid = 0.5 * (lo + hi);
          std::vector<double> zm = z, vm = v;
          rk4(zm, vm, on, mid);
          bool any = false;
          for (std::size_t k = 0; k < n; ++k)
            if ((overlap(zm, k) > 0.0) != static_cast<bool>(on[k])) any = true;
          (any ? hi : lo) = mid;
        }
        step = hi;
        z1 = z, v1 = v;
        rk4(z1, v1, on, step);
      }
      z = z1, v = v1;
      t += step;
      for (std::size_t k = 0; k < n; ++k) on[k] = overlap(z, k) > 0.0;
    }
  }
};

/// The contact events' guards, replicated from docs/physics.md on the
/// engine's state before a step (x, v and the last forces F; the half-step
/// velocity is v + (dt/2) F/m, the prediction v + dt F/m, the drift
/// x + dt v_half): a start event applies while the contact closes and the
/// other forces change its normal velocity over half a step by at most half
/// of it (and the series' g >= 0), an end event while it separates at the
/// full-step speed s and h |a_ext| <= s/2. Counted per kind, so a test can
/// show that the case it covers is one where the corrections switch off.
struct EventCounts {
  int start_applied = 0, start_skipped = 0, end_applied = 0, end_skipped = 0;
};

/// Spheres on the z axis above the floor z = 0: contact 0 is floor–sphere 0,
/// contact k is sphere k-1 – sphere k. Counts the events of the next step.
void count_events(const Engine& en, double e, EventCounts& c) {
  const auto& g = en.grains();
  const std::size_t n = g.size();
  const double dt = en.dt(), h = 0.5 * dt;
  std::vector<double> vh(n), vp(n), zn(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double a = g.force[i].z / g.mass[i];
    vh[i] = g.velocity[i].z + h * a;
    vp[i] = g.velocity[i].z + dt * a;
    zn[i] = g.position[i].z + dt * vh[i];
  }
  for (std::size_t k = 0; k < n; ++k) {
    double d_old, d_new, vnh, vnp, mstar;
    if (k == 0) {
      d_old = g.radius[0] - g.position[0].z, d_new = g.radius[0] - zn[0];
      vnh = vh[0], vnp = vp[0], mstar = g.mass[0];
    } else {
      const double rr = g.radius[k - 1] + g.radius[k];
      d_old = rr - (g.position[k].z - g.position[k - 1].z), d_new = rr - (zn[k] - zn[k - 1]);
      vnh = vh[k] - vh[k - 1], vnp = vp[k] - vp[k - 1];
      mstar = g.mass[k - 1] * g.mass[k] / (g.mass[k - 1] + g.mass[k]);
    }
    const double w = std::sqrt(kStiffness / mstar), tau = w * dt, z0 = zeta_of(e);
    const double k2 = (20 * z0 * z0 - 11) / 24, k3 = z0 * (4 * z0 * z0 - 3) / 4;
    const double cn = 2 * z0 * std::sqrt(mstar * kStiffness) * (tau <= 0.5 ? std::exp(tau * tau * (k2 + k3 * tau)) : 1.0);
    const double zc = cn / (2 * std::sqrt(mstar * kStiffness));
    if (d_old <= 0 && d_new > 0) {
      bool ok = tau <= 0.5 && vnh < 0 && std::abs(vnp - vnh) <= 0.5 * std::abs(vnh);
      if (ok) {
        const double p = std::min(w * d_new / -vnh, tau);
        ok = 1 - p * (2 * zc + p * (0.5 + p * (2.0 / 3.0) * zc)) >= 0;
      }
      (ok ? c.start_applied : c.start_skipped)++;
    } else if (d_old > 0 && d_new <= 0) {
      const double sp = 2 * vnh - vnp;
      const double a_ext = (vnp - vnh) / h - (kStiffness * d_old - cn * sp) / mstar;
      const bool ok = tau <= 0.5 && sp > 0 && h * std::abs(a_ext) <= 0.5 * sp;
      (ok ? c.end_applied : c.end_skipped)++;
    }
  }
}

/// A sphere resting on the floor (touching it at zero overlap, no gravity)
/// is hit from above at v, by an equal sphere and by one of twice the radius
/// (8 times the mass): the lower sphere is in two contacts at once (floor and
/// the upper sphere) and is struck repeatedly. This is where the corrections
/// switch off: pushed from rest into the floor, the lower sphere's floor
/// contact starts with a closing speed that the upper contact's force
/// changes by more than half in half a step, so its start event is skipped
/// and the contact takes the plain step (count_events, a replication of the
/// guards: 10 to 12 of the 40 start events over 20 phases in every case;
/// the test requires some). Expectation: the final velocities of the
/// reference integrator (LineReference) for the same law. Measured
/// 2026-12-20, worst error over 20 phases at the default dt, relative to v:
/// equal spheres 2.3e-4, 1.8e-4, 1.7e-4 (e = 0.1, 0.5, 0.9); upper sphere
/// 2R 5.5e-4, 1.2e-4, 2.7e-4. Held to kStackBound.
constexpr double kStackBound = 1e-3;

TEST(RestitutionScope, SphereOnTheFloorHitFromAbove) {
  constexpr int kMultiPhases = 20;
  for (double ru : {kRadius, 2.0 * kRadius}) {
    for (double e : {0.1, 0.5, 0.9}) {
      const double ml = sphere_mass(), mu = sphere_mass(ru);
      const double tc = analytic_contact_time(e, ml * mu / (ml + mu));
      LineReference ref;
      ref.e = e;
      ref.m = {ml, mu};
      ref.r = {kRadius, ru};
      ref.z = {kRadius, 2 * kRadius + ru + 1e-9};
      ref.v = {0.0, -kSpeed};
      const double t_end = 16.0 * tc;
      LineReference coarse = ref;
      ref.run(t_end, tc / 4000.0);
      coarse.run(t_end, tc / 1000.0);
      const double va_ref = ref.v[0], vb_ref = ref.v[1];
      // The reference's own error: four times the step changes it by far less
      // than the bound below.
      const double self = std::max(std::abs(coarse.v[0] - va_ref), std::abs(coarse.v[1] - vb_ref)) / kSpeed;
      const std::string tag = std::string(ru > kRadius ? "upper 2R" : "equal") + " e=" + std::to_string(e).substr(0, 3);
      std::printf("[measure] line reference %s: h = t_c/1000 vs t_c/4000 differ by %.2e of v\n", tag.c_str(), self);
      EXPECT_LT(self, 1e-9);
      // Every contact is over, and the spheres fly apart upwards.
      ASSERT_GT(va_ref, 0.0) << tag;
      ASSERT_GT(vb_ref, va_ref) << tag;
      double worst = 0;
      EventCounts events;
      for (int i = 0; i < kMultiPhases; ++i) {
        const double phase = (i + 0.5) / kMultiPhases;
        Scene sc = zero_gravity_scene(e, 0.5);
        sc.walls = {Wall::floor(0.0)};
        GrainSpec a, b;
        a.position = {0, 0, kRadius};
        b.radius = ru;
        b.position = {0, 0, 4 * kRadius + ru};
        const double dt = Engine(sc, {a, b}).dt();
        b.position = {0, 0, 2 * kRadius + ru + kSpeed * dt * (3.0 + phase)};
        b.velocity = {0, 0, -kSpeed};
        Engine en(sc, {a, b});
        const std::int64_t steps = static_cast<std::int64_t>(t_end / dt) + 10;
        for (std::int64_t k = 0; k < steps; ++k) {
          count_events(en, e, events);
          en.step(1);
        }
        ASSERT_EQ(en.diagnostics().contacts, 0) << tag;
        const auto& g = en.grains();
        worst = std::max({worst, std::abs(g.velocity[0].z - va_ref) / kSpeed,
                          std::abs(g.velocity[1].z - vb_ref) / kSpeed});
      }
      std::printf("[measure] sphere on the floor hit from above, %s: reference v_lower %.6f v_upper %.6f "
                  "(units of v); events over %d phases: start %d applied %d skipped, end %d applied %d "
                  "skipped; worst |error|/v %.3e\n",
                  tag.c_str(), va_ref / kSpeed, vb_ref / kSpeed, kMultiPhases, events.start_applied,
                  events.start_skipped, events.end_applied, events.end_skipped, worst);
      EXPECT_LT(worst, kStackBound) << tag;
      EXPECT_GT(events.start_skipped, 0) << tag << ": no event took the plain step";
      EXPECT_GT(events.start_applied + events.end_applied, 0) << tag;
    }
  }
}

}  // namespace
}  // namespace jamlab::validation
