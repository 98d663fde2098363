"""Rendering the accuracy study: the paragraph, the tables and the figures.

Contract: every function takes the ``ringshear.accuracy`` Dataset of compare.compare (and the models of
fit.study_models where they are drawn) and returns text (``summary_paragraph``: the noise floor, what
each knob costs in accuracy and saves in CPU time, the rate question; ``markdown_table``; ``rate_table``:
the rate axis against f_o and I, with per-claim rate independence) or writes a figure (``plot_study``:
each quantity's paired deviation against CPU time per knob, the fitted model beside the points;
``plot_rate``: C and mu_eff against I). Numbers are formatted with analysis.number_format.fmt_number (``n/a``
where not finite). Every verdict uses the seed-paired SE.
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..number_format import fmt_number, fmt_pm_each
from .compare import noise_floor, one_knob_names, points_of
from .measure import QUANTITIES
from .models import ErrorModel
from .knobs import RATE

if TYPE_CHECKING:
    from xarray import Dataset

#: display scale and unit per quantity (lengths in mm)
_SCALE = {q: (1e3, "mm") if QUANTITIES[q].units == "m" else (1.0, "") for q in QUANTITIES}
#: the paper claims the rate table speaks of: (quantity, claim, tolerance key)
RATE_CLAIMS = (
    ("R_c", "band centre follows (R_s - R_c)/R_s = (H/R_s)^(5/2) (eq. 1, Fig. 3)", "tol_R_c"),
    ("W", "band width grows with height, W ~ 0.4 R_c at the surface (Fig. 3)", "tol_W"),
    ("mu_eff", "rate-independent friction |tau| = mu_eff p in the band (Fig. 4)", "tol_mu_eff"),
    ("nu", "volume fraction of the bulk (Fig. 2)", "tol_nu"),
    ("C", "coordination number of the bulk (Fig. 2)", "tol_C"),
    ("g2", "trF = g2 nu C with one g2 (Fig. 2)", "tol_g2"),
)


def _q(ds_row, q: str, key: str = "") -> float:
    return _SCALE[q][0] * float(ds_row[q + key])


def _pm(ds_row, q: str, value: str = "_dev", se: str = "_dev_se", digits: int = 2) -> str:
    return fmt_pm_each(_q(ds_row, q, value), _q(ds_row, q, se), digits)


def summary_paragraph(ds: Dataset, models: dict | None = None) -> str:
    """A short paragraph generated from the numbers: noise floor, cheap and expensive knobs, the rate axis."""
    options = json.loads(ds.attrs["settings"])
    ref = ds.sel(point=ds.attrs["reference"])
    k = options["noise_sigmas"]
    parts = [f"Reference {ds.attrs['reference']} over seeds {ds.attrs['reference_seeds']}: "
             f"{fmt_number(float(ref['cpu_time']))} CPU s per seed "
             f"({fmt_number(float(ref['particle_steps']), 3)} particle-steps). Deviations are means of "
             f"seed-paired differences, their errors the SE across the pairs; within noise means within {k:g} SE."]
    floor = noise_floor(ds)
    if floor:
        parts.append("Noise floor (the reference against itself with other seeds): " + ", ".join(
            f"{QUANTITIES[q].symbol} {fmt_pm_each(_SCALE[q][0] * m, _SCALE[q][0] * s, 2)}"
            f"{(' ' + _SCALE[q][1]) if _SCALE[q][1] else ''}" for q, (m, s) in floor.items() if q != "I_band") + ".")
    for knob in one_knob_names(ds):
        names = points_of(ds, knob)
        texts = []
        for n in names:
            row = ds.sel(point=n)
            worst = max((q for q in QUANTITIES if QUANTITIES[q].tolerance and np.isfinite(float(ref[q]))),
                        key=lambda q: np.nan_to_num(float(row[q + "_score"]), nan=np.inf))
            texts.append(f"{fmt_number(float(row['value']), 4)}: {fmt_number(100 * float(row['cost_ratio']), 2)} % "
                         f"of the CPU time, worst {QUANTITIES[worst].symbol} at "
                         f"{fmt_number(float(row[worst + '_score']), 2)} tolerance "
                         f"({'within' if int(row['within_noise']) else 'outside'} noise)")
        parts.append(f"{knob}: " + "; ".join(texts) + ".")
    rates = points_of(ds, RATE)
    if rates:
        parts.append("Rate axis (paired with its slowest rate): " + "; ".join(
            f"f_o = {fmt_number(float(ds.sel(point=n)['value']), 3)} s-1: "
            + ", ".join(f"{QUANTITIES[q].symbol} {fmt_number(float(ds.sel(point=n)[q + '_score']), 2)}"
                        for q, _, _ in RATE_CLAIMS[:3]) + " tolerances" for n in rates[1:]) + ".")
    return " ".join(parts)


def markdown_table(ds: Dataset) -> str:
    cols = ["point", "seeds", "CPU s", "cost", "particle-steps"] + [
        f"Δ{QUANTITIES[q].symbol}" for q in QUANTITIES] + ["score", "noise", "overlap/a", "energy err"]
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for p in ds["point"].values:
        row = ds.sel(point=p)
        cells = [str(p), str(row["seeds"].values), fmt_number(float(row["cpu_time"])),
                 fmt_number(float(row["cost_ratio"]), 2), fmt_number(float(row["particle_steps"]), 3)]
        cells += [_pm(row, q) for q in QUANTITIES]
        cells += [fmt_number(float(row["score"]), 2), "yes" if int(row["within_noise"]) else "no",
                  fmt_number(float(row["overlap_rel"]), 2), fmt_number(float(row["energy_error"]), 2)]
        lines.append("| " + " | ".join(cells) + " |")
    lines.append("")
    lines.append("Δ: mean of the seed-paired deviations from the paired point (the reference; the rate axis: its "
                 "slowest rate) ± their SE across the pairs (R_c, W in mm). CPU s: median over the seeds of the "
                 "CPU seconds of its jobs (packing, the share of the shear run it needs, fields, bands; a warm "
                 "kernel cache); cost = CPU s / the reference's; score = largest |Δ| / tolerance; noise: every Δ "
                 "within the noise.")
    return "\n".join(lines)


def rate_table(ds: Dataset) -> str:
    """The rate axis: per f_o the band's I and every quantity's value and paired deviation, then per paper
    claim the largest f_o up to which it stays within its tolerance and within noise."""
    names = points_of(ds, RATE)
    if not names:
        return "# Rate axis\n\nNo rate axis in this study.\n"
    options = json.loads(ds.attrs["settings"])
    k = options["noise_sigmas"]
    cols = ["f_o s-1", "I (band median)"] + [f"{QUANTITIES[q].symbol}" for q in QUANTITIES if q != "I_band"]
    lines = ["# Rate axis", "", f"Constant strain; every point with seeds {ds.sel(point=names[0])['seeds'].values}, "
             f"paired with the slowest rate, {names[0]}. Values: mean ± across-seed SE; deviations: "
             "mean ± SE of the seed-paired differences (R_c, W in mm).", "",
             "| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for n in names:
        row = ds.sel(point=n)
        cells = [fmt_number(float(row["value"]), 3), fmt_number(float(row["I_band"]), 3)]
        cells += [f"{_pm(row, q, '', '_se', 3)} (Δ {_pm(row, q)})" for q in QUANTITIES if q != "I_band"]
        lines.append("| " + " | ".join(cells) + " |")
    lines += ["", "## Rate independence per claim", "",
              f"A claim is rate-independent up to the largest f_o such that at every rate up to it the paired "
              f"deviation from the slowest rate is within its tolerance (|Δ| <= tol) and within {k:g} SE of zero "
              "(rate-independent and resolved). `tolerance only`: within tolerance but resolved as nonzero.", "",
              "| claim | quantity | tolerance | up to f_o (tolerance and noise) | up to f_o (tolerance only) |",
              "|---|---|---|---|---|"]
    for q, claim, key in RATE_CLAIMS:
        tol = float(ds.sel(point=names[0])[q + "_tolerance"])
        both = only = float(ds.sel(point=names[0])["value"])
        both_open = only_open = True
        for n in names[1:]:
            row = ds.sel(point=n)
            dev, se = float(row[q + "_dev"]), float(row[q + "_dev_se"])
            in_tol = np.isfinite(dev) and abs(dev) <= tol
            in_noise = np.isfinite(dev) and abs(dev) <= k * np.nan_to_num(se)
            if only_open and in_tol:
                only = float(row["value"])
            else:
                only_open = False
            if both_open and in_tol and in_noise:
                both = float(row["value"])
            else:
                both_open = False
        scale, unit = _SCALE[q]
        tol_text = f"{fmt_number(scale * tol, 2)} {unit}".strip() + (
            f" ({fmt_number(100 * options[key], 2)} %)" if QUANTITIES[q].relative else "")
        lines.append(f"| {claim} | {QUANTITIES[q].symbol} | {tol_text} | {fmt_number(both, 3)} s-1 | "
                     f"{fmt_number(only, 3)} s-1 |")
    return "\n".join(lines) + "\n"


def _style():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams.update({"font.size": 7, "axes.titlesize": 7, "legend.fontsize": 6})
    return plt


def _log_x(ax) -> None:
    import matplotlib.ticker

    ax.set_xscale("log")
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())   # minor labels overlap the major ones


def plot_study(ds: Dataset, models: dict, path) -> Path:
    """Per quantity with a tolerance, the paired deviation ± SE against CPU time, one series per knob, the
    fitted bias model as a line through the knob's points, the tolerance band and the noise floor."""
    plt = _style()
    qs = [q for q in QUANTITIES if QUANTITIES[q].tolerance]
    fig, axes = plt.subplots(2, 3, figsize=(7.2, 5.0), constrained_layout=True)
    ref = ds.sel(point=ds.attrs["reference"])
    knobs = one_knob_names(ds)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    floor = noise_floor(ds)
    for ax, q in zip(axes.flat, qs, strict=False):
        scale, unit = _SCALE[q]
        tol = float(ref[q + "_tolerance"])
        ax.axhspan(-scale * tol, scale * tol, color="0.9", zorder=0)
        if q in floor:
            ax.axhspan(-2 * scale * floor[q][1], 2 * scale * floor[q][1], color="0.75", zorder=0)
        for j, knob in enumerate(knobs):
            names = points_of(ds, knob)
            sel = ds.sel(point=names)
            x, y, e = sel["cpu_time"].values, scale * sel[q + "_dev"].values, scale * sel[q + "_dev_se"].values
            ax.errorbar(x, y, yerr=e, fmt="o", ms=3, color=colours[j % len(colours)], label=knob, capsize=2)
            model = models.get("bias", {}).get(knob, {}).get(q)
            if model is not None:
                m = ErrorModel.from_dict(model)
                var = sel["dt_over_tc"].values if knob == "dt_fraction" else sel["value"].values
                xs = np.linspace(min(var.min(), m.x_ref), max(var.max(), m.x_ref), 30)
                cost = np.interp(xs, np.append(var, m.x_ref), np.append(x, float(ref["cpu_time"])))
                order = np.argsort(cost)
                ax.plot(cost[order], scale * np.asarray(m.predict(xs))[order], "-", lw=0.8,
                        color=colours[j % len(colours)])
        ax.plot([float(ref["cpu_time"])], [0.0], "k*", ms=8)
        if not np.isfinite(float(ref[q])):
            ax.text(0.5, 0.5, f"{QUANTITIES[q].symbol} not measurable in this scene", transform=ax.transAxes,
                    ha="center", va="center")
        _log_x(ax)
        ax.set_xlabel("CPU time per seed / s")
        ax.set_ylabel(f"Δ{QUANTITIES[q].symbol}" + (f" / {unit}" if unit else " / 1"))
    for ax in axes.flat[len(qs):]:
        ax.axis("off")
    handles, labels = axes.flat[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=min(6, max(1, len(labels))), fontsize=7)
    fig.suptitle("seed-paired deviation against cost (★ reference; bands: tolerance, 2 SE noise floor; "
                 "lines: error models)")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=150)
    plt.close(fig)
    return path


def plot_rate(ds: Dataset, path) -> Path:
    """C and mu_eff (mean ± across-seed SE) against the band's median inertial number I over the rate axis."""
    plt = _style()
    names = points_of(ds, RATE)
    fig, axes = plt.subplots(1, 2, figsize=(7.2, 2.8), constrained_layout=True)
    if names:
        sel = ds.sel(point=names)
        for ax, q in zip(axes, ("C", "mu_eff"), strict=True):
            ax.errorbar(sel["I_band"].values, sel[q].values, yerr=sel[q + "_se"].values, fmt="o-", ms=4, capsize=2)
            for n in names:
                row = ds.sel(point=n)
                ax.annotate(f"{fmt_number(float(row['value']), 2)} s⁻¹", (float(row["I_band"]), float(row[q])),
                            textcoords="offset points", xytext=(4, 4), fontsize=6)
            _log_x(ax)
            ax.margins(x=0.15)   # room for the last point's label
            ax.set_xlabel("band median inertial number I / 1")
            ax.set_ylabel(f"{QUANTITIES[q].symbol} / 1")
    fig.suptitle("rate axis at constant strain (labels: f_o); mean ± SE across seeds")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=150)
    plt.close(fig)
    return path
