#!/usr/bin/python3
"""Read a jamlab ledger with h5py alone and reproduce the paper's Fig. 3-5.

    /usr/bin/python3 examples/analyse.py quick.ledger [--out FOLDER]

Writes phi_vs_removed.csv, removed_z.csv and displacement_vs_z.csv (and PNG
figures when matplotlib is installed: Debian's python3-matplotlib) into
FOLDER (default: the current folder), and prints a summary. Everything comes
from index.h5 (docs/ledger-format.md): no jamlab code is needed.
"""
import argparse
import math
import os
import sys

try:
    import h5py
except ImportError:
    sys.exit("analyse.py: needs h5py (Debian: apt-get install python3-h5py; run with /usr/bin/python3)")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("ledger", help="ledger folder (NAME.ledger)")
    ap.add_argument("--out", default=".", help="folder for CSV and PNG files")
    args = ap.parse_args()
    index = os.path.join(args.ledger, "index.h5")
    if not os.path.isfile(index):
        sys.exit(f"analyse.py: {index} not found (is {args.ledger} a jamlab ledger?)")
    with h5py.File(index, "r") as f:
        t = f["steps"][:]
    os.makedirs(args.out, exist_ok=True)

    steps = t["step"]
    phi = t["phi_after"]
    z = t["removed_z"]
    d = t["displacement_avg"]
    limited = int((t["hit_step_limit"] == 1).sum())

    # Fig. 3: packing fraction against grains removed (step k removed k grains).
    with open(os.path.join(args.out, "phi_vs_removed.csv"), "w") as out:
        out.write("removed,phi\n")
        for k, p in zip(steps, phi):
            out.write(f"{k},{p:.6f}\n")

    # Fig. 4: contact numbers of the removed grains; Fig. 5: D_avg/R by z.
    removals = [(int(zz), float(dd)) for zz, dd in zip(z[1:], d[1:]) if zz >= 0 and not math.isnan(dd)]
    by_z = {}
    for zz, dd in removals:
        by_z.setdefault(zz, []).append(dd)
    with open(os.path.join(args.out, "removed_z.csv"), "w") as out:
        out.write("z,count\n")
        for zz in sorted(by_z):
            out.write(f"{zz},{len(by_z[zz])}\n")
    with open(os.path.join(args.out, "displacement_vs_z.csv"), "w") as out:
        out.write("z,count,mean_D_over_R,standard_error\n")
        for zz in sorted(by_z):
            v = by_z[zz]
            mean = sum(v) / len(v)
            se = math.sqrt(sum((x - mean) ** 2 for x in v) / (len(v) - 1) / len(v)) if len(v) > 1 else float("nan")
            out.write(f"{zz},{len(v)},{mean:.6e},{se:.3e}\n")

    print(f"{args.ledger}: {len(steps)} steps, phi {phi[0]:.4f} -> {phi[-1]:.4f}, "
          f"{len(removals)} removals, {limited} relaxations hit the time limit")
    for zz in sorted(by_z):
        v = by_z[zz]
        print(f"  removed z = {zz}: {len(v):4d} removals, mean D_avg/R = {sum(v) / len(v):.3e}")

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("(matplotlib not installed: CSV only; Debian: apt-get install python3-matplotlib)")
        return
    fig, ax = plt.subplots(figsize=(5, 3.5))
    ax.plot(steps, phi, "-", lw=1)
    ax.set_xlabel("grains removed")
    ax.set_ylabel(r"packing fraction $\phi$")
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "phi_vs_removed.png"), dpi=150)
    fig, ax = plt.subplots(figsize=(5, 3.5))
    zs = sorted(by_z)
    ax.bar(zs, [len(by_z[k]) for k in zs])
    ax.set_xlabel("contact number z of the removed grain")
    ax.set_ylabel("removals")
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "removed_z.png"), dpi=150)
    print(f"figures in {args.out}")


if __name__ == "__main__":
    main()
