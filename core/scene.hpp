#pragma once
/// \file scene.hpp
/// The descriptive model of a simulation (OpenMM's `System`): material law,
/// body forces, fluid, container and integration settings. Plain values with
/// documented defaults; the runtime state lives in `Engine` (OpenMM's `Context`).
#include <cstdint>
#include <string>
#include <vector>

#include "core/contact_law.hpp"
#include "core/vec3.hpp"

namespace jamlab::core {

/// A wall of the container. All walls use the grains' contact law with the
/// wall's reduced mass equal to the grain mass.
struct Wall {
  /// Kind of wall surface.
  enum class Kind : std::uint8_t {
    Plane,     ///< half-space; grains live on the side `normal` points to
    Cylinder,  ///< inside of an infinite vertical (z-axis) cylinder
  };
  Kind kind = Kind::Plane;
  Vec3 point{0, 0, 0};   ///< plane: a point on it; cylinder: a point on its axis (z ignored)
  Vec3 normal{0, 0, 1};  ///< plane: unit normal pointing into the grains' side
  double radius = 0.0;   ///< cylinder radius [m]
  std::string name;      ///< for messages ("floor", "cylinder", ...)

  /// A plane through `p` with unit normal `n` pointing to where grains are.
  static Wall plane(Vec3 p, Vec3 n, std::string name = "plane");
  /// The floor z = z0, grains above.
  static Wall floor(double z0 = 0.0) { return plane({0, 0, z0}, {0, 0, 1}, "floor"); }
  /// Inner side of the vertical cylinder of radius r around (cx, cy).
  static Wall cylinder(double r, double cx = 0.0, double cy = 0.0);
};

/// Periodicity in x and y (the paper's ellipsoid box). z is never periodic.
struct Periodicity {
  bool x = false, y = false;  ///< periodic directions
  double x_lo = 0, x_hi = 0;  ///< box extent in x when periodic [m]
  double y_lo = 0, y_hi = 0;  ///< box extent in y when periodic [m]
};

/// Quiescent Stokes fluid. Absent when viscosity and density are both 0.
struct Fluid {
  double viscosity = 0.0;  ///< dynamic viscosity η [Pa s]; drag only when > 0
  double density = 0.0;    ///< ρ_f [kg/m³]; buoyancy (1 - ρ_f/ρ_p) g when > 0
};

/// The adaptive time step (docs/physics.md, "The adaptive time step"): the
/// base step while anything moves fast enough for a collision's restitution
/// to matter, larger steps in quiet phases. Off in a core::Scene; jamlab's
/// configs turn it on for sphere scenes (experiments/config.cpp).
struct AdaptiveStep {
  bool enabled = false;  ///< off: every step is the base step
  /// A step is quiet while no contact (two grains, or a grain and a wall,
  /// whose bounding spheres overlap) closes faster than this at the half step
  /// [m/s] (non-spheres add r_b |ω| of each member); one faster contact sends
  /// the next step back to the base dt. Free spin and sliding close nothing. 5 mm/s closes a contact by under 1e-6 m in a
  /// contact time at the paper's stiffness, far below the static overlaps
  /// under gravity.
  double quiet_speed = 5e-3;
  /// Each growth multiplies dt by this (> 1).
  double growth = 2.0;
  /// Quiet steps at one dt before it grows again (>= 1).
  std::int64_t level_steps = 200;
  /// The largest dt: this fraction of the multi-contact stability limit
  /// (Engine::adaptive_limit, in (0, 1]).
  double limit_fraction = 0.8;
};

/// The active set (docs/physics.md, "The active set"): grains at rest are
/// frozen, neither integrated nor their mutual contacts evaluated, until a
/// force from a moving neighbour or a contact event wakes them. Off in a
/// core::Scene; jamlab's configs turn it on for sphere scenes
/// (experiments/config.cpp) and leave it off for superellipsoids unless a
/// config names it. The thresholds are the
/// fastest setting of docs/benchmarks.md's sweep whose outcome stays within
/// the scatter of full dynamics itself ("The speed–accuracy sweep").
struct ActiveSet {
  bool enabled = false;  ///< off: every grain is integrated every step
  /// A grain is at rest at a check when it has drifted at most this × R
  /// from where its run of rest checks began. 2e-5 R over the 400 default
  /// steps (3 ms at the paper's t_c/50) is a creep of 7e-3 R/s; a grain held
  /// by contacts vibrates by far less (v/ω: 4e-9 m at 3e-5 m/s and k_n =
  /// 1e5 N/m). Creep slower than this is what freezing denies a grain.
  double rest_distance = 2e-5;
  /// ... and |v| and R|ω| are at most this [m/s] (no grain frozen in flight),
  double rest_speed = 1e-4;
  /// ... and |F_net| <= this × m g and |τ_net| <= this × m g R, and none of
  /// its contacts slides. Unbalanced by 2e-2 m g, a grain held by contacts
  /// of stiffness k_n is 3e-9 m from its balance: what freezing it misses.
  double rest_force = 2e-2;
  /// A frozen grain wakes when the displacement its unbalance implies,
  /// |F_net| / (z k_n) or |τ_net| / (z k_t R) with z its touching contacts,
  /// exceeds rest_distance R (so freezing it denies it no more motion than
  /// the rest check allows), or when |F_net| or |τ_net| / R exceeds this ×
  /// m g (a grain losing its support, whatever the stiffness). While
  /// frozen and within the displacement bound its unbalance is the motion
  /// freezing denies it, and the certificate counts it as balanced
  /// (Engine::held_frozen).
  double wake_force = 0.3;
  /// The avalanche guard: at a rest check where the mean over all grains of
  /// E_kin / (m g R) exceeds this, every frozen grain wakes and none
  /// freezes, so a collapse that stirs the whole packing runs in full
  /// dynamics until it calms (0: no guard). A removal's local settling stays
  /// below 1e-4 (peaks of 1e-5 to 3e-5 on the ellipsoid proxy); removal 38
  /// of that campaign, a collapse of the whole packing, passed 2e-4 within
  /// 7 ms (docs/physics.md, "The active set").
  double avalanche_kinetic = 0.0;
  /// A removal wakes every grain whose centre lies within this many radii
  /// of the removed grain's, as well as those it touched (0: only those it
  /// touched). The far field then follows the removal's first elastic
  /// response in full dynamics, until its rest checks freeze it again.
  double removal_wake_radii = 0.0;
  /// A non-spherical grain is at rest at a check only if it has also turned
  /// by at most rest_distance radians since its run of rest checks began, so
  /// the tip of its bounding radius drifts no further than its centre may
  /// (a slow rotation below rest_speed / R would otherwise freeze mid-turn).
  /// Spheres are not affected: their orientation is not integrated.
  bool rest_rotation = true;
  /// Steps between two rest checks of the moving grains (>= 1).
  std::int64_t check_steps = 100;
  /// Consecutive rest checks passed before a grain is frozen (>= 1).
  std::int32_t rest_checks = 4;
};

/// Time integration and safety settings.
struct Integration {
  /// Time step [s]; 0 means `dt_fraction * t_c` with t_c the contact time.
  double dt = 0.0;
  double dt_fraction = 1.0 / 50.0;  ///< dt as a fraction of t_c when dt == 0
  /// Run even when dt exceeds the stability limit (the blow-up detector still watches).
  bool force_dt = false;
  /// Verlet skin as a fraction of the largest grain diameter.
  double skin_fraction = 0.1;
  /// Steps between energy checks of the blow-up detector (non-finite values are checked every step).
  std::int64_t blowup_check_interval = 100;
  /// Overlap beyond this fraction of the smaller radius is taken as a blow-up.
  double max_overlap_fraction = 0.25;
  /// Contact corrections: C_n calibrated to dt (all contacts) and, for
  /// sphere contacts (grain–grain and grain–wall), events at the first and
  /// the last step of a contact that follow the exact isolated contact there
  /// instead of sampling the dashpot's force jumps at the nearest step. They
  /// bring the restitution error at dt = t_c/50 from percents to below 1e-4
  /// (docs/physics.md, "Accuracy of the restitution"). Off: the plain
  /// velocity-Verlet scheme (LAMMPS-like).
  bool contact_corrections = true;
  /// The adaptive time step; off by default.
  AdaptiveStep adaptive;
  /// The active set; off by default.
  ActiveSet active_set;
};

/// Everything that describes a scene except the grains themselves.
struct Scene {
  ContactLaw law;                 ///< one law for grain–grain and grain–wall contacts
  Vec3 gravity{0, 0, -9.81};      ///< g [m/s²]
  Fluid fluid;                    ///< background fluid (none by default)
  std::vector<Wall> walls;        ///< container walls
  Periodicity periodic;           ///< periodic x / y
  Integration integration;        ///< time step and safety
  int threads = 0;                ///< OpenMP threads; 0 = OpenMP default
  /// Scenes with fewer grains run every loop on one thread, where a step costs
  /// less than an OpenMP fork/join. Results never depend on it (rule 3).
  std::size_t parallel_min_grains = 256;
};

/// One grain to add: a sphere of `radius`, or a superellipsoid when
/// `semi_axes` is set (then `radius` is ignored and becomes the bounding radius).
struct GrainSpec {
  Vec3 position;              ///< centre [m]
  Vec3 velocity;              ///< [m/s]
  Vec3 angular_velocity;      ///< [rad/s], lab frame
  double radius = 0.005;      ///< sphere radius [m]
  double density = 2700.0;    ///< ρ_p [kg/m³]
  /// Superellipsoid semi-axes (a, b, c) along body x, y, z [m]; all zero: a sphere.
  Vec3 semi_axes{0.0, 0.0, 0.0};
  double exponent = 2.0;      ///< superellipsoid exponent m >= 2 (2: ellipsoid)
  Quat orientation;           ///< body-to-lab rotation (unit; ignored for spheres)
  /// True when this spec describes a superellipsoid.
  bool shaped() const { return !(semi_axes == Vec3{0.0, 0.0, 0.0}); }
};

}  // namespace jamlab::core
