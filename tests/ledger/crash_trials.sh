#!/usr/bin/env bash
# Long crash-safety series: N writers (default 200) killed with SIGKILL at
# random instants; each ledger must then open with exactly the committed
# steps, verify clean and resume. Prints the seed, then "N passed, N failed";
# exit 1 if any trial failed. scripts/test.sh runs it (200 trials) in CI.
#   tests/ledger/crash_trials.sh [TRIALS] [BUILD_DIR] [extra ledger_crash_harness options]
set -euo pipefail
cd "$(dirname "$0")/../.."
trials="${1:-200}"
build="${2:-}"
if [[ -z "$build" ]]; then
  for b in build-ledger build; do
    if [[ -x "$b/tests/ledger/ledger_crash_harness" ]]; then build="$b"; break; fi
  done
fi
harness="$build/tests/ledger/ledger_crash_harness"
if [[ ! -x "$harness" ]]; then
  echo "crash_trials.sh: build ledger_crash_harness first (cmake --build BUILD --target ledger_crash_harness)" >&2
  exit 2
fi
shift $(( $# > 2 ? 2 : $# ))
# A random seed unless SEED is set; printed, so a failing series can be rerun.
seed="${SEED:-$RANDOM}"
echo "crash_trials.sh: $trials trials with $harness, SEED=$seed"
exec "$harness" trials "$trials" --seed "$seed" "$@"
