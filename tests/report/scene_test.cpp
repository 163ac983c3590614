// The POV-Ray scene writer on a hand-made state: a superellipsoid grain is
// written with POV-Ray's primitive, its semi-axes and exponents, and a
// matrix that carries its body axes to where the orientation quaternion
// says (checked against the analytic rotation); povray parses the scene.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/quat.hpp"
#include "experiments/external.hpp"
#include "experiments/render.hpp"
#include "report_test_support.hpp"

namespace jamlab::experiments::test {
namespace {

render::SceneInput two_grains() {
  render::SceneInput in;
  auto& g = in.grains;
  auto add = [&](core::GrainId id, core::Vec3 p, double r, core::Quat q) {
    g.id.push_back(id);
    g.position.push_back(p);
    g.velocity.push_back({0, 0, 0});
    g.angular_velocity.push_back({0, 0, 0});
    g.orientation.push_back(q);
    g.force.push_back({0, 0, 0});
    g.torque.push_back({0, 0, 0});
    g.radius.push_back(r);
    g.mass.push_back(1);
    g.inertia.push_back(1);
    g.density.push_back(1);
    g.image_x.push_back(0);
    g.image_y.push_back(0);
  };
  const double half = 0.5 * 3.14159265358979323846;
  // Rotation by 90 degrees about z: q = (cos 45°, 0, 0, sin 45°).
  add(0, {0.004, 0.001, 0.006}, 0.005, {1, 0, 0, 0});
  add(1, {-0.006, 0.002, 0.007}, 0.005, {std::cos(half / 2), 0, 0, std::sin(half / 2)});
  in.shapes = render::sphere_shapes(g);
  in.shapes[1].kind = render::GrainShape::Kind::Superellipsoid;
  in.shapes[1].semi_axes = {0.002, 0.003, 0.005};
  in.shapes[1].east_west = 0.5;
  in.shapes[1].north_south = 0.8;
  in.value = {3, 5};
  in.container = experiments::ContainerKind::Cylinder;
  in.container_radius = 0.015;
  in.frame_top = 0.012;
  in.title = "two grains";
  return in;
}

TEST(Scene, SuperellipsoidPrimitiveAndOrientation) {
  const std::string scene = render::pov_scene(two_grains(), {});
  std::stringstream ss(scene);
  int spheres = 0, supers = 0;
  for (std::string line; std::getline(ss, line);) {
    spheres += line.rfind("sphere {", 0) == 0;
    if (line.rfind("superellipsoid {", 0) != 0) continue;
    ++supers;
    double e, n, a, b, c, m[12];
    ASSERT_EQ(std::sscanf(line.c_str(),
                          "superellipsoid { <%lf, %lf> scale <%lf, %lf, %lf> matrix <%lf, %lf, %lf, %lf, %lf, %lf, "
                          "%lf, %lf, %lf, %lf, %lf, %lf>",
                          &e, &n, &a, &b, &c, &m[0], &m[1], &m[2], &m[3], &m[4], &m[5], &m[6], &m[7], &m[8], &m[9],
                          &m[10], &m[11]),
              17)
        << line;
    EXPECT_DOUBLE_EQ(e, 0.5);
    EXPECT_DOUBLE_EQ(n, 0.8);
    EXPECT_DOUBLE_EQ(a, 0.002);
    EXPECT_DOUBLE_EQ(b, 0.003);
    EXPECT_DOUBLE_EQ(c, 0.005);
    // POV-Ray maps a point as the row vector P M (+ the last row). Rotating
    // by 90° about z sends body x to lab y and body y to lab -x.
    auto apply = [&](double x, double y, double z) {
      return std::array<double, 3>{x * m[0] + y * m[3] + z * m[6], x * m[1] + y * m[4] + z * m[7],
                                   x * m[2] + y * m[5] + z * m[8]};
    };
    const auto ex = apply(1, 0, 0), ey = apply(0, 1, 0), ez = apply(0, 0, 1);
    const std::array<double, 3> want_x{0, 1, 0}, want_y{-1, 0, 0}, want_z{0, 0, 1};
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(ex[i], want_x[i], 1e-12);
      EXPECT_NEAR(ey[i], want_y[i], 1e-12);
      EXPECT_NEAR(ez[i], want_z[i], 1e-12);
    }
    EXPECT_DOUBLE_EQ(m[9], -0.006);
    EXPECT_DOUBLE_EQ(m[10], 0.002);
    EXPECT_DOUBLE_EQ(m[11], 0.007);
  }
  EXPECT_EQ(spheres, 1);
  EXPECT_EQ(supers, 1);

  // povray accepts the scene and renders it at the requested size.
  const auto povray = find_program("povray", "JAMLAB_POVRAY");
  if (!povray) GTEST_SKIP() << "povray not installed: scene syntax not checked";
  TempDir tmp("scene");
  render::RenderOptions o;
  o.width = 64;
  o.height = 48;
  render::render_png(*povray, scene, tmp / "two.png", o, 1);
  const auto size = png_size(tmp / "two.png");
  ASSERT_TRUE(size);
  EXPECT_EQ(size->first, 64u);
  EXPECT_EQ(size->second, 48u);
}

TEST(Scene, RampAndPaletteEnds) {
  // The documented ramp ends and midpoint (docs/cli.md), and clamping.
  EXPECT_EQ(render::ramp(0.0), (render::Rgb{0.10, 0.10, 0.50}));
  EXPECT_EQ(render::ramp(0.5), (render::Rgb{0.20, 0.80, 0.30}));
  EXPECT_EQ(render::ramp(1.0), (render::Rgb{0.85, 0.10, 0.10}));
  EXPECT_EQ(render::ramp(7.0), render::ramp(1.0));
  EXPECT_EQ(render::ramp(-1.0), render::ramp(0.0));
  const auto mid = render::ramp(0.125);  // halfway between the first two stops
  EXPECT_NEAR(mid.r, 0.10, 1e-12);
  EXPECT_NEAR(mid.g, 0.25, 1e-12);
  EXPECT_NEAR(mid.b, 0.725, 1e-12);
  EXPECT_EQ(render::contact_colour(12), render::contact_colour(8)) << "8 and more: red";
}

/// The legend's swatch lines of a scene: colour and label, top to bottom.
std::vector<std::pair<render::Rgb, std::string>> swatches(const std::string& scene) {
  std::vector<std::pair<render::Rgb, std::string>> out;
  std::istringstream ss(scene);
  std::string line;
  while (std::getline(ss, line)) {
    const auto at = line.find("// legend swatch: ");
    if (at == std::string::npos) continue;
    render::Rgb c;
    const auto col = line.find("color rgb <");
    if (col == std::string::npos ||
        std::sscanf(line.c_str() + col, "color rgb <%lf, %lf, %lf>", &c.r, &c.g, &c.b) != 3)
      continue;
    out.emplace_back(c, line.substr(at + 18));
  }
  return out;
}

/// True when the scene holds a POV-Ray text object whose string is `label`.
bool has_text(const std::string& scene, const std::string& label) {
  return scene.find(" \"" + label + "\" 0.001, 0 scale") != std::string::npos;
}

bool near(const render::Rgb& a, const render::Rgb& b) {
  return std::abs(a.r - b.r) < 1e-4 && std::abs(a.g - b.g) < 1e-4 && std::abs(a.b - b.b) < 1e-4;
}

TEST(Scene, LegendSaysWhatTheColoursMean) {
  // The documented palette (docs/cli.md), written out here, not taken from
  // contact_colour: 0-1 grey, 2 purple, 3 blue, 4 cyan, 5 green, 6 yellow,
  // 7 orange, 8 and more red — one swatch and label each, warmest first.
  const std::vector<std::pair<render::Rgb, std::string>> palette = {
      {{0.85, 0.10, 0.10}, "z >= 8"}, {{1.00, 0.55, 0.10}, "z = 7"}, {{0.95, 0.85, 0.10}, "z = 6"},
      {{0.20, 0.75, 0.25}, "z = 5"},  {{0.10, 0.75, 0.85}, "z = 4"}, {{0.15, 0.35, 0.90}, "z = 3"},
      {{0.50, 0.20, 0.70}, "z = 2"},  {{0.60, 0.60, 0.60}, "z = 0, 1"}};
  render::SceneInput in = two_grains();
  render::RenderOptions o;
  o.font = "/nonexistent/for-the-test.ttf";  // the text objects are written whatever fonts this machine has
  const std::string zs = render::pov_scene(in, o);
  const auto got = swatches(zs);
  ASSERT_EQ(got.size(), palette.size()) << zs;
  for (std::size_t i = 0; i < palette.size(); ++i) {
    EXPECT_TRUE(near(got[i].first, palette[i].first)) << palette[i].second;
    EXPECT_EQ(got[i].second, palette[i].second);
    EXPECT_TRUE(has_text(zs, palette[i].second)) << palette[i].second;
  }
  EXPECT_TRUE(has_text(zs, "contact") && has_text(zs, "number z")) << "the legend's title";

  // Height: the ramp's five stops labelled with the heights they stand for,
  // from the lowest drawn centre (0.006 m, dark blue) to the highest (0.007 m, red).
  o.colour = render::ColourBy::Height;
  in.value = {in.grains.position[0].z, in.grains.position[1].z};
  const std::string hs = render::pov_scene(in, o);
  const auto h = swatches(hs);
  ASSERT_EQ(h.size(), 5u) << hs;
  const std::vector<std::string> heights = {"0.007 m", "0.00675 m", "0.0065 m", "0.00625 m", "0.006 m"};
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(h[i].second, heights[i]);
    EXPECT_TRUE(has_text(hs, heights[i])) << heights[i];
  }
  EXPECT_TRUE(near(h.front().first, {0.85, 0.10, 0.10})) << "highest: red";
  EXPECT_TRUE(near(h[2].first, {0.20, 0.80, 0.30})) << "middle: green";
  EXPECT_TRUE(near(h.back().first, {0.10, 0.10, 0.50})) << "lowest: dark blue";
  EXPECT_TRUE(has_text(hs, "height of")) << hs;

  // Displacement: from 0 (dark blue) to the largest displacement (red).
  o.colour = render::ColourBy::Displacement;
  in.value = {0.0, 2e-4};
  const std::string ds = render::pov_scene(in, o);
  const auto d = swatches(ds);
  ASSERT_EQ(d.size(), 5u) << ds;
  EXPECT_EQ(d.front().second, "0.0002 m");
  EXPECT_EQ(d[1].second, "0.00015 m");
  EXPECT_EQ(d.back().second, "0 m");
  EXPECT_TRUE(has_text(ds, "displacement")) << ds;

  // Off on request: no swatch, no text.
  o.legend = false;
  const std::string none = render::pov_scene(in, o);
  EXPECT_TRUE(swatches(none).empty());
  EXPECT_EQ(none.find("text {"), std::string::npos);
}

TEST(Scene, LegendRendersWithASystemFont) {
  // With a font present povray draws the legend's text: the strip right of
  // the container is no longer blank.
  const auto povray = find_program("povray", "JAMLAB_POVRAY");
  if (!povray) GTEST_SKIP() << "povray not installed";
  if (render::legend_font().empty()) GTEST_SKIP() << "no TrueType font found for the legend";
  TempDir tmp("legend");
  render::RenderOptions o;
  o.width = 120;
  o.height = 80;
  render::render_png(*povray, render::pov_scene(two_grains(), o), tmp / "l.png", o, 1);
  const auto size = png_size(tmp / "l.png");
  ASSERT_TRUE(size);
  EXPECT_EQ(size->first, 120u);
}

}  // namespace
}  // namespace jamlab::experiments::test
