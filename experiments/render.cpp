#include "experiments/render.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "analysis/packing.hpp"
#include "core/quat.hpp"
#include "experiments/protocols/campaign.hpp"
#include "experiments/external.hpp"

namespace jamlab::experiments::render {

namespace fs = std::filesystem;

namespace {
std::string v3(double x, double y, double z) {
  char b[128];
  std::snprintf(b, sizeof b, "<%.9g, %.9g, %.9g>", x, y, z);
  return b;
}
std::string v3(const core::Vec3& v) { return v3(v.x, v.y, v.z); }
std::string rgb(const Rgb& c) {
  char b[96];
  std::snprintf(b, sizeof b, "rgb <%.4f, %.4f, %.4f>", c.r, c.g, c.b);
  return b;
}
Rgb mix(const Rgb& a, const Rgb& b, double t) {
  return {a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t};
}
}  // namespace

std::string legend_font() {
  if (const char* f = std::getenv("JAMLAB_POV_FONT"); f && *f) return f;
  for (const char* f : {"/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
                        "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
                        "/usr/share/fonts/truetype/freefont/FreeSans.ttf", "/usr/share/povray-3.7/include/cyrvetic.ttf"}) {
    std::error_code ec;
    if (fs::is_regular_file(f, ec)) return f;
  }
  return {};
}

std::vector<std::string> legend_title(ColourBy colour) {
  switch (colour) {
    case ColourBy::ContactNumber: return {"contact", "number z"};
    case ColourBy::Displacement: return {"displacement", "since parent"};
    case ColourBy::Height: return {"height of", "the centre"};
  }
  return {};
}

std::vector<LegendEntry> legend_entries(ColourBy colour, double lo, double hi) {
  std::vector<LegendEntry> out;
  if (colour == ColourBy::ContactNumber) {
    out.push_back({contact_colour(8), "z >= 8"});
    for (int z = 7; z >= 2; --z) out.push_back({contact_colour(z), "z = " + std::to_string(z)});
    out.push_back({contact_colour(0), "z = 0, 1"});
    return out;
  }
  for (int i = 4; i >= 0; --i) {
    const double t = i / 4.0;
    char b[48];
    std::snprintf(b, sizeof b, "%.3g m", lo + t * (hi - lo));
    out.push_back({ramp(t), b});
  }
  return out;
}

namespace {
/// POV-Ray string literal: backslashes and quotes escaped.
std::string pov_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}
}  // namespace

std::vector<GrainShape> sphere_shapes(const core::GrainState& s) {
  std::vector<GrainShape> out(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) out[i].semi_axes = {s.radius[i], s.radius[i], s.radius[i]};
  return out;
}

std::vector<GrainShape> grain_shapes(const core::GrainState& s) {
  std::vector<GrainShape> out = sphere_shapes(s);
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.spherical(i)) continue;
    out[i].kind = GrainShape::Kind::Superellipsoid;
    out[i].semi_axes = s.semi_axes[i];
    out[i].east_west = out[i].north_south = 2.0 / s.exponent[i];
  }
  return out;
}

ColourBy parse_colour(const std::string& s) {
  if (s == "z") return ColourBy::ContactNumber;
  if (s == "displacement") return ColourBy::Displacement;
  if (s == "height") return ColourBy::Height;
  throw std::invalid_argument("--color: expected z, displacement or height, got \"" + s + "\"");
}

Rgb contact_colour(std::int64_t z) {
  // Distinct hues in the order of the spectrum, so that "more contacts" reads
  // as "warmer"; the paper's removed grains mostly have z = 3..5 (Fig. 4),
  // which get the three most distinct colours (blue, cyan, green).
  static const Rgb table[] = {
      {0.60, 0.60, 0.60},  // 0: grey (rattler)
      {0.60, 0.60, 0.60},  // 1: grey (rattler)
      {0.50, 0.20, 0.70},  // 2: purple
      {0.15, 0.35, 0.90},  // 3: blue
      {0.10, 0.75, 0.85},  // 4: cyan
      {0.20, 0.75, 0.25},  // 5: green
      {0.95, 0.85, 0.10},  // 6: yellow
      {1.00, 0.55, 0.10},  // 7: orange
      {0.85, 0.10, 0.10},  // 8 and more: red
  };
  return table[std::clamp<std::int64_t>(z, 0, 8)];
}

Rgb ramp(double t) {
  static const Rgb stop[] = {{0.10, 0.10, 0.50}, {0.10, 0.40, 0.95}, {0.20, 0.80, 0.30}, {0.95, 0.85, 0.10},
                             {0.85, 0.10, 0.10}};
  if (!(t > 0)) return stop[0];  // also NaN
  if (t >= 1) return stop[4];
  const double x = t * 4;
  const int i = std::min(3, static_cast<int>(x));
  return mix(stop[i], stop[i + 1], x - i);
}

SceneInput scene_input(const ledger::Ledger& led, std::int64_t k, const Setup& s, ColourBy colour) {
  const Config& c = s.config;
  SceneInput in;
  const core::Checkpoint state = led.read_state(k);
  in.grains = state.grains;
  in.shapes = grain_shapes(in.grains);
  in.container = c.container.kind;
  in.container_radius = c.container.radius;
  in.size_x = c.container.size_x;
  in.size_y = c.container.size_y;
  // The camera frames the step-0 packing, so every step of a ledger is drawn
  // from the same place at the same scale (removals only lower the surface).
  in.frame_top = std::max(analysis::packing_top(in.grains),
                          k == 0 ? 0.0 : analysis::packing_top(led.read_state(0).grains));
  in.title = led.dir().string() + " step " + std::to_string(k);
  const std::size_t n = in.grains.size();
  in.value.assign(n, 0.0);
  const auto obs = led.read_observables(k);
  if (colour == ColourBy::ContactNumber) {
    if (obs.contact_number.size() == n) {
      for (std::size_t i = 0; i < n; ++i) in.value[i] = obs.contact_number[i];
    } else {
      const core::Engine e(s.campaign, state);
      const auto m = measure(e, s);
      for (std::size_t i = 0; i < n; ++i) in.value[i] = m.contacts.z[i];
    }
  } else if (colour == ColourBy::Displacement) {
    if (k == 0) throw std::invalid_argument("--color displacement: step 0 has no parent step to be displaced from");
    std::vector<core::Vec3> d = obs.displacement;
    if (d.size() != n) {
      d = analysis::displacements(led.read_state(k - 1).grains, in.grains, s.measure.period_x, s.measure.period_y);
    }
    for (std::size_t i = 0; i < n; ++i) in.value[i] = norm(d[i]);
  } else {
    for (std::size_t i = 0; i < n; ++i) in.value[i] = in.grains.position[i].z;
  }
  return in;
}

std::string pov_scene(const SceneInput& in, const RenderOptions& o) {
  const auto& g = in.grains;
  const bool box = in.container == ContainerKind::PeriodicBox;
  const double half_w = box ? 0.5 * in.size_x : in.container_radius;
  const double half_d = box ? 0.5 * in.size_y : in.container_radius;
  const double top = std::max(in.frame_top, 1e-9);
  // A camera tilted 15 degrees down shows the free surface as well as the
  // side; orthographic, so the framing is exact and grains keep their size
  // at any depth. The projected height of the container is top cos θ + 2 half_d sin θ.
  const double tilt = 15.0 * 3.14159265358979323846 / 180.0;
  const double aspect = static_cast<double>(o.width) / static_cast<double>(o.height);
  const double need_w = 2 * half_w * 1.08;
  const double need_h = (top * std::cos(tilt) + 2 * half_d * std::sin(tilt)) * 1.08;
  // The legend takes a strip right of the container, at least half its width.
  const double vis_w = std::max(o.legend ? 1.5 * need_w : need_w, need_h * aspect);
  const double vis_h = vis_w / aspect;
  // With a legend the container is drawn at the left, the strip beside it.
  const core::Vec3 centre{o.legend ? 0.5 * (vis_w - need_w) : 0.0, 0, 0.5 * top};
  const core::Vec3 dir{0, std::cos(tilt), -std::sin(tilt)};
  const core::Vec3 up{0, std::sin(tilt), std::cos(tilt)};
  const double dist = 10 * (top + 2 * half_d);
  const core::Vec3 eye{centre.x - dist * dir.x, centre.y - dist * dir.y, centre.z - dist * dir.z};

  // Colour values: z as is; displacement over 0 .. max; height over min .. max (of the drawn grains).
  double lo = 0, hi = 0;
  bool first = true;
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (o.cutaway && g.position[i].y < 0) continue;
    lo = first ? in.value[i] : std::min(lo, in.value[i]);
    hi = first ? in.value[i] : std::max(hi, in.value[i]);
    first = false;
  }
  if (o.colour == ColourBy::Displacement) lo = 0;

  std::ostringstream s;
  s << "// jamlab render: " << in.title << ", " << g.size() << " grains, coloured by "
    << (o.colour == ColourBy::ContactNumber ? "contact number z"
        : o.colour == ColourBy::Displacement ? "displacement since the parent step"
                                             : "height")
    << (o.cutaway ? ", front half (y < 0) cut away" : "") << "\n";
  if (o.colour != ColourBy::ContactNumber) {
    char b[160];
    std::snprintf(b, sizeof b, "// colour ramp: %.6g m (dark blue) .. %.6g m (red)\n", lo, hi);
    s << b;
  }
  s << "// Lab coordinates (z up), metres. Render: povray +Ithis.pov +W" << o.width << " +H" << o.height << "\n";
  s << "#version 3.7;\nglobal_settings { assumed_gamma 1.0 }\nbackground { color rgb <1, 1, 1> }\n";
  s << "camera {\n  orthographic\n  location " << v3(eye) << "\n  direction " << v3(dir) << "\n  up "
    << v3(up.x * vis_h, up.y * vis_h, up.z * vis_h) << "\n  right " << v3(vis_w, 0, 0) << "\n}\n";
  s << "light_source { " << v3(eye.x - 0.5 * dist, eye.y, eye.z + 0.8 * dist) << " color rgb <0.85, 0.85, 0.85> }\n";
  s << "light_source { " << v3(eye.x + 0.6 * dist, eye.y, eye.z + 0.2 * dist)
    << " color rgb <0.35, 0.35, 0.35> shadowless }\n";
  s << "#declare GrainFinish = finish { ambient 0.18 diffuse 0.75 specular 0.25 roughness 0.02 }\n";
  const double floor_t = 0.05 * half_w;
  if (box)
    s << "box { " << v3(-half_w, -half_d, -floor_t) << ", " << v3(half_w, half_d, 0)
      << " pigment { color rgb <0.75, 0.75, 0.75> } }\n";
  else
    s << "cylinder { " << v3(0, 0, -floor_t) << ", " << v3(0, 0, 0) << ", " << half_w
      << " pigment { color rgb <0.75, 0.75, 0.75> } }\n";
  for (std::size_t i = 0; i < g.size(); ++i) {
    const auto& p = g.position[i];
    if (o.cutaway && p.y < 0) continue;
    Rgb c;
    if (o.colour == ColourBy::ContactNumber) c = contact_colour(std::llround(in.value[i]));
    else c = ramp(hi > lo ? (in.value[i] - lo) / (hi - lo) : 0.0);
    const std::string tex = " texture { pigment { color " + rgb(c) + " } finish { GrainFinish } }";
    const GrainShape& sh = in.shapes[i];
    if (sh.kind == GrainShape::Kind::Sphere) {
      char b[160];
      std::snprintf(b, sizeof b, "sphere { <%.9g, %.9g, %.9g>, %.9g", p.x, p.y, p.z, g.radius[i]);
      s << b << tex << " }\n";
    } else {
      // POV-Ray's matrix maps a row vector, P' = P M: its first three rows
      // are the images of the body axes, i.e. the columns of R (body to lab).
      const core::Mat3 r = core::to_matrix(g.orientation[i]);
      char b[512];
      std::snprintf(b, sizeof b,
                    "superellipsoid { <%.9g, %.9g> scale <%.9g, %.9g, %.9g> matrix <%.12g, %.12g, %.12g, %.12g, "
                    "%.12g, %.12g, %.12g, %.12g, %.12g, %.9g, %.9g, %.9g>",
                    sh.east_west, sh.north_south, sh.semi_axes.x, sh.semi_axes.y, sh.semi_axes.z, r.m[0][0],
                    r.m[1][0], r.m[2][0], r.m[0][1], r.m[1][1], r.m[2][1], r.m[0][2], r.m[1][2], r.m[2][2], p.x, p.y,
                    p.z);
      s << b << tex << " }\n";
    }
  }
  if (o.legend) {
    // In the plane through the view's centre, moved towards the camera past
    // every grain (the view is orthographic: sizes do not change), flat
    // shaded so the swatches show the grains' colours unlit.
    const core::Vec3 right{1, 0, 0};
    const double x0 = -0.5 * vis_w + need_w, strip = vis_w - need_w;
    const std::vector<std::string> title = legend_title(o.colour);
    const std::vector<LegendEntry> entries = legend_entries(o.colour, lo, hi);
    const double rows = static_cast<double>(title.size() + entries.size()) + 1.5;
    const double line = std::min(0.9 * vis_h / rows, strip / 6.5);
    const double glyph = 0.62 * line;  // text height (a TrueType em is about 0.7 cap heights)
    const core::Vec3 near{centre.x - 0.5 * dist * dir.x, centre.y - 0.5 * dist * dir.y, centre.z - 0.5 * dist * dir.z};
    auto at = [&](double x, double y) {  // view coordinates from the view's centre
      return core::Vec3{near.x + x * right.x + y * up.x, near.y + x * right.y + y * up.y,
                        near.z + x * right.z + y * up.z};
    };
    // Text and boxes are built in the xy plane (text faces -z) and turned
    // into the view plane: x stays x, y goes to `up`, -z to -dir.
    char m[256];
    std::snprintf(m, sizeof m, "matrix <1, 0, 0, %.12g, %.12g, %.12g, %.12g, %.12g, %.12g, 0, 0, 0>", up.x, up.y, up.z,
                  dir.x, dir.y, dir.z);
    const std::string to_view = m;
    const std::string font = o.font.empty() ? legend_font() : o.font;
    s << "// legend: " << (o.colour == ColourBy::ContactNumber ? "contact number z" : o.colour == ColourBy::Displacement
                                                                                         ? "displacement since the parent step [m]"
                                                                                         : "height of the grain centre [m]")
      << (font.empty() ? " (no TrueType font found: labels as comments only)" : "") << "\n";
    s << "#declare LegendFinish = finish { ambient 1 diffuse 0 }\n";
    s << "union {\n";
    double y = 0.5 * vis_h - 0.75 * line;
    const double tx = x0 + 0.12 * strip;
    auto text = [&](const std::string& what, double x, double yy) {
      s << "  // legend text: " << what << "\n";
      if (font.empty()) return;
      const core::Vec3 p = at(x, yy);
      s << "  text { ttf " << pov_string(font) << " " << pov_string(what) << " 0.001, 0 scale " << glyph << " "
        << to_view << " translate " << v3(p) << " pigment { color rgb <0, 0, 0> } finish { LegendFinish } }\n";
    };
    for (const auto& t : title) {
      text(t, tx, y - glyph);
      y -= line;
    }
    y -= 0.5 * line;
    for (const auto& e : entries) {
      const core::Vec3 p = at(tx, y - 0.8 * line);
      s << "  box { <0, 0, 0>, <" << 0.8 * line << ", " << 0.8 * line << ", 0.0001> " << to_view << " translate "
        << v3(p) << " pigment { color " << rgb(e.colour) << " } finish { LegendFinish } }  // legend swatch: "
        << e.label << "\n";
      text(e.label, tx + 1.1 * line, y - 0.8 * line + 0.1 * line);
      y -= line;
    }
    s << "  no_shadow\n}\n";
  }
  return s.str();
}

void render_png(const fs::path& povray, const std::string& scene_text, const fs::path& png, const RenderOptions& o,
                int threads) {
  const fs::path out = fs::absolute(png);
  const fs::path dir = out.parent_path();
  fs::path pov = out;
  pov.replace_extension(".pov");
  {
    std::ofstream f(pov, std::ios::binary | std::ios::trunc);
    f << scene_text;
    f.close();
    if (!f) throw std::runtime_error("cannot write " + pov.string());
  }
  const fs::path log = dir / (out.filename().string() + ".povray.log");
  std::error_code ec;
  fs::remove(log, ec);
  // povray's default I/O restrictions allow writing below its working
  // folder only: run it in the output folder with relative names.
  std::vector<std::string> args{"+I" + pov.filename().string(), "+O" + out.filename().string(), "+FN",
                                "+W" + std::to_string(o.width), "+H" + std::to_string(o.height), "-D", "-A", "-P",
                                "-V"};
  if (threads > 0) args.push_back("+WT" + std::to_string(threads));
  const int rc = run_program(povray, args, dir, log);
  if (rc != 0 || !fs::exists(out, ec))
    throw std::runtime_error("povray failed (exit " + std::to_string(rc) + "): " + tail_of(log, 3) + " (log: " +
                             log.string() + ")");
  fs::remove(log, ec);
}

}  // namespace jamlab::experiments::render
