#!/usr/bin/env bash
# Issue 16's removal experiments as run on 2026-12-20 (docs/fidelity.md), from the
# preparations that preps.sh makes. Run from a copy of scripts/fidelity under runs/.
#   streams.sh defaults | fixed | h3 | h3-fgh | h3-wall   (BIN: a jamlab build copied beside, default ../jamlab)
cd "$(dirname "$0")"
B=${JAMLAB:-../jamlab}
M=measure.bulk_margin_diameters=2
case "${1:-}" in
  defaults)  # b: the rest-window defaults from each start, 50 removals
    ./exp.sh $B d-mu024 p-mu024 50 $M stability.window.time=0.05
    ./exp.sh $B d-mu1000 p-mu1000 50 $M stability.window.time=0.05
    ./exp.sh $B d-mu1000eta p-mu1000-eta002 50 $M stability.window.time=0.05
    ./exp.sh $B d-mu05 p-mu05 50 $M stability.window.time=0.05
    ./exp.sh $B d-mu1000e01 p-mu1000-e01 50 $M stability.window.time=0.05 contact.restitution=0.5 ;;
  fixed)     # c: every relaxation a fixed 1 s (the certificate can never pass), capped at 15 removals
    ./cap.sh f-mu024 15 & ./exp.sh $B f-mu024 p-mu024 50 $M stability.kinetic_ratio=0 stability.window.time=0; wait
    ./cap.sh f-mu1000eta 15 & ./exp.sh $B f-mu1000eta p-mu1000-eta002 50 $M stability.kinetic_ratio=0 stability.window.time=0; wait ;;
  h3)        # H3: removals at the preparation's friction instead of mu = 1000 (same draws), two seeds
    ./exp.sh $B c-mu024 p-mu024 50 $M stability.window.time=0.05 campaign.friction=0.24
    ./exp.sh $B c-mu05 p-mu05 50 $M stability.window.time=0.05 campaign.friction=0.5
    if [[ ! -d p-mu024-s17.ledger ]]; then
      /usr/bin/python3 -c "
import json; c = json.load(open('p-mu024.json')); c['seed'] = 17; json.dump(c, open('p-mu024-s17.json', 'w'), indent=1)"
      OMP_WAIT_POLICY=PASSIVE nice -n 19 $B run p-mu024-s17.json --ledger p-mu024-s17.ledger --threads 1 -q > p-mu024-s17.log 2>&1
    fi
    ./exp.sh $B d-mu024-s17 p-mu024-s17 50 $M stability.window.time=0.05
    ./exp.sh $B c-mu024-s17 p-mu024-s17 50 $M stability.window.time=0.05 campaign.friction=0.24 ;;
  h3-fgh)    # f-h under H3's protocol (removals at the start's mu = 0.5), same draws as c-mu05
    ./preps.sh p-mu05
    P="$M stability.window.time=0.05 campaign.friction=0.5"
    ./exp.sh $B c-mu05 p-mu05 50 $P
    ./exp.sh $B h-wall0-mu05 p-mu05 50 $P campaign.wall_friction=0
    ./exp.sh $B g-kt1-mu05 p-mu05 50 $P contact.kt_over_kn=1
    ./exp.sh $B f-eta-mu05 p-mu05 50 $P campaign.viscosity=0.001 campaign.fluid_density=0
    ./exp.sh $B g-kt01-mu05 p-mu05 50 $P contact.kt_over_kn=0.1 ;;
  h3-wall)   # h at intermediate wall frictions, and a second seed of the nearest (2026-12-22)
    ./preps.sh p-mu05
    P="$M stability.window.time=0.05 campaign.friction=0.5"
    ./exp.sh $B h-wall025-mu05 p-mu05 50 $P campaign.wall_friction=0.25
    ./exp.sh $B h-wall01-mu05 p-mu05 50 $P campaign.wall_friction=0.1
    if [[ ! -d p-mu05-s17.ledger ]]; then
      /usr/bin/python3 -c "
import json; c = json.load(open('p-mu05.json')); c['seed'] = 17; json.dump(c, open('p-mu05-s17.json', 'w'), indent=1)"
      OMP_WAIT_POLICY=PASSIVE nice -n 19 $B run p-mu05-s17.json --ledger p-mu05-s17.ledger --threads 1 -q > p-mu05-s17.log 2>&1
    fi
    ./exp.sh $B h-wall025-mu05-s17 p-mu05-s17 50 $P campaign.wall_friction=0.25
    ./exp.sh $B c-mu05-s17 p-mu05-s17 50 $P ;;
  *) echo "usage: streams.sh defaults|fixed|h3|h3-fgh|h3-wall" >&2; exit 2 ;;
esac
