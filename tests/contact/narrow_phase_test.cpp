// Narrow phase against analytic answers, pairs with their answer known by
// construction, and the independent long-double reference (reference.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "core/narrow_phase.hpp"
#include "tests/contact/reference.hpp"

using namespace jamlab::core;
namespace ref = jamlab::contact_ref;

namespace {

constexpr double kDeg = M_PI / 180.0;

/// Depth tolerance, relative to the pair's smaller semi-axis. The narrow
/// phase converges to round-off: docs/contact.md measures at most 7.6e-11
/// against the reference over 50,000 pairs (m = 8; 3e-14 at m = 2), so 1e-8
/// leaves a margin of 100 and still sees a depth off by 1e-6 of itself in
/// any overlap above 1 % of the semi-axis.
constexpr double kDepthTol = 1e-8;

PlacedSuperellipsoid placed(const Superellipsoid& s, const Vec3& c, const Quat& q = {}) { return {s, c, q}; }

ref::RefContact reference(const PlacedSuperellipsoid& A, const PlacedSuperellipsoid& B) {
  return ref::reference_contact(ref::make_body(A.shape, A.centre, A.orientation),
                                ref::make_body(B.shape, B.centre, B.orientation));
}

Vec3 to_vec(const ref::V& v) { return {double(v.x), double(v.y), double(v.z)}; }

/// Production against the reference: depth within tol_depth, normal within tol_angle.
void expect_matches_reference(const PlacedSuperellipsoid& A, const PlacedSuperellipsoid& B, double tol_depth,
                              double tol_angle, const char* what) {
  ContactWarmStart w;
  NarrowPhaseCounters c;
  const ContactGeometry g = collide(A, B, w, c);
  const ref::RefContact r = reference(A, B);
  ASSERT_GT(double(r.depth), 0.0) << what;
  ASSERT_TRUE(g.touching) << what;
  EXPECT_NEAR(g.depth, double(r.depth), tol_depth) << what;
  EXPECT_LT(ref::angle_between(g.normal, to_vec(r.normal)), tol_angle) << what;
  EXPECT_EQ(c.failed, 0u) << what;
}

}  // namespace

TEST(NarrowPhase, SphereLimitMatchesSphereSphere) {
  // m = 2, a = b = c: the exact sphere-sphere answer R1 + R2 - |d| along d.
  const Superellipsoid s1{0.5, 0.5, 0.5, 2.0}, s2{0.3, 0.3, 0.3, 2.0};
  const Vec3 d{0.41, -0.37, 0.52};
  const double dist = norm(d);
  for (int k = 1; k <= 3; ++k) {
    const Vec3 cb = d * ((0.8 - 0.001 * k) / dist);
    ContactWarmStart w;
    NarrowPhaseCounters c;
    const ContactGeometry g = collide(placed(s1, {}), placed(s2, cb, normalised({0.3, 0.5, -0.2, 0.7})), w, c);
    ASSERT_TRUE(g.touching);
    EXPECT_NEAR(g.depth, 0.8 - norm(cb), 1e-12);
    EXPECT_LT(ref::angle_between(g.normal, d / dist), 1e-8);
    // Contact point midway between the surfaces along the centre line.
    EXPECT_NEAR(norm(g.point - (0.5 - 0.5 * g.depth) * (d / dist)), 0.0, 1e-10);
    // The same against an exact sphere.
    ContactWarmStart w2;
    const ContactGeometry gs = collide_sphere(placed(s1, {}), cb, 0.3, w2, c);
    ASSERT_TRUE(gs.touching);
    EXPECT_NEAR(gs.depth, 0.8 - norm(cb), 1e-12);
    EXPECT_LT(ref::angle_between(gs.normal, d / dist), 1e-8);
  }
  // Apart: Separated, no force.
  ContactWarmStart w;
  NarrowPhaseCounters c;
  const ContactGeometry g = collide(placed(s1, {}), placed(s2, d * (0.81 / dist)), w, c);
  EXPECT_FALSE(g.touching);
  EXPECT_EQ(g.status, ContactStatus::Separated);
  EXPECT_EQ(g.depth, 0.0);
}

TEST(NarrowPhase, CubesFaceToFaceAtHighExponent) {
  // m = 8 cubes, parallel faces, centred: depth = 2a - dx exactly, normal x.
  // Laterally offset, the minimising normal tilts slightly towards the centre
  // line (the faces are not exactly flat): the reference decides those.
  const Superellipsoid cube{0.5, 0.5, 0.5, 8.0};
  for (double depth : {1e-4, 0.02, 0.1}) {
    ContactWarmStart w;
    NarrowPhaseCounters c;
    const ContactGeometry g = collide(placed(cube, {}), placed(cube, {1.0 - depth, 0, 0}), w, c);
    ASSERT_TRUE(g.touching) << depth;
    EXPECT_NEAR(g.depth, depth, 1e-12) << depth;
    EXPECT_LT(ref::angle_between(g.normal, {1, 0, 0}), 1e-9) << depth;
    EXPECT_EQ(c.failed, 0u);
  }
  for (double off : {0.01, 0.1, 0.3})
    expect_matches_reference(placed(cube, {}), placed(cube, {0.98, off, -0.5 * off}), 1e-6, 0.01 * kDeg,
                             "offset parallel faces");
  // Nearly parallel: B tilted by 0.1 degree about z and y; reference decides.
  for (double tilt : {1e-4, 1e-3 * kDeg, 0.1 * kDeg}) {
    const Quat q = normalised(axis_angle({0, 0.6, 0.8}, tilt));
    expect_matches_reference(placed(cube, {}), placed(cube, {0.985, 0.05, 0.02}, q), 1e-6, 0.01 * kDeg,
                             "nearly parallel faces");
  }
}

TEST(NarrowPhase, CornerOnFaceAtHighExponent) {
  // Cube A turned so its body diagonal (1,1,1) lies along lab x: its farthest
  // point along x is the corner, at the bounding radius. B's face at cB.x - a.
  const Superellipsoid cube{0.5, 0.5, 0.5, 8.0};
  const Vec3 diag = Vec3{1, 1, 1} / std::sqrt(3.0);
  const Vec3 axis = cross(diag, {1, 0, 0});
  const Quat q = axis_angle(axis / norm(axis), std::acos(diag.x));
  const double reach = bounding_radius(cube);
  for (double depth : {0.001, 0.01, 0.025}) {
    const Vec3 cb{reach + 0.5 - depth, 0.0, 0.0};
    ContactWarmStart w;
    NarrowPhaseCounters c;
    const ContactGeometry g = collide(placed(cube, {}, q), placed(cube, cb), w, c);
    ASSERT_TRUE(g.touching);
    EXPECT_NEAR(g.depth, depth, 1e-9);
    EXPECT_LT(ref::angle_between(g.normal, {1, 0, 0}), 1e-6);
    // Force point midway between the corner and B's face.
    EXPECT_NEAR(norm(g.point - Vec3{reach - 0.5 * depth, 0, 0}), 0.0, 1e-6);
  }
}

TEST(NarrowPhase, EdgeToEdgeAtHighExponent) {
  // Cube A turned 45° about z (an edge along z pointing to +x), cube B turned
  // 45° about x (an edge along x pointing to -x): crossed edges, checked
  // against the reference; the symmetric case also against its answer along x.
  const Superellipsoid cube{0.5, 0.5, 0.5, 8.0};
  const Quat qa = axis_angle({0, 0, 1}, M_PI / 4), qb = axis_angle({1, 0, 0}, M_PI / 4);
  // Edge reach of a turned m=8 cube: the support value along the face diagonal.
  const double reach = support(cube, Vec3{1, 1, 0} / std::sqrt(2.0)).h;
  ContactWarmStart w;
  NarrowPhaseCounters c;
  const ContactGeometry g = collide(placed(cube, {}, qa), placed(cube, {reach + 0.5 - 0.01, 0, 0}, qb), w, c);
  ASSERT_TRUE(g.touching);
  EXPECT_NEAR(g.depth, reach + 0.5 - (reach + 0.5 - 0.01), 1e-9);  // A's edge into B's face
  EXPECT_LT(ref::angle_between(g.normal, {1, 0, 0}), 1e-6);
  // B turned about x then y so an edge of B faces A's edge, crossed at an angle;
  // placed 0.015 deeper than touching along x (lateral offsets keep it generic).
  const Quat qb2 = axis_angle({0, 1, 0}, M_PI / 4) * axis_angle({1, 0, 0}, M_PI / 4);
  const double reach_b = support(cube, to_matrix(qb2).transpose_times({-1, 0, 0})).h;
  expect_matches_reference(placed(cube, {}, qa), placed(cube, {reach + reach_b - 0.015, 0.05, 0.03}, qb2), 1e-6,
                           0.05 * kDeg, "edge-edge");
}

TEST(NarrowPhase, VeryElongatedGrainsCrossing) {
  // Prolate aspect 3 along z and along x (turned about y), touching along y:
  // by symmetry the answer is along y with depth 2a - dy.
  for (double m : {2.0, 4.0, 8.0}) {
    const Superellipsoid rod{0.3, 0.3, 0.9, m}, disc{0.9, 0.9, 0.27, m};
    const Quat turn = axis_angle({0, 1, 0}, M_PI / 2);
    ContactWarmStart w;
    NarrowPhaseCounters c;
    const ContactGeometry g = collide(placed(rod, {}), placed(rod, {0, 0.6 - 0.012, 0}, turn), w, c);
    ASSERT_TRUE(g.touching) << m;
    EXPECT_NEAR(g.depth, 0.012, 1e-9) << m;
    EXPECT_LT(ref::angle_between(g.normal, {0, 1, 0}), 1e-6) << m;
    // Oblate aspect 0.3 discs edge-on, crossed, off-centre: reference.
    const Quat edge_a = axis_angle({1, 0, 0}, M_PI / 2), edge_b = axis_angle({0, 1, 0}, M_PI / 2);
    expect_matches_reference(placed(disc, {}, edge_a), placed(disc, {0.3, 0.5, 0.2}, edge_b), 1e-6, 0.05 * kDeg,
                             "oblate crossing");
    expect_matches_reference(placed(rod, {}), placed(rod, {0.1, 0.57, 0.35}, turn * axis_angle({0, 0, 1}, 0.3)),
                             1e-6, 0.05 * kDeg, "prolate crossing");
  }
}

TEST(NarrowPhase, DeepOverlapAfterHardImpact) {
  // 20% of the smaller semi-axis, random shapes and orientations: against the reference.
  for (double m : {2.0, 4.0, 8.0}) {
    for (std::uint64_t i = 0; i < 20; ++i) {
      const ref::GeneratedPair p = ref::generate_pair(77, m, i, 0.2);
      expect_matches_reference(placed(p.A, p.cA, p.qA), placed(p.B, p.cB, p.qB),
                               kDepthTol * std::min(min_semi_axis(p.A), min_semi_axis(p.B)), 0.5 * kDeg, "deep");
    }
  }
}

TEST(NarrowPhase, RandomPairsMatchConstructionAndReference) {
  // CI-size version of tests/contact/contact_accuracy.cpp: 1,000 pairs per
  // class against the constructed answer, the first 100 also against the
  // reference (which also confirms the constructed answer is the minimum).
  for (double m : {2.0, 3.0, 4.0, 6.0, 8.0}) {
    NarrowPhaseCounters c;
    for (std::uint64_t i = 0; i < 1000; ++i) {
      const ref::GeneratedPair p = ref::generate_pair(1, m, i, 0.05);
      const double scale = std::min(min_semi_axis(p.A), min_semi_axis(p.B));
      ContactWarmStart w;
      const ContactGeometry g = collide(placed(p.A, p.cA, p.qA), placed(p.B, p.cB, p.qB), w, c);
      ASSERT_TRUE(g.touching) << "m=" << m << " pair " << i;
      EXPECT_NEAR(g.depth, p.depth, kDepthTol * scale) << "m=" << m << " pair " << i;
      EXPECT_LT(ref::angle_between(g.normal, p.normal), 0.5 * kDeg) << "m=" << m << " pair " << i;
      // Warm restart from its own answer: converges at once to the same answer.
      NarrowPhaseCounters cw;
      const ContactGeometry gw = collide(placed(p.A, p.cA, p.qA), placed(p.B, p.cB, p.qB), w, cw);
      EXPECT_EQ(gw.status, ContactStatus::ConvergedWarm);
      EXPECT_NEAR(gw.depth, g.depth, 1e-9 * scale);
      if (i < 100) {
        const ref::RefContact r = ref::reference_contact(ref::make_body(p.A, p.cA, p.qA), ref::make_body(p.B, p.cB, p.qB));
        EXPECT_NEAR(g.depth, double(r.depth), kDepthTol * scale) << "m=" << m << " pair " << i;
        EXPECT_LT(ref::angle_between(g.normal, to_vec(r.normal)), 0.5 * kDeg) << "m=" << m << " pair " << i;
      }
    }
    EXPECT_EQ(c.failed, 0u) << "m=" << m;
    EXPECT_EQ(c.calls, 1000u);
  }
}

TEST(NarrowPhase, SuperellipsoidSphereMatchesReference) {
  // A sphere placed so it touches A along a constructed normal, checked against
  // the reference with an exact sphere body.
  for (double m : {2.0, 3.0, 4.0, 6.0, 8.0}) {
    NarrowPhaseCounters c;
    for (std::uint64_t i = 0; i < 100; ++i) {
      const ref::GeneratedPair p = ref::generate_pair(11, m, i, 0.05);
      const double R = min_semi_axis(p.B);
      const Vec3 pa = p.cA + rotate(p.qA, support(p.A, rotate_inverse(p.qA, p.normal)).point);
      const Vec3 cs = pa + (R - p.depth) * p.normal;
      ContactWarmStart w;
      const ContactGeometry g = collide_sphere(placed(p.A, p.cA, p.qA), cs, R, w, c);
      ref::RefBody sb = ref::make_body({R, R, R, 2.0}, cs, {});
      sb.sphere = true;
      const ref::RefContact r = ref::reference_contact(ref::make_body(p.A, p.cA, p.qA), sb);
      const double scale = std::min(min_semi_axis(p.A), R);
      ASSERT_TRUE(g.touching);
      EXPECT_NEAR(g.depth, double(r.depth), kDepthTol * scale) << "m=" << m << " pair " << i;
      EXPECT_NEAR(g.depth, p.depth, kDepthTol * scale) << "m=" << m << " pair " << i;
      EXPECT_LT(ref::angle_between(g.normal, to_vec(r.normal)), 0.5 * kDeg) << "m=" << m << " pair " << i;
    }
    EXPECT_EQ(c.failed, 0u);
  }
}

TEST(NarrowPhase, ShallowOverlapsOfAPacking) {
  // The overlaps a packing has: the paper's grains under their own weight
  // press m g / k_n = 2.8e-5 R into a contact (docs/physics.md), so pairs
  // with depth up to 3e-5 of the smaller semi-axis (down to 3e-8 of it, the
  // generator's floor of 1e-3 of the fraction), against the construction
  // (every pair) and the reference (the first 20 per class): the depth to
  // kDepthTol of the semi-axis and to kShallowRelTol of itself plus 1e-14
  // of the semi-axis (the construction's own round-off; the force is k_n δ,
  // so a shallow contact needs the depth accurate relative to δ; measured
  // 2026-12-20: at most 1.6e-14 of the semi-axis, 1.0e-8 of the depth), the
  // normal to 0.01°; the mirrored pairs with the same gap are Separated.
  constexpr double kFraction = 3e-5;
  constexpr double kShallowRelTol = 1e-7;
  for (double m : {2.0, 3.0, 4.0, 6.0, 8.0}) {
    NarrowPhaseCounters c;
    double worst_abs = 0, worst_rel = 0, worst_ref = 0;
    for (std::uint64_t i = 0; i < 300; ++i) {
      const ref::GeneratedPair p = ref::generate_pair(5, m, i, kFraction);
      const double scale = std::min(min_semi_axis(p.A), min_semi_axis(p.B));
      ContactWarmStart w;
      const ContactGeometry g = collide(placed(p.A, p.cA, p.qA), placed(p.B, p.cB, p.qB), w, c);
      ASSERT_TRUE(g.touching) << "m=" << m << " pair " << i;
      EXPECT_NEAR(g.depth, p.depth, kDepthTol * scale) << "m=" << m << " pair " << i;
      EXPECT_NEAR(g.depth, p.depth, kShallowRelTol * p.depth + 1e-14 * scale) << "m=" << m << " pair " << i;
      EXPECT_LT(ref::angle_between(g.normal, p.normal), 0.01 * kDeg) << "m=" << m << " pair " << i;
      worst_abs = std::max(worst_abs, std::abs(g.depth - p.depth) / scale);
      worst_rel = std::max(worst_rel, std::abs(g.depth - p.depth) / p.depth);
      if (i < 20) {
        const ref::RefContact r =
            ref::reference_contact(ref::make_body(p.A, p.cA, p.qA), ref::make_body(p.B, p.cB, p.qB));
        EXPECT_NEAR(g.depth, double(r.depth), kDepthTol * scale) << "m=" << m << " pair " << i;
        worst_ref = std::max(worst_ref, std::abs(g.depth - double(r.depth)) / scale);
      }
      const ref::GeneratedPair gap = ref::generate_pair(5, m, i, -kFraction);
      ContactWarmStart wg;
      EXPECT_FALSE(collide(placed(gap.A, gap.cA, gap.qA), placed(gap.B, gap.cB, gap.qB), wg, c).touching)
          << "m=" << m << " gap pair " << i;
    }
    std::printf("[measure] shallow overlaps (<= 3e-5 of the semi-axis) m=%g: max |depth error| %.2e of the "
                "semi-axis, %.2e of the depth; vs reference %.2e of the semi-axis\n",
                m, worst_abs, worst_rel, worst_ref);
    EXPECT_EQ(c.failed, 0u) << "m=" << m;
  }
  // The engine's own shallow contacts: a sphere (m = 2, a = b = c) and the
  // paper's ellipsoid on a plane, analytic: δ = h(-N) - (c - p)·N.
  const Superellipsoid grain{0.0035, 0.0035, 0.005, 2.0};
  for (int k = 0; k < 50; ++k) {
    const Vec3 ax{0.3 + k, 1.0, 0.2 * k - 4};
    const Quat q = normalised(axis_angle(ax / norm(ax), 0.13 * k));
    const Vec3 d = rotate_inverse(q, {0, 0, -1});
    const double h = std::sqrt(0.0035 * 0.0035 * (d.x * d.x + d.y * d.y) + 0.005 * 0.005 * d.z * d.z);
    const double depth = 2.8e-5 * 0.0035 * (1.0 + 0.02 * k);
    NarrowPhaseCounters c;
    const ContactGeometry g = collide_plane(placed(grain, {0.001, -0.002, h - depth}, q), {0, 0, 0}, {0, 0, 1}, c);
    ASSERT_TRUE(g.touching) << k;
    EXPECT_NEAR(g.depth, depth, kShallowRelTol * depth) << k;
    EXPECT_NEAR(g.depth, depth, kDepthTol * 0.0035) << k;
  }
}

TEST(NarrowPhase, SeparatedPairsAreNeverTouching) {
  // The generator with a negative overlap leaves a gap along the constructed
  // normal, which is then a separating axis: every call must say Separated.
  for (double m : {2.0, 3.0, 4.0, 6.0, 8.0}) {
    NarrowPhaseCounters c;
    for (std::uint64_t i = 0; i < 1000; ++i) {
      const ref::GeneratedPair p = ref::generate_pair(3, m, i, -0.05);
      ContactWarmStart w;
      const ContactGeometry g = collide(placed(p.A, p.cA, p.qA), placed(p.B, p.cB, p.qB), w, c);
      ASSERT_FALSE(g.touching) << "m=" << m << " pair " << i;
      EXPECT_EQ(g.status, ContactStatus::Separated);
      // The axis it found separates: Φ(axis) < 0 with the reference's supports.
      const ref::RefBody A = ref::make_body(p.A, p.cA, p.qA), B = ref::make_body(p.B, p.cB, p.qB);
      const ref::V n{g.normal.x, g.normal.y, g.normal.z}, mn{-g.normal.x, -g.normal.y, -g.normal.z};
      const ref::V pa = ref::reference_support_point(A, n), pb = ref::reference_support_point(B, mn);
      EXPECT_LT(double(n.x * (pa.x - pb.x) + n.y * (pa.y - pb.y) + n.z * (pa.z - pb.z)), 0.0);
    }
    EXPECT_EQ(c.separated, 1000u);
  }
}

TEST(NarrowPhase, DepthGradientGivesForceAndTorque) {
  // Envelope theorem: dδ/dc_B = -n and, for B turned by ε about u through its
  // centre, dδ/dε = u·((x_c - c_B) × (-n)). Central differences of the
  // narrow phase's own depth, on generic pairs (m = 2, 3, 4).
  for (double m : {2.0, 3.0, 4.0}) {
    for (std::uint64_t i = 0; i < 20; ++i) {
      const ref::GeneratedPair p = ref::generate_pair(21, m, i, 0.05);
      NarrowPhaseCounters c;
      auto depth = [&](const Vec3& cb, const Quat& qb) {
        ContactWarmStart w;
        return collide(placed(p.A, p.cA, p.qA), placed(p.B, cb, qb), w, c).depth;
      };
      ContactWarmStart w;
      const ContactGeometry g = collide(placed(p.A, p.cA, p.qA), placed(p.B, p.cB, p.qB), w, c);
      const double h = 1e-6 * min_semi_axis(p.B);
      const Vec3 axes[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
      for (const Vec3& u : axes) {
        const double dd = (depth(p.cB + h * u, p.qB) - depth(p.cB - h * u, p.qB)) / (2 * h);
        EXPECT_NEAR(dd, -dot(g.normal, u), 1e-6) << "m=" << m << " pair " << i;
        const double eps = 1e-6;
        const double dr = (depth(p.cB, normalised(axis_angle(u, eps) * p.qB)) -
                           depth(p.cB, normalised(axis_angle(u, -eps) * p.qB))) / (2 * eps);
        const double expect = dot(u, cross(g.point - p.cB, -g.normal));
        EXPECT_NEAR(dr, expect, 1e-6 * norm(g.point - p.cB) + 1e-9) << "m=" << m << " pair " << i;
      }
      EXPECT_EQ(c.failed, 0u);
    }
  }
}

TEST(NarrowPhase, DeterministicAndNeverNaN) {
  const ref::GeneratedPair p = ref::generate_pair(5, 6.0, 3, 0.05);
  ContactWarmStart w1, w2;
  NarrowPhaseCounters c;
  const ContactGeometry g1 = collide(placed(p.A, p.cA, p.qA), placed(p.B, p.cB, p.qB), w1, c);
  const ContactGeometry g2 = collide(placed(p.A, p.cA, p.qA), placed(p.B, p.cB, p.qB), w2, c);
  EXPECT_EQ(std::memcmp(&g1.depth, &g2.depth, sizeof(double)), 0);
  EXPECT_TRUE(g1.normal == g2.normal && g1.point == g2.point);
  // A NaN centre: Failed, no force, no NaN in the result.
  ContactWarmStart w3;
  NarrowPhaseCounters cf;
  const ContactGeometry gf = collide(placed(p.A, p.cA, p.qA), placed(p.B, {NAN, 0, 0}, p.qB), w3, cf);
  EXPECT_EQ(gf.status, ContactStatus::Failed);
  EXPECT_FALSE(gf.touching);
  EXPECT_EQ(gf.depth, 0.0);
  EXPECT_TRUE(is_finite(gf.normal) && is_finite(gf.point));
  EXPECT_EQ(cf.failed, 1u);
}

TEST(NarrowPhase, EllipsoidOnPlaneIsExact) {
  // Depth of an ellipsoid below the plane z = 0: h(-z) = sqrt(z^T R diag(a^2) R^T z) - c_z.
  const Superellipsoid e{0.7, 0.5, 1.0, 2.0};
  const Quat q = normalised({0.9, 0.2, -0.3, 0.25});
  const Mat3 R = to_matrix(q);
  double h2 = 0;
  const double ax[3] = {0.7, 0.5, 1.0};
  for (int j = 0; j < 3; ++j) h2 += ax[j] * ax[j] * R.m[2][j] * R.m[2][j];
  const double h = std::sqrt(h2);
  NarrowPhaseCounters c;
  const ContactGeometry g = collide_plane(placed(e, {1, 2, h - 0.01}, q), {0, 0, 0}, {0, 0, 1}, c);
  ASSERT_TRUE(g.touching);
  EXPECT_NEAR(g.depth, 0.01, 1e-13);
  EXPECT_EQ(g.normal, (Vec3{0, 0, -1}));
  EXPECT_NEAR(g.point.z, -0.005, 1e-13);
  // The lowest point lies on the ellipsoid's surface.
  const Vec3 low = R.transpose_times(g.point - Vec3{0, 0, 0.005} - Vec3{1, 2, h - 0.01});
  EXPECT_NEAR(inside_function(e, low), 0.0, 1e-12);
  // m = 8 cube standing on a corner: depth = bounding radius - height.
  const Superellipsoid cube{0.5, 0.5, 0.5, 8.0};
  const Vec3 diag = Vec3{1, 1, 1} / std::sqrt(3.0);
  const Vec3 axis = cross(diag, {0, 0, -1});
  const Quat qc = axis_angle(axis / norm(axis), std::acos(-diag.z));
  const ContactGeometry gc = collide_plane(placed(cube, {0, 0, bounding_radius(cube) - 0.02}, qc), {}, {0, 0, 1}, c);
  EXPECT_NEAR(gc.depth, 0.02, 1e-12);
  EXPECT_FALSE(collide_plane(placed(e, {1, 2, h + 1e-9}, q), {0, 0, 0}, {0, 0, 1}, c).touching);
}

TEST(NarrowPhase, CylinderWallMatchesAnalyticAnswers) {
  // Prolate, long axis radial: the farthest point is the tip, depth X + A - Rc.
  const Superellipsoid e{1.0, 0.4, 0.4, 2.0};
  {
    ContactWarmStart w;
    NarrowPhaseCounters c;
    const Vec3 centre{3.0 * 0.6, 3.0 * 0.8, 7.0};  // 3 from the axis
    const Quat radial = axis_angle({0, 0, 1}, std::atan2(0.8, 0.6));
    // Bounding sphere inside the cylinder: Separated without a search.
    EXPECT_FALSE(collide_cylinder_inside(placed(e, centre, radial), 0, 0, 4.0 + 1e-9, w, c).touching);
    const ContactGeometry g = collide_cylinder_inside(placed(e, centre, radial), 0, 0, 3.97, w, c);
    ASSERT_TRUE(g.touching);
    EXPECT_NEAR(g.depth, 0.03, 1e-10);
    EXPECT_LT(ref::angle_between(g.normal, {0.6, 0.8, 0}), 1e-8);
    EXPECT_NEAR(norm(g.point - Vec3{0.6 * 3.985, 0.8 * 3.985, 7.0}), 0.0, 1e-8);
  }
  // Long axis tangential (along y at centre (X, 0)): the farthest point leaves
  // the x axis when A^2 > B (X + B): cos t* = X B / (A^2 - B^2),
  // rho^2 = (X + B cos t*)^2 + A^2 sin^2 t*.
  {
    const double A = 2.0, B = 0.5, X = 1.5;
    const Superellipsoid t{B, A, 0.5, 2.0};
    const double ct = X * B / (A * A - B * B), st = std::sqrt(1 - ct * ct);
    const double rho = std::sqrt((X + B * ct) * (X + B * ct) + A * A * st * st);
    for (int warm_pass = 0; warm_pass < 2; ++warm_pass) {
      ContactWarmStart w;
      if (warm_pass) {
        w.normal = Vec3{1, 0.3, 0} / norm(Vec3{1, 0.3, 0});
        w.valid = 1;
      }
      NarrowPhaseCounters c;
      const ContactGeometry g = collide_cylinder_inside(placed(t, {X, 0, 0}), 0, 0, rho - 0.01, w, c);
      ASSERT_TRUE(g.touching);
      EXPECT_NEAR(g.depth, 0.01, 1e-10);
      // Normal along the farthest point's radial direction (either of the two symmetric maxima).
      const Vec3 p1{X + B * ct, A * st, 0}, p2{X + B * ct, -A * st, 0};
      const double ang = std::min(ref::angle_between(g.normal, p1 / norm(p1)), ref::angle_between(g.normal, p2 / norm(p2)));
      EXPECT_LT(ang, 1e-7);
      EXPECT_EQ(g.status, warm_pass ? ContactStatus::ConvergedWarm : ContactStatus::ConvergedCold);
    }
  }
  // m = 8 cube face-on to the wall: farthest point on the face centre? No: the
  // face is flat but the cylinder curves away, so the farthest points are the
  // face's ends; checked against a dense scan of the face outline.
  {
    const Superellipsoid cube{0.5, 0.5, 0.5, 8.0};
    const double X = 2.0;
    double best = 0;
    for (int k = 0; k <= 200000; ++k) {
      const double th = -M_PI + 2 * M_PI * k / 200000.0;
      const Vec3 n{std::cos(th), std::sin(th), 0};
      best = std::max(best, X * n.x + support(cube, n).h);
    }
    ContactWarmStart w;
    NarrowPhaseCounters c;
    const ContactGeometry g = collide_cylinder_inside(placed(cube, {X, 0, 0.3}), 0, 0, best - 0.005, w, c);
    ASSERT_TRUE(g.touching);
    EXPECT_NEAR(g.depth, 0.005, 1e-9);
    EXPECT_EQ(c.failed, 0u);
  }
}
