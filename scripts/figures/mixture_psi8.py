"""Runs and plots scripts/mixtures: Psi8 against the equal-packing density for one size, a
10 %-bidisperse and a 5 %-polydisperse elastic slab.

Usage: mixture_psi8.py GRANLAYER_HARD OUT_DIR LENGTH JOBS

Each run is one granlayer-hard call (its JSON kept as a CSV row). A row already in the CSV is not
run again, so an interrupted call picks up where it stopped.
"""
import concurrent.futures
import csv
import json
import math
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

KINDS = {
    "one size": ["--diameters", "1", "--fractions", "1"],
    "10 % bidisperse (1 and 1.1)": ["--diameters", "1,1.1", "--fractions", "0.5,0.5"],
    "5 % polydisperse (normal)": ["--polydispersity", "0.05", "--size-distribution", "normal"],
}
MEAN_CUBE = {"one size": 1.0, "10 % bidisperse (1 and 1.1)": 0.5 * (1 + 1.1 ** 3),
             "5 % polydisperse (normal)": 1 + 3 * 0.05 ** 2}
DENSITIES = [0.70, 0.72, 0.74, 0.76, 0.78, 0.80, 0.82, 0.84, 0.86]
SEEDS = [1, 2, 3, 4]
SIDE = 30
FIELDS = ["kind", "density_equivalent", "seed", "n", "packing_fraction", "psi8", "psi8_error",
          "pressure_lateral", "pressure_lateral_error", "collisions"]


def run(hard, kind, density, seed, length):
    eta = math.pi / 6 * density
    per_sphere = round(2000 * length)
    # N from L and the packing fraction, with the distribution's mean d^3 (the runner takes the
    # spheres as drawn for the packing fraction given with --n).
    n = round(eta / (math.pi / 6 * MEAN_CUBE[kind]) * SIDE * SIDE * 1.75)
    command = [hard, "--n", str(n), "--packing-fraction", repr(eta), *KINDS[kind],
               "--seed", str(seed), "--equilibrate", str(per_sphere * n),
               "--collisions", str(per_sphere * n), "--json", "--quiet"]
    result = subprocess.run(command, capture_output=True, text=True, check=True)
    r = json.loads(result.stdout)
    return {"kind": kind, "density_equivalent": density, "seed": seed, "n": r["n"],
            "packing_fraction": r["packing_fraction"], "psi8": r["psi8"],
            "psi8_error": r["psi8_error"], "pressure_lateral": r["pressure_lateral"],
            "pressure_lateral_error": r["pressure_lateral_error"], "collisions": r["collisions"]}


def main():
    hard, out, length, jobs = sys.argv[1], sys.argv[2], float(sys.argv[3]), int(sys.argv[4])
    table = os.path.join(out, "mixture_psi8.csv")
    done = {}
    if os.path.exists(table):
        with open(table, newline="") as f:
            for row in csv.DictReader(f):
                done[(row["kind"], float(row["density_equivalent"]), int(row["seed"]))] = row
    todo = [(k, d, s) for k in KINDS for d in DENSITIES for s in SEEDS if (k, d, s) not in done]
    new_file = not os.path.exists(table)
    with open(table, "a", newline="") as f, \
            concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        writer = csv.DictWriter(f, fieldnames=FIELDS)
        if new_file:
            writer.writeheader()
        futures = [pool.submit(run, hard, k, d, s, length) for k, d, s in todo]
        for future in concurrent.futures.as_completed(futures):
            row = future.result()
            writer.writerow(row)
            f.flush()
            done[(row["kind"], row["density_equivalent"], row["seed"])] = row
            print("mixtures: %s at rho_eq %.2f, seed %d: Psi8 = %.3f" %
                  (row["kind"], row["density_equivalent"], row["seed"], float(row["psi8"])),
                  file=sys.stderr)
    fig, ax = plt.subplots(figsize=(6, 4))
    for kind, marker in zip(KINDS, "osD"):
        means, errors = [], []
        for d in DENSITIES:
            values = [float(done[(kind, d, s)]["psi8"]) for s in SEEDS]
            within = [float(done[(kind, d, s)]["psi8_error"]) for s in SEEDS]
            means.append(np.mean(values))
            # The larger of the runs' own error and the seeds' scatter (docs/sweeps.md).
            scatter = np.std(values, ddof=1) / math.sqrt(len(values)) if len(values) > 1 else 0
            errors.append(max(scatter, math.sqrt(np.mean(np.square(within)) / len(values))))
        ax.errorbar(DENSITIES, means, yerr=errors, marker=marker, capsize=3, label=kind)
    ax.set_xlabel(r"$\rho_{eq} = 6\eta/\pi$")
    ax.set_ylabel(r"$\Psi_8$")
    ax.set_title("elastic slab, H = 1.75, L = 30, compressed starts", fontsize=10)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "mixture_psi8.png"), dpi=120)
    print("mixtures: %s and %s" % (table, os.path.join(out, "mixture_psi8.png")), file=sys.stderr)


if __name__ == "__main__":
    main()
