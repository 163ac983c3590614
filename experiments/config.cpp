#include "experiments/config.hpp"

#include "core/superellipsoid.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <limits>
#include <sstream>
#include <vector>

namespace jamlab::experiments {

namespace {
using json = nlohmann::json;

/// Edit distance, for "did you mean" suggestions.
std::size_t levenshtein(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string fmt(double v) {
  std::ostringstream o;
  o.precision(6);
  o << v;
  return o.str();
}

/// One key of a section: how to read it, write it and describe it. The same
/// table drives parsing, the resolved config and the documented defaults.
struct Field {
  std::string name;
  std::string doc;
  std::function<void(const json&, const std::string&)> read;
  std::function<json()> write;
  std::function<std::vector<Field>()> children;  ///< for nested objects
};

/// `text` with control characters written as \n, \t or \xHH: a message that
/// quotes a user's key or value stays on one line.
std::string one_line(const std::string& text) {
  static const char* const kHex = "0123456789abcdef";
  std::string out;
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\n') out += "\\n";
    else if (c == '\t') out += "\\t";
    else if (u < 0x20 || u == 0x7f) out += std::string("\\x") + kHex[u >> 4] + kHex[u & 15];
    else out += c;
  }
  return out;
}

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw ConfigError(one_line("config: " + path + ": " + what));
}

double read_number(const json& v, const std::string& path) {
  if (!v.is_number()) fail(path, "expected a number, got " + std::string(v.type_name()));
  const double d = v.get<double>();
  if (!std::isfinite(d)) fail(path, "must be finite");
  return d;
}

/// A number in a range; `lo_open` / `hi_open` make the bounds exclusive.
Field number(const std::string& name, double& ref, const std::string& doc, double lo, double hi,
             bool lo_open = false, bool hi_open = false) {
  Field f{name, doc, {}, {}, {}};
  f.read = [&ref, lo, hi, lo_open, hi_open](const json& v, const std::string& path) {
    const double d = read_number(v, path);
    const bool below = lo_open ? !(d > lo) : !(d >= lo);
    const bool above = hi_open ? !(d < hi) : !(d <= hi);
    if (below || above) {
      std::string range = std::string(lo_open ? "(" : "[") + fmt(lo) + ", " +
                          (hi == std::numeric_limits<double>::infinity() ? std::string("inf") : fmt(hi)) +
                          (hi_open ? ")" : "]");
      fail(path, "must be in " + range + ", got " + fmt(d));
    }
    ref = d;
  };
  f.write = [&ref] { return json(ref); };
  return f;
}

template <class Int>
Field integer(const std::string& name, Int& ref, const std::string& doc, std::int64_t lo, std::int64_t hi) {
  Field f{name, doc, {}, {}, {}};
  f.read = [&ref, lo, hi](const json& v, const std::string& path) {
    if (!v.is_number_integer() && !(v.is_number_float() && std::floor(v.get<double>()) == v.get<double>()))
      fail(path, "expected an integer, got " + std::string(v.is_number() ? "a fraction" : v.type_name()));
    if (v.is_number_unsigned() && v.get<std::uint64_t>() > static_cast<std::uint64_t>(hi))
      fail(path, "must be <= " + std::to_string(hi));
    const double d = v.get<double>();
    // 2^63 as a double is one past int64 max: reject it before any conversion.
    if (d < static_cast<double>(lo) || d > static_cast<double>(hi) || d >= 9.223372036854775808e18)
      fail(path, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + fmt(d));
    if (v.is_number_float()) ref = static_cast<Int>(static_cast<std::int64_t>(d));
    else ref = v.is_number_unsigned() ? static_cast<Int>(v.get<std::uint64_t>()) : static_cast<Int>(v.get<std::int64_t>());
  };
  f.write = [&ref] { return json(ref); };
  return f;
}

Field boolean(const std::string& name, bool& ref, const std::string& doc) {
  Field f{name, doc, {}, {}, {}};
  f.read = [&ref](const json& v, const std::string& path) {
    if (!v.is_boolean()) fail(path, "expected true or false, got " + std::string(v.type_name()));
    ref = v.get<bool>();
  };
  f.write = [&ref] { return json(ref); };
  return f;
}

/// One of `options`, read and written by its config name (name_of).
template <class Enum>
Field choice(const std::string& name, Enum& ref, const std::string& doc, std::vector<Enum> options) {
  Field f{name, doc, {}, {}, {}};
  f.read = [&ref, options](const json& v, const std::string& path) {
    if (!v.is_string()) fail(path, "expected a string, got " + std::string(v.type_name()));
    const std::string s = v.get<std::string>();
    for (const Enum o : options)
      if (name_of(o) == s) {
        ref = o;
        return;
      }
    std::string all;
    for (const Enum o : options) all += (all.empty() ? "" : ", ") + ("\"" + name_of(o) + "\"");
    fail(path, "\"" + s + "\" is not one of " + all);
  };
  f.write = [&ref] { return json(name_of(ref)); };
  return f;
}

Field text(const std::string& name, std::string& ref, const std::string& doc) {
  Field f{name, doc, {}, {}, {}};
  f.read = [&ref](const json& v, const std::string& path) {
    if (!v.is_string()) fail(path, "expected a string, got " + std::string(v.type_name()));
    ref = v.get<std::string>();
  };
  f.write = [&ref] { return json(ref); };
  return f;
}

Field vec3(const std::string& name, core::Vec3& ref, const std::string& doc) {
  Field f{name, doc, {}, {}, {}};
  f.read = [&ref](const json& v, const std::string& path) {
    if (!v.is_array() || v.size() != 3) fail(path, "expected an array of 3 numbers");
    ref = {read_number(v[0], path + "[0]"), read_number(v[1], path + "[1]"), read_number(v[2], path + "[2]")};
  };
  f.write = [&ref] { return json::array({ref.x, ref.y, ref.z}); };
  return f;
}

void read_object(const json& v, const std::string& path, const std::vector<Field>& fields);

Field section(const std::string& name, const std::string& doc, std::function<std::vector<Field>()> children) {
  Field f{name, doc, {}, {}, children};
  f.read = [children](const json& v, const std::string& path) { read_object(v, path, children()); };
  f.write = [children] {
    json o = json::object();
    for (const auto& c : children()) o[c.name] = c.write();
    return o;
  };
  return f;
}

void read_object(const json& v, const std::string& path, const std::vector<Field>& fields) {
  if (!v.is_object()) fail(path.empty() ? "(top level)" : path, "expected an object, got " + std::string(v.type_name()));
  for (auto it = v.begin(); it != v.end(); ++it) {
    const std::string key = it.key();
    const std::string kpath = path.empty() ? key : path + "." + key;
    const auto f = std::find_if(fields.begin(), fields.end(), [&](const Field& x) { return x.name == key; });
    if (f == fields.end()) {
      std::string best;
      std::size_t bd = 1000;
      for (const auto& x : fields) {
        const std::size_t d = levenshtein(key, x.name);
        if (d < bd) { bd = d; best = x.name; }
      }
      std::string hint = best.empty() ? "" : "; did you mean \"" + (path.empty() ? best : path + "." + best) + "\"?";
      fail(kpath, "unknown key" + hint);
    }
    f->read(it.value(), kpath);
  }
}

constexpr double kInf = std::numeric_limits<double>::infinity();

std::vector<Field> medium_fields(PhaseMedium& m) {
  return {
      number("friction", m.friction, "Coulomb friction coefficient mu", 0, kInf),
      number("viscosity", m.viscosity, "fluid viscosity eta [Pa s]; Stokes drag when > 0", 0, kInf),
      number("fluid_density", m.fluid_density, "fluid density [kg/m^3]; buoyancy when > 0", 0, kInf),
      number("wall_friction", m.wall_friction,
             "Coulomb friction at the floor and side walls (negative, the default: the grains' friction)", -1, kInf),
  };
}

/// The full field table of a Config (bound to `c`).
std::vector<Field> config_fields(Config& c) {
  return {
      integer("seed", c.seed, "campaign seed: insertion and removal random streams", 0,
              std::numeric_limits<std::int64_t>::max()),
      integer("threads", c.threads, "OpenMP threads (0: OpenMP default); --threads overrides", 0, 1024),
      section("grains", "monodisperse spheres or superellipsoids",
              [&c] {
                return std::vector<Field>{
                    integer("count", c.grains.count, "number of grains N", 1, 10'000'000),
                    number("radius", c.grains.radius, "sphere radius [m]", 0, kInf, true),
                    number("density", c.grains.density, "grain density [kg/m^3]", 0, kInf, true),
                    choice("shape", c.grains.shape, "\"sphere\" or \"superellipsoid\"", {Shape::Sphere, Shape::Superellipsoid}),
                    vec3("semi_axes", c.grains.semi_axes,
                         "superellipsoid semi-axes (a, b, c) along body x, y, z [m] (shape superellipsoid)"),
                    number("exponent", c.grains.exponent, "superellipsoid exponent m (2: ellipsoid; shape superellipsoid)",
                           2, core::kMaxSuperellipsoidExponent),
                };
              }),
      section("container", "container with a floor at z = 0",
              [&c] {
                return std::vector<Field>{
                    choice("kind", c.container.kind, "\"cylinder\" or \"periodic_box\" (periodic in x and y)",
                           {ContainerKind::Cylinder, ContainerKind::PeriodicBox}),
                    number("radius", c.container.radius, "cylinder radius [m]", 0, kInf, true),
                    number("size_x", c.container.size_x, "periodic box edge in x [m]", 0, kInf, true),
                    number("size_y", c.container.size_y, "periodic box edge in y [m]", 0, kInf, true),
                };
              }),
      section("contact", "contact law, paper eq. 1 and 2 (friction is set per phase)",
              [&c] {
                return std::vector<Field>{
                    number("kn", c.contact.kn, "normal stiffness k_n [N/m]", 0, kInf, true),
                    number("kt_over_kn", c.contact.kt_over_kn, "k_t / k_n", 0, kInf),
                    number("restitution", c.contact.restitution, "normal restitution e in (0, 1]", 0, 1, true),
                    number("ct_over_cn", c.contact.ct_over_cn, "tangential / normal damping C_t / C_n", 0, kInf),
                    boolean("clip_tensile", c.contact.clip_tensile, "clip the normal force at zero (off: e is exact)"),
                };
              }),
      vec3("gravity", c.gravity, "gravitational acceleration [m/s^2]"),
      section("integration", "time step and blow-up detection",
              [&c] {
                return std::vector<Field>{
                    number("dt", c.integration.dt, "time step [s]; 0: dt_fraction * contact time", 0, kInf),
                    number("dt_fraction", c.integration.dt_fraction, "dt / t_c when dt is 0", 0, kInf, true),
                    boolean("force_dt", c.integration.force_dt, "run even above the stability limit"),
                    number("skin_fraction", c.integration.skin_fraction, "Verlet skin / largest diameter", 0, kInf,
                           true),
                    integer("blowup_check_interval", c.integration.blowup_check_interval,
                            "steps between energy checks", 1, 1'000'000'000),
                    number("max_overlap_fraction", c.integration.max_overlap_fraction,
                           "overlap / smallest radius taken as a blow-up", 0, kInf, true),
                    boolean("contact_corrections", c.integration.contact_corrections,
                            "C_n calibrated to dt and start/end events of sphere contacts (off: plain Verlet)"),
                    section("adaptive", "adaptive time step: the base dt while any contact closes faster than "
                                        "quiet_speed, growing in quiet phases (off: full dynamics; docs/physics.md)",
                            [&c] {
                              auto& a = c.integration.adaptive;
                              return std::vector<Field>{
                                  boolean("enabled", a.enabled,
                                          "adapt dt to the state (off: every step the base dt); when absent: on "
                                          "for sphere scenes, off for superellipsoids (and off in a ledger "
                                          "stored before the key)"),
                                  number("quiet_speed", a.quiet_speed,
                                         "largest closing speed of a touching contact in a quiet step [m/s]; faster: back to the base dt", 0,
                                         kInf),
                                  number("growth", a.growth, "factor of each growth of dt (> 1)", 1, kInf, true),
                                  integer("level_steps", a.level_steps, "steps between two growths of dt", 1,
                                          1'000'000'000),
                                  number("limit_fraction", a.limit_fraction,
                                         "largest dt / the multi-contact stability limit", 0, 1, true),
                              };
                            }),
                    section("active_set", "active set: grains at rest are frozen (not integrated, their mutual "
                                          "contacts not evaluated) until a load or a contact event wakes them "
                                          "(off: full dynamics; docs/physics.md)",
                            [&c] {
                              auto& a = c.integration.active_set;
                              return std::vector<Field>{
                                  boolean("enabled", a.enabled,
                                          "freeze grains at rest (off: every grain every step); when absent: on "
                                          "for sphere scenes, off for superellipsoids (and off in a ledger "
                                          "stored before the key)"),
                                  number("rest_distance", a.rest_distance,
                                         "largest drift / R over check_steps x rest_checks steps of a grain at rest",
                                         0, kInf),
                                  number("rest_speed", a.rest_speed,
                                         "largest |v| and R|omega| of a grain at rest [m/s]", 0, kInf),
                                  number("rest_force", a.rest_force,
                                         "largest |F_net| / (m g) (and |tau_net| / (m g R)) of a grain at rest", 0,
                                         kInf),
                                  number("wake_force", a.wake_force,
                                         "|F_net| / (m g) (or |tau_net| / (m g R)) that wakes a frozen grain "
                                         "(>= rest_force); it also wakes when |F_net| / (z k_n) exceeds "
                                         "rest_distance R",
                                         0, kInf),
                                  number("avalanche_kinetic", a.avalanche_kinetic,
                                         "mean E_kin / (m g R) over all grains above which every frozen grain "
                                         "wakes and none freezes (the avalanche guard; 0: no guard)",
                                         0, kInf),
                                  number("removal_wake_radii", a.removal_wake_radii,
                                         "a removal wakes every grain within this many radii of the removed "
                                         "grain's centre, besides those it touched (0: only those)",
                                         0, kInf),
                                  boolean("rest_rotation", a.rest_rotation,
                                          "a non-sphere is at rest only if it also turned by at most "
                                          "rest_distance rad since its run of rest checks began"),
                                  integer("check_steps", a.check_steps, "steps between two rest checks", 1,
                                          1'000'000'000),
                                  integer("rest_checks", a.rest_checks,
                                          "rest checks passed in a row before a grain freezes", 1, 1'000'000),
                              };
                            }),
                };
              }),
      section("stability", "mechanical-stability certificate thresholds (docs/physics.md)",
              [&c] {
                return std::vector<Field>{
                    number("kinetic_ratio", c.stability.kinetic_ratio, "mean KE / (m g R), constrained grains", 0,
                           kInf),
                    number("unbalanced_force", c.stability.unbalanced_force,
                           "mean |F_net| / mean |F_contact|", 0, kInf),
                    number("unbalanced_torque", c.stability.unbalanced_torque,
                           "mean |tau_net| / (mean |F_contact| mean R)", 0, kInf),
                    number("sliding_fraction", c.stability.sliding_fraction, "sliding contacts / contacts", 0, 1),
                    number("max_force_ratio", c.stability.max_force_ratio,
                           "max |F_net| / (m g) over constrained grains", 0, kInf),
                    number("free_force_ratio", c.stability.free_force_ratio,
                           "max |F_net| / (m g) over free grains (fewer than constrained_contacts)", 0, kInf),
                    integer("constrained_contacts", c.stability.constrained_contacts,
                            "force-bearing contacts that make a grain constrained (kinetic_ratio, max_force_ratio)", 1, 1000),
                    section("window", "rest window: a removal's relaxation ends only when the certificate passes "
                                      "and, over the last `time` seconds, the packing stayed put",
                            [&c] {
                              return std::vector<Field>{
                                  number("time", c.rest_window.time,
                                         "window length [s] (0: the certificate alone); keep it below campaign.max_relax_time, or every removal hits that limit", 0, kInf),
                                  number("max_displacement", c.rest_window.max_displacement,
                                         "largest displacement of a constrained grain over the window / R", 0, kInf),
                                  number("mean_displacement", c.rest_window.mean_displacement,
                                         "mean displacement of the constrained grains over the window / R", 0, kInf),
                                  number("phi", c.rest_window.phi,
                                         "largest change of the bulk packing fraction over the window", 0, kInf),
                              };
                            }),
                };
              }),
      section("preparation", "sedimentation into the container (step 0)",
              [&c] {
                auto v = medium_fields(c.preparation.medium);
                v.push_back(number("lattice_gap", c.preparation.lattice_gap,
                                   "insertion lattice spacing = 2R (1 + gap)", 0, kInf, true));
                v.push_back(number("jitter", c.preparation.jitter, "random offset / gap, per axis", 0, 1));
                v.push_back(choice("lattice", c.preparation.lattice,
                                   "insertion lattice: \"cubic\" or \"staggered\" (odd layers offset by half a "
                                   "site, ~1.4x denser: a shorter column, but it biases loose ellipsoid "
                                   "packings; docs/physics.md)",
                                   {Lattice::Cubic, Lattice::Staggered}));
                v.push_back(number("max_time", c.preparation.max_time, "settling time limit [s]", 0, kInf, true));
                v.push_back(number("check_interval", c.preparation.check_interval, "certificate check period [s]",
                                   0, kInf, true));
                v.push_back(number("checkpoint_every", c.preparation.checkpoint_every,
                                   "wall seconds between checkpoints of the preparation in <ledger>.preparing/ "
                                   "(`jamlab resume` continues from the last; 0: none)",
                                   0, kInf));
                v.push_back(boolean("full_dynamics", c.preparation.full_dynamics,
                                    "sediment without the cost levers (integration.adaptive, "
                                    "integration.active_set), which then start with step 0's medium "
                                    "relaxation; absent from a ledger stored before the key: false"));
                return v;
              }),
      section("campaign", "removal campaign (steps 1..removals)",
              [&c] {
                auto v = medium_fields(c.campaign.medium);
                v.push_back(integer("removals", c.campaign.removals, "number of removals", 0, 100'000'000));
                v.push_back(section("selection", "which grain each removal takes", [&c] {
                  return std::vector<Field>{
                      choice("rule", c.campaign.selection.rule,
                             "\"uniform\": any grain; \"bulk\": centre in the bulk region; \"contact_number\": "
                             "grains with z = contact_number",
                             {SelectionRule::Uniform, SelectionRule::Bulk, SelectionRule::ContactNumber}),
                      integer("contact_number", c.campaign.selection.contact_number,
                              "z for rule contact_number", 0, 64),
                  };
                }));
                v.push_back(number("max_relax_time", c.campaign.max_relax_time,
                                   "relaxation limit per removal [s]; hitting it is recorded", 0, kInf, true));
                v.push_back(number("medium_relaxation", c.campaign.medium_relaxation,
                                   "limit [s] of the relaxation in the campaign's medium that ends step 0 (the "
                                   "switch of fluid and friction, ended like a removal's relaxation; 0: none)",
                                   0, kInf));
                v.push_back(number("check_interval", c.campaign.check_interval,
                                   "longest certificate check period [s]", 0, kInf, true));
                v.push_back(integer("first_check_steps", c.campaign.first_check_steps,
                                    "first certificate check after this many steps, then doubling", 1,
                                    1'000'000'000));
                v.push_back(integer("rng_step_offset", c.campaign.rng_step_offset,
                                    "added to the step number in the removal RNG counter (set by branch)", 0,
                                    1'000'000'000'000));
                return v;
              }),
      section("measure", "measures recorded with each step",
              [&c] {
                return std::vector<Field>{
                    number("bulk_margin_diameters", c.measure.bulk_margin_diameters,
                           "bulk region margin from walls, floor and free surface [diameters]", 0, kInf),
                };
              }),
  };
}

void cross_checks(const Config& c) {
  if (shaped(c.grains)) {
    const auto& a = c.grains.semi_axes;
    const std::string why = core::validate(core::Superellipsoid{a.x, a.y, a.z, c.grains.exponent});
    if (!why.empty()) fail("grains.semi_axes", why);
  }
  const double rb = bounding_radius(c.grains);
  if (c.container.kind == ContainerKind::Cylinder && c.container.radius <= 2.0 * rb)
    fail("container.radius", "cylinder radius " + fmt(c.container.radius) +
                                 " m is too small for grains of (bounding) radius " + fmt(rb) + " m");
  if (c.container.kind == ContainerKind::PeriodicBox) {
    const double need = 3.0 * 2.0 * rb * (1.0 + c.integration.skin_fraction);
    if (c.container.size_x < need || c.container.size_y < need)
      fail("container.size_x", "periodic box edges must be at least " + fmt(need) +
                                   " m (3 cells of diameter + skin)");
  }
  for (const PhaseMedium* m : {&c.preparation.medium, &c.campaign.medium})
    if (m->fluid_density >= c.grains.density)
      fail(m == &c.preparation.medium ? "preparation.fluid_density" : "campaign.fluid_density",
           "fluid density " + fmt(m->fluid_density) + " >= grain density " + fmt(c.grains.density) +
               ": grains would not settle");
}
}  // namespace

std::string name_of(Shape s) { return s == Shape::Sphere ? "sphere" : "superellipsoid"; }

std::string name_of(ContainerKind k) { return k == ContainerKind::Cylinder ? "cylinder" : "periodic_box"; }

std::string name_of(Lattice l) { return l == Lattice::Cubic ? "cubic" : "staggered"; }

std::string name_of(SelectionRule r) {
  switch (r) {
    case SelectionRule::Uniform: return "uniform";
    case SelectionRule::Bulk: return "bulk";
    case SelectionRule::ContactNumber: return "contact_number";
  }
  return "uniform";
}

bool shaped(const GrainsConfig& g) { return g.shape == Shape::Superellipsoid; }

double bounding_radius(const GrainsConfig& g) {
  if (!shaped(g)) return g.radius;
  return core::bounding_radius(core::Superellipsoid{g.semi_axes.x, g.semi_axes.y, g.semi_axes.z, g.exponent});
}

double equal_volume_radius(const GrainsConfig& g) {
  if (!shaped(g)) return g.radius;
  const double v = core::volume(core::Superellipsoid{g.semi_axes.x, g.semi_axes.y, g.semi_axes.z, g.exponent});
  return std::cbrt(v * 3.0 / (4.0 * 3.14159265358979323846));
}

namespace {
/// %g of a number, as the summaries print them.
std::string short_number(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", x);
  return b;
}
}  // namespace

std::string describe_grains(const GrainsConfig& g) {
  if (!shaped(g)) return "spheres R = " + short_number(g.radius) + " m";
  return "superellipsoids a, b, c = " + short_number(g.semi_axes.x) + ", " + short_number(g.semi_axes.y) + ", " +
         short_number(g.semi_axes.z) + " m, m = " + short_number(g.exponent);
}

std::string describe_container(const ContainerConfig& c) {
  if (c.kind == ContainerKind::PeriodicBox)
    return name_of(c.kind) + " " + short_number(c.size_x) + " x " + short_number(c.size_y) + " m";
  return name_of(c.kind) + " R = " + short_number(c.radius) + " m";
}

core::GrainSpec grain_spec(const GrainsConfig& g) {
  core::GrainSpec s;
  s.radius = g.radius;
  s.density = g.density;
  if (shaped(g)) {
    s.semi_axes = g.semi_axes;
    s.exponent = g.exponent;
  }
  return s;
}

namespace {
/// True when the nested key path exists in j (every level an object).
bool has_key(const json& j, std::initializer_list<const char*> path) {
  const json* node = &j;
  for (const char* k : path) {
    if (!node->is_object() || !node->contains(k)) return false;
    node = &(*node)[k];
  }
  return true;
}
}  // namespace

Config parse_config(const std::string& json_text) {
  json j;
  try {
    j = json::parse(json_text);
  } catch (const json::exception& e) {
    // parse_error for bad syntax, out_of_range for numbers beyond a double.
    std::string what = e.what();
    const auto close = what.find("] ");
    throw ConfigError("config: not valid JSON (" + (close == std::string::npos ? what : what.substr(close + 2)) + ")");
  }
  Config c;
  if (!j.is_object()) fail("(top level)", "expected an object");
  // "from" is handled here: it is the one optional section.
  if (j.contains("from")) {
    const json& f = j["from"];
    if (!f.is_object()) fail("from", "expected an object {\"ledger\": DIR, \"step\": K}");
    FromConfig fc;
    read_object(f, "from",
                {text("ledger", fc.ledger, "source ledger folder"),
                 integer("step", fc.step, "its step", 0, std::numeric_limits<std::int64_t>::max())});
    if (fc.ledger.empty()) fail("from.ledger", "must name a ledger folder");
    c.from = fc;
    j.erase("from");
  }
  read_object(j, "", config_fields(c));
  // The cost levers are on by default where they are measured against full
  // dynamics (sphere scenes; docs/benchmarks.md, "The speed–accuracy
  // sweep"); a config that names `enabled` keeps its choice.
  const bool spheres = !shaped(c.grains);
  if (!has_key(j, {"integration", "adaptive", "enabled"})) c.integration.adaptive.enabled = spheres;
  if (!has_key(j, {"integration", "active_set", "enabled"})) c.integration.active_set.enabled = spheres;
  cross_checks(c);
  return c;
}

Config parse_stored_config(const std::string& json_text) {
  Config c = parse_config(json_text);
  const json j = json::parse(json_text);
  // The rules before each key existed: two contacts made a grain constrained,
  // and every grain was held to max_force_ratio.
  if (!has_key(j, {"stability", "constrained_contacts"})) c.stability.constrained_contacts = 2;
  if (!has_key(j, {"stability", "free_force_ratio"})) c.stability.free_force_ratio = c.stability.max_force_ratio;
  // Relaxations ended at the certificate alone before the rest window existed.
  if (!has_key(j, {"stability", "window"})) c.rest_window.time = 0;
  // Step 0 was the preparation's last state, not relaxed in the campaign's medium.
  if (!has_key(j, {"campaign", "medium_relaxation"})) c.campaign.medium_relaxation = 0;
  // Full dynamics before the cost levers existed (and were on by default),
  // and the levers, where enabled, in the preparation too.
  if (!has_key(j, {"integration", "adaptive", "enabled"})) c.integration.adaptive.enabled = false;
  if (!has_key(j, {"integration", "active_set", "enabled"})) c.integration.active_set.enabled = false;
  if (!has_key(j, {"preparation", "full_dynamics"})) c.preparation.full_dynamics = false;
  // No avalanche guard before the key existed.
  if (!has_key(j, {"integration", "active_set", "avalanche_kinetic"})) c.integration.active_set.avalanche_kinetic = 0;
  if (!has_key(j, {"integration", "active_set", "removal_wake_radii"})) c.integration.active_set.removal_wake_radii = 0;
  // The rest check bounded a non-sphere's drift but not its turn.
  if (!has_key(j, {"integration", "active_set", "rest_rotation"})) c.integration.active_set.rest_rotation = false;
  return c;
}

Config load_config(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError("config: cannot read " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_config(ss.str());
}

std::string to_json(const Config& c_in) {
  Config c = c_in;  // the field table binds by reference
  json o = json::object();
  for (const auto& f : config_fields(c)) o[f.name] = f.write();
  if (c.from) o["from"] = {{"ledger", c.from->ledger}, {"step", c.from->step}};
  return o.dump(2);
}

namespace {
void document(const std::vector<Field>& fields, int indent, std::ostringstream& out) {
  const std::string pad(static_cast<std::size_t>(indent), ' ');
  for (std::size_t k = 0; k < fields.size(); ++k) {
    const Field& f = fields[k];
    const bool last = k + 1 == fields.size();
    out << pad << "// " << f.doc << "\n";
    if (f.children) {
      out << pad << "\"" << f.name << "\": {\n";
      document(f.children(), indent + 2, out);
      out << pad << "}" << (last ? "" : ",") << "\n";
    } else {
      out << pad << "\"" << f.name << "\": " << f.write().dump() << (last ? "" : ",") << "\n";
    }
  }
}
}  // namespace

std::string defaults_documented() {
  // The defaults a config of spheres (the default grains) gets when it names
  // no key, the cost levers included.
  Config c = parse_config("{}");
  std::ostringstream out;
  out << "// jamlab default configuration. Every key is optional; unknown keys are errors.\n"
         "// Lines starting with // are comments for reading; a config file is plain JSON.\n"
         "// Add \"from\": {\"ledger\": DIR, \"step\": K} to start from a stored packing.\n{\n";
  document(config_fields(c), 2, out);
  out << "}\n";
  return out.str();
}

std::string apply_override(const std::string& json_text, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) throw ConfigError("--set: expected key=value, got \"" + assignment + "\"");
  const std::string key = assignment.substr(0, eq), value = assignment.substr(eq + 1);
  json j;
  try {
    j = json::parse(json_text);
  } catch (const json::exception& e) {
    throw ConfigError("--set " + key + ": the config is not valid JSON");
  }
  json* node = &j;
  std::size_t start = 0;
  while (true) {
    const auto dot = key.find('.', start);
    const std::string part = key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (part.empty()) throw ConfigError("--set: empty key component in \"" + key + "\"");
    if (dot == std::string::npos) {
      json v;
      try {
        v = json::parse(value);
      } catch (const json::out_of_range&) {
        throw ConfigError("--set " + key + ": " + value + " is out of the range of a double");
      } catch (const json::exception&) {
        v = value;  // a bare word is a string
      }
      (*node)[part] = v;
      break;
    }
    if (!node->contains(part) || !(*node)[part].is_object()) (*node)[part] = json::object();
    node = &(*node)[part];
    start = dot + 1;
  }
  return j.dump(2);
}

}  // namespace jamlab::experiments
