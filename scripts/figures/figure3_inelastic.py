#!/usr/bin/python3
"""The paper's Fig. 3: inelastic spheres driven by global kicks, against elastic ones.

A: Psi8 against density for each e (and elastic); B: the coexistence window from the Psi8 fits
against e, with the elastic window at e = 1.

    /usr/bin/python3 scripts/figures/figure3_inelastic.py ELASTIC.csv ELASTIC_fit.csv \
        DRIVEN.csv DRIVEN_fit.csv OUT.png
"""
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import sweep_data


def main(elastic_csv, elastic_fit, driven_csv, driven_fit, out):
    curves = sweep_data.curves(sweep_data.read_rows(elastic_csv, driven_csv))
    fits = sweep_data.read_fits(elastic_fit)
    fits.update(sweep_data.read_fits(driven_fit))
    wanted = [k for k, c in curves.items()
              if (c["forcing"] == "none" and c["e"] == "1") or c["forcing"] == "global-kick"]
    wanted.sort(key=lambda k: -float(curves[k]["e"]))
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4.2))
    windows = []
    for key in wanted:
        c = curves[key]
        name = "elastic" if c["forcing"] == "none" else f"e = {c['e']}"
        line = a.errorbar(c["density"], c["psi8"], c["psi8_error"], fmt="o", ms=3.5, mfc="none",
                          label=name)
        fit = fits.get((key, "psi8", "step"))
        general = fits.get((key, "psi8", "general"))
        if fit:
            rho = np.linspace(c["density"].min(), c["density"].max(), 300)
            a.plot(rho, sweep_data.fit_model(fit, rho), "-", lw=0.8, color=line[0].get_color())
        if fit and general:
            windows.append((float(c["e"]), fit, general))
    a.set_xlabel(r"$\rho$")
    a.set_ylabel(r"$\Psi_8$")
    a.legend(fontsize=8)
    a.set_title("A: global kicks, e = e_wall", fontsize=10)
    if windows:
        e = np.array([w[0] for w in windows])
        for index, fill, shape in ((1, "full", "flat ends"), (2, "none", "sloped ends")):
            for edge, marker, colour in (("low", "v", "tab:blue"), ("high", "^", "tab:red")):
                b.errorbar(1 - e + (index - 1) * 0.003, [w[index][edge] for w in windows],
                           [w[index][edge + "_error"] for w in windows], fmt=marker, color=colour,
                           mfc=colour if fill == "full" else "none", capsize=2,
                           label=f"{'lower' if edge == 'low' else 'upper'} knot, {shape}")
    b.set_xlabel(r"$1 - e$")
    b.set_ylabel(r"$\rho$ at the knots of the $\Psi_8$ fit")
    b.legend(fontsize=8)
    b.set_title("B: coexistence window against inelasticity", fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=150)
    print(f"figure3_inelastic.py: wrote {out}")


if __name__ == "__main__":
    if len(sys.argv) != 6:
        sys.exit(__doc__)
    main(*sys.argv[1:])
