"""Tables and plots of docs/accuracy.md from scripts/accuracy's measurements.

The page is a template with generated blocks:
    <!-- generated: NAME -->  ...  <!-- end generated -->
Each block's content is replaced by what the function NAME below makes of the data; text outside
the blocks is left as it is. A block whose data is missing says so instead of keeping stale
numbers.
"""
import argparse
import csv
import json
import math
import os
import re
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def read_jsonl(path):
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def pareto(points):
    """Indices of the points (cost, error) that no other point beats in both."""
    front = []
    for i, (c, e) in enumerate(points):
        dominated = any((c2 <= c and e2 <= e and (c2 < c or e2 < e))
                        for j, (c2, e2) in enumerate(points) if j != i)
        if not dominated:
            front.append(i)
    return set(front)


def mean_and_error(values):
    """Mean and its standard error (scatter over √k); 0 error for a single value."""
    v = np.asarray(values, dtype=float)
    if len(v) < 2:
        return float(v.mean()), 0.0
    return float(v.mean()), float(v.std(ddof=1) / math.sqrt(len(v)))


def fmt(x, digits=3):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "–"
    if x == 0:
        return "0"
    if abs(x) >= 1e4 or abs(x) < 1e-2:
        return f"{x:.{digits - 1}e}"
    return f"{x:.{digits}g}"


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print(f"accuracy_page: wrote {path}")


def finish(ctx, fig, ax, name, xlabel, ylabel, title, legend_size=8):
    """Labels, grid and legend of a one-panel plot, saved as figures/NAME.png."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    if legend_size:
        ax.legend(fontsize=legend_size)
    save(fig, os.path.join(ctx.plots, f"{name}.png"))


# ---------------------------------------------------------------- soft spheres: time step


def soft_rows(ctx, precision):
    rows = [r for r in ctx.soft_step if r["precision"] == precision]
    return sorted(rows, key=lambda r: float(r["k"]))


def soft_cost_per_second(row):
    """Wall-clock ms per simulated second and sphere: ns per particle-step × steps per second."""
    steps_per_second = 1e6 / float(row["dt_us"])
    return float(row["ns_per_particle_step"]) * steps_per_second * 1e-6


def soft_reference_temperature(ctx):
    rows = soft_rows(ctx, "double")
    top = rows[-1]
    return float(top["temperature_horizontal"]), float(top["temperature_horizontal_error"]), top["k"]


def soft_step(ctx):
    rows = soft_rows(ctx, "double")
    if not rows:
        return None
    t_ref, t_ref_err, k_ref = soft_reference_temperature(ctx)
    costs = [soft_cost_per_second(r) for r in rows]
    errors = [abs(float(r["restitution_error"])) for r in rows]
    front = pareto(list(zip(costs, errors)))
    out = []
    for i, r in enumerate(rows):
        th = float(r["temperature_horizontal"])
        th_err = float(r["temperature_horizontal_error"])
        shift = th / t_ref - 1
        shift_err = math.hypot(th_err / t_ref, t_ref_err * th / t_ref**2) if r["k"] != k_ref else 0
        out.append([fmt(float(r["k"])), f"{float(r['dt_us']):.2f}",
                    f"{float(r['restitution_error']):+.2e}", f"{float(r['contact_time_error']):+.2e}",
                    f"{float(r['elastic_energy_rms_error']):.1e}",
                    "(reference)" if r["k"] == k_ref else f"{shift:+.3f} ± {shift_err:.3f}",
                    f"{float(r['ns_per_particle_step']):.1f}", f"{costs[i]:.2f}",
                    "yes" if i in front else ""])
    text = table(["k = t_c/dt", "dt (µs)", "e − e_exact", "t_c relative error",
                  "elastic gas: energy RMS error", f"T_h relative to k = {k_ref}",
                  "ns per particle-step", "cost (ms per simulated s and sphere)",
                  "on the Pareto front (cost, e error)"], out)
    # The recommendation: the cheapest k whose restitution error is within 0.5 %, the accuracy
    # of a measured restitution in experiments.
    ok = [i for i, e in enumerate(errors) if e <= 5e-3]
    if ok:
        best = min(ok, key=lambda i: costs[i])
        text += (f"\n\nCheapest k with |e − e_exact| ≤ 0.5 %: **k = {fmt(float(rows[best]['k']))}** "
                 f"(e error {float(rows[best]['restitution_error']):+.1e}, "
                 f"{costs[best]:.2f} ms per simulated second and sphere).")
    plot_soft_step(ctx, rows, costs)
    return text


def plot_soft_step(ctx, rows, costs):
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for name, label in [("restitution_error", "|e − e_exact|"),
                        ("contact_time_error", "|t_c error|"),
                        ("elastic_energy_rms_error", "elastic gas energy RMS error")]:
        values = [abs(float(r[name])) for r in rows]
        ax.loglog(costs, values, "o-", label=label)
        for c, v, r in zip(costs, values, rows):
            if name == "restitution_error":
                ax.annotate(f"k={fmt(float(r['k']))}", (c, v), textcoords="offset points",
                            xytext=(3, 4), fontsize=7)
    finish(ctx, fig, ax, "accuracy_soft_step",
           "cost: ms of wall-clock per simulated second and sphere (one core)", "relative error",
           "soft spheres: time step dt = t_c / k (double)")


def soft_precision(ctx):
    doubles = {r["k"]: r for r in soft_rows(ctx, "double")}
    floats = {r["k"]: r for r in soft_rows(ctx, "float")}
    ks = [k for k in doubles if k in floats]
    if not ks:
        return None
    out = []
    for k in sorted(ks, key=float):
        d, f = doubles[k], floats[k]
        th_d, th_f = float(d["temperature_horizontal"]), float(f["temperature_horizontal"])
        err = math.hypot(float(d["temperature_horizontal_error"]), float(f["temperature_horizontal_error"]))
        out.append([fmt(float(k)), f"{float(d['restitution_error']):+.2e}",
                    f"{float(f['restitution_error']):+.2e}",
                    f"{float(d['elastic_energy_rms_error']):.1e}", f"{float(f['elastic_energy_rms_error']):.1e}",
                    f"{th_f / th_d - 1:+.3f} ± {err / th_d:.3f}",
                    f"{float(d['ns_per_particle_step']):.1f}", f"{float(f['ns_per_particle_step']):.1f}",
                    f"{float(d['ns_per_particle_step']) / float(f['ns_per_particle_step']):.2f}"])
    return table(["k", "e error (double)", "e error (float)", "gas energy error (double)",
                  "gas energy error (float)", "T_h float / double − 1", "ns/particle-step (double)",
                  "ns/particle-step (float)", "float speed-up"], out)


# ---------------------------------------------------------------- Google Benchmark files


def benchmark_medians(path):
    """{benchmark run name: (median items per second, counters)} from a Google Benchmark JSON
    file, taking the median aggregate when there are repetitions."""
    with open(path) as f:
        doc = json.load(f)
    runs = defaultdict(list)
    for b in doc["benchmarks"]:
        if b.get("run_type") == "aggregate":
            continue
        name = b.get("run_name", b["name"])
        runs[name].append(b)
    out = {}
    for name, bs in runs.items():
        rates = sorted(b.get("items_per_second", 0.0) for b in bs)
        times = sorted(b["real_time"] for b in bs)
        out[name] = {"items_per_second": float(np.median(rates)), "real_time": float(np.median(times)),
                     "time_unit": bs[0].get("time_unit", "ns"), "repetitions": len(bs), "first": bs[0]}
    return out


SOFT_SCENES = [
    ("Paper", "the paper's: rough rotating spheres, shear, gravity, vibrated plates, no probe"),
    ("NoSpin", "without spin (`SoftSphereStore`; shear still acts)"),
    ("NoRotation", "without spin or shear (`SoftSphereStore` + `SmoothSpringDashpot`)"),
    ("NoGravityScene", "without gravity"),
    ("WithTotals", "with the probe `PlateWorkTotals` (plate work, every dissipation term)"),
    ("WithMap", "with the probe `PlateWorkMap` (the same, binned at σ/4)"),
]


def soft_effects(ctx):
    if not ctx.soft_benchmark:
        return None
    m = ctx.soft_benchmark
    base = m.get("BM_TimeStepped_Step<Paper>/1/real_time")
    out = []
    for scene, label in SOFT_SCENES:
        b = m.get(f"BM_TimeStepped_Step<{scene}>/1/real_time")
        if not b:
            continue
        ns = 1e9 / b["items_per_second"]
        ratio = b["items_per_second"] / base["items_per_second"] if base else float("nan")
        out.append([label, f"{ns:.1f}", f"{1 / ratio:.2f}", b["repetitions"]])
    return table(["scene", "ns per particle-step (median)", "cost relative to the paper's scene",
                  "repetitions"], out)


def soft_skin(ctx):
    if not ctx.soft_benchmark:
        return None
    rows = []
    for name, b in ctx.soft_benchmark.items():
        match = re.match(r"BM_TimeStepped_Skin/(\d+)/(\d+)/real_time", name)
        if match:
            skin, margin = int(match.group(1)) / 100, int(match.group(2)) / 100
            counters = b["first"]
            rows.append((skin, margin, 1e9 / b["items_per_second"], counters))
    if not rows:
        return None
    rows.sort()
    best = min(r[2] for r in rows)
    out = []
    for skin, margin, ns, c in rows:
        rebuilds = c.get("rebuilds_per_1000_steps")
        refreshes = c.get("near_refreshes_per_1000_steps")
        out.append([f"{skin:.2f}", "none" if margin == 0 else f"{margin:.2f}", f"{ns:.1f}",
                    f"{ns / best:.2f}", fmt(rebuilds) if rebuilds is not None else "–",
                    fmt(refreshes) if refreshes is not None else "–"])
    fastest = min(rows, key=lambda r: r[2])
    plot_soft_skin(ctx, rows)
    # The skin changes no result, so the error axis is flat: the front is the fastest setting.
    return (table(["skin (σ)", "near margin (σ)", "ns per particle-step (median)", "relative to the best",
                   "rebuilds from cells per 1000 steps", "near-list refreshes per 1000 steps"], out) +
            f"\n\nThe skin changes no result, so the Pareto front is the fastest setting: "
            f"**skin {fastest[0]:.2f} σ, near margin "
            f"{'none' if fastest[1] == 0 else f'{fastest[1]:.2f} σ'}** ({fastest[2]:.1f} ns per particle-step). "
            f"Settings within about 10 % of it are within this benchmark's noise.")


def plot_soft_skin(ctx, rows):
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for margin in sorted({r[1] for r in rows}):
        points = sorted((r[0], r[2]) for r in rows if r[1] == margin)
        x, y = zip(*points)
        ax.plot(x, y, "o-", label="no near list" if margin == 0 else f"near margin {margin:.2f} σ")
    finish(ctx, fig, ax, "accuracy_soft_skin", "Verlet skin (σ)", "ns per particle-step (median)",
           "soft spheres: neighbour skin (cost only; results identical)")


# ---------------------------------------------------------------- event-driven: TC model


def tc_groups(ctx, target):
    groups = defaultdict(list)
    for r in ctx.hard_tc:
        if float(r["target"]) == target:
            groups[(float(r["density"]), float(r["restitution"]), float(r["tc_over_free_time"]))].append(r)
    return groups


def hard_tc_error(ctx):
    if not ctx.hard_tc:
        return None
    groups = tc_groups(ctx, 0.1)
    if not groups:
        return None
    cases = sorted({(d, e) for d, e, _ in groups})
    thresholds = sorted({t for _, _, t in groups})
    header = ["ρ", "e", "exact (t_c = 0): time / Haff's"] + [f"t_c = {fmt(t)} τ" for t in thresholds if t > 0]
    out = []
    plot = {}
    for d, e in cases:
        exact = groups.get((d, e, 0.0), [])
        cooled_exact = [float(r["time_over_haff"]) for r in exact if r["cooled"] == "1"]
        if not cooled_exact:
            continue
        t0, t0_err = mean_and_error(cooled_exact)
        row = [fmt(d), fmt(e), f"{t0:.3f} ± {t0_err:.3f}"]
        series = []
        for t in thresholds:
            if t == 0:
                continue
            runs = [float(r["time_over_haff"]) for r in groups.get((d, e, t), []) if r["cooled"] == "1"]
            elastic = [float(r["elastic_by_tc_fraction"]) for r in groups.get((d, e, t), [])]
            if not runs:
                row.append("stalled")
                continue
            m, m_err = mean_and_error(runs)
            shift = m / t0 - 1
            err = math.hypot(m_err / t0, t0_err * m / t0**2)
            row.append(f"{shift:+.3f} ± {err:.3f} ({np.mean(elastic):.1%} elastic)")
            series.append((t, shift, err, np.mean(elastic)))
        out.append(row)
        plot[(d, e)] = series
    plot_hard_tc(ctx, plot)
    return table(header, out)


def plot_hard_tc(ctx, plot):
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for (d, e), series in sorted(plot.items()):
        if not series:
            continue
        t, shift, err, _ = map(np.array, zip(*series))
        ax.errorbar(t, shift, yerr=err, marker="o", capsize=2, label=f"ρ = {d:g}, e = {e:g}")
    xs = np.logspace(-4, -0.5, 50)
    ax.plot(xs, xs, "k:", label="t_c / τ")
    ax.set_xscale("log")
    finish(ctx, fig, ax, "accuracy_hard_tc",
           "TC threshold t_c / τ (τ: starting mean time between a sphere's collisions)",
           "cooling time to E0/10: TC / exact − 1", "event-driven: what the TC model costs in accuracy",
           legend_size=7)


def hard_tc_collapse(ctx):
    if not ctx.hard_tc:
        return None
    groups = tc_groups(ctx, 1e-3)
    if not groups:
        return None
    out = []
    for (d, e, t), runs in sorted(groups.items()):
        cooled = sum(r["cooled"] == "1" for r in runs)
        events, _ = mean_and_error([float(r["events_per_sphere"]) for r in runs])
        seconds, _ = mean_and_error([float(r["wall_seconds"]) for r in runs])
        reached, _ = mean_and_error([float(r["end_time_over_haff"]) for r in runs])
        out.append([fmt(d), fmt(e), "0 (exact)" if t == 0 else f"{fmt(t)} τ", f"{cooled} of {len(runs)}",
                    f"{reached:.2f}", f"{events:.0f}", f"{seconds:.2f}"])
    return table(["ρ", "e", "t_c", "cooled to E0/1000", "simulated time reached / Haff's time to E0/1000",
                  "events per sphere", "wall-clock s"], out)


def hard_tc_rough(ctx):
    """Rough spheres (β = 0): each threshold's cooling time to E0/10 and T_rot/T_tr there
    against the exact run's, the share of collisions made elastic; and the dense strongly
    inelastic gas cooling on to E0/1000."""
    if not ctx.hard_tc_rough:
        return None
    groups = defaultdict(list)
    for r in ctx.hard_tc_rough:
        groups[(float(r["target"]), float(r["density"]), float(r["restitution"]),
                float(r["tc_over_free_time"]))].append(r)
    out = []
    for (target, d, e, t), runs in sorted(groups.items(), key=lambda kv: (-kv[0][0],) + kv[0][1:]):
        exact = groups.get((target, d, e, 0.0), [])
        cooled = [r for r in runs if r["cooled"] == "1"]
        elastic = np.mean([float(r["elastic_by_tc_fraction"]) for r in runs])
        events, _ = mean_and_error([float(r["events_per_sphere"]) for r in runs])
        label = "0 (exact)" if t == 0 else f"{fmt(t)} τ"
        if not cooled:
            out.append([fmt(d), fmt(e), fmt(target), label, f"0 of {len(runs)}", "stalled", "", "",
                        f"{elastic:.1%}", f"{events:.0f}"])
            continue
        time, time_err = mean_and_error([float(r["time_over_haff"]) for r in cooled])
        ratio, ratio_err = mean_and_error([float(r["rotational_ratio"]) for r in cooled])
        theory = float(cooled[0]["rotational_ratio_theory"])
        exact_cooled = [r for r in exact if r["cooled"] == "1"]
        if t == 0 or not exact_cooled:
            shift = f"{time:.3f} ± {time_err:.3f} (of Haff's)"
            ratio_cell = f"{ratio:.3f} ± {ratio_err:.3f} (theory {theory:.3f})"
        else:
            t0, t0_err = mean_and_error([float(r["time_over_haff"]) for r in exact_cooled])
            r0, r0_err = mean_and_error([float(r["rotational_ratio"]) for r in exact_cooled])
            shift = f"{time / t0 - 1:+.3f} ± {math.hypot(time_err / t0, t0_err * time / t0**2):.3f}"
            ratio_cell = f"{ratio / r0 - 1:+.3f} ± {math.hypot(ratio_err / r0, r0_err * ratio / r0**2):.3f}"
        out.append([fmt(d), fmt(e), fmt(target), label, f"{len(cooled)} of {len(runs)}", shift,
                    ratio_cell, "", f"{elastic:.1%}", f"{events:.0f}"])
    for row in out:
        del row[7]
    return table(["ρ", "e", "cooled to", "t_c", "cooled", "time (exact: / Haff's; TC: / exact − 1)",
                  "T_rot/T_tr there (exact; TC: / exact − 1)", "elastic", "events per sphere"], out)


# ---------------------------------------------------------------- event-driven: runner output


def by_key(rows, *keys):
    groups = defaultdict(list)
    for r in rows:
        groups[tuple(r[k] for k in keys)].append(r)
    return groups


def hard_sampling(ctx):
    if not ctx.hard_sampling:
        return None
    out = []
    groups = by_key(ctx.hard_sampling, "sample_every")
    base = None
    rows = []
    for (every,), runs in sorted(groups.items()):
        seconds = float(np.mean([r["wall_seconds"] for r in runs]))
        rows.append((every, runs, seconds))
        if abs(every - 1) < 1e-12:  # the reference row of the cost column
            base = seconds
    for every, runs, seconds in rows:
        psi_err = np.mean([r["psi8_error"] for r in runs])
        p_err = np.mean([r["pressure_lateral_error"] for r in runs])
        psi_scatter = mean_and_error([r["psi8"] for r in runs])[1]
        p_scatter = mean_and_error([r["pressure_lateral"] for r in runs])[1]
        out.append([fmt(every), f"{np.mean([r['samples'] for r in runs]):.0f}",
                    f"{psi_err:.4f}", f"{psi_scatter * math.sqrt(len(runs)):.4f}",
                    f"{p_err:.4f}", f"{p_scatter * math.sqrt(len(runs)):.4f}",
                    f"{seconds:.2f}", f"{seconds / base:.2f}" if base else "–"])
    n = ctx.hard_sampling[0]["n"]
    rho = ctx.hard_sampling[0]["density"]
    errors = [float(np.mean([r["psi8_error"] for r in runs])) for _, runs, _ in rows]
    front = pareto([(seconds, e) for (_, _, seconds), e in zip(rows, errors)])
    for i, row in enumerate(out):
        row.append("yes" if i in front else "")
    # Recommended: the cheapest interval whose Ψ8 error bar is within 10 % of the finest's.
    finest = errors[0]
    ok = [i for i, e in enumerate(errors) if e <= 1.1 * finest]
    best = min(ok, key=lambda i: rows[i][2]) if ok else None
    plot_hard_sampling(ctx, rows, errors)
    text = (f"N = {n}, ρ = {rho:.3f}, {len(next(iter(groups.values())))} seeds per row.\n\n" +
            table(["collisions per sphere (× N) between samples", "samples", "Ψ8 error bar (block average)",
                   "Ψ8 scatter between seeds", "P_xy/T error bar", "P_xy/T scatter between seeds",
                   "wall-clock s", "cost relative to sampling every 1", "on the Pareto front (cost, Ψ8 error bar)"],
                  out))
    if best is not None:
        text += (f"\n\nCheapest interval whose Ψ8 error bar is within 10 % of the finest sampling's: "
                 f"**{fmt(rows[best][0])} collisions per sphere** ({rows[best][2]:.2f} s against "
                 f"{rows[0][2]:.2f} s).")
    return text


def plot_hard_sampling(ctx, rows, errors):
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    seconds = [r[2] for r in rows]
    ax.plot(seconds, errors, "o-")
    for (every, _, sec), err in zip(rows, errors):
        ax.annotate(f"every {fmt(every)}", (sec, err), textcoords="offset points", xytext=(3, 4), fontsize=7)
    finish(ctx, fig, ax, "accuracy_hard_sampling", "wall-clock s per run", "Ψ8 error bar (block average)",
           "event-driven: sampling interval of Ψ8 and the pressures", legend_size=0)


def hard_length(ctx):
    if not ctx.hard_length:
        return None
    out = []
    series = defaultdict(list)
    for (rho, collisions), runs in sorted(by_key(ctx.hard_length, "density", "collisions_target").items()):
        per_sphere = collisions / runs[0]["n"]
        equilibrated = runs[0]["equilibration_collisions"] / runs[0]["n"]
        psi_err = float(np.mean([r["psi8_error"] for r in runs]))
        p_err = float(np.mean([r["pressure_lateral_error"] for r in runs]))
        psi_sd = float(np.std([r["psi8"] for r in runs], ddof=1)) if len(runs) > 1 else float("nan")
        p_sd = float(np.std([r["pressure_lateral"] for r in runs], ddof=1)) if len(runs) > 1 else float("nan")
        psi_mean = float(np.mean([r["psi8"] for r in runs]))
        seconds = float(np.mean([r["wall_seconds"] for r in runs]))
        out.append([f"{rho:.3f}", f"{equilibrated:.0f}", f"{per_sphere:.0f}", f"{psi_mean:.3f}", f"{psi_err:.4f}", f"{psi_sd:.4f}",
                    f"{p_err:.4f}", f"{p_sd:.4f}", f"{seconds:.2f}"])
        series[rho].append((per_sphere, psi_err, psi_sd, p_err, p_sd))
    plot_hard_length(ctx, series)
    return table(["ρ", "collisions per sphere (× N) equilibrated", "measured", "Ψ8 (mean of seeds)", "Ψ8 error bar (one run)",
                  "Ψ8 scatter between seeds", "P_xy/T error bar", "P_xy/T scatter", "wall-clock s per run"],
                 out)


def plot_hard_length(ctx, series):
    fig, axes = plt.subplots(1, 2, figsize=(9.6, 4.0))
    for rho, points in sorted(series.items()):
        x, psi_err, psi_sd, p_err, p_sd = map(np.array, zip(*sorted(points)))
        for ax, err, sd in [(axes[0], psi_err, psi_sd), (axes[1], p_err, p_sd)]:
            line, = ax.loglog(x, err, "o-", label=f"ρ = {rho:g}: block-averaged error bar")
            ax.loglog(x, sd, "s--", color=line.get_color(), label=f"ρ = {rho:g}: scatter between seeds")
    for ax, name in [(axes[0], "Ψ8"), (axes[1], "P_xy / T")]:
        x = np.array(sorted({p[0] for pts in series.values() for p in pts}))
        if len(x):
            ax.loglog(x, ax.get_ylim()[1] * 0.5 * np.sqrt(x[0] / x), "k:", label="∝ 1/√length")
        ax.set_xlabel("collisions per sphere measured")
        ax.set_ylabel(f"uncertainty of {name}")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=6)
    fig.suptitle("event-driven: run length against the error bars (N = 2048)")
    save(fig, os.path.join(ctx.plots, "accuracy_hard_length.png"))


def hard_boundaries(ctx):
    files = sorted((int(m.group(1)), os.path.join(ctx.data, name)) for name in os.listdir(ctx.data)
                   if (m := re.match(r"boundaries_(\d+)_fit\.csv$", name)))
    if not files:
        return None
    fits = {length: {(r["observable"], r["shape"]): r for r in read_csv(path)} for length, path in files}
    longest = files[-1][0]

    def knots(length, key):
        r = fits[length].get(key)
        if not r:
            return None
        return [(float(r["low"]), float(r["low_error"])), (float(r["high"]), float(r["high_error"]))]

    def window(length, key):
        k = knots(length, key)
        if not k:
            return "–"
        return " – ".join(f"{v:.3f} ± {e:.3f}" for v, e in k)

    def shift(length, key):
        """How far the knots are from the longest run's, in units of the combined error."""
        k, ref = knots(length, key), knots(longest, key)
        if not k or not ref or length == longest:
            return "–"
        return ", ".join(f"{(v - rv) / math.hypot(e, re_):+.1f}σ" for (v, e), (rv, re_) in zip(k, ref))

    out = []
    for length, path in files:
        points_file = path.replace("_fit.csv", ".csv")
        rows = read_csv(points_file) if os.path.exists(points_file) else []
        seconds = sum(float(r["wall_seconds"]) for r in rows)
        collisions = sum(float(r["collisions"]) + float(r["equilibrate"]) for r in rows)
        out.append([f"{length}", window(length, ("psi8", "general")), shift(length, ("psi8", "general")),
                    window(length, ("pressure_lateral", "plateau")),
                    shift(length, ("pressure_lateral", "plateau")),
                    f"{len(rows)}", f"{collisions:.2e}", f"{seconds:.0f}"])
    return table(["collisions per sphere measured (half that equilibrated)", "Ψ8 window (general fit)",
                  f"Ψ8 knots against the {longest} run's", "P_xy/T plateau",
                  f"plateau ends against the {longest} run's", "points", "collisions in all",
                  "wall-clock s (sum over points)"], out)


def hard_skin(ctx):
    if not ctx.hard_skin:
        return None
    out = []
    for r in ctx.hard_skin:
        # The runner's event counts cover equilibration and measurement; its collisions only the
        # measurement.
        collisions = r["collisions"] + r["equilibration_collisions"]
        crossings = (r["events"] - collisions - r["wall_collisions"]) / collisions
        out.append([f"{r['density']:.3f}", "cells" if r["neighbors"] == "cells" else f"list, skin {r.get('skin', '')}",
                    f"{r['collisions_per_second'] / 1e6:.3f}", f"{r['events'] / collisions:.2f}",
                    f"{crossings:.2f}", f"{r['energy_relative_drift']:.1e}"])
    plot_hard_skin(ctx)
    fastest = []
    for rho in sorted({r["density"] for r in ctx.hard_skin}):
        best = max((r for r in ctx.hard_skin if r["density"] == rho), key=lambda r: r["collisions_per_second"])
        what = "cells" if best["neighbors"] == "cells" else f"shell lists with skin {best['skin']:g} σ"
        fastest.append(f"ρ = {rho:.2f}: {what} ({best['collisions_per_second'] / 1e6:.2f} M collisions/s)")
    return (table(["ρ", "neighbours", "M collisions/s", "events per collision",
                   "other events per collision (crossings, stale)", "energy drift"], out) +
            "\n\nThe dynamics are exact with every setting (the energy drift column is rounding), so "
            "the Pareto front is the fastest: " + "; ".join(fastest) +
            ". Single runs, noisy to about ±10 %.")


def plot_hard_skin(ctx):
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for rho in sorted({r["density"] for r in ctx.hard_skin}):
        lists = sorted((r["skin"], r["collisions_per_second"] / 1e6) for r in ctx.hard_skin
                       if r["density"] == rho and r["neighbors"] == "list")
        cells = [r["collisions_per_second"] / 1e6 for r in ctx.hard_skin
                 if r["density"] == rho and r["neighbors"] == "cells"]
        if lists:
            x, y = zip(*lists)
            line, = ax.plot(x, y, "o-", label=f"shell lists, ρ = {rho:.2f}")
            if cells:
                ax.axhline(cells[0], color=line.get_color(), ls=":", label=f"cells, ρ = {rho:.2f}")
    finish(ctx, fig, ax, "accuracy_hard_skin", "shell skin (σ)", "M collisions/s",
           "event-driven: neighbour scheme and skin (cost only; dynamics exact)")


# (benchmark, what it runs, the benchmark it is compared with)
HARD_SCENES = [
    ("BM_EventDriven_Observer<Lists>", "elastic slab, no observer", None),
    ("BM_EventDriven_Observer<ListsMeasured>", "elastic slab, with `CollisionalPressure`",
     "BM_EventDriven_Observer<Lists>"),
    ("BM_EventDriven_Forcing<Lists>", "elastic slab, no forcing (the same scene again)", None),
    ("BM_EventDriven_Forcing<GlobalKickInelastic>", "global kicks, inelastic (e = 0.9)",
     "BM_EventDriven_Forcing<Lists>"),
    ("BM_EventDriven_Forcing<GlobalKickSink>", "global kicks, global sink", "BM_EventDriven_Forcing<Lists>"),
    ("BM_EventDriven_Forcing<LocalKickSink>", "local kicks, global sink", "BM_EventDriven_Forcing<Lists>"),
    ("BM_EventDriven_Forcing<HotWallSink>", "hot wall, global sink", "BM_EventDriven_Forcing<Lists>"),
]


def hard_effects(ctx):
    if not ctx.hard_benchmark:
        return None
    m = ctx.hard_benchmark
    out = []
    for name, label, base in HARD_SCENES:
        b = m.get(name)
        if not b:
            continue
        rate = b["items_per_second"]
        ratio = m[base]["items_per_second"] / rate if base in m else None
        out.append([label, f"`{name}`", f"{rate / 1e6:.3f}", f"{ratio:.2f}" if ratio else "(baseline)",
                    b["repetitions"]])
    return table(["scene", "benchmark", "M collisions/s (median)", "cost relative to the baseline",
                  "repetitions"], out)


# ---------------------------------------------------------------- the page


class Context:
    def __init__(self, data, plots):
        self.data, self.plots = data, plots

        def maybe(name, reader):
            path = os.path.join(data, name)
            return reader(path) if os.path.exists(path) and os.path.getsize(path) > 0 else None
        self.soft_step = maybe("soft_step.csv", read_csv) or []
        self.soft_benchmark = maybe("soft_benchmark.json", benchmark_medians)
        self.hard_tc = maybe("hard_tc.csv", read_csv)
        self.hard_tc_rough = maybe("hard_tc_rough.csv", read_csv)
        self.hard_sampling = maybe("hard_sampling.jsonl", read_jsonl)
        self.hard_length = maybe("hard_length.jsonl", read_jsonl)
        self.hard_skin = maybe("hard_skin.jsonl", read_jsonl)
        self.hard_benchmark = maybe("hard_benchmark.json", benchmark_medians)


# The scripts/accuracy part that measures each block's data.
PART_OF = {"soft-step": "soft-step", "soft-precision": "soft-step", "soft-effects": "soft-benchmark",
           "soft-skin": "soft-benchmark", "hard-tc-error": "hard-tc", "hard-tc-collapse": "hard-tc",
           "hard-tc-rough": "hard-tc-rough",
           "hard-effects": "hard-benchmark"}

BLOCKS = {name: globals()[name.replace("-", "_")] for name in [
    "soft-step", "soft-precision", "soft-effects", "soft-skin", "hard-tc-error", "hard-tc-collapse",
    "hard-tc-rough",
    "hard-sampling", "hard-length", "hard-boundaries", "hard-skin", "hard-effects"]}


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--data", required=True)
    parser.add_argument("--plots", required=True)
    parser.add_argument("--template", required=True)
    parser.add_argument("--page", required=True)
    args = parser.parse_args()
    ctx = Context(args.data, args.plots)
    with open(args.template) as f:
        text = f.read()
    pattern = re.compile(r"(<!-- generated: ([a-z-]+) -->\n)(.*?)(<!-- end generated -->)", re.S)

    def fill(match):
        name = match.group(2)
        if name not in BLOCKS:
            raise SystemExit(f"accuracy_page: unknown generated block '{name}' in {args.template}")
        content = BLOCKS[name](ctx)
        if content is None:
            print(f"accuracy_page: no data for the table '{name}'")
            content = f"(no data for this table: run `scripts/accuracy --only {PART_OF.get(name, name)}`)"
        return match.group(1) + content.rstrip() + "\n" + match.group(4)
    new_text, count = pattern.subn(fill, text)
    if count == 0:
        raise SystemExit(f"accuracy_page: no generated blocks in {args.template}")
    tmp = args.page + ".tmp"
    with open(tmp, "w") as f:
        f.write(new_text)
    os.replace(tmp, args.page)
    print(f"accuracy_page: wrote {args.page} ({count} tables)")


if __name__ == "__main__":
    main()
