#include "experiments/omp_wait.hpp"

#include <unistd.h>

#include <cstdlib>

namespace jamlab::experiments {

bool wants_default_spin(const std::function<const char*(const char*)>& getenv) {
  for (const char* name : {"OMP_WAIT_POLICY", "GOMP_SPINCOUNT", "JAMLAB_KEEP_OMP_WAIT", "OMPI_COMM_WORLD_RANK",
                           "PMIX_RANK", "PMI_RANK"})
    if (getenv(name) != nullptr) return false;
  return true;
}

void apply_default_spin(char** argv) {
  if (!wants_default_spin([](const char* n) { return std::getenv(n); })) return;
  // Set before the exec, so the new image's libgomp reads it and the check
  // above stops a second exec.
  if (::setenv("GOMP_SPINCOUNT", kDefaultSpinCount, 1) != 0) return;
  ::execv("/proc/self/exe", argv);
  // Only reached when the exec failed: go on as before.
  ::unsetenv("GOMP_SPINCOUNT");
}

}  // namespace jamlab::experiments
