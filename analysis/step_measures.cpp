#include "analysis/step_measures.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "analysis/displacement.hpp"
#include "analysis/orientation.hpp"
#include "analysis/voronoi.hpp"

namespace jamlab::analysis {

namespace {
double margin_for(const core::GrainState& s, const MeasureOptions& opt) {
  if (opt.margin >= 0) return opt.margin;
  double rsum = 0;
  for (std::size_t i = 0; i < s.size(); ++i) rsum += equal_volume_radius(s, i);  // R for spheres
  return s.size() ? opt.margin_diameters * 2.0 * (rsum / static_cast<double>(s.size())) : 0.0;
}
}  // namespace

StepMeasures measure_state(const core::Engine& e, const MeasureOptions& opt, const Parent* parent) {
  StepMeasures m;
  const auto& s = e.grains();
  const Container c = container_of(e.scene());
  m.grains = static_cast<std::int64_t>(s.size());
  m.bulk = bulk_region(s, c, margin_for(s, opt));
  // Spheres clipped exactly; superellipsoids by exact_fraction_shaped (identical for a sphere state).
  m.phi = s.has_shapes() ? exact_fraction_shaped(s, m.bulk).phi : exact_fraction(s, m.bulk).phi;
  const PackingFraction cc = centre_count_fraction(s, m.bulk);
  m.phi_centre_count = cc.phi;
  m.bulk_grains = static_cast<std::int64_t>(cc.grains);
  m.contacts = contact_numbers(e, opt.rattler_below);
  if (opt.oriented || s.has_shapes()) {
    const OrientationOrder o = orientation_order(grain_axes(s, opt.body_axis));
    m.chi_theta = o.chi_theta;
    m.chi_theta_normalised = o.chi_theta_normalised;
    m.s2 = o.s2;
    m.q_eigenvalues = o.q_eigenvalues;
    m.director = o.director;
  }
  if (opt.voronoi) {
    const VoronoiCells v = voronoi_cells(s, c, m.bulk);
    m.voronoi_bulk_phi = v.bulk_mean_phi;
    m.voronoi_bulk_cells_touching_walls = v.bulk_cells_touching_walls;
  }
  if (parent) {
    const auto& pg = parent->grains;
    m.has_parent = true;
    m.removed_id = parent->removed_id;
    m.phi_before = parent->measures.phi;
    for (std::size_t i = 0; i < pg.size(); ++i)
      if (static_cast<std::int64_t>(pg.id[i]) == parent->removed_id) m.removed_z = parent->measures.contacts.z[i];
    add_displacements(m, displacements(pg, s, opt.period_x, opt.period_y), s, opt);
  }
  return m;
}

void add_displacements(StepMeasures& m, std::vector<core::Vec3> d, const core::GrainState& now,
                    const MeasureOptions& opt) {
  const DisplacementSummary ds = summarise_displacements(d, now, opt.moved_over_r);
  // mean_displacement_over_radius, not ds.mean_over_r: the record's D_avg, bit for bit.
  m.displacement_avg = mean_displacement_over_radius(d, now);
  if (m.contacts.z.size() == d.size())
    m.displacement_avg_constrained = mean_displacement_over_radius(d, now, m.contacts.z, opt.constrained_contacts);
  m.max_displacement_over_r = ds.max_over_r;
  m.moved = ds.moved;
  m.displacement = std::move(d);
}

void record_measures(const StepMeasures& m, ledger::StepRecord& r) {
  r.phi_after = m.phi;
  r.mean_z = m.contacts.mean_z;
  if (!std::isnan(m.chi_theta)) {
    r.chi_theta = m.chi_theta;
    r.chi_theta_normalised = m.chi_theta_normalised;
    r.s2 = m.s2;
    r.q_eigenvalues = m.q_eigenvalues;
  }
  if (!m.has_parent) return;
  r.removed_id = m.removed_id;
  r.removed_z = m.removed_z;
  r.phi_before = m.phi_before;
  r.displacement_avg = m.displacement_avg;
  r.displacement_avg_constrained = m.displacement_avg_constrained;
}

StepMeasures measure_step(const ledger::Ledger& led, std::int64_t k, const core::Scene& scene,
                          const MeasureOptions& opt) {
  if (k < 0 || k >= led.steps())
    throw std::out_of_range("measure_step: step " + std::to_string(k) + " is not in the ledger (0 .. " +
                            std::to_string(led.steps() - 1) + ")");
  const core::Checkpoint cp = led.read_state(k);
  const core::Engine e(scene, cp);
  StepMeasures m = measure_state(e, opt);
  m.step = k;
  m.removed_z = led.summary(k).removed_z;
  if (k == 0) return m;
  m.has_parent = true;
  m.removed_id = led.summary(k).removed_id;
  std::vector<core::Vec3> d = led.read_observables(k).displacement;
  if (d.empty()) {
    const auto& box = led.box();
    const double lx = box.periodic[0] ? box.edges[0] : 0.0, ly = box.periodic[1] ? box.edges[1] : 0.0;
    d = displacements(led.read_state(k - 1).grains, cp.grains, lx, ly);
  }
  add_displacements(m, std::move(d), cp.grains, opt);
  return m;
}

}  // namespace jamlab::analysis
