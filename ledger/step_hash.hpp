#pragma once
/// \file step_hash.hpp
/// Identity of a step (like a git commit id): XXH3-128 of the parent's step
/// hash, the step parameters (JSON text), the RNG key and the code revision.
/// The byte layout is documented in docs/ledger-format.md ("Step hash").
#include <string_view>

#include "ledger/record.hpp"
#include "ledger/state_hash.hpp"

namespace jamlab::ledger {

/// The step hash of a step with these inputs.
Hash128 step_hash(const Hash128& parent_hash, std::string_view parameters_json, const RngKey& rng,
                  std::string_view code_revision);

/// Parse 32 lowercase or uppercase hex digits (Hash128::hex()); false when malformed.
bool parse_hash(std::string_view hex, Hash128& out);

}  // namespace jamlab::ledger
