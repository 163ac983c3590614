#!/usr/bin/python3
"""Replays of a ledger's steps under several settings, timed side by side.

    tests/bench/replay_settings.py JAMLAB LEDGER OUT_CSV --steps A:B[:S]
                                   --setting NAME=KEY=JSON[,KEY=JSON ...] [--setting ...] [--threads N]

For each step k (A, A+S, ... below B) the step is replayed as recorded
(`jamlab replay LEDGER --step k`, which must reproduce its state hash) and
then under each setting (`--set KEY=JSON ...`), back to back, so every run
of one step meets the same machine load. Writes OUT_CSV (a row per step and
run: wall seconds, relaxation steps, phi after, D_avg/R, certificate; each
step's rows as it completes) and
prints per setting the median of the per-step wall ratios setting/recorded,
the median |Δφ| and the median relative ΔD_avg against the recorded step.
Exit codes: 0 ok, 1 a replay failed or the recorded one did not reproduce, 2 bad usage.
"""
import argparse
import csv
import re
import statistics
import subprocess
import sys
import time

# `replay --set`'s line: this run's measures, each followed by the recorded one.
LINE = re.compile(r"(\d+) relaxation steps \(recorded (\d+)\); phi after ([0-9.eE+-]+) \(recorded ([0-9.eE+-]+)\); "
                  r"D_avg/R ([0-9.eE+-]+) \(recorded ([0-9.eE+-]+)\); certificate (\w+) \(recorded (\w+)\)")
# A replay as recorded: it reproduces the recorded hash.
SAME = re.compile(r"replay reproduces state hash \w+ \(removed \d+, (\d+) relaxation steps\)")


def replay(jamlab, ledger, step, threads, sets):
    cmd = [jamlab, "--threads", str(threads), "replay", ledger, "--step", str(step), "--force"]
    for s in sets:
        cmd += ["--set", s]
    t0 = time.monotonic()
    r = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.monotonic() - t0
    out = r.stdout + r.stderr
    m = (LINE if sets else SAME).search(out)
    if r.returncode != 0 or m is None:
        sys.exit(f"replay_settings: step {step} {' '.join(sets) or '(as recorded)'} failed (exit {r.returncode}):\n{out[-600:]}")
    if not sets:
        return {"wall": wall, "steps": int(m.group(1))}
    mine = {"wall": wall, "steps": int(m.group(1)), "phi": float(m.group(3)), "davg": float(m.group(5)),
            "certified": m.group(7) == "passed"}
    recorded = {"phi": float(m.group(4)), "davg": float(m.group(6)), "certified": m.group(8) == "passed"}
    return mine, recorded


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("jamlab")
    ap.add_argument("ledger")
    ap.add_argument("out_csv")
    ap.add_argument("--steps", required=True, help="A:B[:S]")
    ap.add_argument("--setting", action="append", required=True)
    ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args()
    try:
        parts = [int(x) for x in a.steps.split(":")]
        lo, hi, stride = (parts + [1])[:3] if len(parts) in (2, 3) else (None, None, None)
        if lo is None or lo < 1 or hi <= lo or stride < 1:
            raise ValueError
    except ValueError:
        print(f"replay_settings: --steps wants A:B[:S] with 1 <= A < B, got {a.steps!r}", file=sys.stderr)
        return 2
    settings = []
    for text in a.setting:
        name, sep, keys = text.partition("=")
        if not sep or not name or not keys:
            print(f"replay_settings: --setting wants NAME=KEY=JSON[,KEY=JSON ...], got {text!r}", file=sys.stderr)
            return 2
        settings.append((name, keys.split(",")))
    rows = []
    f = open(a.out_csv, "w", newline="")
    w = csv.DictWriter(f, fieldnames=["step", "setting", "wall", "steps", "phi", "davg", "certified"])
    w.writeheader()
    for k in range(lo, hi, stride):
        rec = {"step": k, "setting": "recorded", **replay(a.jamlab, a.ledger, k, a.threads, [])}
        rows.append(rec)
        line = f"step {k:4d}  recorded {rec['wall']:7.1f} s"
        for name, sets in settings:
            r, recorded = replay(a.jamlab, a.ledger, k, a.threads, sets)
            rec.update(recorded)  # the recorded measures, as every --set replay prints them
            rows.append({"step": k, "setting": name, **r})
            line += f"  {name} {r['wall']:7.1f} s"
        print(line, flush=True)
        # A step's rows as soon as they are complete: a long run can be read, or stopped, midway.
        w.writerows(r for r in rows if r["step"] == k)
        f.flush()
    f.close()
    med = statistics.median
    base = {r["step"]: r for r in rows if r["setting"] == "recorded"}
    for name, _ in settings:
        mine = [r for r in rows if r["setting"] == name]
        print(f"{name:>12}: wall ratio {med(r['wall'] / base[r['step']]['wall'] for r in mine):.2f} (median of "
              f"per-step ratios), |dphi| {med(abs(r['phi'] - base[r['step']]['phi']) for r in mine):.1e}, "
              f"|dD|/D {med(abs(r['davg'] - base[r['step']]['davg']) / base[r['step']]['davg'] for r in mine):.1e}, "
              f"certified {sum(r['certified'] for r in mine)}/{len(mine)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
