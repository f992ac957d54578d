#!/usr/bin/python3
"""Reads the trajectories granlayer_trajectory_sample writes with ASE, Debian's python3-ase, and
checks every value against the ones the program wrote (recomputed here: all are exact in
binary). Exits 77, which ctest reports as skipped, when ASE is not installed.

usage: read_trajectory_ase.py SAMPLE_PROGRAM WORK_DIR

What ASE 3.22 makes of the extended XYZ: the cell and pbc from Lattice and pbc, positions from
pos, every other column in atoms.arrays under its own name (velocities in arrays["velo"]:
atoms.get_velocities() would come from momenta, which the file does not hold), and the header
entries in atoms.info, numbers parsed (Time a float, Timestep and seed ints).
"""
import math
import os
import subprocess
import sys

try:
    import ase.io
    import numpy as np
except ImportError as error:
    print(f"SKIP: {error}")
    sys.exit(77)

N = 4
LENGTHS = (40.0, 30.0, 1.75)
PBC = (True, True, False)


def expected(frame):
    positions = [(0.5 + 9.25 * i + frame, 1.25 + 7.5 * i, 0.5 + 0.25 * i) for i in range(N)]
    velocities = [(0.125 * (i - 1), -0.0 if i == 0 else 0.5 * i, 0.1 if frame == 0 else 1.0 / 3.0)
                  for i in range(N)]
    psi8 = [0.0625 * i for i in range(N)]
    cell = [3 * i - 1 for i in range(N)]
    return positions, velocities, psi8, cell


def same(got, want, what):
    got = np.asarray(got, dtype=float)
    want = np.asarray(want, dtype=float)
    # Bit for bit, sign of zero included: the writer promises a lossless round trip.
    if got.shape != want.shape or got.tobytes() != want.tobytes():
        raise SystemExit(f"FAIL: {what}: ASE read {got.tolist()}, expected {want.tolist()}")


def check_common(frames, path):
    if len(frames) != 2:
        raise SystemExit(f"FAIL: {path}: ASE read {len(frames)} frames, expected 2")
    for f, atoms in enumerate(frames):
        positions, _, _, _ = expected(f)
        if len(atoms) != N:
            raise SystemExit(f"FAIL: {path} frame {f}: {len(atoms)} atoms, expected {N}")
        same(atoms.get_positions(), positions, f"{path} frame {f} positions")
        same(atoms.cell.array, np.diag(LENGTHS), f"{path} frame {f} cell")
        if tuple(bool(p) for p in atoms.pbc) != PBC:
            raise SystemExit(f"FAIL: {path} frame {f}: pbc {atoms.pbc}, expected {PBC}")


def check_extended_xyz(path):
    frames = ase.io.read(path, index=":")
    check_common(frames, path)
    for f, atoms in enumerate(frames):
        _, velocities, psi8, cell = expected(f)
        where = f"{path} frame {f}"
        for name in ("velo", "psi8", "cell"):
            if name not in atoms.arrays:
                raise SystemExit(f"FAIL: {where}: no array '{name}' in {sorted(atoms.arrays)}")
        same(atoms.arrays["velo"], velocities, f"{where} velocities")
        if math.copysign(1.0, atoms.arrays["velo"][0][1]) != -1.0:
            raise SystemExit(f"FAIL: {where}: the sign of -0.0 was lost")
        same(atoms.arrays["psi8"], psi8, f"{where} psi8")
        if atoms.arrays["cell"].dtype.kind != "i" or atoms.arrays["cell"].tolist() != cell:
            raise SystemExit(f"FAIL: {where}: cell {atoms.arrays['cell']!r}, expected {cell}")
        info = atoms.info
        want = {"Time": 2.5 * f + 0.1, "Timestep": 1000 * f, "seed": 42,
                "scene": "slab L=40 H=1.75", "version": "0.1.0"}
        kinds = {int: (int, np.integer), float: (float, np.floating), str: (str,)}
        for key, value in want.items():
            got = info.get(key)
            if not isinstance(got, kinds[type(value)]) or got != value:
                raise SystemExit(f"FAIL: {where}: info[{key!r}] = {got!r}, expected {value!r}")
        if set(atoms.get_chemical_symbols()) != {"X"}:
            raise SystemExit(f"FAIL: {where}: species {set(atoms.get_chemical_symbols())}")


def check_lammps_dump(path):
    # ASE's LAMMPS reader converts velocities from LAMMPS metal units, so only the geometry is
    # compared bit for bit; that it gets past ITEM: TIME and ITEM: METADATA is the point.
    frames = ase.io.read(path, index=":", format="lammps-dump-text")
    check_common(frames, path)


def main():
    program, work_dir = sys.argv[1], sys.argv[2]
    os.makedirs(work_dir, exist_ok=True)
    for name, check in (("sample.xyz", check_extended_xyz), ("sample.lammpstrj", check_lammps_dump)):
        path = os.path.join(work_dir, name)
        subprocess.run([program, path], check=True)
        check(path)
        print(f"ASE {ase.__version__} read {path}: OK")


if __name__ == "__main__":
    main()
