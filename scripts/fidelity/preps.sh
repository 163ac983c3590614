#!/usr/bin/env bash
# Run from a copy of scripts/fidelity under runs/ (git-ignored), e.g. mkdir -p runs/fid && cp scripts/fidelity/* runs/fid/.
# docs/fidelity.md lists the experiments run with it and their commands.
# Issue 16a: preparation grid (preps.sh [NAME ...] makes only those), 2000 spheres, cylinder R = 5 cm (binary $JAMLAB, default ../jamlab: a build copied beside the run folder; 1 thread).
cd "$(dirname "$0")"
BIN=${JAMLAB:-../jamlab}
# preps.sh [NAME ...]: only the named preparations (all of them without arguments).
want=" $* "
mk() { # name, jq-like python edit
  name=$1; shift
  [[ "$want" == "  " || "$want" == *" $name "* ]] || return 0
  [[ -d $name.ledger ]] && { echo "skip $name"; return; }
  /usr/bin/python3 - "$name" "$@" <<'PY'
import json,sys
c=json.load(open('base.json'))
for kv in sys.argv[2:]:
    k,v=kv.split('=',1); d=c; ks=k.split('.')
    for x in ks[:-1]: d=d.setdefault(x,{})
    d[ks[-1]]=json.loads(v)
json.dump(c,open(sys.argv[1]+'.json','w'),indent=1)
PY
  s=$(date +%s); OMP_WAIT_POLICY=PASSIVE nice -n 19 $BIN run $name.json --ledger $name.ledger --threads 1 -q > $name.log 2>&1; rc=$?
  echo "$name rc=$rc wall=$(( $(date +%s)-s ))s" | tee -a preps.done
}
mk p-mu024 preparation.friction=0.24
mk p-mu1000 preparation.friction=1000
mk p-mu1000-stag preparation.friction=1000 'preparation.lattice="staggered"'
mk p-mu05 preparation.friction=0.5
mk p-mu01 preparation.friction=0.1
mk p-mu1000-eta002 preparation.friction=1000 preparation.viscosity=0.02 preparation.fluid_density=1000
mk p-mu1000-e01 preparation.friction=1000 contact.restitution=0.1
mk p-mu1000-gap0 preparation.friction=1000 preparation.lattice_gap=0.02 preparation.jitter=0.4
