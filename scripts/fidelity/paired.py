#!/usr/bin/python3
"""Two branches of one start with the same removal draws: the removed ids must agree, and
then the difference of their phi after each removal is rearrangement alone (the removed
volume is the same). Prints phi_A - phi_B after removals 10, 20, ... and its slope per
removal in units of phi/N (the difference of the refill fractions).
usage: paired.py LEDGER_A LEDGER_B"""
import sys, h5py, numpy as np
A, B = (h5py.File(l + '/index.h5', 'r')['steps'][:] for l in sys.argv[1:3])
A, B = A[A['step'] >= 1], B[B['step'] >= 1]
n = min(len(A), len(B)); A, B = A[:n], B[:n]
same = (A['removed_id'] == B['removed_id']).all()
d = A['phi_after'] - B['phi_after']
unit = A['phi_before'][0] / (A['grains'][0] + 1)
print(f"{sys.argv[1]} - {sys.argv[2]}: {n} paired removals, same ids: {same}")
for k in range(9, n, 10):
    print(f"  after {k+1:3d}: dphi {d[k]:+.4f} = {d[k]/unit:+6.1f} phi/N  (refill difference per removal {d[k]/unit/(k+1):+.2f})")
k = n - 1
print(f"  after {k+1:3d}: dphi {d[k]:+.4f} = {d[k]/unit:+6.1f} phi/N  (refill difference per removal {d[k]/unit/(k+1):+.2f})")
