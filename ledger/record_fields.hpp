#pragma once
/// \file record_fields.hpp
/// The lists of step-record fields. detail::visit_record_fields: every field,
/// visited in a fixed order by the step-file writer/reader, the index table
/// and record comparison, so the three can never disagree.
/// visit_measure_fields: the state measures among them, for the analysis
/// sidecar and the comparison of recorded with recomputed measures. Names
/// are the HDF5 attribute / column names.
#include "ledger/record.hpp"

namespace jamlab::ledger::detail {

/// Call f(name, r.member...) for every field of one or more records, in index
/// column order. Members are std::int64_t, std::uint64_t, double, bool,
/// Hash128 or (last three) std::string. `parameters` is not visited: it is a
/// dataset of its own (see step_file.cpp).
template <class F, class... Rec>
void visit_record_fields(F&& f, Rec&... r) {
  f("step", r.step...);
  f("parent_step", r.parent_step...);
  f("parent_hash", r.parent_hash...);
  f("step_hash", r.step_hash...);
  f("state_hash", r.state_hash...);
  f("grains", r.grains...);
  f("integrator_step", r.integrator_step...);
  f("time", r.time...);
  f("removed_id", r.removed_id...);
  f("removed_z", r.removed_z...);
  f("phi_before", r.phi_before...);
  f("phi_after", r.phi_after...);
  f("displacement_avg", r.displacement_avg...);
  f("displacement_avg_constrained", r.displacement_avg_constrained...);
  f("mean_z", r.mean_z...);
  f("chi_theta", r.chi_theta...);
  f("chi_theta_normalised", r.chi_theta_normalised...);
  f("s2", r.s2...);
  f("q_eigenvalue_1", r.q_eigenvalues[0]...);
  f("q_eigenvalue_2", r.q_eigenvalues[1]...);
  f("q_eigenvalue_3", r.q_eigenvalues[2]...);
  f("relaxation_steps", r.relaxation_steps...);
  f("simulated_time", r.simulated_time...);
  f("wall_time", r.wall_time...);
  f("kinetic_ratio", r.certificate.kinetic_ratio...);
  f("unbalanced_force", r.certificate.unbalanced_force...);
  f("unbalanced_torque", r.certificate.unbalanced_torque...);
  f("sliding_fraction", r.certificate.sliding_fraction...);
  f("max_force_ratio", r.certificate.max_force_ratio...);
  f("free_grains", r.certificate.free_grains...);
  f("free_kinetic_ratio", r.certificate.free_kinetic_ratio...);
  f("free_force_ratio", r.certificate.free_force_ratio...);
  f("contacts", r.certificate.contacts...);
  f("certificate_passed", r.certificate.passed...);
  f("hit_step_limit", r.certificate.hit_step_limit...);
  f("window_steps", r.certificate.window_steps...);
  f("window_max_displacement", r.certificate.window_max_displacement...);
  f("window_mean_displacement", r.certificate.window_mean_displacement...);
  f("window_dphi", r.certificate.window_dphi...);
  f("window_moving_free", r.certificate.window_moving_free...);
  f("rng_seed", r.rng.seed...);
  f("rng_purpose", r.rng.purpose...);
  f("code_revision", r.code_revision...);
  f("build", r.build...);
  f("committed_at", r.committed_at...);
}

}  // namespace jamlab::ledger::detail

namespace jamlab::ledger {

/// Call f(name, r.member...) for the record's state measures, in the analysis
/// sidecar's column order (new columns go last: older sidecars hold a prefix).
/// These are the fields analysis::record_measures writes from a measured
/// state, and `jamlab analyse` recomputes; with step and grains to identify
/// the row. Members are std::int64_t or double. Every other field is
/// recorded by the protocol, not a state measure: the hashes and counts
/// filled by append, the timing, the certificate and its window_* fields
/// (they come from the relaxation's dynamics, which a stored state does not
/// hold), the RNG key and the build strings.
template <class F, class... Rec>
void visit_measure_fields(F&& f, Rec&... r) {
  f("step", r.step...);
  f("grains", r.grains...);
  f("removed_id", r.removed_id...);
  f("removed_z", r.removed_z...);
  f("phi_before", r.phi_before...);
  f("phi_after", r.phi_after...);
  f("displacement_avg", r.displacement_avg...);
  f("mean_z", r.mean_z...);
  f("chi_theta", r.chi_theta...);
  f("chi_theta_normalised", r.chi_theta_normalised...);
  f("s2", r.s2...);
  f("q_eigenvalue_1", r.q_eigenvalues[0]...);
  f("q_eigenvalue_2", r.q_eigenvalues[1]...);
  f("q_eigenvalue_3", r.q_eigenvalues[2]...);
  f("displacement_avg_constrained", r.displacement_avg_constrained...);
}

}  // namespace jamlab::ledger
