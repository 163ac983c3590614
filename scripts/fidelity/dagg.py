#!/usr/bin/python3
"""Per ledger: D_avg/R of all grains and of constrained grains (>= 3 contacts), median and
mean over its removals, from the step files. usage: dagg.py LEDGER..."""
import sys, h5py, numpy as np
for led in sys.argv[1:]:
    idx = h5py.File(led + '/index.h5', 'r')['steps'][:]
    a, c = [], []
    for k in idx['step'][idx['step'] >= 1]:
        f = h5py.File(f'{led}/steps/{k:06d}.h5', 'r')
        d = np.linalg.norm(f['particles/grains/displacement/value'][:].reshape(-1, 3), axis=1)
        z = f['particles/grains/contact_number/value'][:].reshape(-1)
        r = f['particles/grains/radius/value'][:].reshape(-1).mean()
        a.append(d.mean() / r); c.append(d[z >= 3].mean() / r)
    a, c = np.array(a), np.array(c)
    print(f"{led:24s} n={len(a):3d} D/R all median {np.median(a):.1e} mean {a.mean():.1e} | constrained median {np.median(c):.1e} mean {c.mean():.1e}")
