#!/usr/bin/python3
"""The paper's Fig. 1 (energy input of the vibrated layer), from granlayer-soft's maps.

A: colour map of the energy input W_in (the plates' work per unit area and time, both plates),
with the sphere centres at the middle of the averaging window marked +. B: energy input,
horizontal temperature and density along a line through the ordered region, each divided by its
largest value on the line (the paper's a*(x) = a(x)/a_max). The box is periodic, so the maps are
shifted to put the spot where the local order psi8, smoothed over about 2 sigma, is largest in
the middle; the line runs along x through it. Each profile is the mean over a strip 2 sigma wide,
smoothed over 2 sigma along the line.

    /usr/bin/python3 scripts/figures/figure6_vibrated.py FIELDS.csv POSITIONS.csv OUT.png [SIGMA]

SIGMA is the sphere diameter in metres (default 1.19063e-3, the paper's).
"""
import csv
import sys
import warnings

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def grid(path):
    data = np.genfromtxt(path, delimiter=",", names=True)
    xs, ys = np.unique(data["x"]), np.unique(data["y"])
    ix, iy = np.searchsorted(xs, data["x"]), np.searchsorted(ys, data["y"])
    maps = {}
    for name in ("number_density", "temperature_horizontal", "psi8", "power_in"):
        m = np.full((len(ys), len(xs)), np.nan)
        m[iy, ix] = data[name]
        maps[name] = m
    return xs, ys, maps


def smooth_periodic(m, width):
    """Mean over a (2 width + 1)^2 block of bins, periodic, ignoring empty bins."""
    values, counts = np.nan_to_num(m), np.isfinite(m).astype(float)
    total, number = np.zeros_like(values), np.zeros_like(values)
    for dy in range(-width, width + 1):
        for dx in range(-width, width + 1):
            total += np.roll(np.roll(values, dy, 0), dx, 1)
            number += np.roll(np.roll(counts, dy, 0), dx, 1)
    with np.errstate(invalid="ignore"):
        return total / number


def main(fields, positions, out, sigma=1.19063e-3):
    sigma = float(sigma)
    xs, ys, maps = grid(fields)
    bin_size = (xs[1] - xs[0]) / sigma
    with open(positions, newline="") as f:
        centres = np.array([(float(r["x"]), float(r["y"])) for r in csv.DictReader(f)]) / sigma
    side = (xs[-1] - xs[0]) / sigma + bin_size
    strip = max(1, int(round(1.0 / bin_size)))  # ±1 sigma
    order = smooth_periodic(maps["psi8"], strip)
    # The box is periodic: shift it so the most ordered spot sits in the middle of the map.
    peak_y, peak_x = np.unravel_index(np.nanargmax(order), order.shape)
    shift_y, shift_x = len(ys) // 2 - peak_y, len(xs) // 2 - peak_x
    maps = {k: np.roll(np.roll(m, shift_y, 0), shift_x, 1) for k, m in maps.items()}
    order = np.roll(np.roll(order, shift_y, 0), shift_x, 1)
    centres = centres + np.array([shift_x, shift_y]) * bin_size
    row = len(ys) // 2
    rows = [(row + k) % len(ys) for k in range(-strip, strip + 1)]

    # The ordered region and the liquid as the bimodal smoothed order splits them.
    ordered, liquid = order > 0.5, order < 0.1
    print(f"figure6_vibrated.py: ordered bins (smoothed psi8 > 0.5) cover {ordered.mean():.1%} of "
          f"the box, liquid bins (< 0.1) {liquid.mean():.1%}; ordered / liquid means:")
    for name, text in (("power_in", "energy input"), ("temperature_horizontal", "T_h"),
                       ("number_density", "density")):
        ratio = np.nanmean(maps[name][ordered]) / np.nanmean(maps[name][liquid])
        print(f"  {text}: {ratio:.3f}")

    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.8), gridspec_kw={"width_ratios": [1.1, 1]})
    extent = (0, side, 0, side)
    image = a.imshow(maps["power_in"], origin="lower", extent=extent, cmap="viridis",
                     interpolation="nearest")
    fig.colorbar(image, ax=a, label=r"$W_{in}$ (W/m$^2$)", shrink=0.85)
    a.plot(centres[:, 0] % side, centres[:, 1] % side, "+", color="white", ms=2.5, mew=0.4)
    a.axhline((row + 0.5) * bin_size, color="red", lw=0.8)
    a.set_xlabel(r"$x^* = x/\sigma$")
    a.set_ylabel(r"$y^* = y/\sigma$")
    a.set_title("A: energy input and sphere centres", fontsize=10)

    x_star = xs / sigma
    for name, marker, label in (("power_in", "s", r"$W_{in}^*$"),
                                ("temperature_horizontal", "o", r"$T_h^*$"),
                                ("number_density", "^", r"$\rho^*$")):
        with warnings.catch_warnings():  # a column of empty bins has no mean: nan
            warnings.simplefilter("ignore", RuntimeWarning)
            profile = np.nanmean(maps[name][rows, :], axis=0)
        smoothed = np.mean([np.roll(np.nan_to_num(profile), k) for k in range(-strip, strip + 1)], axis=0)
        b.plot(x_star, smoothed / np.nanmax(smoothed), marker + "-", ms=3, lw=0.7,
               mfc="black" if name == "power_in" else "none", color="black", label=label)
    b.set_xlabel(r"$x^* = x/\sigma$ along the red line")
    b.set_ylabel(r"$a^* = a / a_{max}$")
    b.set_title("B: normalised profiles", fontsize=10)
    b.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=150)
    print(f"figure6_vibrated.py: wrote {out} (map shifted by ({shift_x * bin_size:.1f}, "
          f"{shift_y * bin_size:.1f}) sigma to centre the ordered region)")


if __name__ == "__main__":
    if len(sys.argv) not in (4, 5):
        sys.exit(__doc__)
    main(*sys.argv[1:])
