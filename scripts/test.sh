#!/usr/bin/env bash
# Install dependencies, build (Release, warnings on) and run every test.
#   scripts/test.sh            the whole suite
#   scripts/test.sh -R regex   a subset (extra arguments go to ctest)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
ctest --test-dir build --output-on-failure -j"$(nproc)" "$@"
