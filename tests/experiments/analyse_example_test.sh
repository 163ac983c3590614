#!/usr/bin/env bash
# examples/analyse.py reads a real ledger with h5py alone: its phi table has
# one row per committed step and matches `jamlab inspect --json`.
set -euo pipefail
jamlab="$1"; script="$2"
work=$(mktemp -d /tmp/jamlab-analyse.XXXXXX)
trap 'rm -rf "$work"' EXIT
cat > "$work/tiny.json" <<'JSON'
{"grains": {"count": 60}, "container": {"radius": 0.025},
 "preparation": {"max_time": 1.0}, "campaign": {"removals": 3, "max_relax_time": 0.2},
 "measure": {"bulk_margin_diameters": 1}}
JSON
OMP_NUM_THREADS=1 "$jamlab" run "$work/tiny.json" --ledger "$work/t.ledger" -q
/usr/bin/python3 "$script" "$work/t.ledger" --out "$work/out"
rows=$(($(wc -l < "$work/out/phi_vs_removed.csv") - 1))
steps=$("$jamlab" inspect "$work/t.ledger" --json | /usr/bin/python3 -c 'import json,sys; print(len(json.load(sys.stdin)["steps"]))')
[[ "$rows" == "$steps" && "$steps" == 4 ]] || { echo "phi table has $rows rows, ledger has $steps steps"; exit 1; }
last=$(tail -1 "$work/out/phi_vs_removed.csv" | cut -d, -f2)
want=$("$jamlab" inspect "$work/t.ledger" --json | /usr/bin/python3 -c 'import json,sys; print("%.6f" % json.load(sys.stdin)["steps"][-1]["phi_after"])')
[[ "$last" == "$want" ]] || { echo "last phi $last, inspect says $want"; exit 1; }
echo "analyse.py: $rows steps, last phi $last (matches inspect)"
