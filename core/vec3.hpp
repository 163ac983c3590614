#pragma once
/// \file vec3.hpp
/// A plain 3-vector for the hot loop. Eigen is used where its algorithms pay
/// (quaternions, eigen-solvers); the contact kernel uses this trivially
/// copyable struct so the arithmetic order is exactly what is written.
#include <cmath>

namespace jamlab::core {

/// Cartesian 3-vector of doubles; trivially copyable, 24 bytes, no alignment demands.
struct Vec3 {
  double x = 0.0, y = 0.0, z = 0.0;

  constexpr Vec3() = default;
  constexpr Vec3(double x_, double y_, double z_) : x(x_), y(y_), z(z_) {}

  constexpr Vec3 operator+(const Vec3& o) const { return {x + o.x, y + o.y, z + o.z}; }
  constexpr Vec3 operator-(const Vec3& o) const { return {x - o.x, y - o.y, z - o.z}; }
  constexpr Vec3 operator-() const { return {-x, -y, -z}; }
  constexpr Vec3 operator*(double s) const { return {x * s, y * s, z * s}; }
  constexpr Vec3 operator/(double s) const { return {x / s, y / s, z / s}; }
  constexpr Vec3& operator+=(const Vec3& o) { x += o.x; y += o.y; z += o.z; return *this; }
  constexpr Vec3& operator-=(const Vec3& o) { x -= o.x; y -= o.y; z -= o.z; return *this; }
  constexpr Vec3& operator*=(double s) { x *= s; y *= s; z *= s; return *this; }
  constexpr bool operator==(const Vec3& o) const = default;
};

/// Scalar times vector.
constexpr Vec3 operator*(double s, const Vec3& v) { return {s * v.x, s * v.y, s * v.z}; }
/// Dot product.
constexpr double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
/// Cross product a × b.
constexpr Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
/// Squared Euclidean norm.
constexpr double norm2(const Vec3& a) { return dot(a, a); }
/// Euclidean norm.
inline double norm(const Vec3& a) { return std::sqrt(norm2(a)); }
/// True when every component is finite (no NaN, no infinity). One test on the
/// sum: a NaN or infinity in any component makes s - s NaN. (Three finite
/// components near DBL_MAX could overflow the sum and read as non-finite;
/// for a grain's position or velocity that is a blow-up anyway.)
inline bool is_finite(const Vec3& a) {
  const double s = a.x + a.y + a.z;
  return s - s == 0.0;
}

/// Unit quaternion, scalar first (w, x, y, z), as H5MD stores orientations.
struct Quat {
  double w = 1.0, x = 0.0, y = 0.0, z = 0.0;
  constexpr bool operator==(const Quat& o) const = default;
};

}  // namespace jamlab::core
