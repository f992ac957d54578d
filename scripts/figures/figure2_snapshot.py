#!/usr/bin/python3
"""The paper's Fig. 2: the z = H/2 section through an elastic layer in the coexistence region.

Each sphere (diameter 1, all lengths in sigma) cuts the mid-plane in a circle of radius
sqrt(1/4 - (z - H/2)^2): larger for centres nearer the plane. Red: centre above the plane,
blue: below.

    /usr/bin/python3 scripts/figures/figure2_snapshot.py SNAPSHOT.csv L H OUT.png [TITLE]
"""
import csv
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.collections import PatchCollection
from matplotlib.patches import Circle
import numpy as np


def main(snapshot, side, height, out, title=""):
    side, height = float(side), float(height)
    with open(snapshot, newline="") as f:
        rows = [(float(r["x"]), float(r["y"]), float(r["z"])) for r in csv.DictReader(f)]
    r = np.array(rows)
    dz = r[:, 2] - height / 2
    radius = np.sqrt(np.clip(0.25 - dz**2, 0, None))
    fig, ax = plt.subplots(figsize=(6.4, 6.4))
    for above, colour in ((True, "tab:red"), (False, "tab:blue")):
        pick = (dz > 0) == above
        circles = []
        # Periodic images of circles that cross the box edge, so the section looks continuous.
        for x, y, rad in zip(r[pick, 0] % side, r[pick, 1] % side, radius[pick]):
            for sx in (-side, 0, side):
                for sy in (-side, 0, side):
                    if -rad <= x + sx <= side + rad and -rad <= y + sy <= side + rad:
                        circles.append(Circle((x + sx, y + sy), rad))
        ax.add_collection(PatchCollection(circles, facecolor=colour, edgecolor="none", alpha=0.85))
    ax.set_xlim(0, side)
    ax.set_ylim(0, side)
    ax.set_aspect("equal")
    ax.set_xlabel(r"$x/\sigma$")
    ax.set_ylabel(r"$y/\sigma$")
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=150)
    print(f"figure2_snapshot.py: wrote {out}")


if __name__ == "__main__":
    if len(sys.argv) not in (5, 6):
        sys.exit(__doc__)
    main(*sys.argv[1:])
