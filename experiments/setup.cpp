#include "experiments/setup.hpp"

#include <utility>

namespace jamlab::experiments {

namespace {

/// The core scene of a phase: the container walls, the law with the phase's
/// μ, gravity, fluid, integration and threads.
core::Scene scene_of(const Config& c, const PhaseMedium& m) {
  core::Scene sc;
  sc.law = c.contact;
  sc.law.friction = m.friction;
  sc.law.wall_friction = m.wall_friction;
  sc.fluid.viscosity = m.viscosity;
  sc.fluid.density = m.fluid_density;
  sc.gravity = c.gravity;
  sc.integration = c.integration;
  sc.threads = c.threads;
  sc.walls.push_back(core::Wall::floor(0.0));
  if (c.container.kind == ContainerKind::Cylinder) {
    sc.walls.push_back(core::Wall::cylinder(c.container.radius));
  } else {
    // The box is centred on the axis, like the cylinder (exports rely on it).
    sc.periodic.x = sc.periodic.y = true;
    sc.periodic.x_lo = -0.5 * c.container.size_x;
    sc.periodic.x_hi = 0.5 * c.container.size_x;
    sc.periodic.y_lo = -0.5 * c.container.size_y;
    sc.periodic.y_hi = 0.5 * c.container.size_y;
  }
  return sc;
}

analysis::MeasureOptions measure_options_of(const Config& c) {
  analysis::MeasureOptions o;
  // "Diameters" of the equal-volume sphere (the sphere's own for spheres).
  o.margin = c.measure.bulk_margin_diameters * 2.0 * equal_volume_radius(c.grains);
  o.margin_diameters = c.measure.bulk_margin_diameters;
  o.constrained_contacts = c.stability.constrained_contacts;
  if (c.container.kind == ContainerKind::PeriodicBox) {
    o.period_x = c.container.size_x;
    o.period_y = c.container.size_y;
  }
  return o;
}

ledger::Box box_of(const core::Scene& sc) {
  ledger::Box b;
  if (sc.periodic.x && sc.periodic.y) {
    b.periodic = {true, true, false};
    b.lower = {sc.periodic.x_lo, sc.periodic.y_lo, 0.0};
    b.edges = {sc.periodic.x_hi - sc.periodic.x_lo, sc.periodic.y_hi - sc.periodic.y_lo, 0.0};
  }
  return b;
}

}  // namespace

Setup resolve(Config c) {
  Setup s;
  s.preparation = scene_of(c, c.preparation.medium);
  if (c.preparation.full_dynamics) {
    s.preparation.integration.adaptive.enabled = false;
    s.preparation.integration.active_set.enabled = false;
  }
  s.campaign = scene_of(c, c.campaign.medium);
  s.container = analysis::container_of(s.campaign);
  s.measure = measure_options_of(c);
  s.box = box_of(s.campaign);
  s.config = std::move(c);
  return s;
}

}  // namespace jamlab::experiments
