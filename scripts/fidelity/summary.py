#!/usr/bin/python3
"""One line per experiment ledger: removals done, phi at removal 1 (before) and
after the last, mean change per removal, rises of phi, D_avg/R median and per-z
means, relaxation time, wall time. usage: summary.py LEDGER... [--first K]"""
import sys, h5py, numpy as np
args = sys.argv[1:]
first = None
if '--first' in args:
    i = args.index('--first'); first = int(args[i+1]); del args[i:i+2]
for led in args:
    try:
        t = h5py.File(led + '/index.h5', 'r')['steps'][:]
    except Exception as e:
        print(led, 'unreadable', e); continue
    t = t[t['step'] >= 1]
    if first: t = t[:first]
    if len(t) == 0: print(led, 'no removals yet'); continue
    phi0 = t['phi_before'][0]; phi1 = t['phi_after'][-1]
    dphi = t['phi_after'] - t['phi_before']
    d = t['displacement_avg']
    z = t['removed_z']
    perz = ' '.join(f"z{k}:{d[z==k].mean():.1e}({(z==k).sum()})" for k in range(2, 9) if (z == k).sum())
    n0 = t['grains'][0] + 1  # grains before the first removal
    fall = -(phi1 - phi0) / len(t)
    refill = 1 - fall / (phi0 / n0)  # 0: the packing does not rearrange; the paper's is about 0.5
    print(f"{led:28s} n={len(t):3d} phi {phi0:.4f}->{phi1:.4f} per-removal {(phi1-phi0)/len(t):+.1e} refill {refill:+.2f} "
          f"rises>1e-4 {(dphi>1e-4).sum():2d} max rise {dphi.max():+.1e} D/R median {np.median(d):.1e} mean {d.mean():.1e} "
          f"T_relax median {np.median(t['simulated_time']):.3f}s limit-hits {int(t['hit_step_limit'].sum())} "
          f"wall {t['wall_time'].sum():.0f}s | {perz}")
