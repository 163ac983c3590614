#!/usr/bin/python3
"""Split D_avg/R of each removal into constrained grains (z >= 3) and free ones
(z < 3, rattlers and rockers), from the per-grain displacement and contact
numbers stored in the step files. usage: dsplit.py LEDGER [K]"""
import sys, h5py, numpy as np
led = sys.argv[1]; K = int(sys.argv[2]) if len(sys.argv) > 2 else 10**9
idx = h5py.File(led + '/index.h5', 'r')['steps'][:]
for k in range(1, min(len(idx), K + 1)):
    f = h5py.File(f'{led}/steps/{k:06d}.h5', 'r')
    d = np.linalg.norm(f['particles/grains/displacement/value'][:].reshape(-1, 3), axis=1)
    z = f['particles/grains/contact_number/value'][:].reshape(-1)
    r = f['particles/grains/radius/value'][:].reshape(-1).mean()
    c = z >= 3
    top = np.sort(d)[-5:] / r
    print(f"{led} {k:3d} D/R all {d.mean()/r:.2e} constrained {d[c].mean()/r:.2e} ({c.sum()}) free {d[~c].mean()/r:.2e} ({(~c).sum()}) "
          f"free share {d[~c].sum()/d.sum():.2f} largest5/R {' '.join(f'{t:.1e}' for t in top)} window_free {idx[k]['window_moving_free']}")
