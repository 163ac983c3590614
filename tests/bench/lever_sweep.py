#!/usr/bin/python3
"""Several lever settings against full dynamics on the same parents, charted (issue 17 item 3).

    tests/bench/lever_sweep.py JAMLAB REF_LEDGER OUT_DIR --parents A:B:S
                               --setting NAME=KEY=JSON[,KEY=JSON ...] [--setting ...]
                               [--set KEY=JSON ...] [--yardstick NAME]
                               [--seed-scatter LEDGER_A,LEDGER_B] [--threads N]

REF_LEDGER is a chain of removals already run with full dynamics (for
example tests/bench/lever_removals.py's OUT_DIR/ref.ledger, or a campaign's
ledger); parents are its steps A, A+S, ... below B. For each parent k, one
removal is run back to back, so that all of them meet the same machine load:
with full dynamics (OUT_DIR/full-k.ledger, which must repeat the chain's step
k+1 bit for bit) and with each setting (OUT_DIR/NAME-k.ledger). --set keys
apply to every run, a setting's keys to its own. The setting named by
--yardstick is meant to be full dynamics perturbed by a change that has no
physical meaning (e.g. integration.dt_fraction off by 1e-5): its difference
from full dynamics is the trajectory-to-trajectory scatter, the smallest
difference any approximation can be asked for. --seed-scatter names two
full-dynamics campaigns of the same protocol from packings of two seeds: the
difference of their mean change of phi per removal and the relative
difference of their median D_avg are drawn as the seed-to-seed yardstick
(issue 17's rule for a default: within it on every measure).

Writes OUT_DIR/sweep.csv (a row per removal and setting, the columns of
lever_removals.py plus `setting`), OUT_DIR/summary.csv (per setting: the
median of the per-removal wall ratios full/lever, the medians of |dphi|,
|dD_avg|/D_full, the largest per-grain |dx|/R and the certificates) and
OUT_DIR/sweep.png (speed-up against each difference, the yardstick's as a
dashed line). Resumable: a ledger that holds its removal is not rerun.
Exit codes: 0 ok, 1 a run failed or a full-dynamics rerun differed, 2 bad usage.
"""
import argparse
import csv
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from lever_removals import branch, compare, steps_table  # noqa: E402

MEASURES = [
    ("dphi", "median |φ_lever − φ_full|"),
    ("ddavg_rel", "median |ΔD_avg| / D_avg,full"),
    ("dpos_max", "median of the largest |Δx| / R"),
]


def parse_setting(text):
    name, sep, keys = text.partition("=")
    if not sep or not name or not keys or not name.replace("-", "").replace("_", "").isalnum():
        sys.exit(f"lever_sweep: expected NAME=KEY=JSON[,KEY=JSON ...], got {text!r}")
    return name, keys.split(",")


def summarise(name, rows):
    med = statistics.median
    return {
        "setting": name, "removals": len(rows),
        "speedup": med(r["wall_full"] / r["wall_lever"] for r in rows),
        "step_ratio": med(r["steps_full"] / r["steps_lever"] for r in rows),
        "dphi": med(abs(r["phi_lever"] - r["phi_full"]) for r in rows),
        "ddavg_rel": med(abs(r["davg_lever"] - r["davg_full"]) / r["davg_full"] for r in rows if r["davg_full"] > 0),
        "dpos_max": med(r["dpos_max"] for r in rows),
        "cert_lever": sum(r["cert_lever"] for r in rows), "cert_full": sum(r["cert_full"] for r in rows),
    }


def seed_scatter(pair):
    """The seed-to-seed differences of two campaigns' per-removal measures."""
    a, b = (steps_table(x)[1:] for x in pair.split(","))
    mean_dphi = lambda t: float(statistics.mean(r["phi_after"] - r["phi_before"] for r in t))
    med_d = lambda t: float(statistics.median(r["displacement_avg"] for r in t))
    return {"dphi": abs(mean_dphi(a) - mean_dphi(b)),
            "ddavg_rel": abs(med_d(a) - med_d(b)) / (0.5 * (med_d(a) + med_d(b)))}


def chart(summary, yardstick, seeds, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(MEASURES), figsize=(4.2 * len(MEASURES), 3.6), constrained_layout=True)
    for ax, (key, label) in zip(axes, MEASURES):
        for i, s in enumerate(summary):
            if s["setting"] == yardstick:
                if s[key] > 0:
                    ax.axhline(s[key], ls="--", color="grey", lw=1)
                    ax.annotate(f"{yardstick} (scatter)", (0.02, s[key]), xycoords=("axes fraction", "data"),
                                fontsize=7, color="grey", va="bottom")
                continue
            ax.plot(s["speedup"], max(s[key], 1e-12), "o")
            ax.annotate(s["setting"], (s["speedup"], max(s[key], 1e-12)), fontsize=7,
                        textcoords="offset points", xytext=(4, -10 if i % 2 else 3))
        if key in seeds:
            ax.axhline(seeds[key], ls=":", color="black", lw=1)
            ax.annotate("seed scatter (campaign means)", (0.02, seeds[key]), xycoords=("axes fraction", "data"),
                        fontsize=7, va="bottom")
        ax.set_yscale("log")
        ax.set_xlabel("wall time per removal, full ÷ lever (median)")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    fig.savefig(path, dpi=120)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("jamlab")
    ap.add_argument("ref")
    ap.add_argument("out")
    ap.add_argument("--parents", required=True, help="A:B:S, the chain's steps A, A+S, ... below B")
    ap.add_argument("--setting", action="append", default=[], required=True)
    ap.add_argument("--set", action="append", default=[], dest="sets")
    ap.add_argument("--yardstick", default="")
    ap.add_argument("--seed-scatter", default="")
    ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args()
    try:
        lo, hi, every = (int(x) for x in a.parents.split(":"))
    except ValueError:
        ap.print_usage(sys.stderr)
        sys.exit(2)
    settings = [parse_setting(s) for s in a.setting]
    if not os.path.isdir(a.ref) or every < 1 or lo < 0 or hi <= lo:
        ap.print_usage(sys.stderr)
        sys.exit(2)
    reft = steps_table(a.ref)
    if hi > len(reft) - 1:
        sys.exit(f"lever_sweep: {a.ref} has removals up to step {len(reft) - 1}; --parents asks for {hi}")
    os.makedirs(a.out, exist_ok=True)
    one = a.sets + ["campaign.removals=1"]
    rows, mismatches = {n: [] for n, _ in settings}, 0
    for k in range(lo, hi, every):
        full = os.path.join(a.out, f"full-{k}.ledger")
        branch(a.jamlab, a.ref, k, full, one, a.threads)
        for name, keys in settings:
            lever = os.path.join(a.out, f"{name}-{k}.ledger")
            branch(a.jamlab, a.ref, k, lever, one + keys, a.threads)
            rows[name].append(compare(k, reft[k + 1], full, lever))
        same = rows[settings[0][0]][-1]["full_repeats_ref"] == 1
        mismatches += 0 if same else 1
        print(f"k={k:4d} z={rows[settings[0][0]][-1]['removed_z']} full {rows[settings[0][0]][-1]['wall_full']:6.1f} s"
              + "".join(f"  {n} {rows[n][-1]['wall_lever']:6.1f} s" for n, _ in settings)
              + f"  ref {'=' if same else 'DIFFERS'}", flush=True)
    with open(os.path.join(a.out, "sweep.csv"), "w", newline="") as f:
        fields = ["setting"] + list(rows[settings[0][0]][0])
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        for n, _ in settings:
            for r in rows[n]:
                w.writerow({"setting": n, **r})
    summary = [summarise(n, rows[n]) for n, _ in settings]
    with open(os.path.join(a.out, "summary.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(summary[0]))
        w.writeheader()
        w.writerows(summary)
    for s in summary:
        print(f"{s['setting']:>14}: speed-up {s['speedup']:5.2f} (steps {s['step_ratio']:4.2f})  "
              f"|dphi| {s['dphi']:.1e}  |dD|/D {s['ddavg_rel']:.1e}  max|dx|/R {s['dpos_max']:.1e}  "
              f"certified {s['cert_lever']}/{s['removals']}")
    seeds = seed_scatter(a.seed_scatter) if a.seed_scatter else {}
    if seeds:
        print(f"seed scatter: mean dphi per removal {seeds['dphi']:.1e}, median D_avg {seeds['ddavg_rel']:.2f} (relative)")
    chart(summary, a.yardstick, seeds, os.path.join(a.out, "sweep.png"))
    print(f"full-dynamics reruns equal to the chain: {len(rows[settings[0][0]]) - mismatches}/{len(rows[settings[0][0]])}")
    sys.exit(1 if mismatches else 0)


if __name__ == "__main__":
    start = time.time()
    try:
        main()
    finally:
        print(f"bench wall {time.time() - start:.0f} s", file=sys.stderr)
