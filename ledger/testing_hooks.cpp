#include "ledger/testing_hooks.hpp"

#include <atomic>

namespace jamlab::ledger::testing {

namespace {
std::atomic<Hook> g_hook{nullptr};
}

void set_hook(Hook hook) { g_hook.store(hook); }

void reach(Point p) {
  if (Hook h = g_hook.load()) h(p);
}

namespace {
std::atomic<const char*> g_revision{nullptr};
}

void override_code_revision(const char* revision) { g_revision.store(revision && *revision ? revision : nullptr); }

const char* code_revision_override() { return g_revision.load(); }

}  // namespace jamlab::ledger::testing
