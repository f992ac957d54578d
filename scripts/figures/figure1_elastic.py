#!/usr/bin/python3
"""Figure 1 of the paper: elastic spheres in the slab, P_xy/T and Psi8 against density.

Reads a granlayer-sweep CSV and its fitted windows; draws P_xy/T (triangles, left axis) and Psi8
(squares, right axis) with their three-segment fits, shades the window from the Psi8 fit and marks
the paper's "roughly 0.75 to 0.77".

    /usr/bin/python3 scripts/figures/figure1_elastic.py SWEEP.csv FITS.csv OUT.png
"""
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import sweep_data

PAPER_WINDOW = (0.75, 0.77)


def main(sweep_path, fits_path, out_path):
    curves = sweep_data.curves(sweep_data.read_rows(sweep_path))
    fits = sweep_data.read_fits(fits_path)
    elastic = [k for k, c in curves.items()
               if c["e"] == "1" and c["e_wall"] == "1" and c["forcing"] == "none"]
    if len(elastic) != 1:
        sys.exit(f"figure1_elastic.py: expected one elastic undriven curve in {sweep_path}, "
                 f"found {len(elastic)}")
    key = elastic[0]
    c = curves[key]
    rho = np.linspace(c["density"].min(), c["density"].max(), 400)

    fig, left = plt.subplots(figsize=(6, 4.2))
    right = left.twinx()
    left.errorbar(c["density"], c["pressure"], c["pressure_error"], fmt="^", color="tab:red",
                  mfc="none", label=r"$P_{xy}\sigma^3/kT$")
    right.errorbar(c["density"], c["psi8"], c["psi8_error"], fmt="s", color="tab:blue",
                   mfc="none", label=r"$\Psi_8$")
    psi_fit = fits.get((key, "psi8", "step"))
    psi_general = fits.get((key, "psi8", "general"))
    pressure_fit = fits.get((key, "pressure_lateral", "plateau"))
    if pressure_fit:
        left.plot(rho, sweep_data.fit_model(pressure_fit, rho), "-", color="tab:red", lw=0.8)
        left.axvspan(pressure_fit["low"], pressure_fit["high"], color="tab:red", alpha=0.10,
                     label=r"plateau of $P/T$: %.3f–%.3f" % (pressure_fit["low"], pressure_fit["high"]))
    if psi_general:
        right.plot(rho, sweep_data.fit_model(psi_general, rho), "--", color="tab:blue", lw=0.8)
        for x in (psi_general["low"], psi_general["high"]):
            left.axvline(x, color="tab:blue", ls="--", lw=0.8)
        left.plot([], [], "--", color="tab:blue", lw=0.8,
                  label=r"$\Psi_8$, sloped ends: %.3f–%.3f" % (psi_general["low"], psi_general["high"]))
    if psi_fit:
        right.plot(rho, sweep_data.fit_model(psi_fit, rho), "-", color="tab:blue", lw=0.8)
        left.axvspan(psi_fit["low"], psi_fit["high"], color="tab:blue", alpha=0.12,
                     label=r"$\Psi_8$, flat ends: %.3f–%.3f" % (psi_fit["low"], psi_fit["high"]))
    for x in PAPER_WINDOW:
        left.axvline(x, color="0.4", ls=":", lw=1)
    left.plot([], [], ":", color="0.4", label="paper: %.2f–%.2f" % PAPER_WINDOW)
    left.set_xlabel(r"$\rho = N\sigma^3/(L^2 H)$")
    left.set_ylabel(r"$P_{xy}\sigma^3/kT$", color="tab:red")
    right.set_ylabel(r"$\Psi_8$", color="tab:blue")
    title = f"elastic, L = {c['l']}σ, H = {c['height']}σ"
    left.set_title(title, fontsize=10)
    handles = left.get_legend_handles_labels()
    more = right.get_legend_handles_labels()
    left.legend(handles[0] + more[0], handles[1] + more[1], loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(out_path, dpi=150)
    print(f"figure1_elastic.py: wrote {out_path}")


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    main(*sys.argv[1:])
