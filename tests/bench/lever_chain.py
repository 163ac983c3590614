#!/usr/bin/python3
"""A cost lever as a campaign uses it: two chains of K removals from one parent.

    tests/bench/lever_chain.py JAMLAB PARENT_LEDGER OUT_DIR K [--set KEY=JSON ...]
                               [--lever KEY=JSON ...] [--threads N]

Where tests/bench/lever_removals.py starts every lever removal from a
full-dynamics parent, a lever that carries state from one removal to the
next (the active set's frozen grains) only shows its cost in a chain. This
runs K removals from step 0 of PARENT_LEDGER twice, one chain after the
other: full dynamics (OUT_DIR/full.ledger, the --set keys applied) and the
lever (OUT_DIR/lever.ledger, --set and --lever keys). The removal draws are
the same (they depend on the step and the ids present); the states drift
apart, so the outcome is compared step by step (phi after, D_avg/R) and in
its medians, not grain by grain. Prints one row per removal and the medians;
writes OUT_DIR/chain.csv.

Resumable: a chain that holds its K removals is not rerun.
Exit codes: 0 ok, 1 a run failed, 2 bad usage.
"""
import argparse
import csv
import os
import statistics
import subprocess
import sys
import time

import h5py


def run(cmd):
    env = dict(os.environ, OMP_WAIT_POLICY="PASSIVE")
    r = subprocess.run(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        sys.stderr.write(r.stderr)
        sys.exit(f"lever_chain: {' '.join(cmd)} failed with {r.returncode}")


def steps_table(ledger):
    with h5py.File(os.path.join(ledger, "index.h5"), "r") as f:
        return f["steps"][()]


def chain(jamlab, parent, out, sets, k, threads):
    """K removals from step 0 of parent into out (resumed when interrupted); its steps table."""
    if os.path.isdir(out):
        if len(steps_table(out)) < k + 1:
            run([jamlab, "resume", out, "--threads", str(threads), "-q"])
    else:
        cmd = [jamlab, "branch", parent, "--step", "0", "--out", out, "--threads", str(threads), "-q"]
        for s in sets + [f"campaign.removals={k}"]:
            cmd += ["--set", s]
        run(cmd)
    return steps_table(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("jamlab")
    ap.add_argument("parent")
    ap.add_argument("out")
    ap.add_argument("k", type=int)
    ap.add_argument("--set", action="append", default=[], dest="sets")
    ap.add_argument("--lever", action="append", default=[])
    ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args()
    if a.k < 1 or not a.lever or not os.path.isdir(a.parent):
        ap.print_usage(sys.stderr)
        sys.exit(2)
    os.makedirs(a.out, exist_ok=True)
    full = chain(a.jamlab, a.parent, os.path.join(a.out, "full.ledger"), a.sets, a.k, a.threads)
    lever = chain(a.jamlab, a.parent, os.path.join(a.out, "lever.ledger"), a.sets + a.lever, a.k, a.threads)
    rows = []
    for s in range(1, a.k + 1):
        f, l = full[s], lever[s]
        rows.append({
            "step": s, "removed_id_full": int(f["removed_id"]), "removed_id_lever": int(l["removed_id"]),
            "removed_z_full": int(f["removed_z"]), "removed_z_lever": int(l["removed_z"]),
            "wall_full": float(f["wall_time"]), "wall_lever": float(l["wall_time"]),
            "steps_full": int(f["relaxation_steps"]), "steps_lever": int(l["relaxation_steps"]),
            "phi_full": float(f["phi_after"]), "phi_lever": float(l["phi_after"]),
            "davg_full": float(f["displacement_avg"]), "davg_lever": float(l["displacement_avg"]),
            "cert_full": int(f["certificate_passed"]), "cert_lever": int(l["certificate_passed"]),
        })
        x = rows[-1]
        print(f"step {s:3d} id {x['removed_id_full']}/{x['removed_id_lever']} z {x['removed_z_full']}/{x['removed_z_lever']}"
              f"  wall {x['wall_full']:6.1f} -> {x['wall_lever']:6.1f} s  steps {x['steps_full']:7d} -> {x['steps_lever']:7d}"
              f"  phi {x['phi_full']:.5f} {x['phi_lever']:.5f}  D/R {x['davg_full']:.2e} {x['davg_lever']:.2e}"
              f"  cert {x['cert_full']}{x['cert_lever']}", flush=True)
    with open(os.path.join(a.out, "chain.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    med = lambda key: statistics.median(r[key] for r in rows)
    same_ids = sum(r["removed_id_full"] == r["removed_id_lever"] for r in rows)
    print(f"removals {len(rows)} (same grain removed in {same_ids}); lever {' '.join(a.lever)}")
    print(f"wall, sum: full {sum(r['wall_full'] for r in rows):.1f} s, lever {sum(r['wall_lever'] for r in rows):.1f} s, "
          f"ratio {sum(r['wall_full'] for r in rows) / sum(r['wall_lever'] for r in rows):.2f}; "
          f"median of per-removal ratios {statistics.median(r['wall_full'] / r['wall_lever'] for r in rows):.2f}")
    print(f"median steps: full {med('steps_full'):.0f}, lever {med('steps_lever'):.0f}")
    print(f"phi after {a.k}: full {rows[-1]['phi_full']:.5f}, lever {rows[-1]['phi_lever']:.5f}; "
          f"median |phi_lever - phi_full| {statistics.median(abs(r['phi_lever'] - r['phi_full']) for r in rows):.2e}")
    print(f"median D/R: full {med('davg_full'):.2e}, lever {med('davg_lever'):.2e}; "
          f"certificates passed: full {sum(r['cert_full'] for r in rows)}, lever {sum(r['cert_lever'] for r in rows)}")


if __name__ == "__main__":
    start = time.time()
    try:
        main()
    finally:
        print(f"bench wall {time.time() - start:.0f} s", file=sys.stderr)
