// branch() and lineage(): ledgers as a chain of parents, like git commits.
#include <set>
#include <sstream>

#include "ledger/ledger.hpp"
#include "ledger/ledger_impl.hpp"

namespace jamlab::ledger {

namespace stdfs = std::filesystem;

Ledger branch(const std::filesystem::path& src, std::int64_t k, const std::filesystem::path& dst,
              const std::string& config_json, Provenance prov, const RngKey* rng) {
  const Ledger parent = Ledger::open(src, Mode::Read);
  const core::Checkpoint state = parent.read_state(k);  // checks k, the seal and the state hash
  const StepRecord from = parent.read_record(k);
  GrainObservables obs;
  obs.contact_number = parent.read_observables(k).contact_number;  // a property of the state; displacement is not

  prov.parent_ledger_id = parent.provenance().ledger_id;
  prov.parent_ledger_path = parent.dir().string();
  prov.parent_step = k;
  prov.parent_step_hash = from.step_hash;
  prov.parent_state_hash = from.state_hash;
  prov.ledger_id.clear();
  prov.start_time.clear();

  // Step 0 of the branch describes the copied state: its measures and
  // certificate carry over; what described the step that produced it does not.
  StepRecord rec = from;
  rec.removed_id = -1;
  rec.removed_z = -1;
  rec.phi_before = kNotComputed;
  rec.displacement_avg = kNotComputed;
  rec.relaxation_steps = 0;
  rec.simulated_time = kNotComputed;
  rec.wall_time = kNotComputed;
  rec.parameters.clear();
  if (rng) rec.rng = *rng;
  return Ledger::create(dst, config_json, std::move(prov), state, std::move(rec), obs, parent.box());
}

std::vector<LineageEntry> Ledger::lineage() const {
  if (!impl_) throw Error(ErrorKind::Usage, "lineage on a closed ledger");
  std::vector<LineageEntry> chain;
  LineageEntry self;
  self.ledger_id = impl_->info.provenance.ledger_id;
  self.path = impl_->dir;
  self.steps = steps();
  chain.push_back(self);
  std::set<std::string> seen{self.ledger_id};
  Provenance p = impl_->info.provenance;
  while (!p.parent_ledger_id.empty()) {
    LineageEntry e;
    e.ledger_id = p.parent_ledger_id;
    e.path = p.parent_ledger_path;
    e.branched_at = p.parent_step;
    e.branched_hash = p.parent_step_hash;
    try {
      const Ledger up = Ledger::open(e.path, Mode::Read);
      if (up.provenance().ledger_id != p.parent_ledger_id) {
        e.found = false;
        e.problem = "the ledger at this path has id " + up.provenance().ledger_id + ", not the recorded " +
                    p.parent_ledger_id + " (moved or replaced?)";
        chain.push_back(e);
        break;
      }
      e.steps = up.steps();
      if (p.parent_step >= up.steps())
        e.problem = "it has only " + std::to_string(up.steps()) + " steps, the branch was taken at step " +
                    std::to_string(p.parent_step);
      else if (!(up.summary(p.parent_step).step_hash == p.parent_step_hash))
        e.problem = "step " + std::to_string(p.parent_step) + " has step hash " +
                    up.summary(p.parent_step).step_hash.hex() + ", the branch recorded " + p.parent_step_hash.hex();
      chain.push_back(e);
      if (!seen.insert(e.ledger_id).second) {
        chain.back().problem = "lineage cycle";
        break;
      }
      p = up.provenance();
    } catch (const Error& err) {
      e.found = false;
      e.problem = err.what();
      chain.push_back(e);
      break;
    }
  }
  return chain;
}

std::string format_lineage(const std::vector<LineageEntry>& chain) {
  std::ostringstream o;
  for (std::size_t i = 0; i < chain.size(); ++i) {
    const auto& e = chain[i];
    if (i == 0) o << "ledger " << e.ledger_id << "  " << e.path.string() << "  (" << e.steps << " steps)\n";
    else
      o << "  branched from step " << e.branched_at << " (step hash " << e.branched_hash.hex() << ") of ledger "
        << e.ledger_id << "  " << e.path.string() << (e.found ? "  (" + std::to_string(e.steps) + " steps)" : "")
        << (e.problem.empty() ? "" : "  [" + e.problem + "]") << "\n";
  }
  if (!chain.empty() && chain.back().found && chain.back().problem.empty()) o << "  (root)\n";
  return o.str();
}

}  // namespace jamlab::ledger
