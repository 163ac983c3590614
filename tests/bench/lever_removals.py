#!/usr/bin/python3
"""A cost lever against full dynamics on the same parent states (issue 17 item 3).

    tests/bench/lever_removals.py JAMLAB PARENT_LEDGER OUT_DIR K [--set KEY=JSON ...]
                                  [--lever KEY=JSON ...] [--threads N] [--no-rerun]

1. Runs the reference chain: K removals from step 0 of PARENT_LEDGER with full
   dynamics (the --set keys applied), into OUT_DIR/ref.ledger.
2. For each parent step k = 0 .. K-1 of that chain, runs one removal from it
   twice, back to back so both meet the same machine load: with full dynamics
   (OUT_DIR/full-k.ledger, which must repeat ref's step k+1 bit for bit, a
   determinism check) and with the lever keys (OUT_DIR/lever-k.ledger).
3. Prints one row per removal and the medians: wall time, relaxation steps and
   simulated time of each, and the outcome's difference from full dynamics
   (phi after, D_avg/R, the largest and mean per-grain final position
   difference over R, normalised chi_theta for shaped grains, the certificate). Writes OUT_DIR/lever.csv.
   With --no-rerun the lever is compared with the reference chain's step k+1
   itself (no full-k ledger, no determinism check: for scenes where a full
   removal costs minutes; the full wall times are then not back to back with
   the lever's, so compare steps as well as wall).

Resumable: a ledger that exists and holds its removal is not rerun.
Exit codes: 0 ok, 1 a run failed or a full-dynamics rerun differed, 2 bad usage.
"""
import argparse
import csv
import os
import statistics
import subprocess
import sys
import time

import h5py
import numpy as np


def run(cmd):
    env = dict(os.environ, OMP_WAIT_POLICY="PASSIVE")
    r = subprocess.run(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        sys.stderr.write(r.stderr)
        sys.exit(f"lever_removals: {' '.join(cmd)} failed with {r.returncode}")


def steps_table(ledger):
    with h5py.File(os.path.join(ledger, "index.h5"), "r") as f:
        return f["steps"][()]


def final_positions(ledger, step):
    with h5py.File(os.path.join(ledger, "steps", f"{step:06d}.h5"), "r") as f:
        g = f["particles/grains"]
        ids = g["id"]["value"][()] if isinstance(g["id"], h5py.Group) else g["id"][()]
        pos = g["position"]["value"][()] if isinstance(g["position"], h5py.Group) else g["position"][()]
        img = g["image"]["value"][()] if isinstance(g["image"], h5py.Group) else g["image"][()]
        box = g["box"]
        edges = None
        if isinstance(box, h5py.Group) and "edges" in box:
            edges = box["edges"][()]
    pos = np.asarray(pos, dtype=float).reshape(-1, 3)
    if edges is not None and np.ndim(edges) >= 1:
        unwrap = np.zeros_like(pos)
        img = np.asarray(img).reshape(len(pos), -1)
        for d in range(min(img.shape[1], 2)):
            if np.isfinite(edges[d]) and edges[d] > 0:
                unwrap[:, d] = img[:, d] * edges[d]
        pos = pos + unwrap
    return dict(zip(np.asarray(ids).ravel().tolist(), pos))


def branch(jamlab, parent, step, out, sets, threads):
    if os.path.isdir(out):
        if len(steps_table(out)) >= 2:
            return
        run([jamlab, "resume", out, "--threads", str(threads), "-q"])
        return
    cmd = [jamlab, "branch", parent, "--step", str(step), "--out", out, "--threads", str(threads), "-q"]
    for s in sets:
        cmd += ["--set", s]
    run(cmd)


def compare(k, ref_next, full, lever, full_step=1):
    """One removal from parent step k, run with full dynamics into the ledger
    `full` (its step `full_step`) and with a lever into `lever`: a row of costs
    and differences. ref_next is the reference chain's row of step k + 1 (the
    determinism check)."""
    ft, lt = steps_table(full)[full_step], steps_table(lever)[1]
    same = bytes(ft["state_hash"]) == bytes(ref_next["state_hash"])
    pf, pl = final_positions(full, full_step), final_positions(lever, 1)
    with h5py.File(os.path.join(full, "steps", f"{full_step:06d}.h5"), "r") as f:
        g = f["particles/grains/radius"]
        r = float(np.mean(g["value"][()] if isinstance(g, h5py.Group) else g[()]))
    d = np.array([np.linalg.norm(pf[i] - pl[i]) for i in pf if i in pl]) / r
    return {
        "parent_step": k, "removed_z": int(ft["removed_z"]),
        "wall_full": float(ft["wall_time"]), "wall_lever": float(lt["wall_time"]),
        "steps_full": int(ft["relaxation_steps"]), "steps_lever": int(lt["relaxation_steps"]),
        "time_full": float(ft["simulated_time"]), "time_lever": float(lt["simulated_time"]),
        "phi_full": float(ft["phi_after"]), "phi_lever": float(lt["phi_after"]),
        "davg_full": float(ft["displacement_avg"]), "davg_lever": float(lt["displacement_avg"]),
        "dpos_max": float(d.max()), "dpos_mean": float(d.mean()),
        "chi_full": float(ft["chi_theta_normalised"]), "chi_lever": float(lt["chi_theta_normalised"]),
        "cert_full": int(ft["certificate_passed"]), "cert_lever": int(lt["certificate_passed"]),
        "full_repeats_ref": int(same),
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("jamlab")
    ap.add_argument("parent")
    ap.add_argument("out")
    ap.add_argument("k", type=int)
    ap.add_argument("--set", action="append", default=[], dest="sets")
    ap.add_argument("--lever", action="append", default=[])
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--no-rerun", action="store_true")
    a = ap.parse_args()
    if a.k < 1 or not a.lever or not os.path.isdir(a.parent):
        ap.print_usage(sys.stderr)
        sys.exit(2)
    os.makedirs(a.out, exist_ok=True)
    ref = os.path.join(a.out, "ref.ledger")
    if not os.path.isdir(ref):
        run([a.jamlab, "branch", a.parent, "--step", "0", "--out", ref, "--threads", str(a.threads), "-q",
             *sum((["--set", s] for s in a.sets + [f"campaign.removals={a.k}"]), [])])
    elif len(steps_table(ref)) < a.k + 1:
        run([a.jamlab, "resume", ref, "--threads", str(a.threads), "-q"])
    reft = steps_table(ref)
    rows, mismatches = [], 0
    one = a.sets + ["campaign.removals=1"]
    for k in range(a.k):
        full = os.path.join(a.out, f"full-{k}.ledger")
        lever = os.path.join(a.out, f"lever-{k}.ledger")
        if a.no_rerun:
            branch(a.jamlab, ref, k, lever, one + a.lever, a.threads)
            rows.append(compare(k, reft[k + 1], ref, lever, full_step=k + 1))
        else:
            branch(a.jamlab, ref, k, full, one, a.threads)
            branch(a.jamlab, ref, k, lever, one + a.lever, a.threads)
            rows.append(compare(k, reft[k + 1], full, lever))
        same = rows[-1]["full_repeats_ref"] == 1
        mismatches += 0 if same else 1
        x = rows[-1]
        print(f"k={k:3d} z={x['removed_z']} wall {x['wall_full']:7.1f} -> {x['wall_lever']:7.1f} s  "
              f"steps {x['steps_full']:7d} -> {x['steps_lever']:7d}  phi {x['phi_full']:.5f} {x['phi_lever']:.5f}  "
              f"D/R {x['davg_full']:.2e} {x['davg_lever']:.2e}  |dx|/R max {x['dpos_max']:.1e} mean {x['dpos_mean']:.1e}  "
              f"cert {x['cert_full']}{x['cert_lever']}  ref {'-' if a.no_rerun else '=' if same else 'DIFFERS'}", flush=True)
    with open(os.path.join(a.out, "lever.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    med = lambda key: statistics.median(r[key] for r in rows)
    print(f"removals {len(rows)}; lever {' '.join(a.lever)}")
    print(f"median wall per removal: full {med('wall_full'):.1f} s, lever {med('wall_lever'):.1f} s, "
          f"ratio of medians {med('wall_full') / med('wall_lever'):.2f}; "
          f"median of per-removal ratios {statistics.median(r['wall_full'] / r['wall_lever'] for r in rows):.2f}")
    print(f"median steps: full {med('steps_full'):.0f}, lever {med('steps_lever'):.0f}; "
          f"median simulated time: full {med('time_full'):.3f} s, lever {med('time_lever'):.3f} s")
    print(f"median |phi_lever - phi_full| {statistics.median(abs(r['phi_lever'] - r['phi_full']) for r in rows):.2e}; "
          f"median |D_lever - D_full|/R {statistics.median(abs(r['davg_lever'] - r['davg_full']) for r in rows):.2e} "
          f"(median D_full/R {med('davg_full'):.2e}); median of max |dx|/R {med('dpos_max'):.2e}")
    chi = [abs(r["chi_lever"] - r["chi_full"]) for r in rows if r["chi_full"] == r["chi_full"]]
    if chi:  # shaped grains: the orientational order (normalised chi_theta, NaN for spheres)
        print(f"median |chi_lever - chi_full| (normalised chi_theta) {statistics.median(chi):.2e}")
    print(f"certificates passed: full {sum(r['cert_full'] for r in rows)}, lever {sum(r['cert_lever'] for r in rows)}; "
          f"full-dynamics reruns equal to the reference chain: "
          f"{'not run (--no-rerun)' if a.no_rerun else f'{len(rows) - mismatches}/{len(rows)}'}")
    sys.exit(1 if mismatches else 0)


if __name__ == "__main__":
    start = time.time()
    try:
        main()
    finally:
        print(f"bench wall {time.time() - start:.0f} s", file=sys.stderr)
