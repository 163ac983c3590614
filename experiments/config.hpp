#pragma once
/// \file config.hpp
/// The campaign configuration: typed structs, parsed from JSON with every key
/// checked (unknown keys are errors that suggest the nearest valid one), and
/// written back as the resolved config the ledger stores.
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include "core/scene.hpp"
#include "core/stability.hpp"

namespace jamlab::experiments {

/// A configuration error: one complete line, naming the key path.
class ConfigError : public std::runtime_error {
 public:
  /// Construct with a complete message.
  explicit ConfigError(const std::string& msg) : std::runtime_error(msg) {}
};

/// Grain shapes.
enum class Shape { Sphere, Superellipsoid };
/// Containers; every one has a floor at z = 0.
enum class ContainerKind { Cylinder, PeriodicBox };
/// Insertion lattices of the preparation.
enum class Lattice { Cubic, Staggered };
/// Rules choosing the grain a removal takes.
enum class SelectionRule { Uniform, Bulk, ContactNumber };

/// The config's (JSON) name of a shape: "sphere" or "superellipsoid". The
/// stored config and every message spell the kinds this way.
std::string name_of(Shape s);
/// The config's name of a container kind: "cylinder" or "periodic_box".
std::string name_of(ContainerKind k);
/// The config's name of a lattice: "cubic" or "staggered".
std::string name_of(Lattice l);
/// The config's name of a rule: "uniform", "bulk" or "contact_number".
std::string name_of(SelectionRule r);

/// The grains: monodisperse spheres or superellipsoids.
struct GrainsConfig {
  std::int64_t count = 500;   ///< number of grains N
  double radius = 0.005;      ///< sphere radius [m] (1 cm diameter, see docs/physics.md); unused for superellipsoids
  double density = 2700.0;    ///< ρ_p [kg/m³] (the paper's)
  Shape shape = Shape::Sphere; ///< sphere or superellipsoid
  /// Superellipsoid semi-axes (a, b, c) along body x, y, z [m]; the default is
  /// the paper's prolate grain, aspect ratio a/c = 0.7, long axis 1 cm.
  core::Vec3 semi_axes{0.0035, 0.0035, 0.005};
  double exponent = 2.0;      ///< superellipsoid exponent m >= 2 (2: ellipsoid)
};

/// True when the config's grains are superellipsoids.
bool shaped(const GrainsConfig& g);
/// Radius of the sphere enclosing a grain [m] (the sphere radius for spheres).
double bounding_radius(const GrainsConfig& g);
/// Radius of the sphere of equal volume [m]: the length unit of "diameters" in
/// the measures (the sphere radius for spheres).
double equal_volume_radius(const GrainsConfig& g);
/// One grain as the config describes it, at the origin, unrotated.
core::GrainSpec grain_spec(const GrainsConfig& g);
/// The grains in a few words for summaries, e.g. "spheres R = 0.005 m" or
/// "superellipsoids a, b, c = 0.0035, 0.0035, 0.005 m, m = 2".
std::string describe_grains(const GrainsConfig& g);

/// The container.
struct ContainerConfig {
  ContainerKind kind = ContainerKind::Cylinder;  ///< a cylinder, or a box periodic in x and y
  double radius = 0.04;           ///< cylinder radius [m]
  double size_x = 0.1;            ///< periodic box edge in x [m]
  double size_y = 0.1;            ///< periodic box edge in y [m]
};

/// The container in a few words for summaries, e.g. "cylinder R = 0.04 m" or
/// "periodic_box 0.1 x 0.1 m".
std::string describe_container(const ContainerConfig& c);

/// Friction and fluid of one protocol phase (preparation or campaign).
struct PhaseMedium {
  double friction = 0.5;       ///< Coulomb μ
  double viscosity = 0.0;      ///< η [Pa s]
  double fluid_density = 0.0;  ///< ρ_f [kg/m³]
  double wall_friction = -1.0; ///< Coulomb μ at the floor and side walls (negative: `friction`)
};

/// Preparation by sedimentation.
struct PreparationConfig {
  PhaseMedium medium{0.5, 0.0, 0.0}; ///< μ, η, ρ_f while settling
  double lattice_gap = 0.1;          ///< insertion lattice spacing = 2R (1 + gap)
  double jitter = 0.4;               ///< random offset per axis as a fraction of the gap
  /// Insertion lattice: "cubic" (simple cubic, the default and the rule of
  /// ledgers written before the key existed) or "staggered" (odd layers
  /// offset by half a site, ~1.4 times denser, so a shorter settling column).
  Lattice lattice = Lattice::Cubic;
  double max_time = 4.0;             ///< settling time limit [s]
  double check_interval = 0.01;      ///< certificate check period [s]
  /// Wall seconds between checkpoints of a preparation in progress, saved in
  /// `<ledger>.preparing/` so `jamlab resume` can continue it (0: none; an
  /// interrupted preparation is then lost). Does not change any result.
  double checkpoint_every = 600.0;
  /// The sedimentation runs without the cost levers (integration.adaptive,
  /// integration.active_set), whatever they say: the adaptive step measurably
  /// changes a sedimented packing (docs/physics.md, "The adaptive time step").
  /// The medium relaxation that ends step 0 and the removals use them.
  bool full_dynamics = true;
};

/// Which grain a removal takes.
struct SelectionConfig {
  SelectionRule rule = SelectionRule::Uniform;  ///< any present grain, centre in the bulk region, or z = contact_number
  std::int64_t contact_number = 4; ///< z for rule "contact_number"
};

/// The removal campaign.
struct CampaignConfig {
  std::int64_t removals = 20;             ///< removals to perform (steps 1..removals)
  PhaseMedium medium{1000.0, 0.0, 0.0};   ///< μ, η, ρ_f during relaxations (the paper: 1000, 0)
  SelectionConfig selection;              ///< removal rule
  double max_relax_time = 1.0;            ///< relaxation limit per removal [s]
  /// Limit [s] of the relaxation in the campaign's medium that ends the
  /// preparation, sealed into step 0, so that the switch of medium (fluid
  /// to air, μ to the campaign's) is not carried by removal 1 (0: none).
  double medium_relaxation = 1.0;
  double check_interval = 0.002;          ///< longest certificate check period [s]
  std::int64_t first_check_steps = 50;    ///< first check after this many steps, then doubling
  /// Offset of this ledger's step numbers in the RNG counter: a branch from
  /// step K sets K, so its step j draws what the parent's step K + j drew.
  std::int64_t rng_step_offset = 0;
};

/// The rest window that ends a removal's relaxation with the certificate
/// (docs/physics.md, "The end of a relaxation"): over the last `time` seconds
/// no constrained grain moved more than `max_displacement` R, their mean
/// displacement stayed under `mean_displacement` R, and the bulk φ changed by
/// less than `phi`. The defaults resolve a tenth of the paper's smallest mean
/// displacement per removal and a sixth of its mean fall of φ per removal.
struct RestWindowConfig {
  double time = 0.05;               ///< window length [s] (0: the certificate alone)
  double max_displacement = 5e-4;   ///< largest |Δx| / R of a constrained grain over the window
  double mean_displacement = 2.5e-5;///< mean |Δx| / R of the constrained grains over the window
  double phi = 1e-5;                ///< largest |Δφ| of the bulk over the window
};

/// Measures recorded with every step.
struct MeasureConfig {
  double bulk_margin_diameters = 4.0;  ///< bulk region: this many diameters from walls, floor and free surface
};

/// Start a campaign from a stored packing instead of preparing one.
struct FromConfig {
  std::string ledger;     ///< source ledger folder
  std::int64_t step = 0;  ///< its step
};

/// The whole configuration.
struct Config {
  std::uint64_t seed = 1;            ///< campaign seed (insertion and removal streams)
  int threads = 0;                   ///< OpenMP threads (0: default); the command line overrides
  GrainsConfig grains;               ///< grains
  ContainerConfig container;         ///< container
  core::ContactLaw contact;          ///< contact law (friction comes from the phase)
  core::Vec3 gravity{0, 0, -9.81};   ///< g [m/s²]
  core::Integration integration;     ///< time step and safety
  core::StabilityThresholds stability; ///< relaxation end criteria
  RestWindowConfig rest_window;      ///< stability.window: the trailing window of a removal's relaxation
  PreparationConfig preparation;     ///< sedimentation
  CampaignConfig campaign;           ///< removals
  MeasureConfig measure;             ///< measures
  std::optional<FromConfig> from;    ///< start from a stored packing
};

/// Parse and validate a JSON text. Throws ConfigError naming the key.
Config parse_config(const std::string& json_text);
/// Parse the resolved config stored in a ledger. Keys added to the schema after
/// the ledger was written take the value that reproduces the code that wrote it,
/// not today's default: a ledger without `stability.constrained_contacts` was
/// certified with 2, so it resumes, branches and replays with 2; one without
/// `stability.free_force_ratio` held free grains to `max_force_ratio`; one
/// without `stability.window` ended its relaxations at the certificate alone.
Config parse_stored_config(const std::string& json_text);
/// Read and parse a file. Throws ConfigError (also for a missing file).
Config load_config(const std::string& path);
/// The resolved config as canonical JSON (every key, defaults filled in).
std::string to_json(const Config& c);
/// The default config as annotated JSON-with-comments (for `jamlab config --defaults`).
std::string defaults_documented();
/// Apply "a.b.c=value" (value parsed as JSON, else taken as a string) to a config JSON text.
std::string apply_override(const std::string& json_text, const std::string& assignment);

}  // namespace jamlab::experiments
