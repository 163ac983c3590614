#pragma once
/// \file omp_wait.hpp
/// How long jamlab's OpenMP threads spin at a barrier before they sleep.
/// libgomp spins GOMP_SPINCOUNT iterations (300000 by default) before it
/// waits in the kernel: alone, spinning keeps the step fast; beside another
/// run on the same cores, the spinning threads take the cores the working
/// ones need and both runs collapse. 300 keeps both (tests/bench/wait_policy.sh,
/// docs/benchmarks.md "OpenMP's wait at 2 threads"). libgomp reads the
/// variable when it loads, before main, so jamlab sets it and executes
/// itself again once.
#include <functional>

namespace jamlab::experiments {

/// The spin count jamlab runs under when the user set no wait policy.
inline constexpr const char* kDefaultSpinCount = "300";

/// True when the environment (read through `getenv`) holds no wait setting
/// of the user's (OMP_WAIT_POLICY, GOMP_SPINCOUNT), no opt-out
/// (JAMLAB_KEEP_OMP_WAIT) and no MPI launcher's rank (OMPI_COMM_WORLD_RANK,
/// PMIX_RANK, PMI_RANK): jamlab then sets kDefaultSpinCount.
bool wants_default_spin(const std::function<const char*(const char*)>& getenv);

/// When wants_default_spin: set GOMP_SPINCOUNT and re-execute this program
/// with the same arguments (/proc/self/exe). Returns only when it did not
/// (not wanted, or the exec failed: the run goes on with libgomp's default).
void apply_default_spin(char** argv);

}  // namespace jamlab::experiments
