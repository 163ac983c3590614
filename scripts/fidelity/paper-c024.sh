#!/usr/bin/env bash
# Issue 16 item 4 candidate: examples/spheres-paper.json with the removals at the
# preparation's friction (campaign.friction = 0.24; H3 in docs/fidelity.md), 350 removals,
# binary da53a84 (1 thread, nice 10). Resumable: rerun this script. Run from a copy in
# runs/paper/ beside paper-c024.json (spheres-paper.json with campaign.friction = 0.24).
cd "$(dirname "$0")"
while pgrep -f stream5.sh > /dev/null; do sleep 30; done
export OMP_WAIT_POLICY=PASSIVE
B=../jamlab-da53a84
s=$(date +%s)
if [[ -d paper-c024.ledger ]]; then
  nice -n 10 $B resume paper-c024.ledger --threads 1 -q >> paper-c024.log 2>&1; rc=$?
else
  nice -n 10 $B run paper-c024.json --ledger paper-c024.ledger --threads 1 -q >> paper-c024.log 2>&1; rc=$?
fi
echo "paper-c024 rc=$rc wall=$(( $(date +%s)-s ))s bin=$B $(date -u +%FT%TZ)" | tee -a done.txt
