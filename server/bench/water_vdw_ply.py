#!/usr/bin/python3
"""water_vdw_ply: the first step of a LAMMPS dump of SPC/E water (columns id type x y z ...) as a
PLY with per-atom radii, type 1 (O) 1.52 and type 2 (H) 1.10 angstrom (Bondi's van der Waals
radii): the MD-like scene of mixed, overlapping radii that bench_texture_levels measures.

Usage: water_vdw_ply.py DUMP OUT.ply
"""
import sys

import numpy as np

RADIUS_BY_TYPE = {1: 1.52, 2: 1.10}


def main():
    dump, out = sys.argv[1], sys.argv[2]
    with open(dump) as f:
        lines = [next(f) for _ in range(9)]
        n = int(lines[3])
        assert lines[8].startswith("ITEM: ATOMS id type x y z"), f"{dump}: columns {lines[8].strip()!r}"
        atoms = np.array([[float(v) for v in next(f).split()[:5]] for _ in range(n)])
    radii = np.array([RADIUS_BY_TYPE[int(t)] for t in atoms[:, 1]], dtype="<f4")
    rows = np.column_stack([atoms[:, 2:5].astype("<f4"), radii]).astype("<f4")
    with open(out, "wb") as f:
        f.write((f"ply\nformat binary_little_endian 1.0\nelement vertex {n}\nproperty float x\nproperty float y\n"
                 "property float z\nproperty float radius\nend_header\n").encode())
        f.write(rows.tobytes())


if __name__ == "__main__":
    main()
