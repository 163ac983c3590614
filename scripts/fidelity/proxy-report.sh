#!/usr/bin/env bash
# The report of the ellipsoid proxy campaign (examples/ellipsoids-proxy.json)
# against the paper's Figs. 6 and 7, its removal counts scaled to the proxy.
#
#   scripts/fidelity/proxy-report.sh LEDGER OUT [JAMLAB]
#
# The proxy has a third of the paper's 4500 grains in a box of the paper's
# height, so its removal k stands for the paper's removal 3k (the same
# fraction of the grains removed). Writes OUT/paper-values-proxy.csv (the
# ellipsoid rows of examples/paper/paper-values.csv with x and x_end times
# 1500/4500; the sphere rows as they are) and runs `jamlab report LEDGER
# --out OUT --paper OUT/paper-values-proxy.csv`. JAMLAB defaults to
# build/experiments/jamlab. Exit codes: those of jamlab report; 2 for bad usage.
set -euo pipefail
[[ $# -ge 2 ]] || { sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }
root=$(cd "$(dirname "$0")/../.." && pwd)
ledger=$1 out=$2 bin=${3:-$root/build/experiments/jamlab}
[[ -x "$bin" ]] || { echo "proxy-report.sh: no jamlab binary at $bin" >&2; exit 2; }
mkdir -p "$out"
/usr/bin/python3 - "$root/examples/paper/paper-values.csv" "$out/paper-values-proxy.csv" <<'PY'
import csv, sys
src, dst = sys.argv[1], sys.argv[2]
scale = 1500 / 4500
with open(src, newline="") as f, open(dst, "w", newline="") as g:
    for line in f:
        if line.startswith("#") or line.startswith("figure,"):
            g.write(line)
            continue
        row = next(csv.reader([line]))
        if row[1] == "ellipsoids" and row[0] in ("6", "7"):
            for i in (3, 4):  # x, x_end: grains removed
                if row[i]:
                    row[i] = f"{float(row[i]) * scale:g}"
        csv.writer(g, lineterminator="\n").writerow(row)
PY
"$bin" report "$ledger" --out "$out" --paper "$out/paper-values-proxy.csv"
