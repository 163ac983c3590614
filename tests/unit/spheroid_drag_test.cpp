// Stokes resistance of spheroids (core/spheroid_drag): the sphere limit, the
// shape integrals against quadrature written here, the published closed forms
// in eccentricity (Kim & Karrila 1991, ch. 3) written here independently,
// reference values at aspect ratios 2 and 1/2, the flat-disk limits, and
// settling of a heavy spheroid: terminal velocity and drift angle.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "core/spheroid_drag.hpp"

using namespace jamlab::core;

namespace {

constexpr double kPi = 3.141592653589793;

double rel(double a, double b) { return std::fabs(a / b - 1.0); }

/// ∫₀^∞ dλ / ((1+λ)^m (p²+λ)^n) by the trapezoidal rule in x = ln λ: the
/// integrand λ f(λ) is analytic in a strip of half-width π about the real x
/// axis (its poles sit at λ = −1, −p²) and decays exponentially at both ends,
/// so the rule converges geometrically; h = 0.05 and x ∈ [−45, 90] leave
/// errors far below 1e-13 for 0.05 ≤ p ≤ 20.
double shape_integral(double p, double m, double n) {
  const double h = 0.05;
  double sum = 0.0;
  for (double x = -45.0; x <= 90.0; x += h) {
    const double lam = std::exp(x);
    sum += lam / (std::pow(1.0 + lam, m) * std::pow(p * p + lam, n));
  }
  return h * sum;
}

/// Kim & Karrila (1991, ch. 3) closed forms, in the eccentricity e of the
/// generating ellipse, scaled to a spheroid with equatorial semi-axis a = 1
/// and polar semi-axis p, viscosity 1. Returns {F_axial, F_transverse, T_axial, T_transverse}.
struct Four {
  double ta, tt, ra, rt;
};
Four kim_karrila(double p) {
  if (p > 1.0) {  // prolate: semi-major axis p, e = √(1 − 1/p²), L = ln((1+e)/(1−e))
    const double e = std::sqrt(1.0 - 1.0 / (p * p)), e3 = e * e * e, L = std::log((1 + e) / (1 - e));
    const double XA = 8.0 / 3.0 * e3 / (-2 * e + (1 + e * e) * L);
    const double YA = 16.0 / 3.0 * e3 / (2 * e + (3 * e * e - 1) * L);
    const double XC = 4.0 / 3.0 * e3 * (1 - e * e) / (2 * e - (1 - e * e) * L);
    const double YC = 4.0 / 3.0 * e3 * (2 - e * e) / (-2 * e + (1 + e * e) * L);
    return {6 * kPi * p * XA, 6 * kPi * p * YA, 8 * kPi * p * p * p * XC, 8 * kPi * p * p * p * YC};
  }
  // oblate: semi-major axis 1, e = √(1 − p²), C = arcsin e
  const double e = std::sqrt(1.0 - p * p), e3 = e * e * e, C = std::asin(e), r = std::sqrt(1 - e * e);
  const double XA = 4.0 / 3.0 * e3 / ((2 * e * e - 1) * C + e * r);
  const double YA = 8.0 / 3.0 * e3 / ((2 * e * e + 1) * C - e * r);
  const double XC = 2.0 / 3.0 * e3 / (C - e * r);
  const double YC = 2.0 / 3.0 * e3 * (2 - e * e) / (e * r - (1 - 2 * e * e) * C);
  return {6 * kPi * XA, 6 * kPi * YA, 8 * kPi * XC, 8 * kPi * YC};
}

}  // namespace

TEST(SpheroidDrag, SphereLimit) {
  const double a = 0.003, eta = 1.3e-3;
  for (const double c : {a, a * (1 + 1e-9), a * (1 - 1e-9), a * 1.02, a * 0.98}) {
    const SpheroidResistance r = spheroid_resistance(a, c, eta);
    // The exact sphere to 1e-12; nearby shapes within first order of c/a − 1.
    const double tol = 1e-12 + 2.0 * std::fabs(c / a - 1.0);
    EXPECT_LT(rel(r.translation_axial, 6 * kPi * eta * a), tol);
    EXPECT_LT(rel(r.translation_transverse, 6 * kPi * eta * a), tol);
    EXPECT_LT(rel(r.rotation_axial, 8 * kPi * eta * a * a * a), tol);
    EXPECT_LT(rel(r.rotation_transverse, 8 * kPi * eta * a * a * a), tol);
  }
  const SpheroidResistance r = spheroid_resistance(a, a, eta);
  const SpheroidResistance s = equal_volume_sphere_resistance(a, a, eta);
  EXPECT_LT(rel(r.translation_axial, s.translation_axial), 1e-12);
  EXPECT_LT(rel(r.rotation_transverse, s.rotation_transverse), 1e-12);
  // Near the sphere the coefficients are linear in c − a: the series and the
  // closed forms meet at |p² − 1| = 0.05 without a jump.
  for (const double p2 : {1.05, 0.95}) {
    const double p = std::sqrt(p2);
    const SpheroidIntegrals lo = spheroid_integrals(p * (1 - 1e-14)), hi = spheroid_integrals(p * (1 + 1e-14));
    EXPECT_LT(rel(lo.alpha_axis, hi.alpha_axis), 1e-13);
    EXPECT_LT(rel(lo.alpha_equator, hi.alpha_equator), 1e-13);
    EXPECT_LT(rel(lo.chi, hi.chi), 1e-13);
  }
}

TEST(SpheroidDrag, IntegralsMatchQuadrature) {
  for (const double p : {0.05, 0.3, 0.5, 0.7, 0.97, 0.99, 1.0, 1.001, 1.02, 1.03, 1.5, 2.0, 5.0, 20.0}) {
    const SpheroidIntegrals s = spheroid_integrals(p);
    EXPECT_LT(rel(s.chi, shape_integral(p, 1.0, 0.5)), 1e-11) << p;
    EXPECT_LT(rel(s.alpha_equator, shape_integral(p, 2.0, 0.5)), 1e-11) << p;
    EXPECT_LT(rel(s.alpha_axis, shape_integral(p, 1.0, 1.5)), 1e-11) << p;
  }
}

TEST(SpheroidDrag, MatchesPublishedClosedForms) {
  for (const double p : {0.02, 0.1, 0.5, 0.7, 0.9, 0.97, 1.03, 1.1, 1.0 / 0.7, 2.0, 4.0, 10.0, 50.0}) {
    const SpheroidResistance r = spheroid_resistance(1.0, p, 1.0);
    const Four k = kim_karrila(p);
    // Their forms cancel like e³/e³ as e → 0; tolerance scaled to that loss.
    const double e2 = std::fabs(1.0 - (p > 1 ? 1.0 / (p * p) : p * p));
    const double tol = 5e-13 / (e2 * std::sqrt(e2));
    EXPECT_LT(rel(r.translation_axial, k.ta), tol) << p;
    EXPECT_LT(rel(r.translation_transverse, k.tt), tol) << p;
    EXPECT_LT(rel(r.rotation_axial, k.ra), tol) << p;
    EXPECT_LT(rel(r.rotation_transverse, k.rt), tol) << p;
  }
}

TEST(SpheroidDrag, ReferenceValuesAtAspectRatiosTwoAndHalf) {
  // a = 1, η = 1. Reference values: the Kim & Karrila (1991, ch. 3) closed
  // forms and, separately, Oberbeck's/Jeffery's integrals by quadrature, both
  // evaluated at 30 significant digits with mpmath (they agree to all printed
  // digits). The Perrin factors f/f0 (equal-volume sphere, orientation-averaged
  // translational friction 3 / (1/f∥ + 2/f⊥)) round to the three-digit 1.044
  // (p = 2) and 1.042 (p = 1/2) usually quoted for these ratios.
  struct Row {
    double p, ta, tt, ra, rt, perrin;
  };
  for (const Row& w : {Row{2.0, 22.6937530132454, 25.9916348835662, 40.5479934783798, 75.6458433774848, 1.043867568},
                       Row{0.5, 17.0646021527269, 14.9421829869039, 17.7190892900258, 14.2205017939391, 1.041946321}}) {
    const SpheroidResistance r = spheroid_resistance(1.0, w.p, 1.0);
    EXPECT_LT(rel(r.translation_axial, w.ta), 1e-12) << w.p;
    EXPECT_LT(rel(r.translation_transverse, w.tt), 1e-12) << w.p;
    EXPECT_LT(rel(r.rotation_axial, w.ra), 1e-12) << w.p;
    EXPECT_LT(rel(r.rotation_transverse, w.rt), 1e-12) << w.p;
    const double f = 3.0 / (1.0 / r.translation_axial + 2.0 / r.translation_transverse);
    const double f0 = equal_volume_sphere_resistance(1.0, w.p, 1.0).translation_axial;
    EXPECT_NEAR(f / f0, w.perrin, 1e-9) << w.p;
    EXPECT_NEAR(f / f0, w.p > 1 ? 1.044 : 1.042, 5e-4) << w.p;
  }
}

TEST(SpheroidDrag, FlatDiskLimits) {
  // Circular disk of radius a (the p → 0 limit; classical): broadside 16ηaU,
  // edgewise 32ηaU/3, torque 32ηa³ω/3 about the axis and about a diameter.
  const SpheroidResistance r = spheroid_resistance(2.0, 2e-9, 0.5);
  const double a = 2.0, eta = 0.5;
  EXPECT_LT(rel(r.translation_axial, 16 * eta * a), 1e-8);
  EXPECT_LT(rel(r.translation_transverse, 32.0 / 3 * eta * a), 1e-8);
  EXPECT_LT(rel(r.rotation_axial, 32.0 / 3 * eta * a * a * a), 1e-8);
  EXPECT_LT(rel(r.rotation_transverse, 32.0 / 3 * eta * a * a * a), 1e-8);
}

TEST(SpheroidDrag, TerminalVelocityAndDriftAngle) {
  // Heavy prolate spheroid (the paper's aspect ratio 0.7 short/long) settling
  // at fixed orientation: m dv/dt = F_g + drag_force(v). Integrated here by
  // explicit Euler to steady state; the fixed point of the map is exact.
  const double a = 0.5e-3, c = a / 0.7, eta = 1e-3, drho = 1700.0, g = 9.81;
  const double V = 4.0 / 3.0 * kPi * a * a * c, m = 2700.0 * V;
  const Vec3 Fg{0, 0, -drho * V * g};
  const SpheroidResistance r = spheroid_resistance(a, c, eta);
  auto settle = [&](const Quat& q) {
    Vec3 v{};
    const double tau = m / std::fmax(r.translation_axial, r.translation_transverse);
    const double dt = 0.2 * tau;
    for (int k = 0; k < 400; ++k) v += (dt / m) * (Fg + drag_force(q, r, v));
    return v;
  };
  // Axis vertical: U = Δρ V g / R_axial; axis horizontal: Δρ V g / R_transverse.
  const Vec3 up = settle(Quat{});
  EXPECT_LT(rel(-up.z, drho * V * g / r.translation_axial), 1e-12);
  EXPECT_LT(std::hypot(up.x, up.y), 1e-12 * std::fabs(up.z));
  const Vec3 side = settle(axis_angle(Vec3{1, 0, 0}, kPi / 2));
  EXPECT_LT(rel(-side.z, drho * V * g / r.translation_transverse), 1e-12);
  EXPECT_GT(-up.z, -side.z);  // prolate: falls faster end-on

  // Axis tilted by θ from the vertical in the x–z plane: the velocity leans
  // towards the axis by the drift angle δ from the vertical, tan δ = sinθ cosθ
  // (1/R∥ − 1/R⊥) / (cos²θ/R∥ + sin²θ/R⊥) (resolve F_g along and across the axis).
  for (const double th : {0.3, kPi / 4, 1.2}) {
    const Quat q = axis_angle(Vec3{0, 1, 0}, th);  // body z → (sin θ, 0, cos θ)
    const Vec3 v = settle(q);
    const double Ra = r.translation_axial, Rt = r.translation_transverse;
    const double s = std::sin(th), co = std::cos(th);
    const double tan_delta = s * co * (1 / Ra - 1 / Rt) / (co * co / Ra + s * s / Rt);
    ASSERT_GT(tan_delta, 0.01);
    EXPECT_NEAR(v.x / v.z, tan_delta, 1e-12) << th;  // v.z < 0, v.x < 0: drifts towards the lower end
    EXPECT_LT(std::fabs(v.y), 1e-15);
    // Same as the lab-frame resistance tensor R = Q diag Qᵀ inverted by Eigen.
    const Mat3 Q = to_matrix(q);
    Eigen::Matrix3d Qe, D = Eigen::Vector3d(Rt, Rt, Ra).asDiagonal();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) Qe(i, j) = Q.m[i][j];
    const Eigen::Vector3d u = (Qe * D * Qe.transpose()).inverse() * Eigen::Vector3d(Fg.x, Fg.y, Fg.z);
    EXPECT_LT(std::hypot(u(0) - v.x, u(2) - v.z), 1e-12 * std::fabs(v.z));
    const Vec3 mob = translational_mobility(q, r, Fg);
    EXPECT_LT(norm(mob - v), 1e-12 * norm(v));
  }
  // The torque is −R_r ω in the lab frame: about the tilted axis, −R_axial ω.
  const Quat q = axis_angle(Vec3{0, 1, 0}, 0.4);
  const Vec3 axis = rotate(q, Vec3{0, 0, 1});
  EXPECT_LT(norm(drag_torque(q, r, 3.0 * axis) + 3.0 * r.rotation_axial * axis), 1e-15 * r.rotation_axial);
  const Vec3 across = rotate(q, Vec3{0, 1, 0});
  EXPECT_LT(norm(drag_torque(q, r, across) + r.rotation_transverse * across), 1e-15 * r.rotation_transverse);
}
