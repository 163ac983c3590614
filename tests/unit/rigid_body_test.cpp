// Rigid-body rotation (core/rigid_body): conservation, the intermediate-axis
// flip against the elliptic-function solution of Euler's equations, second-order
// convergence against an RK4 reference written here, exactness of the sphere
// and symmetric-top flows, reversibility, and a constant-torque case.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/rigid_body.hpp"

using namespace jamlab::core;

namespace {

constexpr double kPi = 3.141592653589793;

/// Torque-free rigid body integrated by classical RK4 in (q, L_b): Euler's
/// equations dL_b/dt = L_b × ω_b and dq/dt = ½ q ⊗ (0, ω_b). Independent of
/// the splitting under test; at 100× smaller dt its error is negligible.
struct Rk4Body {
  Quat q;
  Vec3 Lb;
  Vec3 I;

  struct D {
    Quat dq;
    Vec3 dL;
  };
  D rate(const Quat& qq, const Vec3& L) const {
    const Vec3 w{L.x / I.x, L.y / I.y, L.z / I.z};
    const Quat p = qq * Quat{0.0, w.x, w.y, w.z};
    return {Quat{0.5 * p.w, 0.5 * p.x, 0.5 * p.y, 0.5 * p.z}, cross(L, w)};
  }
  static Quat axpy(const Quat& a, double h, const Quat& d) {
    return {a.w + h * d.w, a.x + h * d.x, a.y + h * d.y, a.z + h * d.z};
  }
  void step(double h) {
    const D k1 = rate(q, Lb);
    const D k2 = rate(axpy(q, 0.5 * h, k1.dq), Lb + 0.5 * h * k1.dL);
    const D k3 = rate(axpy(q, 0.5 * h, k2.dq), Lb + 0.5 * h * k2.dL);
    const D k4 = rate(axpy(q, h, k3.dq), Lb + h * k3.dL);
    const double s = h / 6.0;
    q = Quat{q.w + s * (k1.dq.w + 2 * k2.dq.w + 2 * k3.dq.w + k4.dq.w),
             q.x + s * (k1.dq.x + 2 * k2.dq.x + 2 * k3.dq.x + k4.dq.x),
             q.y + s * (k1.dq.y + 2 * k2.dq.y + 2 * k3.dq.y + k4.dq.y),
             q.z + s * (k1.dq.z + 2 * k2.dq.z + 2 * k3.dq.z + k4.dq.z)};
    Lb = Lb + s * (k1.dL + 2.0 * k2.dL + 2.0 * k3.dL + k4.dL);
  }
};

/// Rotation angle between two unit quaternions (sign-insensitive): 2 asin |vec(a* ⊗ b)|,
/// well conditioned for small angles, unlike acos of the dot product.
double angle_between(const Quat& a, const Quat& b) {
  const Quat d = conjugate(a) * b;
  return 2.0 * std::asin(std::fmin(1.0, std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z)));
}

/// Complete elliptic integral of the first kind K(k) by the arithmetic-geometric mean.
double elliptic_k(double k) {
  double a = 1.0, b = std::sqrt(1.0 - k * k);
  for (int i = 0; i < 40 && std::fabs(a - b) > 1e-16 * a; ++i) {
    const double an = 0.5 * (a + b);
    b = std::sqrt(a * b);
    a = an;
  }
  return kPi / (2.0 * a);
}

const Quat kStart = axis_angle(Vec3{1, 2, 3} / std::sqrt(14.0), 0.7);
const Vec3 kTop{1.0, 2.0, 3.0};

}  // namespace

TEST(RigidBody, AsymmetricTopConservesEnergyAndMomentum) {
  const Vec3 Lb0{1.0, 0.5, 1.5};  // ω_b = (1, 0.25, 0.5), |ω| = 1.146
  Quat q = kStart;
  const Vec3 L = rotate(q, Lb0);
  const Vec3 L0 = L;
  const double w = norm(angular_velocity_lab(q, L, kTop));
  const double dt = 0.01 / w;  // dt |ω| = 0.01
  const double E0 = rotational_kinetic_energy(q, L, kTop);
  EXPECT_NEAR(E0, 0.5 * (1.0 + 0.125 + 0.75), 1e-15);
  const int n = 100000, window = n / 10;
  double first = 0, last = 0, max_err = 0, max_lb = 0, max_qn = 0;
  for (int k = 1; k <= n; ++k) {
    free_rotation(q, L, kTop, dt);
    const double e = rotational_kinetic_energy(q, L, kTop) / E0 - 1.0;
    max_err = std::fmax(max_err, std::fabs(e));
    if (k <= window) first += e / window;
    if (k > n - window) last += e / window;
    // |L_b| = |Rᵀ L| equals |L| only while q stays a unit quaternion.
    max_lb = std::fmax(max_lb, std::fabs(norm(body_angular_momentum(q, L)) / norm(L) - 1.0));
    max_qn = std::fmax(max_qn, std::fabs(norm2(q) - 1.0));
  }
  // Lab angular momentum: never written by the free rotation, so bit-exact.
  EXPECT_TRUE(L == L0);
  // Energy: a splitting method conserves a nearby "shadow" energy, so the
  // error oscillates at O((dt ω)²) without secular drift. The drift is the
  // change of the mean error between the first and the last tenth of the run
  // (each ~20 periods), the oscillation bounded separately.
  std::printf("energy: max |dE/E| %.3e, drift %.3e; |L_b| %.3e; |q|^2-1 %.3e\n", max_err, last - first, max_lb,
              max_qn);
  EXPECT_LT(std::fabs(last - first), 1e-6);
  EXPECT_LT(max_err, 2e-6);  // measured 6.3e-7: the O((dt ω)²) oscillation
  EXPECT_LT(max_lb, 1e-13);
  EXPECT_LT(max_qn, 1e-15);
}

TEST(RigidBody, DipoleInFieldConservesTotalEnergyAndReverses) {
  // Kick–rotate–kick with an orientation-dependent torque: a rigid dipole d
  // (body frame) in a uniform field B, V = −(R d)·B, τ = (R d) × B. The
  // scheme is symplectic and reversible, so H = T + V oscillates without
  // drift, and flipping L retraces the path.
  const Vec3 d{0.6, 0.8, 0.0}, B{0.0, 0.0, 1.0};
  auto torque = [&](const Quat& q) { return cross(rotate(q, d), B); };
  auto energy = [&](const Quat& q, const Vec3& L) {
    return rotational_kinetic_energy(q, L, kTop) - dot(rotate(q, d), B);
  };
  Quat q = kStart;
  Vec3 L = rotate(q, Vec3{1.0, 0.5, 1.5});
  const double dt = 0.01 / 1.146, H0 = energy(q, L), T0 = rotational_kinetic_energy(q, L, kTop);
  Vec3 tau = torque(q);
  auto step = [&] {
    kick_angular_momentum(L, tau, 0.5 * dt);
    free_rotation(q, L, kTop, dt);
    tau = torque(q);
    kick_angular_momentum(L, tau, 0.5 * dt);
  };
  const int n = 100000, window = n / 10;
  double first = 0, last = 0, max_err = 0, tmin = T0, tmax = T0;
  for (int k = 1; k <= n; ++k) {
    step();
    const double e = (energy(q, L) - H0) / T0;
    max_err = std::fmax(max_err, std::fabs(e));
    const double t = rotational_kinetic_energy(q, L, kTop);
    tmin = std::fmin(tmin, t);
    tmax = std::fmax(tmax, t);
    if (k <= window) first += e / window;
    if (k > n - window) last += e / window;
  }
  std::printf("dipole: max |dH|/T0 %.3e, drift %.3e, T in [%.3f, %.3f]\n", max_err, last - first, tmin, tmax);
  EXPECT_GT(tmax - tmin, 0.3 * T0);  // the field really exchanges energy
  // Measured: max 1.7e-5 (dt|ω| reaches 0.016 as T doubles), drift 1.3e-7.
  EXPECT_LT(std::fabs(last - first), 1e-6);
  EXPECT_LT(max_err, 4e-5);

  // Reversibility: N steps, L → −L, N steps: back at the start, L → −L0.
  q = kStart;
  L = rotate(q, Vec3{1.0, 0.5, 1.5});
  const Vec3 L0 = L;
  tau = torque(q);
  for (int k = 0; k < 2000; ++k) step();
  EXPECT_GT(angle_between(kStart, q), 0.5);
  L = -L;
  for (int k = 0; k < 2000; ++k) step();
  EXPECT_LT(angle_between(kStart, q), 1e-11);
  EXPECT_LT(norm(L + L0), 1e-11 * norm(L0));
}

TEST(RigidBody, SplitDoesNotDependOnAxisLabels) {
  // The same body with its principal axes relabelled cyclically, I' = (3, 1, 2):
  // body x' = z, y' = x, z' = y, i.e. body'→body is a −120° turn about (1,1,1).
  // The split is ordered by the moments, so both runs take the same sub-flows
  // and agree to rounding.
  const Quat p = axis_angle(Vec3{1, 1, 1} / std::sqrt(3.0), -2.0 * kPi / 3.0);
  ASSERT_LT(norm(rotate(p, Vec3{1, 0, 0}) - Vec3{0, 0, 1}), 1e-15);
  Quat q = kStart, r = kStart * p;
  const Vec3 L = rotate(q, Vec3{1.0, 0.5, 1.5});
  for (int k = 0; k < 1000; ++k) {
    free_rotation(q, L, kTop, 0.01);
    free_rotation(r, L, Vec3{3.0, 1.0, 2.0}, 0.01);
  }
  EXPECT_GT(angle_between(kStart, q), 0.5);
  EXPECT_LT(angle_between(q * p, r), 1e-12);
}

TEST(RigidBody, IntermediateAxisFlipPeriodMatchesEllipticSolution) {
  // Started spinning about the intermediate axis with a small perturbation,
  // the body flips over (Dzhanibekov effect): L_b,2 changes sign every half
  // period of sn in the Jacobi-elliptic solution (Landau & Lifshitz, Mechanics §37).
  const double I1 = kTop.x, I2 = kTop.y, I3 = kTop.z;
  // ω_b = (0.02, 1, 0): L² < 2E I2, and ω_3 (the cn component in that case)
  // starts at zero, so L_b,2 (the sn component) starts at its maximum.
  const Vec3 Lb0{I1 * 0.02, I2 * 1.0, 0.0};
  const double L2 = norm2(Lb0);
  const double E2 = Lb0.x * Lb0.x / I1 + Lb0.y * Lb0.y / I2 + Lb0.z * Lb0.z / I3;  // 2E
  // Landau & Lifshitz take L² > 2E I2; otherwise exchange the roles of axes 1 and 3.
  const bool above = L2 > E2 * I2;
  ASSERT_FALSE(above);
  const double Ia = above ? I1 : I3, Ic = above ? I3 : I1;
  const double lambda = std::sqrt((Ic - I2) * (L2 - E2 * Ia) / (Ia * I2 * Ic));
  const double k = std::sqrt((I2 - Ia) * (E2 * Ic - L2) / ((Ic - I2) * (L2 - E2 * Ia)));
  const double half_period = 2.0 * elliptic_k(k) / lambda;  // between sign changes of L_b,2
  ASSERT_GT(k, 0.99);  // close to the separatrix: a long, sharp flip

  Quat q = kStart;
  const Vec3 L = rotate(q, Lb0);
  const double dt = 0.01;  // |ω| ≈ 1
  std::vector<double> crossings;
  double prev = Lb0.y, t = 0.0;
  while (crossings.size() < 5 && t < 20 * half_period) {
    free_rotation(q, L, kTop, dt);
    t += dt;
    const double y = body_angular_momentum(q, L).y;
    if ((y < 0) != (prev < 0)) crossings.push_back(t - dt * y / (y - prev));  // linear interpolation
    prev = y;
  }
  ASSERT_EQ(crossings.size(), 5u);
  const double measured = (crossings.back() - crossings.front()) / 4.0;
  std::printf("flip half-period: measured %.6f, elliptic %.6f (k = %.8f), rel %.2e\n", measured, half_period, k,
              measured / half_period - 1.0);
  EXPECT_NEAR(measured / half_period, 1.0, 1e-4);  // measured 4e-6
  // The first crossing: at t = 0 L_b,2 is at its maximum (sn = ±1, τ = K), so the
  // first sign change comes a quarter period later.
  EXPECT_NEAR(crossings.front() / (0.5 * half_period), 1.0, 2e-3);
}

TEST(RigidBody, OrientationErrorIsSecondOrder) {
  const Vec3 Lb0{1.0, 0.5, 1.5};
  const double T = 10.0;
  Rk4Body ref{kStart, Lb0, kTop};
  const int nref = 100 * 1000;  // RK4 at 100x the finest dt below
  for (int k = 0; k < nref; ++k) ref.step(T / nref);
  ref.q = normalised(ref.q);
  std::vector<double> err;
  for (int n : {250, 500, 1000}) {  // dt |ω| = 0.046, 0.023, 0.011
    Quat q = kStart;
    const Vec3 L = rotate(q, Lb0);
    for (int k = 0; k < n; ++k) free_rotation(q, L, kTop, T / n);
    err.push_back(angle_between(ref.q, q));
  }
  const double r1 = err[0] / err[1], r2 = err[1] / err[2];
  std::printf("orientation error %.3e %.3e %.3e, ratios %.4f %.4f\n", err[0], err[1], err[2], r1, r2);
  EXPECT_NEAR(r1, 4.0, 0.4);
  EXPECT_NEAR(r2, 4.0, 0.4);
  EXPECT_GT(err[2], 1e-9);  // far above the reference's own error, so the ratio means something
}

TEST(RigidBody, SymmetricTopFlowIsExact) {
  // Two equal moments (either pairing): the closed-form flow matches a fine
  // RK4 solution at a step ten times the usual one, where the split scheme
  // would err by ~1e-3.
  for (const Vec3 I : {Vec3{1.0, 1.0, 2.5}, Vec3{2.0, 0.7, 2.0}, Vec3{0.6, 1.5, 1.5}}) {
    ASSERT_EQ(rotor_kind(I), RotorKind::Symmetric);
    const Vec3 Lb0{0.8 * I.x, -0.5 * I.y, 0.9 * I.z};
    const double T = 10.0;
    Rk4Body ref{kStart, Lb0, I};
    for (int k = 0; k < 100000; ++k) ref.step(T / 100000);
    Quat q = kStart;
    const Vec3 L = rotate(q, Lb0);
    for (int k = 0; k < 100; ++k) free_rotation(q, L, I, T / 100);  // dt |ω| ≈ 0.13
    EXPECT_LT(angle_between(normalised(ref.q), q), 1e-10) << I.x << " " << I.y << " " << I.z;
    const Vec3 d = body_angular_momentum(q, L) - ref.Lb;
    EXPECT_LT(norm(d), 1e-10 * norm(Lb0));
  }
}

TEST(RigidBody, StepWithMinusDtUndoesStep) {
  for (const Vec3 I : {kTop, Vec3{1.0, 1.0, 2.5}, Vec3{0.4, 0.4, 0.4}}) {
    Quat q = kStart;
    const Vec3 L = rotate(q, Vec3{1.0, 0.5, 1.5});
    for (int k = 0; k < 1000; ++k) free_rotation(q, L, I, 0.01);
    EXPECT_GT(angle_between(kStart, q), 0.5);
    for (int k = 0; k < 1000; ++k) free_rotation(q, L, I, -0.01);
    EXPECT_LT(angle_between(kStart, q), 1e-12);
  }
}

TEST(RigidBody, SphereUnderConstantTorque) {
  // L(t) = τ t and ω(t) = τ t / I; with L ∥ τ fixed in the lab the angle is
  // θ(t) = |τ| t² / (2I), which kick–rotate–kick reproduces exactly (the
  // midpoint sum Σ (n + ½) dt² = N² dt² / 2).
  const Vec3 I{0.4, 0.4, 0.4};
  const Vec3 tau{0.2, -0.1, 0.3};
  Quat q = kStart;
  Vec3 L{};
  const double dt = 1e-3;
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    kick_angular_momentum(L, tau, 0.5 * dt);
    free_rotation(q, L, I, dt);
    kick_angular_momentum(L, tau, 0.5 * dt);
  }
  const double t = n * dt;
  const Vec3 w = angular_velocity_lab(q, L, I);
  EXPECT_LT(norm(L - t * tau), 1e-13 * norm(tau) * t);
  EXPECT_LT(norm(w - (t / 0.4) * tau), 1e-13 * norm(tau) * t / 0.4);
  const Quat expect = axis_angle(tau / norm(tau), norm(tau) * t * t / (2 * 0.4)) * kStart;
  EXPECT_LT(angle_between(expect, q), 1e-12);
  EXPECT_NEAR(rotational_kinetic_energy(q, L, I), 0.5 * norm2(tau) * t * t / 0.4, 1e-13);
}

TEST(RigidBody, SphereReducesToExponentialMap) {
  const Vec3 I{0.3, 0.3, 0.3};
  ASSERT_EQ(rotor_kind(I), RotorKind::Sphere);
  Quat q = kStart;
  const Vec3 L{0.03, -0.06, 0.09};
  const Vec3 w = L / 0.3;
  const double dt = 0.05;
  free_rotation(q, L, I, dt);
  // q ← exp(½ ω dt) ⊗ q, built here from the axis-angle form.
  const Quat e = axis_angle(w / norm(w), norm(w) * dt) * kStart;
  EXPECT_NEAR(q.w, e.w, 1e-15);
  EXPECT_NEAR(q.x, e.x, 1e-15);
  EXPECT_NEAR(q.y, e.y, 1e-15);
  EXPECT_NEAR(q.z, e.z, 1e-15);
  // Many steps about z from the identity: q = (cos(Ωt/2), 0, 0, sin(Ωt/2)).
  Quat r{};
  for (int k = 0; k < 10000; ++k) free_rotation(r, Vec3{0, 0, 0.6}, I, 1e-3);
  EXPECT_NEAR(r.w, std::cos(0.5 * 2.0 * 10.0), 1e-12);
  EXPECT_NEAR(r.z, std::sin(0.5 * 2.0 * 10.0), 1e-12);
  EXPECT_EQ(r.x, 0.0);
  EXPECT_EQ(r.y, 0.0);
}

TEST(RigidBody, ZeroAngularMomentumIsExact) {
  for (const Vec3 I : {kTop, Vec3{1.0, 1.0, 2.5}, Vec3{0.4, 0.4, 0.4}}) {
    Quat q = normalised(kStart);
    const Quat q0 = q;
    const Vec3 L{};
    for (int k = 0; k < 10; ++k) free_rotation(q, L, I, 0.1);
    EXPECT_TRUE(q == q0);
    const Vec3 w = angular_velocity_lab(q, L, I);
    EXPECT_TRUE(w == Vec3{});
    EXPECT_EQ(rotational_kinetic_energy(q, L, I), 0.0);
  }
  EXPECT_TRUE(rotation_quaternion(Vec3{}) == Quat{});
  // Tiny and subnormal rotation vectors: finite, first-order exact.
  const Quat t = rotation_quaternion(Vec3{1e-10, 0, 0});
  EXPECT_EQ(t.w, 1.0);
  EXPECT_DOUBLE_EQ(t.x, 5e-11);
  const Quat u = rotation_quaternion(Vec3{0, 4e-310, 0});
  EXPECT_TRUE(std::isfinite(u.y));
  EXPECT_EQ(u.w, 1.0);
}

TEST(RigidBody, AngularVelocityAndMomentumAreInverse) {
  const Quat q = normalised(kStart);
  const Vec3 wb{0.3, -1.2, 0.7};
  const Vec3 w = rotate(q, wb);
  const Vec3 L = angular_momentum_lab(q, w, kTop);
  // Body frame: L_b = I ω_b component by component.
  const Vec3 Lb = body_angular_momentum(q, L);
  EXPECT_NEAR(Lb.x, 0.3, 1e-15);
  EXPECT_NEAR(Lb.y, -2.4, 1e-15);
  EXPECT_NEAR(Lb.z, 2.1, 1e-15);
  const Vec3 back = angular_velocity_lab(q, L, kTop);
  EXPECT_LT(norm(back - w), 1e-15);
  EXPECT_NEAR(rotational_kinetic_energy(q, L, kTop), 0.5 * dot(w, L), 1e-15);
}
