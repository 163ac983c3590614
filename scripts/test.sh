#!/usr/bin/env bash
# Install dependencies, build (Release, warnings on) and run every test, then
# the ledger's corruption and crash tests again under AddressSanitizer.
#   scripts/test.sh            the whole suite
#   scripts/test.sh -R regex   a subset of the main suite (arguments go to ctest)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
ctest --test-dir build --output-on-failure -j"$(nproc)" "$@"
if [[ $# -eq 0 ]]; then
  # Damaged files must be reported, never crash or leak: checked with ASan.
  cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Release -DJAMLAB_SANITIZE=address \
        -DJAMLAB_BUILD_BENCH=OFF > /dev/null
  cmake --build build-asan -j"$(nproc)" --target ledger_tests ledger_crash_harness
  ctest --test-dir build-asan --output-on-failure -j"$(nproc)" -R 'ledger\.(Corruption|Crash|Lock)'
fi
