#pragma once
/// \file index.hpp
/// Internal: index.h5, the derived table of every committed step (the
/// fixed-size step-record fields) plus external links to each step file.
/// Rewritten whole after each commit (tmp + rename) and rebuilt from the step
/// files whenever it is missing, damaged or behind.
#include <filesystem>
#include <string>
#include <vector>

#include "ledger/record.hpp"

namespace jamlab::ledger::detail {

/// Write the index for `records` (step k at position k) to `p` (a .tmp path), sealed and fsynced.
void write_index(const std::filesystem::path& p, const std::string& ledger_id, const std::vector<StepRecord>& records);

/// Read an index: the records with their fixed-size fields (string fields
/// empty). Throws FileError (kinds NotALedger, FormatVersion, Damaged).
std::vector<StepRecord> read_index(const std::filesystem::path& p, const std::string& display, std::string& ledger_id);

/// Names of the index's external links, "states/000003" → "steps/000003.h5".
/// Throws FileError when the index cannot be read.
std::vector<std::pair<std::string, std::string>> index_links(const std::filesystem::path& p, const std::string& display);

}  // namespace jamlab::ledger::detail
