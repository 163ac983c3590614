#pragma once
/// \file ledger_file.hpp
/// Internal: ledger.h5, written once at creation: format version, ledger id,
/// the resolved config (JSON), provenance, lineage and the box.
#include <filesystem>
#include <string>

#include "ledger/provenance.hpp"
#include "ledger/record.hpp"

namespace jamlab::ledger::detail {

/// Everything in ledger.h5.
struct LedgerInfo {
  Provenance provenance;  ///< build, host, time, lineage
  std::string config;     ///< resolved config, canonical JSON
  Box box;                ///< simulation box
};

/// Write ledger.h5 content to `p` (a .tmp path), sealed and fsynced.
void write_ledger_file(const std::filesystem::path& p, const LedgerInfo& info);
/// Read and check ledger.h5; throws FileError (NotALedger, FormatVersion,
/// Damaged) naming the file and field.
LedgerInfo read_ledger_file(const std::filesystem::path& p);

}  // namespace jamlab::ledger::detail
