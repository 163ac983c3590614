#!/usr/bin/env bash
# The scatter of one avalanche under tiny perturbations, full dynamics against the
# active set (docs/benchmarks.md, "Removal 38 replayed"): what-if replays of step K
# of a ledger, each with the restitution perturbed in its sixth decimal.
#
#   scripts/fidelity/avalanche-scatter.sh run BIN LEDGER K OUTDIR LABEL [KEY=JSON ...]
#   scripts/fidelity/avalanche-scatter.sh table OUTDIR
#
# run: one replay (`BIN replay LEDGER --step K --set ...`, 1 thread, nice 19) into
# OUTDIR/LABEL.log; skipped when that log already holds its result line, so a
# queue of these resumes. table: one markdown row per log (label, overrides,
# phi after, D_avg/R, certificate, wall). Exit codes: jamlab's; 2 for bad usage.
set -uo pipefail
usage() { sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }
case "${1:-}" in
  run)
    [[ $# -ge 6 ]] || usage
    bin=$2 led=$3 k=$4 out=$5 label=$6; shift 6
    mkdir -p "$out" || exit 2
    log="$out/$label.log"
    grep -q "phi after" "$log" 2>/dev/null && { echo "skip $label"; exit 0; }
    sets=(); for kv in "$@"; do sets+=(--set "$kv"); done
    s=$(date +%s)
    OMP_WAIT_POLICY=PASSIVE nice -n 19 "$bin" replay "$led" --step "$k" "${sets[@]}" --threads 1 > "$log" 2>&1; rc=$?
    echo "wall=$(( $(date +%s) - s ))s rc=$rc bin=$bin $(date -u +%FT%TZ)" >> "$log"
    exit $rc ;;
  table)
    [[ $# -eq 2 ]] || usage
    echo "| label | overrides | phi after | D_avg/R | certificate | wall |"
    echo "|---|---|---|---|---|---|"
    for log in "$2"/*.log; do
      /usr/bin/python3 - "$log" <<'PY'
import re, sys, os
text = open(sys.argv[1]).read()
m = re.search(r"with (.*?): state hash.*phi after ([0-9.]+).*D_avg/R ([0-9.e+-]+).*certificate (\w+)", text)
w = re.search(r"wall=(\d+)s", text)
label = os.path.basename(sys.argv[1])[:-4]
if m:
    print(f"| {label} | {m.group(1)} | {m.group(2)} | {m.group(3)} | {m.group(4)} | {w.group(1) + ' s' if w else '—'} |")
else:
    print(f"| {label} | (no result yet) | | | | |")
PY
    done ;;
  *) usage ;;
esac
