#!/usr/bin/python3
"""Psi8 against density for every curve in one or more granlayer-sweep CSV files.

Used for the paper's figures of forcing and dissipation (its Fig. 4 A and B): each curve is
labelled by what sets it apart (e, forcing, dissipation, kick).

    /usr/bin/python3 scripts/figures/figure_curves.py [--title T] OUT.png SWEEP.csv [SWEEP.csv ...]
"""
import argparse

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import sweep_data

MARKERS = {"none": "s", "global-kick": "o", "local-kick": "D", "hot-wall": "^"}


def label(curve):
    if curve["forcing"] == "none":
        return "elastic" if curve["e"] == "1" else f"e = {curve['e']}, undriven"
    text = curve["forcing"]
    text += ", sink" if curve["dissipation"] == "global-sink" else f", e = {curve['e']}"
    return text


def compare_with_elastic(curves):
    """Prints how far each curve lies from the elastic one, at the densities both have."""
    elastic = [c for c in curves.values() if c["forcing"] == "none" and c["e"] == "1"]
    if len(elastic) != 1:
        return
    ref = elastic[0]
    for c in curves.values():
        if c is ref:
            continue
        common = np.intersect1d(np.round(c["density"], 10), np.round(ref["density"], 10))
        if len(common) == 0:
            continue
        pick = np.isin(np.round(c["density"], 10), common)
        pick_ref = np.isin(np.round(ref["density"], 10), common)
        difference = c["psi8"][pick] - ref["psi8"][pick_ref]
        variance = c["psi8_error"][pick] ** 2 + ref["psi8_error"][pick_ref] ** 2
        print(f"figure_curves.py: {label(c)} against elastic at {len(common)} densities "
              f"{common.min():.2f}-{common.max():.2f}: mean dPsi8 = {difference.mean():+.4f}, "
              f"max |dPsi8| = {np.abs(difference).max():.4f}, "
              f"chi2/n = {np.sum(difference**2 / variance) / len(common):.2f}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--title", default="")
    parser.add_argument("out")
    parser.add_argument("sweeps", nargs="+")
    args = parser.parse_args()
    curves = sweep_data.curves(sweep_data.read_rows(*args.sweeps))
    fig, ax = plt.subplots(figsize=(6, 4.2))
    for key in sorted(curves, key=lambda k: (k[5] != "none", k)):
        c = curves[key]
        ax.errorbar(c["density"], c["psi8"], c["psi8_error"], fmt=MARKERS.get(c["forcing"], "x") + "-",
                    mfc="none", ms=4, lw=0.7, label=label(c))
    compare_with_elastic(curves)
    ax.set_xlabel(r"$\rho = N\sigma^3/(L^2 H)$")
    ax.set_ylabel(r"$\Psi_8$")
    ax.set_title(args.title, fontsize=10)
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    fig.savefig(args.out, dpi=150)
    print(f"figure_curves.py: wrote {args.out}")


if __name__ == "__main__":
    main()
