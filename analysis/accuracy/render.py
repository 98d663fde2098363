"""Rendering the accuracy study: the paragraph, the table, the combinations' report and the figure.

Contract: every function takes the ``ringshear.accuracy`` Dataset of compare.compare and returns text
(``summary_paragraph``: which knobs are cheap and which are not, from the numbers;
``combination_sentences`` / ``combinations_report``: the combinations against the default
profile's goal; ``markdown_table``) or writes a figure (``plot_study``). Numbers are formatted with
analysis.verdicts.fmt_number (``n/a`` where not finite).
"""
from __future__ import annotations

import json
import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..verdicts import fmt_number
from .compare import (chosen_combination, classify_knobs, combination_points, component_points,
                      one_knob_names)
from .measure import QUANTITIES
from .point import COMBINATION, knob_legend

if TYPE_CHECKING:
    from xarray import Dataset


def _pct(ratio: float) -> str:
    return "n/a" if not np.isfinite(ratio) else f"{100 * ratio:.0f} %"


def _signed(x: float, digits: int = 2) -> str:
    return "n/a" if not np.isfinite(x) else f"{x:+.{digits}g}"


def summary_paragraph(ds: Dataset) -> str:
    """A short paragraph, generated from the numbers, on which knobs are cheap and which are not."""
    options = json.loads(ds.attrs["settings"])
    verdicts = classify_knobs(ds)
    ref = ds.sel(point=ds.attrs["reference"])
    unit = lambda p: {"1": "", "": ""}.get(u := str(ds["value_units"].sel(point=p).values), " " + u)  # noqa: E731
    parts = [f"Against the reference ({ds.attrs['reference']}, {fmt_number(float(ref['wall_time']))} s of wall time), "
             f"a setting counts as cheaper below {options['cheap_cost_ratio']:g} of that wall time, and a deviation "
             f"within {options['noise_sigmas']:g} combined standard errors reads as noise."]
    cheap = [k for k, v in verdicts.items() if v["verdict"] == "cheap"]
    if cheap:
        parts.append("Cheap (deviation within noise at lower cost): " + "; ".join(
            f"{k} down to {verdicts[k]['best_value']:g}{unit(verdicts[k]['best_point'])} "
            f"({_pct(verdicts[k]['best_cost_ratio'])} of the reference's wall time, largest deviation "
            f"{fmt_number(verdicts[k]['best_sigmas'], 2)} sigma)" for k in cheap) + ".")
    tol = [k for k, v in verdicts.items() if v["verdict"] == "cheap_within_tolerance"]
    if tol:
        parts.append("Cheap within the tolerances but outside the noise: " + "; ".join(
            f"{k} at {verdicts[k]['best_value']:g}{unit(verdicts[k]['best_point'])} "
            f"({_pct(verdicts[k]['best_cost_ratio'])}, {verdicts[k]['worst_quantity']} at "
            f"{fmt_number(verdicts[k]['best_score'], 2)} of its tolerance)" for k in tol) + ".")
    unsure = [k for k, v in verdicts.items() if v["verdict"] == "inconclusive"]
    if unsure:
        parts.append("Inconclusive (within the noise, but the noise is wider than a tolerance; average longer): "
                     + "; ".join(f"{k} at {verdicts[k]['best_value']:g}{unit(verdicts[k]['best_point'])} "
                                 f"({_pct(verdicts[k]['best_cost_ratio'])})" for k in unsure) + ".")
    bad = [k for k, v in verdicts.items() if v["verdict"] == "not_cheap"]
    if bad:
        parts.append("Not cheap (every cheaper setting leaves a tolerance): " + "; ".join(
            f"{k} (at {verdicts[k]['best_value']:g}{unit(verdicts[k]['best_point'])}, "
            f"{_pct(verdicts[k]['best_cost_ratio'])} of the cost, {verdicts[k]['worst_quantity']} is off "
            f"by {fmt_number(verdicts[k]['best_score'], 2)} tolerances)" for k in bad) + ".")
    none = [k for k, v in verdicts.items() if v["verdict"] == "no_saving"]
    if none:
        parts.append("No saving: " + ", ".join(f"{k} (cheapest setting {_pct(verdicts[k]['min_cost_ratio'])})"
                                               for k in none) + ".")
    front = [str(p) for p in ds["point"].values[ds["pareto"].values == 1]]
    parts.append("Pareto front (wall time, error score): " + (", ".join(front) or "empty (no finite score)") + ".")
    failed = [str(p) for p in ds["point"].values[~np.isfinite(ds["score"].values)]]
    if failed:
        parts.append("Not scored (a fit or a cell selection failed): " + ", ".join(failed) + ".")
    parts += combination_sentences(ds)
    return " ".join(parts)


def _dev(row: Dataset, q: str, scale: float) -> str:
    """'+0.31 ± 0.12': a point's deviation of q and its standard error, times scale."""
    return f"{_signed(scale * float(row[q + '_dev']))} ± {fmt_number(scale * float(row[q + '_dev_se']), 2)}"


def combination_sentences(ds: Dataset) -> list[str]:
    """One sentence per combination against the default profile's goal, then the verdict: the cheapest
    combination that meets it, or the closest (smallest largest goal ratio) when none does."""
    combos = combination_points(ds)
    if not combos:
        return []
    options = json.loads(ds.attrs["settings"])
    ref = ds.sel(point=ds.attrs["reference"])
    tau_ref = float(ref["tau_over_p"])
    goal = (f"R_c within {1e3 * options['goal_R_c']:g} mm, |τ|/p within {100 * options['goal_tau_over_p']:g} %, "
            f"cost <= {options['goal_cost_ratio']:g}")
    out = [f"Goal of the default profile: {goal} of the reference."]
    for c in combos:
        d = ds.sel(point=c)
        rel = 100.0 / abs(tau_ref) if tau_ref else math.nan
        missed = []
        if not float(d["goal_cost_ratio"]) <= 1.0:
            missed.append(f"cost {fmt_number(float(d['cost_ratio']), 3)} > {options['goal_cost_ratio']:g}")
        if not float(d["goal_R_c_ratio"]) <= 1.0:
            missed.append(f"R_c off by {fmt_number(1e3 * abs(float(d['R_c_dev'])), 3)} mm > "
                          f"{1e3 * options['goal_R_c']:g} mm")
        if not float(d["goal_tau_over_p_ratio"]) <= 1.0:
            missed.append(f"|τ|/p off by {fmt_number(rel * abs(float(d['tau_over_p_dev'])), 3)} % > "
                          f"{100 * options['goal_tau_over_p']:g} %")
        if not int(d["goal_met"]):
            verdict = "does not meet the goal (" + "; ".join(missed) + ")"
        elif int(d["goal_met_1se"]):
            verdict = "meets the goal, also with one standard error added to its deviations"
        else:
            verdict = "meets the goal, but not with one standard error added to its deviations (at the edge)"
        cpu = (f" (CPU time {fmt_number(float(d['cpu_time']))} s, {fmt_number(float(d['cpu_cost_ratio']), 2)} of the "
               f"reference's)" if np.isfinite(float(d["cpu_cost_ratio"])) else "")
        out.append(f"Combination {c} ({d['settings'].item()}): {fmt_number(float(d['wall_time']))} s, "
                   f"{fmt_number(float(d['cost_ratio']), 2)} of the reference's wall time{cpu}; "
                   f"R_c {_dev(d, 'R_c', 1e3)} mm, W {_dev(d, 'W', 1e3)} mm, "
                   f"|τ|/p {_dev(d, 'tau_over_p', rel)} %: {verdict}.")
    best = chosen_combination(ds)
    if best["meets_goal"]:
        spare = "with one standard error to spare" if best["with_1se"] else "(none with one standard error to spare)"
        out.append(f"Cheapest combination that meets the goal {spare}: {best['point']} "
                   f"({_pct(best['cost_ratio'])} of the reference's cost).")
    elif best["point"] is not None:
        out.append(f"No combination meets the goal; the closest is {best['point']} (largest goal ratio "
                   f"{fmt_number(best['worst_ratio'], 3)}, from {best['worst_goal']}).")
    return out


def combinations_report(ds: Dataset) -> str:
    """Markdown of the combinations: a table of the reference, the combinations and their one-knob parts
    present in the study, and the goal sentences."""
    keep = [ds.attrs["reference"]] + component_points(ds) + combination_points(ds)
    sub = ds.sel(point=list(dict.fromkeys(keep)))
    return ("# Combined settings against the reference\n\n" + markdown_table(sub) + "\n\n"
            + " ".join(combination_sentences(ds)) + "\n")


def markdown_table(ds: Dataset) -> str:
    cols = ["point", "knob", "value", "wall s", "cost", "steps"] + [f"d{q}" for q in QUANTITIES] + [
        "score", "max σ", "noise", "overlap/a", "energy err", "Pareto"]
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for i, p in enumerate(ds["point"].values):
        value = (str(ds["settings"].values[i]) if str(ds["knob"].values[i]) == COMBINATION
                 else fmt_number(float(ds["value"].values[i]), 4))
        row = [str(p), str(ds["knob"].values[i]), value,
               fmt_number(float(ds["wall_time"].values[i])), fmt_number(float(ds["cost_ratio"].values[i]), 2),
               fmt_number(float(ds["particle_steps"].values[i]), 3)]
        for q in QUANTITIES:
            scale = 1e3 if QUANTITIES[q].units == "m" else 1.0
            row.append(f"{fmt_number(scale * float(ds[q + '_dev'].values[i]), 2)} ± "
                       f"{fmt_number(scale * float(ds[q + '_dev_se'].values[i]), 2)}")
        row += [fmt_number(float(ds["score"].values[i]), 2), fmt_number(float(ds["max_sigmas"].values[i]), 2),
                "yes" if ds["within_noise"].values[i] else "no", fmt_number(float(ds["overlap_rel"].values[i]), 2),
                fmt_number(float(ds["energy_error"].values[i]), 2), "●" if ds["pareto"].values[i] else ""]
        lines.append("| " + " | ".join(row) + " |")
    lines.append("")
    lines.append("Deviations from the reference ± their standard error (R_c, W in mm; |τ|/p, ν, C in 1); "
                 "cost = wall time / the reference's; score = largest |deviation| / tolerance; "
                 "noise: every deviation within the noise."
                 + (f" A combination's value lists its knobs by point-name tag ({knob_legend()})."
                    if combination_points(ds) else ""))
    return "\n".join(lines)


def plot_study(ds: Dataset, path) -> Path:
    """Error score and |deviation|/sigma against wall time, one curve per knob (through the reference),
    Pareto front marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    options = json.loads(ds.attrs["settings"])
    ref = ds.attrs["reference"]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    knobs = one_knob_names(ds)
    combos = combination_points(ds)
    rsel = ds.sel(point=ref)
    finite = lambda a: np.where(np.isfinite(a), a, np.nan)  # noqa: E731 - inf (failed fit) is not drawn
    for name, ax, ylabel, line in (("score", axes[0], "error score (max |deviation| / tolerance)", 1.0),
                                   ("max_sigmas", axes[1], "max |deviation| / standard error",
                                    options["noise_sigmas"])):
        for k in knobs:
            sel = ds.where(ds["knob"] == k, drop=True)
            x = np.append(sel["wall_time"].values, float(rsel["wall_time"]))
            y = finite(np.append(sel[name].values, float(rsel[name])))
            order = np.argsort(x)
            ax.plot(x[order], y[order], "o-", label=k, ms=4)
        for j, c in enumerate(combos):
            csel = ds.sel(point=c)
            x, y = float(csel["wall_time"]), finite(float(csel[name]))
            ax.plot([x], [y], "D", color="crimson", ms=7, mec="k", label="combinations" if j == 0 else None)
            ax.annotate(c.removeprefix("acc_combo"), (x, y), textcoords="offset points", xytext=(5, 4),
                        fontsize=7, color="crimson")
        if combos:
            ax.axvline(options["goal_cost_ratio"] * float(rsel["wall_time"]), color="crimson", lw=0.8, ls="--",
                       label=f"goal: {options['goal_cost_ratio']:g} x the reference's cost")
        ax.plot([float(rsel["wall_time"])], [finite(float(rsel[name]))], "k*", ms=12, label="reference")
        if name == "score" and int(ds["pareto"].sum()) > 0:
            front = ds.where(ds["pareto"] == 1, drop=True)
            order = np.argsort(front["wall_time"].values)
            ax.step(front["wall_time"].values[order], front["score"].values[order], "k--", where="post", lw=1,
                    label="Pareto front")
            ax.plot(front["wall_time"].values, front["score"].values, "o", mfc="none", mec="k", ms=10)
        ax.axhline(line, color="grey", lw=0.8, ls=":")
        if np.any(np.isfinite(ds["wall_time"].values) & (ds["wall_time"].values > 0)):
            ax.set_xscale("log")
            ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())   # minor labels overlap
        ax.set_xlabel("wall time to produce the point, s")
        ax.set_ylabel(ylabel)
    axes[0].legend(fontsize=7)
    fig.suptitle("accuracy against cost, one knob changed per curve"
                 + ("; combined settings as diamonds" if combos else ""))
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
