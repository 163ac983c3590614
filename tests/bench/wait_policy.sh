#!/usr/bin/env bash
# OpenMP's waiting at 2 threads, alone and with a second run on the same cores
# (issue 17 item 5): for each setting of libgomp's spin count, the step time
# of jamlab_bench_kernel (1000 settled spheres, 10 steps per call) with one
# 2-thread run alone, then with two 2-thread runs started together, and one
# 1-thread run alone for the speed-up.
#
#   tests/bench/wait_policy.sh BUILD_DIR [SPIN ...]
#
# SPIN is a GOMP_SPINCOUNT value, "default" (libgomp's own: OMP_WAIT_POLICY
# and GOMP_SPINCOUNT unset) or "passive" (OMP_WAIT_POLICY=PASSIVE). Default
# list: default passive 100 1000 10000 100000. Prints ns per grain-step
# (medians of 3 repetitions) and the ratios. Needs the machine otherwise idle.
# Exit codes: 0 ok, 2 bad usage.
set -u
build=${1:?usage: wait_policy.sh BUILD_DIR [SPIN ...]}
bench=$build/tests/bench/jamlab_bench_kernel
[[ -x $bench ]] || { echo "wait_policy.sh: $bench is not built" >&2; exit 2; }
shift
spins=("$@")
[[ ${#spins[@]} -gt 0 ]] || spins=(default passive 100 1000 10000 100000)
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT

# One benchmark run with the given setting; prints the median ns per grain-step.
one() {  # spin threads outfile
  local spin=$1 threads=$2 out=$3
  local env=(env -u OMP_WAIT_POLICY -u GOMP_SPINCOUNT)
  case $spin in
    default) ;;
    passive) env+=(OMP_WAIT_POLICY=PASSIVE) ;;
    *) env+=(GOMP_SPINCOUNT="$spin") ;;
  esac
  "${env[@]}" "$bench" --benchmark_filter="BM_EngineStep/threads:$threads/steps_per_call:10/" --benchmark_repetitions=3 \
    --benchmark_min_time=1 --benchmark_report_aggregates_only=true --benchmark_format=json > "$out" 2>/dev/null
}
ns() {  # jsonfile
  /usr/bin/python3 -c "
import json, sys
b = [x for x in json.load(open(sys.argv[1]))['benchmarks'] if x.get('aggregate_name') == 'median']
print(f\"{b[0]['ns_per_grain_step'] * 1e9:.1f}\")" "$1"
}

printf '%-9s %12s %12s %10s %14s %14s %12s\n' setting "1 thread" "2 alone" speed-up "2+2 shared a" "2+2 shared b" "shared/alone"
for spin in "${spins[@]}"; do
  one "$spin" 1 "$tmp/one.json"
  one "$spin" 2 "$tmp/alone.json"
  one "$spin" 2 "$tmp/a.json" & pa=$!
  one "$spin" 2 "$tmp/b.json" & pb=$!
  wait $pa $pb
  t1=$(ns "$tmp/one.json") t2=$(ns "$tmp/alone.json") sa=$(ns "$tmp/a.json") sb=$(ns "$tmp/b.json")
  /usr/bin/python3 -c "
import sys
s, t1, t2, sa, sb = sys.argv[1], *map(float, sys.argv[2:])
print(f'{s:9s} {t1:12.1f} {t2:12.1f} {t1 / t2:10.2f} {sa:14.1f} {sb:14.1f} {max(sa, sb) / t2:12.2f}')" \
    "$spin" "$t1" "$t2" "$sa" "$sb"
done
echo "ns per grain-step, medians of 3; 'shared/alone': the slower shared run against the lone 2-thread run (2.0 = each gets its share)"
