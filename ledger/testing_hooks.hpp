#pragma once
/// \file testing_hooks.hpp
/// Internal, for tests only: named points of the commit protocol where a
/// crash test can stop the process (e.g. raise(SIGKILL)) deterministically,
/// in addition to the random-instant kills. No hook is installed in normal use.
namespace jamlab::ledger::testing {

/// Points of the commit protocol, in the order they are reached.
enum class Point {
  CreateFolderReady,  ///< create: temporary folder complete and fsynced, not yet renamed
  CreateRenamed,      ///< create: folder renamed into place, parent not yet fsynced
  StepWritten,        ///< append: steps/k.h5.tmp sealed and fsynced, not yet renamed
  StepRenamed,        ///< append: renamed to steps/k.h5 (committed), folder not yet fsynced
  StepSynced,         ///< append: steps/ fsynced
  IndexWritten,       ///< append: index.h5.tmp written, not yet renamed
  IndexRenamed,       ///< append: index.h5 replaced
};

/// A hook called at every point.
using Hook = void (*)(Point);
/// Install (or, with nullptr, remove) the hook.
void set_hook(Hook hook);
/// Called by the ledger at each point.
void reach(Point p);

/// Pretend to be a build with this code revision (empty: the real one), so
/// tests can produce steps "recorded by another build".
void override_code_revision(const char* revision);
/// The override, or nullptr.
const char* code_revision_override();

}  // namespace jamlab::ledger::testing
