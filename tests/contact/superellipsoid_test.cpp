// Superellipsoid geometry against independent expectations: Monte Carlo volume
// and inertia, brute-force surface sampling for the bounding radius and the
// support function, finite differences for the derivatives, and one-sided
// proofs (a separating direction, a shared point) for the box test.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "core/superellipsoid.hpp"

using namespace jamlab::core;

namespace {

struct Mix {  // splitmix64
  std::uint64_t s;
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double u() { return (next() >> 11) * (1.0 / 9007199254740992.0); }
};

double sp(double v, double e) { return (v < 0 ? -1.0 : 1.0) * std::pow(std::fabs(v), e); }

/// Surface point from the angle parametrisation (independent of the support formula).
Vec3 surface_point(const Superellipsoid& s, double eta, double om) {
  const double e = 2.0 / s.m;
  return {s.a * sp(std::cos(eta), e) * sp(std::cos(om), e), s.b * sp(std::cos(eta), e) * sp(std::sin(om), e),
          s.c * sp(std::sin(eta), e)};
}

const Superellipsoid kShapes[] = {
    {1.0, 1.0, 1.0, 2.0}, {0.7, 0.7, 1.0, 2.0}, {1.0, 0.6, 0.4, 3.0}, {0.5, 1.5, 1.0, 4.0},
    {1.0, 1.0, 1.0, 8.0}, {2.0, 0.8, 0.6, 6.0}, {1.0, 1.3, 0.3, 16.0},
};

}  // namespace

TEST(Superellipsoid, ValidationRejectsBadShapes) {
  EXPECT_TRUE(validate({1, 1, 1, 2}).empty());
  EXPECT_TRUE(validate({1, 2, 3, 8}).empty());
  EXPECT_FALSE(validate({0, 1, 1, 2}).empty());
  EXPECT_FALSE(validate({1, -1, 1, 2}).empty());
  EXPECT_FALSE(validate({1, 1, NAN, 2}).empty());
  EXPECT_FALSE(validate({1, 1, 1, 1.5}).empty());  // not convex
  EXPECT_FALSE(validate({1, 1, 1, 100}).empty());
  EXPECT_FALSE(validate({1, 1, 1, NAN}).empty());
}

TEST(Superellipsoid, EllipsoidVolumeAndInertiaMatchClosedForm) {
  const Superellipsoid s{0.7, 0.7, 1.0, 2.0};
  EXPECT_NEAR(volume(s), 4.0 / 3.0 * M_PI * 0.49, 1e-12);
  // Solid ellipsoid: I_xx = m (b^2 + c^2) / 5.
  const double mass = volume(s) * 2700.0;
  const Vec3 I = inertia(s, 2700.0);
  EXPECT_NEAR(I.x, mass * (0.49 + 1.0) / 5.0, 1e-9 * mass);
  EXPECT_NEAR(I.z, mass * (0.49 + 0.49) / 5.0, 1e-9 * mass);
  // Cube limit: m large tends to the box 8abc.
  EXPECT_NEAR(volume({1, 1, 1, 64}), 8.0, 0.1);
}

TEST(Superellipsoid, VolumeAndInertiaMatchMonteCarlo) {
  // Seeded Monte Carlo in the bounding box, 10^6 points per shape: the
  // standard error of the volume is below 0.07%, the 0.2% bound is ~3σ.
  for (const Superellipsoid& s : kShapes) {
    Mix r{12345};
    constexpr int N = 1000000;
    double inside = 0, sx = 0, sy = 0, sz = 0;
    for (int k = 0; k < N; ++k) {
      const Vec3 x{(2 * r.u() - 1) * s.a, (2 * r.u() - 1) * s.b, (2 * r.u() - 1) * s.c};
      if (inside_function(s, x) <= 0.0) {
        inside += 1;
        sx += x.x * x.x;
        sy += x.y * x.y;
        sz += x.z * x.z;
      }
    }
    const double box = 8 * s.a * s.b * s.c;
    const double V = box * inside / N;
    EXPECT_NEAR(volume(s) / V, 1.0, 2e-3) << "m=" << s.m;
    const Vec3 I = inertia_unit_density(s);
    EXPECT_NEAR(I.x / (box * (sy + sz) / N), 1.0, 2e-3) << "m=" << s.m;
    EXPECT_NEAR(I.y / (box * (sx + sz) / N), 1.0, 2e-3) << "m=" << s.m;
    EXPECT_NEAR(I.z / (box * (sx + sy) / N), 1.0, 2e-3) << "m=" << s.m;
  }
}

TEST(Superellipsoid, BoundingRadiusIsTheFarthestSurfacePoint) {
  EXPECT_DOUBLE_EQ(bounding_radius({0.7, 0.7, 1.0, 2.0}), 1.0);
  // Cube-like m = 8: the corner |x| = |y| = |z| = a 3^(-1/m) reaches a sqrt(3) 3^(-1/8).
  EXPECT_NEAR(bounding_radius({1, 1, 1, 8}), std::sqrt(3.0) * std::pow(3.0, -1.0 / 8.0), 1e-12);
  for (const Superellipsoid& s : kShapes) {
    double best = 0;
    constexpr int K = 400;
    for (int i = 0; i <= K; ++i)
      for (int j = 0; j <= K; ++j) {
        const Vec3 x = surface_point(s, 0.5 * M_PI * i / K, 0.5 * M_PI * j / K);
        best = std::max(best, norm(x));
      }
    const double R = bounding_radius(s);
    EXPECT_GE(R, best * (1 - 1e-12)) << "m=" << s.m;
    EXPECT_NEAR(R, best, 2e-4 * R) << "m=" << s.m;
  }
}

TEST(Superellipsoid, SupportFunctionMatchesSurfaceSampling) {
  Mix r{7};
  for (const Superellipsoid& s : kShapes) {
    for (int t = 0; t < 6; ++t) {
      Vec3 n{2 * r.u() - 1, 2 * r.u() - 1, 2 * r.u() - 1};
      n = n / norm(n);
      const Support sup = support(s, n);
      // On the surface, outward normal parallel to n, and h = n·x.
      EXPECT_NEAR(inside_function(s, sup.point), 0.0, 1e-12);
      EXPECT_NEAR(dot(surface_normal(s, sup.point), n), 1.0, 1e-12);
      EXPECT_NEAR(sup.h, dot(n, sup.point), 1e-12);
      // Homogeneous of degree 1.
      EXPECT_NEAR(support(s, 3.0 * n).h, 3.0 * sup.h, 1e-12);
      // No sampled surface point goes farther along n; the densest comes close.
      double best = -1e300;
      constexpr int K = 150;
      for (int i = 0; i <= 2 * K; ++i)
        for (int j = 0; j < 4 * K; ++j)
          best = std::max(best, dot(n, surface_point(s, M_PI * (double(i) / (2 * K) - 0.5), M_PI * j / (2.0 * K))));
      EXPECT_GE(sup.h, best - 1e-12);
      EXPECT_NEAR(sup.h, best, 2e-4 * sup.h) << "m=" << s.m;
    }
  }
}

TEST(Superellipsoid, DerivativesMatchFiniteDifferences) {
  Mix r{99};
  for (const Superellipsoid& s : kShapes) {
    for (int t = 0; t < 10; ++t) {
      const Vec3 x{(2 * r.u() - 1) * s.a, (2 * r.u() - 1) * s.b, (2 * r.u() - 1) * s.c};
      const double h = 1e-6;
      const Vec3 g = inside_gradient(s, x), H = inside_hessian_diagonal(s, x), gr = radial_gradient(s, x);
      const Vec3 e[3] = {{h, 0, 0}, {0, h, 0}, {0, 0, h}};
      const double gi[3] = {g.x, g.y, g.z}, Hi[3] = {H.x, H.y, H.z}, gri[3] = {gr.x, gr.y, gr.z};
      for (int i = 0; i < 3; ++i) {
        const double fd = (inside_function(s, x + e[i]) - inside_function(s, x - e[i])) / (2 * h);
        EXPECT_NEAR(gi[i], fd, 1e-6 * (1 + std::fabs(fd)));
        const Vec3 gp = inside_gradient(s, x + e[i]), gm = inside_gradient(s, x - e[i]);
        const double fd2 = ((i == 0 ? gp.x - gm.x : i == 1 ? gp.y - gm.y : gp.z - gm.z)) / (2 * h);
        EXPECT_NEAR(Hi[i], fd2, 1e-5 * (1 + std::fabs(fd2)));
        const double fdr = (radial_function(s, x + e[i]) - radial_function(s, x - e[i])) / (2 * h);
        EXPECT_NEAR(gri[i], fdr, 1e-6 * (1 + std::fabs(fdr)));
      }
      // Support Hessian = d(support point)/dn, checked where no component of n is tiny.
      Vec3 n{0.3 + r.u(), 0.3 + r.u(), 0.3 + r.u()};
      n = n / norm(n);
      Sym3 Hs;
      support_with_hessian(s, n, Hs);
      for (int i = 0; i < 3; ++i) {
        const Vec3 d = (support(s, n + e[i]).point - support(s, n - e[i]).point) / (2 * h);
        const Vec3 col = Hs * (e[i] / h);
        EXPECT_NEAR(col.x, d.x, 1e-5 * (1 + std::fabs(d.x)));
        EXPECT_NEAR(col.y, d.y, 1e-5 * (1 + std::fabs(d.y)));
        EXPECT_NEAR(col.z, d.z, 1e-5 * (1 + std::fabs(d.z)));
      }
    }
  }
}

TEST(Superellipsoid, ObbSeparatingAxisTestAgreesWithProofs) {
  // For random near-touching box pairs: when the SAT says "apart", no grid
  // point of A may lie in B; when it says "overlap", no direction of a dense
  // sphere may separate them. Each side is a certain proof against the other.
  Mix r{2024};
  int apart = 0, overlap = 0;
  auto inside_box = [](const Vec3& p, const Vec3& h, const Vec3& c, const Mat3& R) {
    const Vec3 l = R.transpose_times(p - c);
    return std::fabs(l.x) <= h.x && std::fabs(l.y) <= h.y && std::fabs(l.z) <= h.z;
  };
  auto extent = [](const Vec3& n, const Vec3& h, const Mat3& R) {
    const Vec3 l = R.transpose_times(n);
    return h.x * std::fabs(l.x) + h.y * std::fabs(l.y) + h.z * std::fabs(l.z);
  };
  for (int t = 0; t < 300; ++t) {
    auto rq = [&]() {
      Quat q{2 * r.u() - 1, 2 * r.u() - 1, 2 * r.u() - 1, 2 * r.u() - 1};
      return normalised(q);
    };
    const Vec3 ha{0.3 + r.u(), 0.3 + r.u(), 0.3 + r.u()}, hb{0.3 + r.u(), 0.3 + r.u(), 0.3 + r.u()};
    const Mat3 Ra = to_matrix(rq()), Rb = to_matrix(rq());
    Vec3 dir{2 * r.u() - 1, 2 * r.u() - 1, 2 * r.u() - 1};
    dir = dir / norm(dir);
    const double dist = (0.6 + 1.4 * r.u()) * (norm(ha) + norm(hb)) * 0.6;
    const Vec3 ca{0, 0, 0}, cb = dist * dir;
    const bool sat = obb_overlap(ha, ca, Ra, hb, cb, Rb);
    if (sat) {
      ++overlap;
      const int K = 4000;
      for (int k = 0; k < K; ++k) {
        const double z = 1 - (2 * k + 1.0) / K, rr = std::sqrt(1 - z * z), ph = M_PI * (3 - std::sqrt(5.0)) * k;
        const Vec3 n{rr * std::cos(ph), rr * std::sin(ph), z};
        ASSERT_LE(std::fabs(dot(n, cb - ca)), extent(n, ha, Ra) + extent(n, hb, Rb) + 1e-12) << "pair " << t;
      }
    } else {
      ++apart;
      const int G = 16;
      for (int i = 0; i <= G; ++i)
        for (int j = 0; j <= G; ++j)
          for (int k = 0; k <= G; ++k) {
            const Vec3 l{ha.x * (2.0 * i / G - 1), ha.y * (2.0 * j / G - 1), ha.z * (2.0 * k / G - 1)};
            ASSERT_FALSE(inside_box(ca + Ra * l, hb, cb, Rb)) << "pair " << t;
          }
    }
  }
  EXPECT_GT(apart, 30);
  EXPECT_GT(overlap, 30);
}
