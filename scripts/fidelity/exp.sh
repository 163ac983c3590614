#!/usr/bin/env bash
# Run from a copy of scripts/fidelity under runs/ (git-ignored), e.g. mkdir -p runs/fid && cp scripts/fidelity/* runs/fid/.
# docs/fidelity.md lists the experiments run with it and their commands.
# Issue 16 experiments: branches from step 0 of a preparation ledger, same removal draws.
#   exp.sh BIN NAME PARENT REMOVALS key=value ...
# Resumable: an existing ledger is resumed. Appends "NAME rc wall" to exp.done.
cd "$(dirname "$0")"
BIN=$1 NAME=$2 PARENT=$3 N=$4; shift 4
sets=(--set campaign.removals=$N)
for kv in "$@"; do sets+=(--set "$kv"); done
s=$(date +%s)
export OMP_WAIT_POLICY=PASSIVE
if [[ -d $NAME.ledger ]]; then
  nice -n 19 $BIN resume $NAME.ledger --threads 1 -q >> $NAME.log 2>&1; rc=$?
else
  nice -n 19 $BIN branch $PARENT.ledger --step 0 --out $NAME.ledger "${sets[@]}" --threads 1 -q >> $NAME.log 2>&1; rc=$?
fi
echo "$NAME rc=$rc wall=$(( $(date +%s)-s ))s bin=$BIN $(date -u +%FT%TZ)" | tee -a exp.done
