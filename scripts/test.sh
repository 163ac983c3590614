#!/usr/bin/env bash
# Install dependencies, build (Release, warnings on) and run every test; then
# the long series (200 SIGKILLed ledger writers, a short narrow-phase accuracy
# table) and the whole suite again under AddressSanitizer and
# UndefinedBehaviorSanitizer (core, ledger, analysis and experiments all
# instrumented; UBSan halts at its first finding).
#   scripts/test.sh            everything (what CI runs, via .ci/run)
#   scripts/test.sh -R regex   a subset of the main suite only (arguments go to ctest)
# JAMLAB_BUILD_DIR and JAMLAB_SANITIZE_BUILD_DIR (default build, build-asan)
# choose the build folders.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${JAMLAB_BUILD_DIR:-build}"
san_build="${JAMLAB_SANITIZE_BUILD_DIR:-build-asan}"
jobs="$(nproc)"
timings=()
stage() {  # stage NAME COMMAND...: run it and note its wall time
  local name="$1" t0=$SECONDS
  shift
  echo "=== test.sh: $name"
  "$@"
  timings+=("$(printf '%-44s %5d s' "$name" $((SECONDS - t0)))")
}

scripts/install-deps.sh
# The MPI executor of sweeps and its test (experiments.SweepMpi) where OpenMPI is installed.
mpi=OFF
if command -v mpicc > /dev/null && command -v mpirun > /dev/null; then mpi=ON; fi
stage "build ($build, MPI $mpi)" bash -c "cmake -S . -B '$build' -DCMAKE_BUILD_TYPE=Release -DJAMLAB_MPI=$mpi && \
  cmake --build '$build' -j$jobs"
# --no-tests=error: a regex that selects nothing is a failure, not a pass.
stage "tests ($build)" ctest --test-dir "$build" --output-on-failure --no-tests=error -j"$jobs" "$@"
if [[ $# -gt 0 ]]; then
  printf '%s\n' "${timings[@]}"
  exit 0
fi

# The long crash series: 200 writers killed with SIGKILL at random instants;
# each ledger must open with exactly its committed steps, verify and resume.
# The seed is printed so that a failure can be rerun (SEED=... crash_trials.sh).
stage "crash series (200 SIGKILL trials)" tests/ledger/crash_trials.sh 200 "$build"

# The narrow-phase accuracy table of docs/contact.md on 4,000 pairs per shape
# class, each also against the long-double reference (the full table uses
# 10,000): exit 1 if any pair is outside the documented depth and normal
# thresholds. 1,000 pairs cost 12 s of CPU here, so this is about 50 s.
stage "contact_accuracy (4000 pairs per class)" "$build/tests/contact/contact_accuracy" 4000

# The whole suite under ASan + UBSan. Every test binary runs, so core, ledger,
# analysis and experiments code is all exercised; excluded are only the cases
# named here, each for a stated reason (the same cases run in the Release
# suite above):
#  - experiments.Robustness.WideContainerWithFewGrainsRunsInBoundedMemory
#    caps the child's address space at 1 GiB (`ulimit -v`): ASan reserves
#    terabytes of shadow memory and cannot start under such a cap.
#  - experiments.Fuzz.StructuredMutationsGiveAConfigErrorOrAValidRun: some
#    mutants nest JSON hundreds deep, and nlohmann's recursive serializer in
#    the test process overflows the stack with ASan's larger frames (seen
#    2026-12-20); the jamlab runs it drives are covered by the Release suite.
san_exclude='^experiments\.(Robustness\.WideContainerWithFewGrainsRunsInBoundedMemory|Fuzz\.StructuredMutationsGiveAConfigErrorOrAValidRun)$'
# abort_on_error: a finding in a jamlab child ends it with SIGABRT, which no
# test accepts, where a plain exit 1 could pass for "run failed".
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1"
export UBSAN_OPTIONS="halt_on_error=1:abort_on_error=1:print_stacktrace=1"
stage "build ($san_build, address+undefined)" bash -c "cmake -S . -B '$san_build' -DCMAKE_BUILD_TYPE=Release \
  -DJAMLAB_SANITIZE=address,undefined -DJAMLAB_BUILD_BENCH=OFF > /dev/null && cmake --build '$san_build' -j$jobs"
stage "tests ($san_build, address+undefined)" ctest --test-dir "$san_build" --output-on-failure --no-tests=error \
  -j"$jobs" -E "$san_exclude"

echo "=== test.sh: all passed; wall time per stage:"
printf '%s\n' "${timings[@]}"
printf '%-44s %5d s\n' "total" "$SECONDS"
