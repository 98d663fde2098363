"""Reproduction report: the paper's numbers next to the ones ringshear measures, over seed ensembles.

Contract: ``write_report(out_md, ensembles, scaling_by_mu, figure_paths, ...)`` writes the report as
Markdown and, beside it, the same text as a standalone HTML page (``analysis.report_html``: headings with
anchors, the figures embedded), and returns both paths. The report opens with what it finds and ends with
how: after the title, the seeds and a list of contents come

1. the findings: the claims' verdict counts, the verdict of every claim (``verdict_summary_lines``) and the
   headline figure (``HEADLINE_FIGURE``, when among the figures);
2. the friction effects: the rows comparing μ = 0.4 with μ = 0 and the friction shift per height
   (``analysis.report_stats``);
3. one table of claim rows per friction coefficient (``analysis.report_rows``), the scaling fits per height,
   the claims more seeds would resolve, the causes of every claim not reproduced (``analysis.causes``), the
   statements no row tests, the stationarity of every ensemble and the other figures with their captions;
4. the methods: definitions, the verdict rule and tolerances, why a reduced-scale run is not comparable, the
   run's configuration, ensembles and particle number, its measured cost and the stages' wall times
   (``stage_table_lines``: every job counted, as Snakemake counts them).

``config_summary_from(ds)`` reads the run's configuration summary from a dataset's scene. The numbers
are the ensembles' (``analysis.ensemble``: each quantity measured per seed, then averaged); each μ's
reference ensemble is chosen by ``analysis.paper_measures.reference_scenes``. Nothing here reads a
simulation result that was not passed in.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import xarray as xr

from . import ensemble as E
from .causes import cause_lines, ensemble_run_settings
from .claim_measures import MEASURE_DEFINITIONS
from .convergence import STATIONARITY_DEFINITION
from .files import fill_height_of, mu_of, open_output, scene_of
from .number_format import fmt_number, fmt_pm
from .paper import PAPER_MU, PAPER_N_MOBILE
from .paper_measures import PLATEAU_ONSET_DEFINITION, VISCOSITY_JOINT_DEFINITION, reference_scenes
from .report_html import CONTENTS_TITLE, contents_lines, markdown_to_html, read_images, slugify
from .report_rows import bare_verdict, fmt_stat, friction_rows, report_rows, table_lines
from .report_sections import (claim_count_text, convergence_lines, not_tested_lines, particle_number_lines,
                              scaling_height_lines, stage_table_lines, unsteady_flags, verdict_summary_lines)
from .report_stats import friction_shifts
from .scaling import (AGREEMENT_ABOVE_BIN_DEFINITION, ERROR_MODEL_DEFINITION, PREFACTOR_DEFINITION,
                      PREFACTOR_OFFSET_DEFINITION)
from .verdicts import RESOLVE_RULE, SEEDS_ESTIMATE_LIMIT, VERDICT_RULE, reduced_scale_notes, tolerance_notes

#: the figure shown with the findings (the README's too): R_c and W against H with the 5/2 law
HEADLINE_FIGURE = "fig7_scaling"
#: headings the report links to or adds around blocks without one (anchors: analysis.report_html.slugify)
NOT_COMPARABLE_HEADING = "Comparability with the paper"
SCALING_FITS_HEADING = "The 5/2-law fits per height"
FRICTION_SHIFT_HEADING = "Friction shift of the band centre"

#: eq. (6) makes the viscosity's exponents readings of |τ|/p: stated beside the rows
VISCOSITY_IDENTITY = (MEASURE_DEFINITIONS["viscosity_identity"]
                      + ". Every reading is shown; none is chosen because it agrees.")


# ----------------------------------------------------------------------------- friction

def _shift_lines(ensembles: dict) -> list[str]:
    shifts = friction_shifts(ensembles)
    if not shifts:
        return []
    out = ["Friction shift of the surface band centre, R_c(μ = 0.4) − R_c(μ = 0) at the same configured H "
           "(ensemble means ± SE across seeds; within-run SE where one seed), and its significance |shift| / SE:",
           "", "| H set / m | R_c(0) / mm | R_c(0.4) / mm | shift / mm | significance | seeds (0, 0.4) |",
           "|---|---|---|---|---|---|"]
    for H, r0, r4, d, se in shifts:
        sig = f"{abs(d) / se:.1f} SE" if np.isfinite(d) and se > 0 else "n/a"
        out.append(f"| {fmt_number(H)} | {fmt_pm(r0.mean * 1e3, r0.se * 1e3)} | {fmt_pm(r4.mean * 1e3, r4.se * 1e3)} "
                   f"| {fmt_pm(d * 1e3, se * 1e3)} | {sig} | {r0.n}, {r4.n} |")
    out.append("")
    return out


# ----------------------------------------------------------------------------- configuration

def config_summary_from(ds: xr.Dataset) -> dict:
    """A config summary (geometry, wedge, duration, dt, f_o; N if stored) from a dataset's scene attribute."""
    s = scene_of(ds)
    g = s.get("geometry", {})
    out = {"geometry": {k: g[k] for k in ("R_i", "R_s", "R_o") if k in g}}
    if "wedge_angle_deg" in g:
        out["wedge_angle_deg"] = g["wedge_angle_deg"]
    for key, (sec, name) in {"duration": ("shear", "duration"), "f_o": ("shear", "f_o"),
                             "dt": ("numerics", "dt"), "N": ("filling", "n_mobile")}.items():
        value = s.get(sec, {}).get(name)
        if value is not None:
            out[key] = value
    if "n_mobile" in ds.attrs:
        out["N"] = int(ds.attrs["n_mobile"])
    return out


def _seed_counts(ensembles: dict) -> tuple[str, list[int]]:
    counts = sorted({int(ds.attrs.get("n_seeds", ds.sizes.get("seed", 1))) for ds in ensembles.values()})
    seeds = sorted({int(s) for ds in ensembles.values() for s in np.atleast_1d(ds["seed"].values)})
    text = str(counts[0]) if len(counts) == 1 else f"{counts[0]}–{counts[-1]}"
    return text, seeds


def _ensemble_lines(ensembles: dict, refs: dict[float, str]) -> list[str]:
    """Table of the (H, mu) ensembles: mu, configured and measured fill height, seeds, mobile particles, role."""
    if not ensembles:
        return []
    names = sorted(ensembles, key=lambda n: (mu_of(ensembles[n]), fill_height_of(ensembles[n])))
    out = ["| (H, μ) | μ | H set / m | H measured / m (± SE, n) | seeds | N mobile | packings settled | used for |",
           "|---|---|---|---|---|---|---|---|"]
    for n in names:
        ds = ensembles[n]
        H, N = E.stat(ds, "H_measured"), E.stat(ds, "n_mobile")
        role = "tables, Figs. 1–6, scaling" if n in refs.values() else "scaling"
        seeds = ", ".join(str(int(s)) for s in np.atleast_1d(ds["seed"].values))
        out.append(f"| {n} | {mu_of(ds):g} | {fmt_number(fill_height_of(ds))} | {fmt_stat(H, 4)} | {seeds} | "
                   f"{fmt_number(N.mean, 5)} | {_settled_text(ds)} | {role} |")
    return out


SETTLED_NOTE = ("*packings settled*: the seeds whose packing met its settling criterion (kinetic energy below "
                "`preparation.ke_ratio` × elastic energy) before `preparation.max_time`; the others were sheared "
                "from a packing that still moved when its settling stopped.")


def _settled_text(ds) -> str:
    """'2 of 3': the seeds whose packing met its settling criterion before preparation.max_time ('not recorded'
    for ensembles made before the packings' record reached them)."""
    if "packing_settled_per_seed" not in ds:
        return "not recorded"
    flags = np.asarray(ds["packing_settled_per_seed"].values, float)
    known = flags[np.isfinite(flags)]
    if not known.size:
        return "not recorded"
    return f"{int(known.sum())} of {known.size}" + ("" if known.size == flags.size else
                                                   f" ({flags.size - known.size} not recorded)")


def _averaging(ensembles: dict, refs: dict[float, str]) -> str:
    """'a–b (n snapshots)' of the reference ensembles (their window_start/end, n_snapshots attributes)."""
    parts = []
    for name in dict.fromkeys(refs.values()):
        f = ensembles.get(name)
        if f is not None and "window_start" in f.attrs:
            parts.append(f"{float(f.attrs['window_start']):.3g}–{float(f.attrs['window_end']):.3g} "
                         f"({int(f.attrs.get('n_snapshots', 0))} snapshots)")
    parts = list(dict.fromkeys(parts))
    return "; ".join(parts) if parts else "n/a"


def _verdict_counts(rows) -> str:
    counts: dict[str, int] = {}
    for row in rows:
        key = bare_verdict(row[5])
        counts[key] = counts.get(key, 0) + 1
    plural = {"agrees": "agree", "disagrees": "disagree", "inconclusive": "inconclusive",
              "not measured": "not measured"}
    daggers = sum("†" in row[5] for row in rows)
    unsteady = sum("‡" in row[5] for row in rows)
    text = ", ".join(f"{counts[k]} {k if counts[k] == 1 else v}" for k, v in plural.items() if counts.get(k))
    return (text + (f"; {daggers} of them marked † (not comparable at this scale)" if daggers else "")
            + (f"; {unsteady} marked ‡ (built on a run that is not stationary)" if unsteady else ""))


def _unresolved_lines(items: list) -> list[str]:
    if not items:
        return []
    out = ["## Claims this profile cannot resolve", "",
           "Verdicts within 2 SE of the tolerance's edge, with the number of seeds that would resolve them "
           f"({RESOLVE_RULE}):", ""]
    for mu, q, n, need, se, excess in items:
        mu_text = f"μ = {mu:g}" if isinstance(mu, float) else f"μ = {mu}"
        how = (f"more than {SEEDS_ESTIMATE_LIMIT} seeds: the value sits almost on the edge" if need is not None
               and need > SEEDS_ESTIMATE_LIMIT else
               f"about {need} seeds would resolve it" if need is not None else
               "not estimable: one seed has no measured scatter (its SE is within-run)" if n < 2 else
               "not estimable (the value lies on the edge)")
        out.append(f"- {mu_text}, {q}: n = {n}, {fmt_number(abs(excess), 2)} from the edge with SE "
                   f"{fmt_number(se, 2)}; {how}")
    return out + [""]


# ----------------------------------------------------------------------------- report

def write_report(out_md, ensembles: dict, scaling_by_mu: dict, figure_paths, config_summary: dict | None = None,
                 benchmarks=None, accuracy_models=None, run_record: dict | None = None,
                 embed_figures: bool = True) -> tuple[Path, Path]:
    """Write the reproduction report ``out_md`` (Markdown) and ``out_md`` with suffix .html.

    ``ensembles``: (H, mu) id (``H0.02_mu0.4``) -> ringshear.ensemble (Dataset or path); ``scaling_by_mu``:
    mu -> ringshear.scaling; ``figure_paths``: PNG paths to show; ``config_summary``: see
    ``reduced_scale_notes`` (N is filled in from the reference ensembles when absent); ``benchmarks``: Snakemake
    benchmark files results/benchmarks/<stage>/<job>.tsv. The numbers of the tables come from the reference
    ensemble of each mu (``reference_scenes``: fill height closest to 0.037 m × R_o/0.110).
    ``accuracy_models``: the accuracy study's models.json (path or dict), which ``analysis.causes`` uses to
    measure how much of each unreproduced claim the run's reductions explain (without it, the causes are the
    table's hypotheses); ``run_record``: the measured cost of the whole run (``wall_s``, ``cpu_s``,
    ``command``, ``load``; e.g. reports/reproduction/data/run.json), shown with the methods.
    ``embed_figures``: the HTML page carries its figures (data: URIs) and stands alone as one file; False
    links them where they lie beside it (a committed report, whose PNGs are committed already).
    Returns (markdown path, html path).
    """
    out_md = Path(out_md)
    ens = {k: open_output(v, "ensemble") for k, v in (ensembles or {}).items()}
    scaling = {float(k): open_output(v, "scaling") for k, v in (scaling_by_mu or {}).items()}
    refs = reference_scenes(ens, {})
    c = dict(config_summary or {})
    counts = [E.stat(ens[name], "n_mobile").mean for name in refs.values()]
    if "N" not in c and any(np.isfinite(n) for n in counts):
        c["N"] = int(round(max(n for n in counts if np.isfinite(n))))
    notes = reduced_scale_notes(c)

    models = _load_models(accuracy_models)
    mu_sections, all_rows, unresolved, findings, claim_sections, summary = [], [], [], [], [], []
    flags = unsteady_flags(ens, refs, scaling)
    for mu in sorted(set(refs) | set(scaling) | set(PAPER_MU)):
        name = refs.get(mu)
        e, s = (ens.get(name) if name else None), scaling.get(mu)
        lines = [f"## μ = {mu:g}" + (f" (reference ensemble {name})" if name else ""), ""]
        if e is None and s is None:
            mu_sections += lines + [f"No ringshear output for μ = {mu:g}: nothing to compare.", ""]
            continue
        rows = report_rows(mu, e, s, c, unresolved, findings, flags.get(mu))
        claim_sections.append(rows)
        summary.append((f"μ = {mu:g}", rows))
        all_rows += rows
        lines += table_lines(rows) + [""]
        if s is not None and "H" in s.coords:
            excl = [f"H = {float(h):.4g} m: {str(r)}" for h, r, u in zip(s["H"].values, s["reason"].values,
                                                                         s["used"].values, strict=True) if not u]
            if excl:
                lines += ["Heights excluded from the scaling fits:", ""] + [f"- {x}" for x in excl] + [""]
            lines += [f"Scaling errors: {s.attrs.get('error_source', 'n/a')}; {s.attrs.get('ci_method', '')}.", ""]
        mu_sections += lines
    qual = friction_rows({mu: ens[name] for mu, name in refs.items()}, scaling, unresolved, findings, c,
                         {"reference": any(f["reference"] for f in flags.values()),
                          "scaling": any(f["scaling"] for f in flags.values())})
    friction = []
    if qual:
        all_rows += qual
        claim_sections.append(qual)
        summary.append(("μ = 0.4 against 0", qual))
        friction += ["## Friction: μ = 0.4 against μ = 0", ""] + table_lines(qual) + [""]
    shifts = _shift_lines(ens)
    if shifts:
        friction += ([] if friction else [f"## {FRICTION_SHIFT_HEADING}", ""]) + shifts
    scaling_fits = scaling_height_lines(scaling)
    if scaling_fits:
        scaling_fits = [f"## {SCALING_FITS_HEADING}", ""] + scaling_fits
    ref_ds = ens.get(refs.get(0.4) or next(iter(refs.values()), ""))
    # with the rate measured at the rows' own scenes, each μ's findings get its own reference ensemble's settings
    by_mu = ({mu: ensemble_run_settings(ens[name], models) for mu, name in refs.items()}
             if models is not None and "rate_scenes" in models else None)
    causes = cause_lines(findings, models, ensemble_run_settings(ref_ds, models), by_mu)

    figs = [Path(p) for p in (figure_paths or [])]
    headline = next((p for p in figs if p.stem == HEADLINE_FIGURE), None)
    findings_lines = ["## Findings", ""]
    if all_rows:
        findings_lines += [f"**{claim_count_text(claim_sections)}.** Over all rows (a claim has one or more "
                           f"readings, the first its primary one): {_verdict_counts(all_rows)}. A claim's verdict "
                           "is its primary reading's, or *depends on the reading* where another reading reaches "
                           "the opposite verdict.", ""]
    table = verdict_summary_lines(summary)
    if table:
        legend = [text for mark, text in (("†", "† not comparable at this scale"),
                                          ("‡", "‡ built on a run that is not stationary")) if mark in "".join(table)]
        findings_lines += ["Verdict of every claim (its readings are in the tables below" +
                           (f"; marks as its primary reading's: {', '.join(legend)}" if legend else "") + "):", ""]
        findings_lines += table + [""]
    if headline is not None:
        findings_lines += _figure_lines(headline, out_md.parent)
    if len(findings_lines) == 2:
        findings_lines += ["No claim was compared: no ringshear output.", ""]

    others = [p for p in figs if p != headline]
    figure_lines = []
    if others:
        figure_lines += ["## Figures", ""]
        if headline is not None:
            figure_lines += [f"{headline.stem} is shown with the [findings](#findings) above.", ""]
        for p in others:
            figure_lines += _figure_lines(p, out_md.parent)

    results = (findings_lines + friction + mu_sections + scaling_fits + _unresolved_lines(unresolved) + causes
               + not_tested_lines() + convergence_lines(ens, STATIONARITY_DEFINITION) + figure_lines)
    methods = _methods_lines(c, notes, ens, refs, run_record, benchmarks)

    title = "reduced-scale reproduction" if notes else "reproduction"
    n_text, seeds = _seed_counts(ens) if ens else ("0", [])
    head = [f"# ringshear: {title} of Luding, “The effect of friction on wide shear bands”", ""]
    if notes:
        head += ["**This run is reduced-scale**: every number below is indicative; rows marked † are not "
                 f"comparable with the paper ([reasons](#{slugify(NOT_COMPARABLE_HEADING)})).", ""]
    head += [f"**Seeds per (H, μ): {n_text}** (packing seeds {', '.join(map(str, seeds)) or 'n/a'}). Every "
             "number is the mean over the seeds of the value measured in each run; ± is the SE across seeds "
             "(sd/√n) where n ≥ 2, else the within-run SE, which understates the scatter between seeds.", ""]
    body = results + methods
    contents = contents_lines("\n".join(head + [f"## {CONTENTS_TITLE}", ""] + body))
    text = "\n".join(head + [f"## {CONTENTS_TITLE}", ""] + contents + [""] + body) + "\n"
    out_md.parent.mkdir(parents=True, exist_ok=True)
    out_md.write_text(text)
    out_html = out_md.with_suffix(".html")
    out_html.write_text(markdown_to_html(text, images=read_images(text, out_md.parent) if embed_figures else None))
    return out_md, out_html


def _figure_lines(p: Path, base: Path) -> list[str]:
    """A figure's image (its path relative to the report's folder ``base``) and its caption (the .rst beside it,
    when there is one)."""
    lines = [f"![{p.stem}]({_relative(p, base)})", ""]
    cap = p.with_suffix(".rst")
    if cap.exists():
        lines += [cap.read_text().strip().replace("\\|", "|"), ""]  # the .rst escapes bars
    return lines


def _methods_lines(c: dict, notes: list[str], ens: dict, refs: dict[float, str], run_record: dict | None,
                   benchmarks) -> list[str]:
    """The report's methods: definitions, the verdict rule and tolerances, why the run is (not) comparable, the
    run's configuration and ensembles, and its measured cost with the stages' wall times."""
    lines = ["## Methods", "", "### Definitions", "",
             "Window of Fig. 2: 0.03 ≤ r ≤ 0.10 m, 0.005 ≤ z ≤ 0.030 m times R_o/0.110, and at least 7 mm "
             "(times R_o/0.110) below the local free surface and 10 mm from the inner cylinder (the paper's "
             "window ends 7 mm below its surface and 10 mm from its outer wall); "
             "band: γ̇ > 0.02 s-1 times f_o/0.01 s-1 (the paper's γ̇_c; γ̇ is the tensor norm of eq. (3)), in the "
             "cells at least 7 mm below the local free surface, 10 mm from both cylinders and 5 mm above the bottom "
             "(times R_o/0.110; the window's margins, `analysis.paper_measures.in_band`), the one band selection of "
             "every band row. "
             "Within one run, the SE of cell means treats cells as independent.",
             "", f"Definition of the measured {PLATEAU_ONSET_DEFINITION}.",
             "", f"Viscosity exponent: {VISCOSITY_JOINT_DEFINITION}. {VISCOSITY_IDENTITY}",
             "", "Scaling: H is the measured fill height (mean over seeds of the median free-surface height).",
             "", f"Errors of the scaling fits (analysis/scaling.py): {ERROR_MODEL_DEFINITION}.",
             "", f"Prefactor: {PREFACTOR_DEFINITION}. With a free offset: {PREFACTOR_OFFSET_DEFINITION}.",
             "", f"The paper's agreement: {AGREEMENT_ABOVE_BIN_DEFINITION}.", "",
             "### Verdicts and tolerances", "", f"Verdicts ({VERDICT_RULE}); tolerances:", ""]
    lines += [f"- {t}" for t in tolerance_notes()] + ["", f"### {NOT_COMPARABLE_HEADING}", ""]
    if notes:
        lines += ["Why this run is not comparable with the paper in every row (rows marked †):", ""]
        lines += [f"- {n}" for n in notes] + [""]
    else:
        lines += ["The run is at the paper's scale; every row is comparable.", ""]
    n_text, _ = _seed_counts(ens) if ens else ("0", [])
    geom = ", ".join(fmt_number(c.get("geometry", {}).get(k, math.nan)) for k in ("R_i", "R_s", "R_o"))
    lines += ["### Run configuration", "", "| setting | this run | paper |", "|---|---|---|",
              f"| geometry R_i, R_s, R_o / m | {geom} | 0.0147, 0.085, 0.110 |",
              f"| wedge / ° | {c.get('wedge_angle_deg', 'n/a')} | 90 |",
              f"| N mobile (reference ensembles) | {c.get('N', 'n/a')} | {PAPER_N_MOBILE} |",
              f"| N mobile per degree of wedge | {_per_degree(c)} | {PAPER_N_MOBILE / 90:.4g} |",
              f"| seeds per (H, μ) | {n_text} | 1 |",
              f"| duration / s | {c.get('duration', 'n/a')} | > 50 |",
              f"| averaging window / s | {_averaging(ens, refs)} | larger times, typically 40–60 snapshots |",
              f"| dt / s | {c.get('dt', 'n/a')} | n/a |",
              f"| f_o / s-1 | {c.get('f_o', 'n/a')} | 0.01 |", ""]
    table = _ensemble_lines(ens, refs)
    if table:
        lines += ["Ensembles:", ""] + table + ["", SETTLED_NOTE, ""]
    lines += particle_number_lines(c, refs, ens)
    timing = stage_table_lines(benchmarks)
    if run_record or timing:
        lines += ["### Cost and stage wall times", ""]
    if run_record:
        lines += [_run_record_line(run_record), ""]
    if timing:
        lines += ["Wall time of every stage, from the Snakemake benchmark files of the jobs that made these results "
                  "(results/benchmarks/<stage>/; a job shorter than Snakemake's sampling interval has no CPU or "
                  "memory record; the report job's own time is not known while it is written):", ""]
        lines += timing + [""]
    return lines


def _per_degree(c: dict) -> str:
    N, wedge = c.get("N"), c.get("wedge_angle_deg")
    return f"{float(N) / float(wedge):.4g}" if N is not None and wedge else "n/a"


def _load_models(models) -> dict | None:
    if models is None or isinstance(models, dict):
        return models
    from .study import load_models

    return load_models(models)


def _run_record_line(rec: dict) -> str:
    wall, cpu = float(rec.get("wall_s", math.nan)), float(rec.get("cpu_s", math.nan))
    text = f"**Cost of the whole run, measured**: {wall / 60:.0f} min of wall time"
    if math.isfinite(cpu):
        text += f", {cpu / 3600:.2f} h of CPU time"
    if rec.get("cores"):
        text += f" on {rec['cores']} cores"
    if rec.get("load") is not None:
        text += f" (load average {rec['load']} before the run)"
    if rec.get("command"):
        text += f": `{rec['command']}`"
    return text + "."


def _relative(p: Path, base: Path) -> str:
    try:
        return str(p.resolve().relative_to(base.resolve()))
    except ValueError:
        return str(p)
