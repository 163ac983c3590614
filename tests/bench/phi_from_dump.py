#!/usr/bin/python3
"""Centre-count packing fraction of a LAMMPS text dump (columns id x y z radius).

The same estimator and region as analysis::centre_count_fraction with
tests/bench/bench_scene.hpp's bulk_region():
  top    = max(z + R) over all grains
  region = cylinder on the z axis, radius 0.075 - 2*0.01 (two diameters in
           from the wall), z in [0.02, top - 0.02)
  phi    = sum of 4/3 pi R^3 of grains whose centre satisfies
           x^2 + y^2 < r^2 and z_lo <= z < z_hi, divided by pi r^2 (z_hi - z_lo).
Prints "phi <value>", "top <value>", "region_grains <count>", "grains <count>".
Only the Python standard library is used.
"""
import math
import sys

WALL_RADIUS = 0.075
DIAMETER = 0.01


def read_dump(path):
    """Return [(x, y, z, r)] of the last snapshot in a LAMMPS text dump."""
    with open(path) as f:
        lines = f.read().splitlines()
    start = max(k for k, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
    cols = lines[start].split()[2:]
    ix, iy, iz, ir = (cols.index(c) for c in ("x", "y", "z", "radius"))
    count = int(lines[max(k for k, l in enumerate(lines[:start]) if l.startswith("ITEM: NUMBER OF ATOMS")) + 1])
    out = []
    for l in lines[start + 1:start + 1 + count]:
        v = l.split()
        out.append((float(v[ix]), float(v[iy]), float(v[iz]), float(v[ir])))
    return out


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: phi_from_dump.py DUMP")
    g = read_dump(sys.argv[1])
    top = max(0.0, max(z + r for _, _, z, r in g))
    radius = WALL_RADIUS - 2.0 * DIAMETER
    z_lo = 2.0 * DIAMETER
    z_hi = top - 2.0 * DIAMETER
    vol = 0.0
    n = 0
    for x, y, z, r in g:
        if x * x + y * y >= radius * radius or z < z_lo or z >= z_hi:
            continue
        vol += 4.0 / 3.0 * math.pi * r * r * r
        n += 1
    region = math.pi * radius * radius * (z_hi - z_lo)
    print("phi %.6f" % (vol / region if region > 0 else 0.0))
    print("top %.17g" % top)
    print("region_grains %d" % n)
    print("grains %d" % len(g))


if __name__ == "__main__":
    main()
