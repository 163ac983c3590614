
#include "analysis/packing.hpp"

#include "core/quat.hpp"
#include "core/superellipsoid.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace jamlab::analysis {

namespace {
constexpr double kPi = 3.14159265358979323846;

double sphere_volume(double r) { return 4.0 / 3.0 * kPi * r * r * r; }

/// Gauss–Legendre nodes and weights on [-1, 1] (Newton on P_n, Golub–Welsch
/// accuracy is not needed: Newton from the Chebyshev guess converges to
/// machine precision in a few steps for n <= 100).
struct GaussLegendre {
  std::vector<double> x, w;
  explicit GaussLegendre(int n) : x(static_cast<std::size_t>(n)), w(static_cast<std::size_t>(n)) {
    for (int i = 0; i < n; ++i) {
      double t = std::cos(kPi * (i + 0.75) / (n + 0.5));
      double dp = 0;
      for (int it = 0; it < 100; ++it) {
        double p0 = 1, p1 = t;
        for (int k = 2; k <= n; ++k) {
          const double p2 = ((2.0 * k - 1.0) * t * p1 - (k - 1.0) * p0) / k;
          p0 = p1;
          p1 = p2;
        }
        dp = n * (t * p1 - p0) / (t * t - 1.0);
        const double dt = p1 / dp;
        t -= dt;
        if (std::abs(dt) < 1e-16) break;
      }
      x[static_cast<std::size_t>(i)] = t;
      w[static_cast<std::size_t>(i)] = 2.0 / ((1.0 - t * t) * dp * dp);
    }
  }
};

/// 64 nodes per sub-interval: the integrand is analytic on each piece after
/// the substitution below, but slivers of a sphere barely inside the region
/// converge slowly (24 nodes: errors up to 1e-10 of the ball, measured in
/// tests/analysis/packing_test.cpp against an independent reference; 64
/// nodes: below the reference's own 1e-13). Only grains that cross the
/// region's boundary are integrated, so the cost is small.
const GaussLegendre& rule() {
  static const GaussLegendre gl(64);
  return gl;
}

/// ∫ area(ρ(z)) dz over the sphere's slices in [z_lo, z_hi], ρ(z)² = R² − (z − zc)².
/// `rho_breaks` are the slice radii where area(ρ) has a kink (tangencies);
/// the z interval is split there. On each piece z = p + (q − p)(3s² − 2s³):
/// the substitution's derivative vanishes at both ends, which turns the
/// (z − z_b)^{k/2} behaviour of the area at tangencies and of ρ at the poles
/// into powers of s, so Gauss–Legendre converges exponentially again.
template <class Area>
double integrate_slices(double zc, double R, double z_lo, double z_hi, const std::vector<double>& rho_breaks,
                        const Area& area) {
  const double a = std::max(zc - R, z_lo), b = std::min(zc + R, z_hi);
  if (!(a < b)) return 0.0;
  std::vector<double> cuts{a, b};
  for (const double rb : rho_breaks) {
    if (!(rb > 0.0 && rb < R)) continue;
    const double h = std::sqrt(R * R - rb * rb);
    for (const double z : {zc - h, zc + h})
      if (z > a && z < b) cuts.push_back(z);
  }
  std::sort(cuts.begin(), cuts.end());
  const auto& gl = rule();
  double sum = 0;
  for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
    const double p = cuts[k], q = cuts[k + 1];
    if (!(q > p)) continue;
    double piece = 0;
    for (std::size_t i = 0; i < gl.x.size(); ++i) {
      const double s = 0.5 * (gl.x[i] + 1.0);
      const double z = p + (q - p) * s * s * (3.0 - 2.0 * s);
      const double jac = (q - p) * 6.0 * s * (1.0 - s);
      const double dz = z - zc;
      const double rho = std::sqrt(std::max(0.0, R * R - dz * dz));
      piece += gl.w[i] * area(rho) * jac;
    }
    sum += 0.5 * piece;
  }
  return sum;
}

/// ∫_{lo}^{hi} sqrt(ρ² − x²) dx with the odd primitive (x s + ρ² asin(x/ρ)) / 2.
double chord_primitive(double x, double rho) {
  x = std::clamp(x, -rho, rho);
  const double s = std::sqrt(std::max(0.0, rho * rho - x * x));
  return 0.5 * (x * s + rho * rho * std::asin(x / rho));
}
double chord_integral(double lo, double hi, double rho) {
  return hi > lo ? chord_primitive(hi, rho) - chord_primitive(lo, rho) : 0.0;
}

/// Area of the disc of radius ρ about the origin with x < a and y < b.
/// Per x the vertical chord [−s, s] is cut at b: length clamp(b, −s, s) + s.
double quadrant_area(double a, double b, double rho) {
  if (a <= -rho || b <= -rho) return 0.0;
  const double ac = std::min(a, rho);
  if (b >= rho) return 2.0 * chord_integral(-rho, ac, rho);
  const double w = std::sqrt(rho * rho - b * b);  // |x| < w: the chord crosses y = b
  double area = 0;
  const double hi = std::min(ac, w);
  if (hi > -w) area += chord_integral(-w, hi, rho) + b * (hi + w);
  if (b > 0) area += 2.0 * (chord_integral(-rho, std::min(ac, -w), rho) + chord_integral(w, ac, rho));
  return area;
}

/// Periodic image shifts n·L that bring [c − R, c + R] onto [lo, hi] (just 0 when L = 0).
std::vector<double> image_shifts(double c, double R, double lo, double hi, double L) {
  if (!(L > 0)) return {0.0};
  std::vector<double> out;
  const auto n0 = static_cast<long>(std::ceil((lo - R - c) / L));
  const auto n1 = static_cast<long>(std::floor((hi + R - c) / L));
  for (long n = n0; n <= n1; ++n) out.push_back(static_cast<double>(n) * L);
  return out;
}

bool point_in(const BulkRegion& r, const core::Vec3& p) {
  if (r.cylinder) {
    const double dx = p.x - r.cyl.cx, dy = p.y - r.cyl.cy;
    return p.z >= r.cyl.z_lo && p.z < r.cyl.z_hi && dx * dx + dy * dy < r.cyl.radius * r.cyl.radius;
  }
  return p.z >= r.box.z_lo && p.z < r.box.z_hi && p.x >= r.box.x_lo && p.x < r.box.x_hi && p.y >= r.box.y_lo &&
         p.y < r.box.y_hi;
}

double x_lo_of(const BulkRegion& r) { return r.cylinder ? r.cyl.cx - r.cyl.radius : r.box.x_lo; }
double x_hi_of(const BulkRegion& r) { return r.cylinder ? r.cyl.cx + r.cyl.radius : r.box.x_hi; }
double y_lo_of(const BulkRegion& r) { return r.cylinder ? r.cyl.cy - r.cyl.radius : r.box.y_lo; }
double y_hi_of(const BulkRegion& r) { return r.cylinder ? r.cyl.cy + r.cyl.radius : r.box.y_hi; }

/// Clip [t0, t1] (0 <= t0 <= t1 on entry) to the parameters t at which the ray
/// p + t w (|w| = 1) is inside the region, a convex set: slabs for the box and
/// the z extent, the quadratic of the lateral distance for the cylinder.
/// False when nothing of [t0, t1] is left.
bool ray_interval(const BulkRegion& r, const core::Vec3& p, const core::Vec3& w, double& t0, double& t1) {
  auto slab = [&](double pc, double wc, double lo, double hi) {
    if (wc == 0.0) {
      if (pc < lo || pc > hi) t1 = -1.0;  // parallel and outside: empty
      return;
    }
    double a = (lo - pc) / wc, b = (hi - pc) / wc;
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  };
  if (r.cylinder) {
    slab(p.z, w.z, r.cyl.z_lo, r.cyl.z_hi);
    const double dx = p.x - r.cyl.cx, dy = p.y - r.cyl.cy;
    const double A = w.x * w.x + w.y * w.y, B = dx * w.x + dy * w.y, C = dx * dx + dy * dy - r.cyl.radius * r.cyl.radius;
    if (A == 0.0) {
      if (C > 0.0) return false;
    } else {
      const double disc = B * B - A * C;
      if (disc < 0.0) return false;
      const double q = std::sqrt(disc);
      t0 = std::max(t0, (-B - q) / A);
      t1 = std::min(t1, (-B + q) / A);
    }
  } else {
    slab(p.x, w.x, r.box.x_lo, r.box.x_hi);
    slab(p.y, w.y, r.box.y_lo, r.box.y_hi);
    slab(p.z, w.z, r.box.z_lo, r.box.z_hi);
  }
  return t1 > t0;
}

/// Radical inverse of i in base b (Halton sequence).
double radical_inverse(std::uint64_t i, std::uint64_t b) {
  double f = 1.0, r = 0.0;
  while (i > 0) {
    f /= static_cast<double>(b);
    r += f * static_cast<double>(i % b);
    i /= b;
  }
  return r;
}
}  // namespace

double CylinderRegion::volume() const { return kPi * radius * radius * (z_hi - z_lo); }

double BoxRegion::volume() const {
  return std::max(0.0, x_hi - x_lo) * std::max(0.0, y_hi - y_lo) * std::max(0.0, z_hi - z_lo);
}

double Container::area() const {
  return kind == Kind::Cylinder ? kPi * radius * radius : (x_hi - x_lo) * (y_hi - y_lo);
}

Container container_of(const core::Scene& sc) {
  Container c;
  bool have_x_lo = false, have_x_hi = false, have_y_lo = false, have_y_hi = false, cylinder = false;
  for (const auto& w : sc.walls) {
    if (w.kind == core::Wall::Kind::Cylinder) {
      cylinder = true;
      c.cx = w.point.x;
      c.cy = w.point.y;
      c.radius = w.radius;
      continue;
    }
    const auto& n = w.normal;
    if (n.x == 0 && n.y == 0 && n.z > 0) c.floor_z = w.point.z;
    if (n.y == 0 && n.z == 0 && n.x > 0) { c.x_lo = w.point.x; have_x_lo = true; }
    if (n.y == 0 && n.z == 0 && n.x < 0) { c.x_hi = w.point.x; have_x_hi = true; }
    if (n.x == 0 && n.z == 0 && n.y > 0) { c.y_lo = w.point.y; have_y_lo = true; }
    if (n.x == 0 && n.z == 0 && n.y < 0) { c.y_hi = w.point.y; have_y_hi = true; }
  }
  if (cylinder) {
    c.kind = Container::Kind::Cylinder;
    return c;
  }
  c.kind = Container::Kind::Box;
  if (sc.periodic.x) {
    c.periodic_x = true;
    c.x_lo = sc.periodic.x_lo;
    c.x_hi = sc.periodic.x_hi;
  } else if (!(have_x_lo && have_x_hi)) {
    throw std::invalid_argument("container_of: the scene has neither a cylinder wall nor a bounded x extent");
  }
  if (sc.periodic.y) {
    c.periodic_y = true;
    c.y_lo = sc.periodic.y_lo;
    c.y_hi = sc.periodic.y_hi;
  } else if (!(have_y_lo && have_y_hi)) {
    throw std::invalid_argument("container_of: the scene has neither a cylinder wall nor a bounded y extent");
  }
  return c;
}

double BulkRegion::volume() const { return cylinder ? std::max(0.0, cyl.volume()) : box.volume(); }

bool BulkRegion::contains(const core::Vec3& p) const {
  if (cylinder) {
    if (p.z < cyl.z_lo || p.z >= cyl.z_hi) return false;
    const double dx = p.x - cyl.cx, dy = p.y - cyl.cy;
    return dx * dx + dy * dy < cyl.radius * cyl.radius;
  }
  if (p.z < box.z_lo || p.z >= box.z_hi) return false;
  // Periodic directions: a wrapped centre is in the period by definition,
  // so no test (one rounded onto x_hi must not drop out).
  if (!(lx > 0) && (p.x < box.x_lo || p.x >= box.x_hi)) return false;
  if (!(ly > 0) && (p.y < box.y_lo || p.y >= box.y_hi)) return false;
  return true;
}

BulkRegion bulk_region(const core::GrainState& s, const Container& c, double margin) {
  BulkRegion b;
  const double z_lo = c.floor_z + margin;
  const double z_hi = std::max(z_lo, free_surface(s, c.area()) - margin);
  if (c.kind == Container::Kind::Cylinder) {
    b.cylinder = true;
    b.cyl.cx = c.cx;
    b.cyl.cy = c.cy;
    b.cyl.radius = std::max(0.0, c.radius - margin);
    b.cyl.z_lo = z_lo;
    b.cyl.z_hi = z_hi;
    return b;
  }
  b.cylinder = false;
  b.lx = c.lx();
  b.ly = c.ly();
  // No walls in periodic directions: the region spans the whole period.
  const double mx = c.periodic_x ? 0.0 : margin, my = c.periodic_y ? 0.0 : margin;
  b.box.x_lo = c.x_lo + mx;
  b.box.x_hi = std::max(b.box.x_lo, c.x_hi - mx);
  b.box.y_lo = c.y_lo + my;
  b.box.y_hi = std::max(b.box.y_lo, c.y_hi - my);
  b.box.z_lo = z_lo;
  b.box.z_hi = z_hi;
  return b;
}

PackingFraction centre_count_fraction(const core::GrainState& s, const CylinderRegion& r) {
  BulkRegion b;
  b.cylinder = true;
  b.cyl = r;
  return centre_count_fraction(s, b);
}

PackingFraction centre_count_fraction(const core::GrainState& s, const BulkRegion& r) {
  PackingFraction out;
  double vol = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    if (!r.contains(s.position[k])) continue;
    vol += grain_volume(s, k);
    ++out.grains;
  }
  const double v = r.volume();
  out.phi = v > 0 ? vol / v : 0.0;
  return out;
}

double disc_in_disc_area(double x, double y, double rho, double cx, double cy, double rc) {
  if (!(rho > 0) || !(rc > 0)) return 0.0;
  const double d = std::hypot(x - cx, y - cy);
  if (d >= rho + rc) return 0.0;
  if (d <= std::abs(rc - rho)) {
    const double m = std::min(rho, rc);
    return kPi * m * m;
  }
  // Lens: two circular segments.
  const double c1 = std::clamp((d * d + rho * rho - rc * rc) / (2.0 * d * rho), -1.0, 1.0);
  const double c2 = std::clamp((d * d + rc * rc - rho * rho) / (2.0 * d * rc), -1.0, 1.0);
  const double k = std::max(0.0, (-d + rho + rc) * (d + rho - rc) * (d - rho + rc) * (d + rho + rc));
  return rho * rho * std::acos(c1) + rc * rc * std::acos(c2) - 0.5 * std::sqrt(k);
}

double disc_in_rectangle_area(double x, double y, double rho, double x_lo, double x_hi, double y_lo, double y_hi) {
  if (!(rho > 0) || !(x_hi > x_lo) || !(y_hi > y_lo)) return 0.0;
  const double a0 = x_lo - x, a1 = x_hi - x, b0 = y_lo - y, b1 = y_hi - y;
  if (a0 <= -rho && a1 >= rho && b0 <= -rho && b1 >= rho) return kPi * rho * rho;
  if (a1 <= -rho || a0 >= rho || b1 <= -rho || b0 >= rho) return 0.0;
  // Inclusion–exclusion over the four corners.
  return quadrant_area(a1, b1, rho) - quadrant_area(a0, b1, rho) - quadrant_area(a1, b0, rho) +
         quadrant_area(a0, b0, rho);
}

double sphere_in_cylinder(const core::Vec3& c, double R, const CylinderRegion& r) {
  if (!(R > 0) || !(r.radius > 0) || !(r.z_hi > r.z_lo)) return 0.0;
  const double d = std::hypot(c.x - r.cx, c.y - r.cy);
  if (d >= R + r.radius || c.z + R <= r.z_lo || c.z - R >= r.z_hi) return 0.0;
  if (d + R <= r.radius && c.z - R >= r.z_lo && c.z + R <= r.z_hi) return sphere_volume(R);
  // Kinks of the lens area in ρ: internal tangency (|r − d|) and external (r + d).
  const std::vector<double> breaks{std::abs(r.radius - d), r.radius + d};
  return integrate_slices(c.z, R, r.z_lo, r.z_hi, breaks,
                          [&](double rho) { return disc_in_disc_area(c.x, c.y, rho, r.cx, r.cy, r.radius); });
}

double sphere_in_box(const core::Vec3& c, double R, const BoxRegion& b) {
  if (!(R > 0) || b.volume() <= 0) return 0.0;
  const double a0 = c.x - b.x_lo, a1 = b.x_hi - c.x, b0 = c.y - b.y_lo, b1 = b.y_hi - c.y;
  if (a0 <= -R || a1 <= -R || b0 <= -R || b1 <= -R || c.z + R <= b.z_lo || c.z - R >= b.z_hi) return 0.0;
  if (a0 >= R && a1 >= R && b0 >= R && b1 >= R && c.z - R >= b.z_lo && c.z + R <= b.z_hi) return sphere_volume(R);
  // Kinks of the disc–rectangle area in ρ: distances to the edge lines and corners.
  std::vector<double> breaks{std::abs(a0), std::abs(a1), std::abs(b0), std::abs(b1)};
  for (const double ex : {a0, a1})
    for (const double ey : {b0, b1}) breaks.push_back(std::hypot(ex, ey));
  return integrate_slices(c.z, R, b.z_lo, b.z_hi, breaks, [&](double rho) {
    return disc_in_rectangle_area(c.x, c.y, rho, b.x_lo, b.x_hi, b.y_lo, b.y_hi);
  });
}

double sphere_in_region(const core::Vec3& c, double R, const BulkRegion& r) {
  double v = 0;
  for (const double sx : image_shifts(c.x, R, x_lo_of(r), x_hi_of(r), r.lx))
    for (const double sy : image_shifts(c.y, R, y_lo_of(r), y_hi_of(r), r.ly)) {
      const core::Vec3 p{c.x + sx, c.y + sy, c.z};
      v += r.cylinder ? sphere_in_cylinder(p, R, r.cyl) : sphere_in_box(p, R, r.box);
    }
  return v;
}

PackingFraction fraction_with(const core::GrainState& s, const BulkRegion& r, const GrainVolumeInRegion& volume_in) {
  PackingFraction out;
  double vol = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    const double v = volume_in(s, k, r);
    if (v > 0) {
      vol += v;
      ++out.grains;
    }
  }
  const double rv = r.volume();
  out.phi = rv > 0 ? vol / rv : 0.0;
  return out;
}

PackingFraction exact_fraction(const core::GrainState& s, const BulkRegion& r) {
  return fraction_with(s, r, [](const core::GrainState& st, std::size_t i, const BulkRegion& reg) {
    return sphere_in_region(st.position[i], st.radius[i], reg);
  });
}

double sampled_volume_in_region(const core::GrainState& s, std::size_t i, const BulkRegion& r, const GrainInside& inside,
                                std::int64_t samples) {
  const core::Vec3 c = s.position[i];
  const double R = s.radius[i];
  if (samples <= 0 || !(R > 0)) return 0.0;
  const double side = 2.0 * R;
  // Point p of the grain lies in the region when one of its periodic images does.
  const auto xs = image_shifts(c.x, R, x_lo_of(r), x_hi_of(r), r.lx);
  const auto ys = image_shifts(c.y, R, y_lo_of(r), y_hi_of(r), r.ly);
  std::int64_t hits = 0;
  for (std::int64_t k = 1; k <= samples; ++k) {  // index 0 of Halton is the corner: skip it
    const auto u = static_cast<std::uint64_t>(k);
    const core::Vec3 p{c.x - R + side * radical_inverse(u, 2), c.y - R + side * radical_inverse(u, 3),
                       c.z - R + side * radical_inverse(u, 5)};
    bool in_region = false;
    for (const double sx : xs)
      for (const double sy : ys) in_region = in_region || point_in(r, {p.x + sx, p.y + sy, p.z});
    if (in_region && inside(s, i, p)) ++hits;
  }
  return side * side * side * static_cast<double>(hits) / static_cast<double>(samples);
}

bool inside_grain(const core::GrainState& s, std::size_t i, const core::Vec3& p) {
  const core::Vec3 d = p - s.position[i];
  if (!s.has_shapes()) return dot(d, d) < s.radius[i] * s.radius[i];
  const core::Superellipsoid shape{s.semi_axes[i].x, s.semi_axes[i].y, s.semi_axes[i].z, s.exponent[i]};
  return core::inside_function(shape, core::rotate_inverse(s.orientation[i], d)) < 0.0;
}

double shaped_volume_in_region(const core::GrainState& s, std::size_t i, const BulkRegion& r, std::int64_t samples) {
  const core::Vec3 c = s.position[i];
  const double R = s.radius[i];
  const double bound = sphere_in_region(c, R, r);
  if (s.spherical(i)) return bound;
  if (!(bound > 0.0)) return 0.0;  // the bounding sphere misses the region: so does the grain
  const core::Superellipsoid shape{s.semi_axes[i].x, s.semi_axes[i].y, s.semi_axes[i].z, s.exponent[i]};
  const double exact = core::volume(shape);
  // sphere_in_region returns sphere_volume(R) itself (not a quadrature) when
  // the ball is wholly inside; a quadrature of a ball cut by less than its
  // 1e-12 error could also reach it, and then the grain's missing share is
  // below that error too.
  if (bound >= sphere_volume(R)) return exact;
  if (samples <= 0) return 0.0;
  // Radial integration from the centre: the grain is star-shaped about it,
  // with surface distance ρ(ω) = (Σ |ω_j / a_j|^m)^(-1/m) along body
  // direction ω, and the region (a box or a cylinder, both convex) meets the
  // ray c + tω in one interval [t0, t1]. So |G ∩ region| = ∫_{S²} (min(ρ, t1)³
  // − min(ρ, t0)³)⁺ / 3 dω, an integral of a continuous function of the
  // direction: a product rule (Gauss–Legendre in cos θ, uniform in the body
  // azimuth) converges far faster than points sampled in the volume, whose
  // indicator function is discontinuous (Halton: ~n^(-2/3), 0.5% of the grain
  // at 2^14 points; this rule: see docs/analysis.md §1). The sum is divided
  // by the same rule's whole-grain sum Σ ρ³/3 and multiplied by the exact
  // volume, so the rule's error on the grain itself cancels.
  const core::Mat3 rot = core::to_matrix(s.orientation[i]);
  const auto xs = image_shifts(c.x, R, x_lo_of(r), x_hi_of(r), r.lx);
  const auto ys = image_shifts(c.y, R, y_lo_of(r), y_hi_of(r), r.ly);
  const auto& gl = rule();
  const std::size_t n_mu = gl.x.size();
  const auto n_phi = static_cast<std::size_t>(std::max<std::int64_t>(8, samples / static_cast<std::int64_t>(n_mu)));
  std::vector<double> cos_ph(n_phi), sin_ph(n_phi);
  for (std::size_t k = 0; k < n_phi; ++k) {
    const double ph = 2.0 * kPi * (static_cast<double>(k) + 0.5) / static_cast<double>(n_phi);
    cos_ph[k] = std::cos(ph);
    sin_ph[k] = std::sin(ph);
  }
  double whole = 0, cut = 0;
  for (std::size_t a = 0; a < n_mu; ++a) {
    const double mu = gl.x[a], st = std::sqrt(std::max(0.0, 1.0 - mu * mu));
    for (std::size_t k = 0; k < n_phi; ++k) {
      const core::Vec3 wb{st * cos_ph[k], st * sin_ph[k], mu};
      const double ux = wb.x / shape.a, uy = wb.y / shape.b, uz = wb.z / shape.c;
      // m = 2 (ellipsoids, the paper's grains) without pow: 8x cheaper.
      const double rho = shape.m == 2.0 ? 1.0 / std::sqrt(ux * ux + uy * uy + uz * uz)
                                        : 1.0 / std::pow(std::pow(std::abs(ux), shape.m) + std::pow(std::abs(uy), shape.m) +
                                                             std::pow(std::abs(uz), shape.m),
                                                         1.0 / shape.m);
      const double r3 = rho * rho * rho;
      whole += gl.w[a] * r3;
      const core::Vec3 w = rot * wb;
      for (const double sx : xs)
        for (const double sy : ys) {
          double t0 = 0, t1 = rho;
          if (!ray_interval(r, {c.x + sx, c.y + sy, c.z}, w, t0, t1)) continue;
          cut += gl.w[a] * (t1 * t1 * t1 - t0 * t0 * t0);
        }
    }
  }
  return whole > 0 ? exact * cut / whole : 0.0;
}

double grain_top(const core::GrainState& s, std::size_t i) {
  if (s.spherical(i)) return s.position[i].z + s.radius[i];
  // The support function in the vertical direction, taken in the body frame.
  const core::Superellipsoid shape{s.semi_axes[i].x, s.semi_axes[i].y, s.semi_axes[i].z, s.exponent[i]};
  return s.position[i].z + core::support(shape, core::rotate_inverse(s.orientation[i], {0, 0, 1})).h;
}

double grain_volume(const core::GrainState& s, std::size_t i) {
  if (s.spherical(i)) return sphere_volume(s.radius[i]);
  return core::volume(core::Superellipsoid{s.semi_axes[i].x, s.semi_axes[i].y, s.semi_axes[i].z, s.exponent[i]});
}

double equal_volume_radius(const core::GrainState& s, std::size_t i) {
  if (s.spherical(i)) return s.radius[i];
  return std::cbrt(3.0 * grain_volume(s, i) / (4.0 * kPi));
}

PackingFraction exact_fraction_shaped(const core::GrainState& s, const BulkRegion& r, std::int64_t samples) {
  return fraction_with(s, r, [samples](const core::GrainState& st, std::size_t i, const BulkRegion& reg) {
    return shaped_volume_in_region(st, i, reg, samples);
  });
}

double free_surface(const core::GrainState& s, double area) {
  if (s.size() == 0) return 0.0;
  std::vector<double> tops(s.size());
  double rmean = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    tops[k] = grain_top(s, k);
    rmean += equal_volume_radius(s, k);
  }
  rmean /= static_cast<double>(s.size());
  const auto layer = static_cast<std::size_t>(std::max(1.0, 0.5 * area / (kPi * rmean * rmean)));
  const std::size_t take = std::min(layer, tops.size());
  std::partial_sort(tops.begin(), tops.begin() + static_cast<std::ptrdiff_t>(take), tops.end(), std::greater<>());
  double sum = 0;
  for (std::size_t k = 0; k < take; ++k) sum += tops[k];
  return sum / static_cast<double>(take);
}

CylinderRegion bulk_cylinder(const core::GrainState& s, double rc, double margin) {
  CylinderRegion r;
  r.radius = std::max(0.0, rc - margin);
  r.z_lo = margin;
  r.z_hi = std::max(margin, free_surface(s, kPi * rc * rc) - margin);
  return r;
}

std::vector<core::Vec3> displacements(const core::GrainState& a, const core::GrainState& b, double lx, double ly) {
  // Both id arrays are ascending: merge.
  std::vector<core::Vec3> out(b.size());
  std::size_t i = 0;
  for (std::size_t j = 0; j < b.size(); ++j) {
    while (i < a.size() && a.id[i] < b.id[j]) ++i;
    if (i == a.size() || a.id[i] != b.id[j])
      throw std::invalid_argument("displacements: grain " + std::to_string(b.id[j]) + " is not in the earlier state");
    core::Vec3 d = b.position[j] - a.position[i];
    d.x += lx * static_cast<double>(b.image_x[j] - a.image_x[i]);
    d.y += ly * static_cast<double>(b.image_y[j] - a.image_y[i]);
    out[j] = d;
  }
  return out;
}

double mean_displacement_over_radius(const std::vector<core::Vec3>& d, const core::GrainState& now) {
  double sum = 0, rsum = 0;
  for (std::size_t j = 0; j < d.size(); ++j) {
    sum += core::norm(d[j]);
    rsum += now.radius[j];
  }
  const double n = static_cast<double>(d.size());
  return d.empty() ? 0.0 : (sum / n) / (rsum / n);
}

double mean_displacement_over_radius(const std::vector<core::Vec3>& d, const core::GrainState& now,
                                     const std::vector<std::int32_t>& z, int min_contacts) {
  if (z.size() != d.size()) throw std::invalid_argument("mean_displacement_over_radius: one contact count per grain");
  double sum = 0, rsum = 0;
  std::size_t counted = 0;
  for (std::size_t j = 0; j < d.size(); ++j) {
    rsum += now.radius[j];
    if (z[j] < min_contacts) continue;
    sum += core::norm(d[j]);
    ++counted;
  }
  if (counted == 0) return 0.0;
  return (sum / static_cast<double>(counted)) / (rsum / static_cast<double>(d.size()));
}

double packing_top(const core::GrainState& s) {
  double top = 0;
  for (std::size_t k = 0; k < s.size(); ++k) top = std::max(top, grain_top(s, k));
  return top;
}

}  // namespace jamlab::analysis
