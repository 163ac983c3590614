#!/usr/bin/python3
"""Contact numbers of a step by two definitions: jamlab's recorded mean over
non-rattlers (index.h5 mean_z, grain-grain + wall contacts) and the paper's
likely one (all grains, rattlers included, grain-grain contacts only:
2 N_gg / N), plus the bulk phi from the index. Spheres only.
usage: zpaper.py LEDGER [STEP]"""
import sys, h5py, numpy as np
led = sys.argv[1]; k = int(sys.argv[2]) if len(sys.argv) > 2 else 0
idx = h5py.File(led + '/index.h5', 'r')['steps']
row = idx[k]
f = h5py.File(f'{led}/steps/{k:06d}.h5', 'r')
x = f['particles/grains/position/value'][:].reshape(-1, 3)
r = f['particles/grains/radius/value'][:].reshape(-1)
n = len(x)
ngg = 0
for i in range(n):
    d = np.linalg.norm(x[i+1:] - x[i], axis=1)
    ngg += int(np.sum(d < r[i+1:] + r[i]))
cn = f['particles/grains/contact_number/value'][:].reshape(-1)
z = cn.astype(float)
print(f"{led} step {k}: N {n} phi {row['phi_after']:.4f} Z(jamlab, non-rattlers) {row['mean_z']:.3f} "
      f"Z(all grains, with walls) {z.mean():.3f} Z(paper-like: all grains, grain-grain) {2*ngg/n:.3f} "
      f"rattlers(z<2) {int(np.sum(cn<2))}")
