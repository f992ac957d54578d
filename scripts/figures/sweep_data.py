"""Reading granlayer-sweep's CSV files (points and fitted windows) for the figure scripts."""
import csv
from collections import defaultdict

import numpy as np

CURVE_COLUMNS = ["geometry", "l", "height", "e", "e_wall", "forcing", "dissipation", "kick",
                 "kicks_per_collision", "tc"]


def read_rows(*paths):
    rows = []
    for path in paths:
        with open(path, newline="") as f:
            rows.extend(csv.DictReader(f))
    return rows


def curves(rows):
    """Rows grouped into curves as granlayer-sweep groups them: {identity: arrays by density}.

    Seeds at one density are averaged; the error of the mean is the larger of their error bars
    combined as independent and their scatter (s/sqrt(k)), as granlayer-sweep's fit does.
    """
    grouped = defaultdict(lambda: defaultdict(list))
    for row in rows:
        grouped[tuple(row[c] for c in CURVE_COLUMNS)][float(row["density"])].append(row)
    out = {}
    for identity, by_density in grouped.items():
        rho = np.array(sorted(by_density))
        def combine(name):
            values, errors = [], []
            for d in rho:
                v = np.array([float(r[name]) for r in by_density[d]])
                e = np.array([float(r[name + "_error"]) for r in by_density[d]])
                own = np.sqrt(np.sum(e**2)) / len(v)
                between = np.std(v, ddof=1) / np.sqrt(len(v)) if len(v) > 1 else 0.0
                values.append(v.mean())
                errors.append(max(own, between))
            return np.array(values), np.array(errors)
        psi8, psi8_error = combine("psi8")
        pressure, pressure_error = combine("pressure_lateral")
        out[identity] = dict(zip(CURVE_COLUMNS, identity))
        out[identity].update(density=rho, psi8=psi8, psi8_error=psi8_error, pressure=pressure,
                             pressure_error=pressure_error)
    return out


def read_fits(path):
    """{(identity, observable, shape): fit row with numbers as floats}.

    shape is "step" or "general" for psi8 and "plateau" for pressure_lateral."""
    fits = {}
    for row in read_rows(path):
        identity = tuple(row[c] for c in CURVE_COLUMNS)
        numbers = {k: float(v) for k, v in row.items()
                   if k not in CURVE_COLUMNS + ["observable", "shape"]}
        fits[(identity, row["observable"], row["shape"])] = numbers
    return fits


def fit_model(fit, x):
    """The three-segment model of a fitted window at densities x."""
    x = np.asarray(x, dtype=float)
    low, high = fit["low"], fit["high"]
    y = np.where(x < low, fit["value_at_low"] + fit["slope_1"] * (x - low),
                 np.where(x > high, fit["value_at_high"] + fit["slope_3"] * (x - high),
                          fit["value_at_low"] + fit["slope_2"] * (x - low)))
    return y
