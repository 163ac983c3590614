#include "experiments/protocols/campaign.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <algorithm>
#include <cmath>
#include <tuple>
#include <stdexcept>

#include "analysis/contacts.hpp"
#include "analysis/packing.hpp"
#include "core/rng.hpp"
#include "experiments/protocols/sedimentation.hpp"

namespace jamlab::experiments {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Bulk region of a state: bulk_margin_diameters grain diameters from the
/// side walls (none in periodic directions), the floor and the free surface.
analysis::BulkRegion bulk_region(const core::GrainState& g, const Setup& s) {
  return analysis::bulk_region(g, s.container, s.measure.margin);
}

core::StabilityThresholds thresholds(const Config& c) { return c.stability; }

/// The last rest window of a relaxation into the step's certificate.
void record_window(const WindowMeasures& w, ledger::Certificate& cert) {
  if (w.steps < 0) return;
  cert.window_steps = w.steps;
  cert.window_max_displacement = w.max_displacement;
  cert.window_mean_displacement = w.mean_displacement;
  cert.window_dphi = w.dphi;
  cert.window_moving_free = w.moving_free;
}

ledger::RngKey removal_key(const Config& c) {
  return {c.seed, static_cast<std::uint64_t>(core::RngPurpose::Removal)};
}
}  // namespace

RestWindow rest_window(const Setup& s, double dt) {
  const Config& c = s.config;
  RestWindow w;
  const auto& rw = c.rest_window;
  if (rw.time <= 0) return w;
  w.steps = std::max<std::int64_t>(1, std::llround(rw.time / dt));
  w.time = rw.time;
  w.max_displacement = rw.max_displacement;
  w.mean_displacement = rw.mean_displacement;
  w.phi = rw.phi;
  w.constrained_contacts = c.stability.constrained_contacts;
  w.bulk_phi = [&s](const core::GrainState& first) {
    const analysis::BulkRegion region = bulk_region(first, s);
    return std::function<double(const core::GrainState&)>([region](const core::GrainState& s) {
      return s.has_shapes() ? analysis::exact_fraction_shaped(s, region).phi : analysis::exact_fraction(s, region).phi;
    });
  };
  return w;
}

Progress preparation_progress(const core::Engine& e, const core::StabilityCertificate& cert) {
  Progress p;
  p.phase = "preparation";
  p.time = e.time();
  p.kinetic_ratio = cert.kinetic_ratio;
  p.unbalanced_force = cert.unbalanced_force;
  return p;
}

std::string ledger_config_json(const Config& c_in) {
  Config c = c_in;
  c.threads = 0;
  auto j = nlohmann::json::parse(to_json(c));
  // Run control that changes no result stays out of the stored config (and
  // so out of every step hash): the thread count, the checkpoint period.
  j.erase("threads");
  j["preparation"].erase("checkpoint_every");
  return j.dump();
}

analysis::StepMeasures measure(const core::Engine& e, const Setup& s, const analysis::Parent* parent) {
  return analysis::measure_state(e, s.measure, parent);
}

namespace {
/// Narrow-phase outcomes since `before` (engine counters are cumulative), and the failed contacts.
ledger::NarrowPhaseSummary narrow_phase_summary(core::Engine& e, const core::NarrowPhaseCounters& before) {
  ledger::NarrowPhaseSummary out;
  if (!e.shaped()) return out;
  const auto& c = e.narrow_phase_counters();
  out.present = true;
  out.calls = static_cast<std::int64_t>(c.calls - before.calls);
  out.warm_rejected = static_cast<std::int64_t>(c.warm_rejected - before.warm_rejected);
  out.fallbacks = static_cast<std::int64_t>(c.converged_fallback - before.converged_fallback);
  out.failures = static_cast<std::int64_t>(c.failed - before.failed);
  out.failed_contacts = e.take_narrow_phase_failures();
  return out;
}
}  // namespace

namespace {
/// Add the narrow-phase counts of `more` to `into` (failures kept sorted, each once, at most 64).
void accumulate(ledger::NarrowPhaseSummary& into, ledger::NarrowPhaseSummary more) {
  if (!more.present) return;
  into.present = true;
  into.calls += more.calls;
  into.warm_rejected += more.warm_rejected;
  into.fallbacks += more.fallbacks;
  into.failures += more.failures;
  auto& f = into.failed_contacts;
  f.insert(f.end(), more.failed_contacts.begin(), more.failed_contacts.end());
  core::canonicalise(f);
  if (f.size() > 64) f.resize(64);
}

SedimentationSpec sedimentation_spec(const Config& c) {
  SedimentationSpec spec;
  spec.grains = c.grains.count;
  spec.radius = c.grains.radius;
  spec.density = c.grains.density;
  if (shaped(c.grains)) {
    spec.semi_axes = c.grains.semi_axes;
    spec.exponent = c.grains.exponent;
  }
  spec.container_radius = c.container.radius;
  spec.periodic_box = c.container.kind == ContainerKind::PeriodicBox;
  spec.box_x = c.container.size_x;
  spec.box_y = c.container.size_y;
  spec.lattice_gap = c.preparation.lattice_gap;
  spec.jitter = c.preparation.jitter;
  spec.staggered = c.preparation.lattice == Lattice::Staggered;
  spec.seed = c.seed;
  return spec;
}
}  // namespace

std::unique_ptr<core::Engine> prepare(const Setup& s, StepResult& result, const std::atomic<bool>* stop,
                                      const ProgressFn& progress, const PreparationCheckpoints* checkpoints) {
  const Config& c = s.config;
  const auto t0 = std::chrono::steady_clock::now();
  const ledger::PreparationPoint* restart = checkpoints ? checkpoints->restart : nullptr;
  core::Engine prep = restart ? core::Engine(s.preparation, restart->state)
                              : core::Engine(s.preparation, insertion_lattice(sedimentation_spec(c)));
  // Counts before the first step of this run (a restored engine's own
  // construction is not part of the preparation), and those of earlier runs.
  core::NarrowPhaseCounters counted = prep.shaped() ? prep.narrow_phase_counters() : core::NarrowPhaseCounters{};
  if (prep.shaped()) prep.take_narrow_phase_failures();
  ledger::NarrowPhaseSummary narrow = restart ? restart->narrow_phase : ledger::NarrowPhaseSummary{};
  const double earlier_wall = restart ? restart->wall_time : 0.0;
  auto take_narrow = [&] {
    accumulate(narrow, narrow_phase_summary(prep, counted));
    if (prep.shaped()) counted = prep.narrow_phase_counters();
  };
  const bool saving = checkpoints && checkpoints->save && checkpoints->every > 0;
  auto last_save = t0;
  auto save = [&] {
    take_narrow();
    checkpoints->save({prep.checkpoint(), earlier_wall + seconds_since(t0), narrow, false, {}});
    last_save = std::chrono::steady_clock::now();
  };
  const bool sedimented = restart && restart->sedimented;
  if (sedimented && !(c.campaign.medium_relaxation > 0))
    throw std::runtime_error("the preparation checkpoint holds an ended sedimentation, but the config has no "
                             "medium relaxation to resume (campaign.medium_relaxation = 0)");
  RelaxSchedule sched;
  sched.max_time = c.preparation.max_time;
  sched.first_check = std::max<std::int64_t>(1, std::llround(c.preparation.check_interval / prep.base_dt()));
  sched.max_interval = c.preparation.check_interval;
  sched.start_steps = restart ? restart->state.step : 0;
  sched.start_time = restart ? restart->state.time : 0.0;
  const bool adaptive = s.preparation.integration.adaptive.enabled;
  const std::int64_t max_steps = max_relax_steps(sched, prep.base_dt());
  // Before the limit, where a restart can begin (the preparation's clock starts at 0).
  auto before_limit = [&](const core::Engine& e) {
    return adaptive ? e.time() < sched.max_time : e.step_count() < max_steps;
  };
  RelaxOutcome out;
  if (sedimented) {
    // Saved when the sedimentation had ended: its outcome as recorded then.
    out.steps = restart->state.step;
    out.time = adaptive ? restart->state.time : static_cast<double>(out.steps) * prep.base_dt();
    out.passed = restart->certificate.passed;
    out.hit_limit = restart->certificate.hit_step_limit;
  } else {
    out = relax(prep, thresholds(c), sched, stop, [&](const core::Engine& e, const core::StabilityCertificate& cert) {
      if (progress) progress(preparation_progress(e, cert));
      // Only at a check that failed before the limit: the restart then steps
      // on, exactly as the uninterrupted run does (a passing or final check
      // ends the sedimentation; a restart cannot begin there).
      if (saving && !cert.check(thresholds(c)) && before_limit(e) && seconds_since(last_save) >= checkpoints->every) save();
    });
  }
  result.interrupted = out.interrupted;
  // Stopped between checks, so the state is on the schedule: a restart from it continues exactly.
  if (out.interrupted && saving && checkpoints->on_interrupt) save();
  // Step 0 continues in the campaign scene (the paper: μ = 1000, η = 0).
  auto engine = std::make_unique<core::Engine>(s.campaign, prep.checkpoint());
  take_narrow();
  RelaxOutcome last = out;
  if (!out.interrupted && c.campaign.medium_relaxation > 0) {
    // Buoyancy, drag and friction change at once; the packing settles into
    // the new medium here, so that removal 1 measures a removal only.
    const core::NarrowPhaseCounters counted_campaign =
        engine->shaped() ? engine->narrow_phase_counters() : core::NarrowPhaseCounters{};
    if (engine->shaped()) engine->take_narrow_phase_failures();
    const ledger::NarrowPhaseSummary narrow_before_switch = narrow;
    RelaxSchedule sw;
    sw.max_time = c.campaign.medium_relaxation;
    sw.first_check = c.campaign.first_check_steps;
    sw.max_interval = c.campaign.check_interval;
    sw.window = rest_window(s, engine->base_dt());
    result.medium_switch.phi_before = measure(*engine, s).phi;
    last = relax(*engine, thresholds(c), sw, stop, [&](const core::Engine& e, const core::StabilityCertificate& cert) {
      if (!progress) return;
      Progress p = preparation_progress(e, cert);
      p.phase = "medium switch";
      progress(p);
    });
    accumulate(narrow, narrow_phase_summary(*engine, counted_campaign));
    result.medium_switch.steps = last.steps;
    result.medium_switch.time = last.time;
    result.medium_switch.hit_limit = last.hit_limit;
    result.interrupted = last.interrupted;
    // The sedimentation's last state, marked ended: a resume redoes only this
    // relaxation, which starts from that state exactly as here.
    if (last.interrupted && saving && checkpoints->on_interrupt) {
      checkpoints->save({prep.checkpoint(), earlier_wall + seconds_since(t0), narrow_before_switch, true,
                         ledger::Certificate::from(out.certificate, out.hit_limit)});
    }
  }
  analysis::StepMeasures m = result.medium_switch.steps >= 0 ? measure(*engine, s) : measure(prep, s);
  auto& r = result.record;
  r.removed_id = -1;
  r.removed_z = -1;
  analysis::record_measures(m, r);
  result.observables.narrow_phase = narrow;
  r.relaxation_steps = out.steps + std::max<std::int64_t>(0, result.medium_switch.steps);
  r.simulated_time = out.time + (result.medium_switch.steps >= 0 ? last.time : 0.0);
  r.certificate = ledger::Certificate::from(last.certificate, out.hit_limit || last.hit_limit);
  if (result.medium_switch.steps >= 0) record_window(last.window, r.certificate);
  r.rng = {c.seed, static_cast<std::uint64_t>(core::RngPurpose::Insertion)};
  r.wall_time = earlier_wall + seconds_since(t0);
  result.observables.contact_number = std::move(m.contacts.z);
  return engine;
}

std::size_t choose_grain(const core::Engine& e, const Setup& setup, std::int64_t k, const std::vector<std::int32_t>& z) {
  const Config& c = setup.config;
  const auto& s = e.grains();
  const SelectionRule rule = c.campaign.selection.rule;
  std::vector<std::size_t> candidates;
  if (rule == SelectionRule::Uniform) {
    candidates.resize(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) candidates[i] = i;
  } else if (rule == SelectionRule::Bulk) {
    const analysis::BulkRegion b = bulk_region(s, setup);
    for (std::size_t i = 0; i < s.size(); ++i)
      if (b.contains(s.position[i])) candidates.push_back(i);
  } else {
    for (std::size_t i = 0; i < s.size(); ++i)
      if (z[i] == c.campaign.selection.contact_number) candidates.push_back(i);
  }
  if (candidates.empty())
    throw std::runtime_error("step " + std::to_string(k) + ": no grain matches the selection rule \"" + name_of(rule) + "\"");
  // Counter (step, 0, 0): the draw depends on the step number only, not on
  // how the run got there (resume, branch with rng_step_offset).
  const core::CounterRng rng(c.seed, core::RngPurpose::Removal);
  const auto pick = rng.below(candidates.size(), static_cast<std::uint64_t>(k + c.campaign.rng_step_offset), 0, 0);
  return candidates[pick];
}

StepResult removal_step(core::Engine& e, const Setup& s, std::int64_t k, const std::atomic<bool>* stop,
                        const ProgressFn& progress, const FrameHook* frames) {
  const Config& c = s.config;
  const auto t0 = std::chrono::steady_clock::now();
  StepResult result;
  auto& r = result.record;
  const analysis::StepMeasures before = measure(e, s);
  const std::size_t idx = choose_grain(e, s, k, before.contacts.z);
  const core::GrainState parent = e.grains();
  const std::int64_t removed_id = static_cast<std::int64_t>(parent.id[idx]);
  e.remove_grain(parent.id[idx]);
  const core::NarrowPhaseCounters counted = e.shaped() ? e.narrow_phase_counters() : core::NarrowPhaseCounters{};
  if (e.shaped()) e.take_narrow_phase_failures();  // this step's failures only
  RelaxSchedule sched;
  sched.max_time = c.campaign.max_relax_time;
  sched.first_check = c.campaign.first_check_steps;
  sched.max_interval = c.campaign.check_interval;
  sched.window = rest_window(s, e.base_dt());
  const double start_time = e.time();
  const RelaxOutcome out = relax(e, thresholds(c), sched, stop, [&](const core::Engine& en, const core::StabilityCertificate& cert) {
    if (!progress) return;
    Progress p;
    p.phase = "removal";
    p.step = k;
    p.total = c.campaign.removals;
    p.time = en.time() - start_time;
    p.kinetic_ratio = cert.kinetic_ratio;
    p.unbalanced_force = cert.unbalanced_force;
    p.phi = before.phi;
    progress(p);
  }, frames);
  result.interrupted = out.interrupted;
  if (out.interrupted) return result;
  const analysis::Parent from{parent, before, removed_id};
  analysis::StepMeasures after = measure(e, s, &from);
  analysis::record_measures(after, r);
  result.observables.narrow_phase = narrow_phase_summary(e, counted);
  result.observables.displacement = std::move(after.displacement);
  r.relaxation_steps = out.steps;
  r.simulated_time = out.time;
  r.certificate = ledger::Certificate::from(out.certificate, out.hit_limit);
  record_window(out.window, r.certificate);
  r.rng = removal_key(c);
  r.wall_time = seconds_since(t0);
  result.observables.contact_number = std::move(after.contacts.z);
  return result;
}

std::unique_ptr<core::Engine> restore(const ledger::Ledger& led, std::int64_t k, const Setup& s) {
  return std::make_unique<core::Engine>(s.campaign, led.read_state(k));
}

CampaignStatus run_campaign(ledger::Ledger& led, core::Engine& e, const Setup& s, const std::atomic<bool>* stop,
                            const ProgressFn& progress, const CommittedFn& committed) {
  for (std::int64_t k = led.steps(); k <= s.config.campaign.removals; ++k) {
    if (stop && stop->load()) return CampaignStatus::Interrupted;
    StepResult res = removal_step(e, s, k, stop, progress);
    if (res.interrupted) return CampaignStatus::Interrupted;
    const ledger::StepRecord& stored = led.append(e.checkpoint(), res.record, res.observables);
    if (committed) committed(stored);
  }
  return CampaignStatus::Complete;
}

}  // namespace jamlab::experiments
