#pragma once
/// \file render.hpp
/// `jamlab render`: a POV-Ray scene of one step (the paper's Fig. 1) and the
/// PNG that povray renders from it. Spheres are POV-Ray spheres;
/// superellipsoid grains (states with shape arrays) POV-Ray's own
/// `superellipsoid` primitive, scaled by the semi-axes, rotated by the
/// grain's orientation and moved to its centre.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/grain_state.hpp"
#include "experiments/config.hpp"
#include "experiments/setup.hpp"
#include "ledger/ledger.hpp"

namespace jamlab::experiments::render {

/// An RGB colour, components in [0, 1].
struct Rgb {
  double r = 0, g = 0, b = 0;  ///< red, green, blue
  bool operator==(const Rgb&) const = default;
};

/// The shape of one grain in its body frame.
struct GrainShape {
  /// Which primitive.
  enum class Kind { Sphere, Superellipsoid } kind = Kind::Sphere;
  core::Vec3 semi_axes{0, 0, 0};  ///< superellipsoid semi-axes a, b, c along body x, y, z [m]
  /// POV-Ray's exponents <e, n>: the surface (|x/a|^(2/e) + |y/b|^(2/e))^(e/n) + |z/c|^(2/n) = 1;
  /// e = n = 1 is an ellipsoid, small values tend to a box.
  double east_west = 1, north_south = 1;
};

/// Spheres of the state's radii (every grain drawn as a sphere).
std::vector<GrainShape> sphere_shapes(const core::GrainState& s);

/// The state's own shapes: a sphere for every grain when the state has no
/// shape arrays or for a grain that is spherical(i); otherwise a
/// superellipsoid with the grain's semi-axes (a, b, c) and POV-Ray exponents
/// e = n = 2/m (POV-Ray's surface (|x|^(2/e) + |y|^(2/e))^(e/n) + |z|^(2/n) = 1
/// on −1..1 is then |x|^m + |y|^m + |z|^m = 1, scaled by (a, b, c)).
std::vector<GrainShape> grain_shapes(const core::GrainState& s);

/// What the grains are coloured by.
enum class ColourBy {
  ContactNumber,  ///< z, a fixed palette (contact_colour)
  Displacement,   ///< |displacement since the parent step|, ramp over 0 .. max
  Height,         ///< centre height z, ramp over min .. max
};

/// Parse "z", "displacement" or "height"; throws std::invalid_argument otherwise.
ColourBy parse_colour(const std::string& s);

/// The documented colour of contact number z (docs/cli.md): 0–1 grey,
/// 2 purple, 3 blue, 4 cyan, 5 green, 6 yellow, 7 orange, 8 and more red.
Rgb contact_colour(std::int64_t z);

/// The documented ramp for t in [0, 1] (clamped): dark blue (0) → blue →
/// green → yellow → red (1), piecewise linear through five stops at 0, ¼, ½, ¾, 1.
Rgb ramp(double t);

/// What to render and how.
struct RenderOptions {
  ColourBy colour = ColourBy::ContactNumber;  ///< colouring
  bool cutaway = false;                       ///< drop grains with centre y < 0 (the front half)
  int width = 800;                            ///< image width [px]
  int height = 800;                           ///< image height [px]
  /// Draw the legend (what the colours mean) in a strip right of the packing.
  bool legend = true;
  /// TrueType font of the legend's text; "": legend_font() finds one.
  std::string font;
};

/// The legend's font: $JAMLAB_POV_FONT when set, else the first present of
/// DejaVu Sans, Liberation Sans, FreeSans and POV-Ray's own cyrvetic.ttf; ""
/// when none is (the legend's labels are then comments in the scene and only
/// its colour swatches are drawn).
std::string legend_font();

/// One entry of the legend: a colour and what it stands for.
struct LegendEntry {
  Rgb colour;         ///< the swatch's colour
  std::string label;  ///< e.g. "z = 3", "z >= 8" or "1.25e-03 m"
};
/// The legend of a colouring (title lines, then entries top to bottom): for
/// z the palette of contact_colour, one entry per colour; for displacement
/// and height the ramp's five stops, labelled with the values [m] they stand
/// for over [lo, hi] (highest first).
std::vector<LegendEntry> legend_entries(ColourBy colour, double lo, double hi);
/// The legend's title, one or two short lines.
std::vector<std::string> legend_title(ColourBy colour);

/// The scene's inputs, gathered from a ledger step.
struct SceneInput {
  core::GrainState grains;                 ///< the state
  std::vector<GrainShape> shapes;          ///< one per grain
  std::vector<double> value;               ///< per grain: z, |displacement| [m] or height [m]
  ContainerKind container = ContainerKind::Cylinder;  ///< the config's container kind
  double container_radius = 0;             ///< cylinder radius [m]
  double size_x = 0, size_y = 0;           ///< periodic box edges [m]
  double frame_top = 0;                    ///< height the camera frames up to [m]
  std::string title;                       ///< comment line at the top of the scene
};

/// Gather a step's state, shapes and colour values (z and displacement
/// from the stored observables, or recomputed when the step has none).
/// Throws std::invalid_argument for a displacement colouring of step 0.
SceneInput scene_input(const ledger::Ledger& led, std::int64_t k, const Setup& s, ColourBy colour);

/// The POV-Ray scene text: a fixed orthographic camera on the −y side
/// framing the container (its width, and the height from the floor up to
/// frame_top), two lights, the floor, one primitive per grain, and (with
/// o.legend) the legend in a strip to the right: a union of flat-shaded
/// swatches and text between the camera and the grains.
std::string pov_scene(const SceneInput& in, const RenderOptions& o);

/// Run povray on `scene_text` to write `png` (width × height, no
/// antialiasing, no display). The scene is kept beside the PNG as
/// FILE.pov. Throws std::runtime_error with povray's last lines on failure.
/// `povray` is the program (find_program("povray", "JAMLAB_POVRAY")); `threads` > 0 limits its threads.
void render_png(const std::filesystem::path& povray, const std::string& scene_text, const std::filesystem::path& png,
                const RenderOptions& o, int threads);

}  // namespace jamlab::experiments::render
