"""Sections of the reproduction report beyond the claim tables: claim counts, convergence, particle number,
the scaling fits per height, and the statements no row tests.

Contract: pure functions of the report's ensembles (``ringshear.ensemble`` datasets by (H, μ) id), scalings
(by μ) and rows (``analysis.report_rows.Row``), each returning Markdown lines (or, for ``unsteady_flags``, the
‡ flags of the claim rows). ``claim_count_text(sections)`` counts claims, not rows: one per claim and friction
coefficient (``analysis.claims``), the experimental law shown beside them not counted.
``convergence_lines`` gives every (H, μ)'s stationarity over the averaging window (``analysis.convergence``'s
test, carried per seed by the ensembles) and reads the spread of the deepest heights from it.
``particle_number_lines`` compares the particle number per unit wedge angle with the paper's and states what
the paper's N and H imply. ``verdict_summary_lines`` lists every claim once with its verdict per section (the
findings' list). ``stage_table_lines`` is the stages' wall-time table (``analysis.timings``) with every job of
the run counted, as Snakemake counts them: the report job, while it writes the report, and the target rule
``all`` leave no benchmark file. Nothing here reads files but the benchmark files given.
"""
from __future__ import annotations

import math

import numpy as np
import xarray as xr

from . import ensemble as E
from .claims import CLAIMS, DEPENDS, NOT_TESTED
from .files import fill_height_of, mu_of
from .number_format import fmt_duration, fmt_number, fmt_pm
from .paper import PAPER_N_MOBILE
from .report_rows import MARKS, claim_verdicts, per_seed
from .timings import stage_timings, timing_lines

PAPER_WEDGE_DEG = 90.0
PAPER_R_I, PAPER_R_O, PAPER_H = 0.0147, 0.110, 0.037


# ----------------------------------------------------------------------------- claims

def claim_count_text(sections: list[list]) -> str:
    """'31 claims: 12 agree, …' over the row lists of the report's sections (one claim per claim key and section)."""
    counts: dict[str, int] = {}
    total = 0
    for rows in sections:
        for key, verdict in claim_verdicts(rows):
            claim = CLAIMS.get(key)
            if claim is None or not claim.counted:
                continue
            total += 1
            counts[verdict] = counts.get(verdict, 0) + 1
    order = ("agrees", "disagrees", "inconclusive", DEPENDS, "not measured")
    plural = {"agrees": "agree", "disagrees": "disagree"}
    parts = [f"{counts[k]} {plural.get(k, k) if counts[k] != 1 else k}" for k in order if counts.get(k)]
    return f"{total} claims (each claim once per μ it is stated for, once for each friction comparison): " + \
        ", ".join(parts)


def verdict_summary_lines(sections: list[tuple[str, list]]) -> list[str]:
    """A table of every counted claim once, in the report's order: its primary reading (the first row of the
    claim), where the paper states it, and its verdict (``claim_verdicts``, with the primary reading's marks †
    and ‡) in each of ``sections`` ((column heading, rows), e.g. ('μ = 0', rows)); '–' where a section does
    not state the claim. Empty without a counted claim."""
    order: dict[str, str] = {}
    verdicts: dict[tuple[str, int], str] = {}
    for col, (_, rows) in enumerate(sections):
        marks = {}
        for row in rows:
            key = getattr(row, "claim", "")
            if key not in marks:
                marks[key] = "".join(m for m in MARKS if m in row[5])
                order.setdefault(key, row[0])
        for key, verdict in claim_verdicts(rows):
            verdicts[key, col] = verdict + marks.get(key, "")
    keys = [k for k in order if k in CLAIMS and CLAIMS[k].counted]
    if not keys:
        return []
    out = ["| claim (its primary reading) | in the paper | " + " | ".join(h for h, _ in sections) + " |",
           "|---|---|" + "---|" * len(sections)]
    for key in keys:
        cells = [order[key], CLAIMS[key].where] + [verdicts.get((key, col), "–") for col in range(len(sections))]
        out.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    return out


def not_tested_lines() -> list[str]:
    """The paper's statements no row tests, with the reason."""
    out = ["## Statements of the paper that no row tests", ""]
    out += [f"- *“{quote}”*: {why}." for quote, why in NOT_TESTED.items()]
    return out + [""]


# ----------------------------------------------------------------------------- convergence

def _stationary(ds: xr.Dataset) -> np.ndarray:
    """Per seed: 1 stationary, 0 not, NaN not tested (the ensemble's ``stationary_per_seed``; -1 means untested)."""
    values, _ = per_seed(ds, "stationary")
    return np.where(values >= 0, values, np.nan)


def unsteady(ds: xr.Dataset | None) -> bool:
    """Whether a seed of the ensemble ``ds`` failed the stationarity test."""
    return ds is not None and bool(np.any(_stationary(ds) == 0))


def unsteady_flags(ensembles: dict, refs: dict[float, str], scaling: dict) -> dict[float, dict[str, bool]]:
    """Per μ: {'reference': the reference ensemble has a non-stationary seed, 'scaling': a used height has one}."""
    out = {}
    for mu in set(refs) | set(scaling):
        used = set()
        s = scaling.get(mu)
        if s is not None and "used" in s:
            used = {round(float(h), 9) for h, u in zip(s["H_nominal"].values, s["used"].values, strict=True) if u}
        heights = [ds for ds in ensembles.values() if mu_of(ds) == mu and round(fill_height_of(ds), 9) in used]
        out[mu] = {"reference": unsteady(ensembles.get(refs.get(mu, ""))),
                   "scaling": any(unsteady(ds) for ds in heights)}
    return out


def convergence_lines(ensembles: dict, definition: str = "") -> list[str]:
    """The stationarity of every (H, μ): seeds stationary, each seed's drift of the surface R_c and W over the
    averaging window ± its SE, the (H, μ) that are not stationary, and what the deepest height's spread is."""
    names = sorted(ensembles, key=lambda n: (mu_of(ensembles[n]), fill_height_of(ensembles[n])))
    if not any("stationary_per_seed" in ensembles[n] for n in names):
        return ["## Convergence", "", "The ensembles carry no stationarity test (made before the sub-window fits "
                "existed): rerun the bands and ensemble stages.", ""]
    out = ["## Convergence", "", "Surface band centre and width fitted in sub-windows of the run; the stationarity "
           "test per seed: " + (definition or "the drift over the averaging window against its SE") + ".", "",
           "| (H, μ) | stationary seeds | drift of R_c per seed / mm | drift of W per seed / mm |", "|---|---|---|---|"]
    steady_not = []
    for n in names:
        ds = ensembles[n]
        flags = _stationary(ds)
        known = flags[np.isfinite(flags)]
        text = f"{int(known.sum())} of {known.size}" if known.size else "not tested"
        out.append(f"| {n} | {text} | {_drifts(ds, 'surface_R_c_drift')} | {_drifts(ds, 'surface_W_drift')} |")
        if np.any(flags == 0):
            steady_not.append(n)
    out += ["", "Not stationary (at least one seed): " + (", ".join(steady_not) if steady_not else "none") +
            ". Rows built on them are marked ‡.", ""]
    out += _deepest_lines(ensembles, names)
    return out


def _drifts(ds: xr.Dataset, name: str) -> str:
    values, se = per_seed(ds, name)
    if not np.isfinite(values).any():
        return "n/a"
    return ", ".join(fmt_pm(v * 1e3, s * 1e3, 2) if np.isfinite(v) else "n/a" for v, s in zip(values, se, strict=True))


def _deepest_lines(ensembles: dict, names: list[str]) -> list[str]:
    out = []
    for mu in sorted({mu_of(ensembles[n]) for n in names}):
        group = [n for n in names if mu_of(ensembles[n]) == mu]
        if not group:
            continue
        n = max(group, key=lambda k: E.stat(ensembles[k], "H_measured").mean)
        ds = ensembles[n]
        rc, _ = per_seed(ds, "surface_R_c")
        drift, drift_se = per_seed(ds, "surface_R_c_drift")
        flags = _stationary(ds)
        seeds = [int(s) for s in np.atleast_1d(ds["seed"].values)]
        each = ", ".join(f"seed {s}: {fmt_number(r * 1e3, 3)} mm" for s, r in zip(seeds, rc, strict=True))
        spread = (np.nanmax(rc) - np.nanmin(rc)) * 1e3 if np.isfinite(rc).any() else math.nan
        moving = [s for s, f in zip(seeds, flags, strict=True) if f == 0]
        if not np.isfinite(flags).any():
            why = "no seed has a stationarity test"
        elif moving:
            why = (f"seed(s) {', '.join(map(str, moving))} still drift over the averaging window: the spread includes "
                   "the transient, and the ensemble's R_c is not yet the steady band's")
        else:
            resolution = float(np.nanmedian(drift_se)) * 1e3 if np.isfinite(drift_se).any() else math.nan
            if np.isfinite(resolution) and resolution < spread / 2:
                why = (f"every seed is stationary, with drift SEs (median {fmt_number(resolution, 2)} mm) well below "
                       "the spread: the seeds' steady bands differ, the spread is between packings")
            else:
                why = (f"every seed passes the stationarity test, but its drift SE (median {fmt_number(resolution, 2)} "
                       "mm) is not small against the spread: the test cannot tell a transient of that size from "
                       "a steady band, and longer runs (or more sub-window snapshots) would")
        out.append(f"Deepest height, μ = {mu:g} ({n}): surface R_c {each}; spread {fmt_number(spread, 2)} mm; {why}.")
    return out + [""] if out else []


# ----------------------------------------------------------------------------- particle number

def particle_number_lines(config_summary: dict, refs: dict[float, str], ensembles: dict) -> list[str]:
    """N per degree of wedge against the paper's, and what the paper's N and H imply for the particle volume."""
    wedge = float(config_summary.get("wedge_angle_deg", math.nan))
    geom = config_summary.get("geometry", {})
    R_i, R_o = float(geom.get("R_i", math.nan)), float(geom.get("R_o", math.nan))
    out = []
    paper_per_deg = PAPER_N_MOBILE / PAPER_WEDGE_DEG
    for mu, name in sorted(refs.items()):
        ds = ensembles.get(name)
        if ds is None:
            continue
        N, H, nu = (E.stat(ds, q).mean for q in ("n_mobile", "H_measured", "nu_window_mean"))
        if not (np.isfinite(N) and np.isfinite(H) and np.isfinite(wedge)):
            continue
        per_deg = N / wedge
        volume = math.radians(wedge) / 2 * (R_o ** 2 - R_i ** 2) * H
        need = per_deg * PAPER_WEDGE_DEG * PAPER_H / H * (PAPER_R_O ** 2 - PAPER_R_I ** 2) / (R_o ** 2 - R_i ** 2)
        text = (f"μ = {mu:g}: {fmt_number(N, 5)} mobile particles in {wedge:g}° at H = {fmt_number(H * 1e3, 3)} mm, "
                f"{fmt_number(per_deg, 3)} per degree (the paper: {PAPER_N_MOBILE} in 90°, "
                f"{fmt_number(paper_per_deg, 3)} per degree at H ≈ 37 mm). At this run's packing a quarter ring of "
                f"the paper's radii needs about {fmt_number(need, 3)} mobile particles for H = 37 mm")
        if np.isfinite(nu):
            v_ours = nu * volume / N
            v_paper = nu * math.pi / 4 * (PAPER_R_O ** 2 - PAPER_R_I ** 2) * PAPER_H / PAPER_N_MOBILE
            text += (f"; at this run's window density ν = {fmt_number(nu, 3)} the mean particle volume is "
                     f"{fmt_number(v_ours * 1e9, 3)} mm³ here and {fmt_number(v_paper * 1e9, 3)} mm³ for the "
                     "paper's N and H")
        out.append("- " + text + ".")
    if not out:
        return []
    return (["Particle number against fill height:", ""] + out +
            ["", "The paper's N and H do not fit this run's size distribution (radii uniform in 0.5–1.5 mm, a mean "
             "volume of 5.24 mm³): either the paper's size distribution or its definition of H differs. The tables "
             "compare equal fill heights, so the paper's equal-N friction comparison is made here at this run's "
             "equal N; g2 and C, which depend on the size distribution, carry that difference.", ""])


# ----------------------------------------------------------------------------- stage timings

#: the stage of the job that writes the report (its benchmark is written after the report)
REPORT_STAGE = "report"
#: Snakemake's target rule: one job of every run's count, which runs no code and writes no benchmark file
TARGET_RULE = "all"


def stage_table_lines(benchmarks) -> list[str]:
    """``analysis.timings.timing_lines(benchmarks)`` with a row for each job that has no benchmark file: the
    report job, where no benchmark of stage ``REPORT_STAGE`` is among ``benchmarks`` (the workflow's report is
    written before its own benchmark), and Snakemake's target rule ``TARGET_RULE``. Its 'all stages' row counts
    every job, as Snakemake does (``jobs`` of a run record), and sums the recorded wall times. Empty when
    ``benchmarks`` is."""
    lines = timing_lines(benchmarks)
    if not lines:
        return []
    timings = stage_timings(benchmarks)
    extra = []
    if not any(t.stage == REPORT_STAGE for t in timings):
        extra.append(f"| {REPORT_STAGE} | 1 (this job: not recorded while it writes the report) | n/a | n/a | n/a "
                     "| n/a |")
    extra.append(f"| `{TARGET_RULE}` (Snakemake's target rule) | 1 (runs no code, writes no benchmark file) "
                 "| | | | |")
    walls = [t.wall_s for t in timings if np.isfinite(t.wall_s)]
    n_jobs = sum(t.n_jobs for t in timings) + len(extra)
    total = f"| all stages | {n_jobs} | {fmt_duration(sum(walls) if walls else math.nan)} | | | |"
    return [line for line in lines if not line.startswith("| all stages |")] + extra + [total]


# ----------------------------------------------------------------------------- scaling per height

def scaling_height_lines(scaling: dict) -> list[str]:
    """Per μ and height: R_c with the error the fits use, its source, the height's share of the prefactor fit,
    the expected and the measured shift, the agreement's term and whether the shift exceeds a bin."""
    if not scaling:
        return []
    out = ["The 5/2-law fits per height (errors: the larger of the across-seed SE and the within-run SE; share: "
           "the height's part of the prefactor fit's weight):", "",
           "| μ | H / mm | R_c / mm | error from | share of a | expected shift / mm | measured shift / mm | term of "
           "the agreement | above a bin | used |", "|---|---|---|---|---|---|---|---|---|---|"]
    for mu, s in sorted(scaling.items()):
        if "H" not in s.coords:
            continue
        R_s = float(s.attrs.get("R_s", math.nan))
        col = lambda k, s=s: s[k].values if k in s else np.full(s.sizes["H"], np.nan)  # noqa: E731
        err = col("R_c_err")
        floor = col("error_floor_used")
        for i, H in enumerate(s["H"].values):
            src = "within run" if floor[i] == 1 else "across seeds" if np.isfinite(floor[i]) else "n/a"
            out.append(f"| {mu:g} | {fmt_number(float(H) * 1e3, 3)} | {fmt_pm(col('R_c')[i] * 1e3, err[i] * 1e3)} | "
                       f"{src} | {fmt_number(col('prefactor_weight')[i] * 100, 2)} % | "
                       f"{fmt_number(col('shift_law')[i] * R_s * 1e3, 3)} | "
                       f"{fmt_number(col('shift')[i] * R_s * 1e3, 3)} "
                       f"| {fmt_number(col('agreement_term')[i], 2)} | {'yes' if col('above_bin')[i] == 1 else 'no'} "
                       f"| {'yes' if col('used')[i] == 1 else 'no'} |")
    return out + [""]


__all__ = ["REPORT_STAGE", "TARGET_RULE", "claim_count_text", "convergence_lines", "not_tested_lines",
           "particle_number_lines", "scaling_height_lines", "stage_table_lines", "unsteady", "unsteady_flags",
           "verdict_summary_lines"]
