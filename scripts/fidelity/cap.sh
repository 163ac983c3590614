#!/usr/bin/env bash
# Run from a copy of scripts/fidelity under runs/ (git-ignored), e.g. mkdir -p runs/fid && cp scripts/fidelity/* runs/fid/.
# docs/fidelity.md lists the experiments run with it and their commands.
# Stop a running experiment ledger at K removals (SIGTERM: the ledger keeps its last commit; resumable).
cd "$(dirname "$0")"
NAME=$1 K=$2
while true; do
  n=$(ls $NAME.ledger/steps 2>/dev/null | grep -c '^[0-9]*\.h5$')
  if [[ $n -gt $K ]]; then
    pkill -TERM -f "ledger $NAME.ledger|out $NAME.ledger|resume $NAME.ledger" && echo "capped $NAME at $((n-1)) removals $(date -u +%T)" >> exp.done
    break
  fi
  sleep 20
done
