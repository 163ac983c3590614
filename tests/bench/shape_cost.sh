#!/usr/bin/env bash
# Cost per step by grain shape, side by side in one run (docs/benchmarks.md,
# "Cost per step by shape").
#
#   tests/bench/shape_cost.sh [--repetitions N] [--build DIR]
#
# Runs jamlab_bench_shapes (400 spheres, ellipsoids and m = 4 superellipsoids
# of the same scene, one thread, the same dt) N times (default 5), alternating
# the shapes in random order (Google Benchmark interleaving), and prints per shape the median
# ns per grain-step, its ratio to the sphere's, and the contacts per grain.
# The binary is taken from DIR/tests/bench (default: build/, Release).
# Exit codes: 0 ok, 1 the benchmark failed, 2 bad usage or no binary.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
reps=5 build="$root/build"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --repetitions) reps=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    -h|--help) sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "shape_cost.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
bin="$build/tests/bench/jamlab_bench_shapes"
[[ -x "$bin" ]] || { echo "shape_cost.sh: no $bin (configure with Google Benchmark installed and build)" >&2; exit 2; }
out=$(mktemp)
trap 'rm -f "$out"' EXIT
# One process: the three packings are prepared once (about a minute), then
# the repetitions of the three shapes run interleaved.
OMP_NUM_THREADS=1 OMP_WAIT_POLICY=PASSIVE "$bin" --benchmark_repetitions="$reps" \
  --benchmark_min_time=2 --benchmark_enable_random_interleaving=true --benchmark_format=json --benchmark_out="$out" --benchmark_out_format=json >/dev/null || exit 1
/usr/bin/python3 - "$out" <<'PY'
import json, statistics, sys
d = json.load(open(sys.argv[1]))
runs = {}
for b in d["benchmarks"]:
    if b.get("run_type") != "iteration":
        continue
    # The inverted rate counter is stored in seconds per grain-step.
    runs.setdefault(b["label"], []).append((1e9 * b["ns_per_grain_step"], b["contacts_per_grain"]))
ctx = d["context"]
print(f"# {ctx.get('host_name', '?')}, {ctx.get('num_cpus', '?')} CPUs, {ctx.get('date', '?')}; "
      f"medians of {len(next(iter(runs.values())))} repetitions, 1 thread")
print("| shape | ns per grain-step | ratio to sphere | contacts per grain |")
print("|---|---:|---:|---:|")
base = statistics.median(v[0] for v in runs["sphere"])
for label, v in sorted(runs.items(), key=lambda kv: statistics.median(x[0] for x in kv[1])):
    ns = statistics.median(x[0] for x in v)
    z = statistics.median(x[1] for x in v)
    print(f"| {label} | {ns:.1f} | {ns / base:.2f} | {z:.2f} |")
PY
