"""The reduced chain checked against the paper-scale run: every claim row of the reproduction report, side by side.

Contract: ``comparison_rows(campaign, reference, models)`` joins the claim rows (``analysis.report_rows``) of the
campaign's reference ensembles (``campaign``: ``load_runs`` of the reproduction report's directory) with those of
the paper-scale runs (``reference``: ``load_runs`` of the paper-reference report's directory) by (μ, row key), in
the campaign's order, and gives for each row (``Comparison``):

- the paper's value;
- the campaign at its reference ensemble: mean ± across-seed SE (n seeds), as the reproduction report gives it;
- the campaign corrected to the paper-scale run's settings by the accuracy study's bias models (CORRECTION_RULE);
- the paper-scale run (one seed) with its estimated error (ONE_SEED_ERROR);
- their difference in units of the combined error;
- the paper-scale run's verdict against the paper, under the row's tolerance with that error.

Claims that need several heights (β, α, the prefactor fits, the agreement over heights) cannot be measured by one
run: both sides are also compared at their reference height (``height_entries``). ``table_lines(rows)`` writes the
table; ``write_comparison(report_dir, campaign_dir, ...)`` the report. Pure except ``load_runs`` and
``write_comparison``.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import NamedTuple

import numpy as np

from . import ensemble as E
from .causes import AGAINST_R_C, STUDY_QUANTITY, describe_settings, ensemble_run_settings
from .claims import CLAIMS
from .number_format import fmt_number, fmt_pm
from .paper import PAPER
from .report_rows import Measure, bare_verdict, friction_rows, report_rows
from .verdicts import assess

ONE_SEED_ERROR = ("the paper-scale run has one seed: its error is max(its within-run SE, the campaign's seed sd × "
                  "sqrt(N_campaign / N_paper-scale)), assuming that the scatter between seeds of a mean over N "
                  "particles falls as 1/sqrt(N), as the accuracy study's noise model does (a one-parameter fit of "
                  "that form through its 15° and 30° wedges: the exponent is assumed there, not measured)")
CORRECTION_RULE = ("corrected = campaign − Σ over the study's knobs of [b(the campaign's value) − b(the paper-scale "
                   "run's value)], b the accuracy study's bias model of the row's statistic (measured at H = 12 mm, "
                   "μ = 0.4, on interior means); a value beyond the range the study measured is held at its end "
                   "(named in the row); only rows whose statistic a model measures are corrected. Where the study "
                   "measured the rate on the row's own statistic at the campaign's own scene (its rate scenes: the "
                   "campaign's H and μ, seed-paired), the rate's term is that measurement, with its sign, per end of a "
                   "range and in ln for γ̇_c and the pressure of the |τ|/p peak, and the other knobs' terms are the "
                   "models above without the rate; the friction rows (0.4 − 0) get the rate's term alone, the other "
                   "knobs' bias, shared by both runs, cancelling in the difference")
#: rows whose SE is relative (log units): they are compared in logarithms
LOG_KEYS = frozenset({"gamma_dot_c", "tau_peak_p"})
#: rows whose Measure is in m but whose table shows mm
MM_KEYS = frozenset({"surface_dip", "narrower", "inward", "taller"})
#: rows of fits over several heights: one paper-scale height cannot measure them
SCALING_KEYS = frozenset({"beta_free", "prefactor_law", "prefactor", "prefactor_offset", "agreement", "alpha",
                          "inward_prefactor"})
#: rows shown in %
PERCENT_KEYS = frozenset({"agreement", "agreement_height"})
#: rows whose statistic the accuracy study's models measure: the band's mean stress ratio (μ_eff) and the band's
#: centre (R_c, through the prefactor); not the ν and C ranges, whose ends widen with each cell's noise
#: rather than move with the interior mean the models measure, nor the friction differences (both runs share
#: every reduction, whose bias cancels in their difference; only the rate, whose effect differs with μ, is
#: corrected there, where a rate scene measured the friction row itself)
CORRECTED_KEYS = frozenset({"mu_eff", "tau_over_p", "tau_over_p_high_rate", "prefactor", "prefactor_law",
                            "prefactor_height"})
#: rows whose verdict is the row's own rule, not one assessment of its value (γ̇_c: every criterion and seed)
OWN_RULE_KEYS = frozenset({"gamma_dot_c", "inward_prefactor"})
HEADER = ("the paper says", "μ", "reading", "paper", "campaign (± SE, n)", "campaign corrected (± SE)",
          "paper-scale run (± estimated error)", "difference / combined error", "verdict of the paper-scale run")


class Runs(NamedTuple):
    """The derived data of one report: ensembles by name, scaling by μ, the reference ensemble's name by μ."""
    ensembles: dict
    scaling: dict
    refs: dict
    config: dict


class Entry(NamedTuple):
    """One run's row: the claim, the row key, its reading, the paper's text, the value text, the assessed Measure."""
    claim: str
    key: str
    quantity: str
    paper: str
    text: str
    measure: Measure
    verdict: str


class Comparison(NamedTuple):
    claim: str
    mu: object                  # the friction coefficient, or "0.4 − 0"
    quantity: str
    paper: str
    campaign: str               # the campaign's value text as the reproduction report gives it
    corrected: str
    reference: str
    difference_sigma: float     # (paper-scale − corrected campaign) / combined error; NaN where not measured
    verdict: str                # of the paper-scale run against the paper, with its estimated error


def load_runs(report_dir) -> Runs:
    """The ensembles, scalings and reference ensembles of a report directory's data/ (analysis.rebuild layout)."""
    from .files import open_output
    from .paper_measures import reference_scenes
    from .rebuild import data_files
    from .report import config_summary_from

    ens_paths, scl_paths, _ = data_files(Path(report_dir))
    ens = {k: open_output(p, "ensemble") for k, p in ens_paths.items()}
    scaling = {float(k.removeprefix("mu")): open_output(p, "scaling") for k, p in scl_paths.items()}
    return Runs(ens, scaling, reference_scenes(ens, {}), config_summary_from(next(iter(ens.values()))))


# ----------------------------------------------------------------------------- one run's rows

def _entries(rows, findings) -> list[Entry]:
    return [Entry(r.claim, f.key, r.quantity, r.paper, r.value, f.context["measure"], bare_verdict(r.verdict))
            for r, f in zip(rows, findings, strict=True)]


def height_entries(mu: float, scaling, H_nominal: float) -> list[Entry]:
    """The prefactor a_H = ((R_s − R_c)/R_s)/(H/R_s)^(5/2) and the paper's agreement term 1 − |a_H − 1| at the
    scaling's height whose configured H is ``H_nominal`` (m), each with its error R_c_err/(R_s (H/R_s)^(5/2))."""
    if scaling is None or "H_nominal" not in scaling or not np.isfinite(H_nominal):
        return []
    i = int(np.argmin(np.abs(scaling["H_nominal"].values - H_nominal)))
    shift, law, se = (float(scaling[k].values[i]) for k in ("shift", "shift_law", "shift_se"))
    across = "errors_across_seeds" in scaling and bool(int(scaling["errors_across_seeds"].values[i]))
    n = int(scaling["n_seeds"].values[i]) if across and "n_seeds" in scaling else 1
    a, a_se = shift / law, se / law
    paper = PAPER.get(float(mu), PAPER[0.4 if mu > 0.2 else 0.0])
    H_mm = float(scaling["H"].values[i]) * 1e3
    out = []
    for key, tol_key, quantity, paper_text, value, target in (
            ("prefactor_height", "prefactor", f"a at the reference height (H = {H_mm:.3g} mm): ((R_s − R_c)/R_s) / "
             "(H/R_s)^(5/2)", f"≈ {paper['prefactor']:g}", a, paper["prefactor"]),
            ("agreement_height", "agreement", "the paper's agreement term at the reference height, 1 − |a_H − 1|",
             f"{paper['agreement'] * 100:.0f} %", 1.0 - abs(a - 1.0), paper["agreement"])):
        verdict = assess(tol_key, value, a_se, target)[1]
        text = fmt_pm(value * 100, a_se * 100) + " %" if tol_key == "agreement" else fmt_pm(value, a_se)
        out.append(Entry("prefactor", key, quantity, paper_text, text, Measure(value, a_se, target, n), verdict))
    return out


def run_entries(runs: Runs) -> dict[tuple, Entry]:
    """(μ, key) -> Entry of every claim row of ``runs``' reference ensembles, and of the friction rows where both
    μ ran."""
    out: dict[tuple, Entry] = {}
    for mu in sorted(runs.refs):
        ens, scl, findings = runs.ensembles[runs.refs[mu]], runs.scaling.get(mu), []
        rows = report_rows(mu, ens, scl, runs.config, None, findings)
        for e in _entries(rows, findings) + height_entries(mu, scl, float(ens.attrs.get("fill_height", math.nan))):
            assert (mu, e.key) not in out, f"two rows of key {e.key!r} for μ = {mu:g}: the join needs one"
            out[(mu, e.key)] = e
    findings = []
    rows = friction_rows({mu: runs.ensembles[n] for mu, n in runs.refs.items()}, runs.scaling, None, findings,
                         runs.config)
    for e in _entries(rows, findings):
        assert ("0.4 − 0", e.key) not in out, f"two friction rows of key {e.key!r}: the join needs one"
        out[("0.4 − 0", e.key)] = e
    return out


# ----------------------------------------------------------------------------- the comparison

def measured_ranges(models: dict) -> dict[str, tuple[float, float]]:
    """Per knob (its setting's name; ``f_o`` for the rate), the range of values the accuracy study measured."""
    ref = models["reference"]["settings"]
    out = {k: (min(list(v) + [ref[k]]), max(list(v) + [ref[k]])) for k, v in models["values"].items() if k in ref}
    rates = models.get("rate_inertial", {}).get("f_o_values")
    if rates:
        out["f_o"] = (min(rates), max(rates))
    return out


def held_settings(settings: dict, ranges: dict) -> tuple[dict, list[str]]:
    """``settings`` with each value beyond its measured range held at the range's end, and the knobs held."""
    out, held = dict(settings), []
    for k, v in settings.items():
        if k in ranges and not ranges[k][0] <= v <= ranges[k][1]:
            out[k] = min(max(v, ranges[k][0]), ranges[k][1])
            held.append(f"{k} {v:.3g} held at {out[k]:.3g}")
    return out, held


def _scene_rate_term(models: dict, key: str, context: dict, campaign: dict, reference: dict, mu):
    """(shift per end, the SE of an end, hold texts) of the rate measured on the row's own statistic at the
    campaign's scene: analysis.causes.row_rate_term at the campaign's f_o against the paper-scale run's (the
    shift signed, in the row's units, ln for LOG_KEYS; the SE the larger of the ends'); None where no rate scene
    measures the row or its term cannot be used (``RateTerm.unusable``: then the study's models correct it)."""
    from .causes import row_rate_term

    if "f_o" not in campaign or "f_o" not in reference:
        return None
    r = row_rate_term(models, key, context, mu, campaign["f_o"], reference["f_o"])
    if r is None or r.unusable:
        return None
    held = [f"the rate measured at {r.bias.held}"] if r.bias.held else []
    return r.shift, max(r.se), held


def correction(models: dict | None, key: str, context: dict, campaign: dict | None, reference: dict | None,
               mu=None):
    """(shift to subtract from the campaign's value: a float, or one per end of a range; its SE; knobs held) by
    CORRECTION_RULE, in the row's units (ln for LOG_KEYS); None where no model measures the row's statistic or a
    run's settings are missing. The study's models (CORRECTED_KEYS): each knob's term is the difference of one
    fitted model at two values, its SE by the delta method on that difference (a knob at the same value on both
    sides adds nothing). The rate measured at the campaign's own scene (``models["rate_scenes"]``, at
    ``context["fill_height"]`` and ``mu``) replaces the study's rate model where it measures the row."""
    from .study.predict import RATE_SETTING, knob_bias_differences

    if models is None or not campaign or not reference:
        return None
    rate = _scene_rate_term(models, key, context, campaign, reference, mu)
    study = None
    if key in CORRECTED_KEYS:
        q, factor_of = STUDY_QUANTITY["prefactor" if key == "prefactor_height" else key]
        factor = factor_of(context) * (-1.0 if key in AGAINST_R_C else 1.0)
        if rate is not None:      # the rate is measured at the scene: the study's models for the other knobs only
            campaign = {k: v for k, v in campaign.items() if k != RATE_SETTING}
            reference = {k: v for k, v in reference.items() if k != RATE_SETTING}
        held_ref, held = held_settings(reference, measured_ranges(models))
        held_cam, held_c = held_settings(campaign, measured_ranges(models))
        terms = knob_bias_differences(models, held_cam, held_ref).get(q, {})
        if terms and math.isfinite(factor):
            study = (factor * sum(d for d, _ in terms.values()),
                     abs(factor) * math.sqrt(sum(e * e for _, e in terms.values())),
                     held + [f"campaign's {h}" for h in held_c])
    if rate is None and study is None:
        return None
    if rate is None:
        return study
    shift, se, held = rate
    if study is not None:
        shift = tuple(v + study[0] for v in shift)
        se, held = math.hypot(se, study[1]), held + study[2]
    return (shift[0] if len(shift) == 1 else shift), se, held


def one_seed_error(campaign: Measure, reference: Measure, n_campaign: float, n_reference: float) -> float:
    """ONE_SEED_ERROR: max(the reference's within-run SE, the campaign's seed sd × sqrt(N_c / N_r))."""
    scaled = math.nan
    if campaign is not None and campaign.n >= 2 and np.isfinite(campaign.se) and n_campaign > 0 and n_reference > 0:
        scaled = campaign.se * math.sqrt(campaign.n) * math.sqrt(n_campaign / n_reference)
    own = reference.se if np.isfinite(reference.se) else math.nan
    return float(np.nanmax([own, scaled])) if np.isfinite([own, scaled]).any() else math.nan


def _ends(value) -> np.ndarray:
    return np.asarray(value if isinstance(value, tuple) else (value,), float)


def difference_sigma(key: str, corrected, se_c: float, reference, err: float) -> float:
    """(reference − corrected) / sqrt(se_c² + err²), the larger |·| over a range's two ends; logs for LOG_KEYS."""
    c, r = _ends(corrected), _ends(reference)
    if c.size != r.size or not (np.isfinite(c).all() and np.isfinite(r).all()):
        return math.nan
    if key in LOG_KEYS:
        if (c <= 0).any() or (r <= 0).any():
            return math.nan
        c, r = np.log(c), np.log(r)
    sig = math.hypot(se_c, err)
    if not np.isfinite(sig) or sig <= 0:          # an unknown error on either side: no significance
        return math.nan
    z = (r - c) / sig
    return float(z[np.argmax(np.abs(z))])


def _fmt(key: str, value, se: float) -> str:
    scale, unit = (1e3, " mm") if key in MM_KEYS else (100.0, " %") if key in PERCENT_KEYS else (1.0, "")
    if key in LOG_KEYS:
        return "–".join(fmt_number(v) for v in _ends(value)) + (f" (± {se * 100:.2g} %)" if np.isfinite(se) else "")
    ends = _ends(value) * scale
    if ends.size == 2:
        return f"{fmt_number(ends[0])}–{fmt_number(ends[1])} (± {fmt_number(se * scale, 2)} an end){unit}"
    return fmt_pm(float(ends[0]), se * scale) + unit


def _shifted(key: str, value, shift):
    """The campaign's value less the correction's shift (a float, or one per end), in ln for LOG_KEYS
    (analysis.causes.apply_shift)."""
    from .causes import apply_shift

    return apply_shift(value, shift, key in LOG_KEYS)


def _n_mobile(runs: Runs, mu) -> float:
    names = [runs.refs[m] for m in (runs.refs if mu == "0.4 − 0" else [mu]) if m in runs.refs]
    counts = [E.stat(runs.ensembles[n], "n_mobile").mean for n in names]
    return float(np.nanmean(counts)) if counts else math.nan


def comparison_rows(campaign: Runs, reference: Runs, models: dict | None = None) -> list[Comparison]:
    """The comparison of every claim row (module contract), in the campaign's order, then rows only the
    paper-scale run has."""
    cam, ref = run_entries(campaign), run_entries(reference)
    settings = {side: {mu: ensemble_run_settings(runs.ensembles[n], models) for mu, n in runs.refs.items()}
                for side, runs in (("campaign", campaign), ("reference", reference))}
    out = []
    for mu, key in list(cam) + [k for k in ref if k not in cam]:
        c, r = cam.get((mu, key)), ref.get((mu, key))
        first = c or r
        context = {"R_s": float(reference.ensembles[reference.refs[mu]].attrs.get("R_s", math.nan))
                   if mu in reference.refs else math.nan,
                   "H": E.stat(campaign.ensembles[campaign.refs[mu]], "H_measured").mean
                   if mu in campaign.refs else math.nan}
        side = 0.4 if isinstance(mu, str) else mu        # the friction rows: the frictional runs' settings
        context["fill_height"] = (float(campaign.ensembles[campaign.refs[side]].attrs.get("fill_height", math.nan))
                                  if side in campaign.refs else math.nan)
        corr = correction(models, key, context, settings["campaign"].get(side), settings["reference"].get(side), mu)
        if c is not None and corr is not None and np.isfinite(_ends(c.measure.value)).all():
            shift, se_shift, held = corr
            value_c = _shifted(key, c.measure.value, shift)
            se_c = math.hypot(c.measure.se, se_shift)
            corrected = _fmt(key, value_c, se_c) + (f" (held: {', '.join(held)})" if held else "")
        elif c is not None:
            value_c, se_c, corrected = c.measure.value, c.measure.se, "no model: as measured"
        else:
            value_c, se_c, corrected = math.nan, math.nan, "not in the campaign"
        if r is None:
            out.append(Comparison(first.claim, mu, first.quantity, first.paper, c.text, corrected, "not run",
                                  math.nan, "not run"))
            continue
        err = one_seed_error(c.measure if c else None, r.measure, _n_mobile(campaign, mu), _n_mobile(reference, mu))
        tol_key = {"prefactor_height": "prefactor", "agreement_height": "agreement"}.get(key, key)
        verdict = (f"{r.verdict} (the row's rule, within-run SE)" if key in OWN_RULE_KEYS
                   else assess(tol_key, r.measure.value, err, r.measure.paper)[1])
        ref_text = (_fmt(key, r.measure.value, err) if np.isfinite(_ends(r.measure.value)).all()
                    else "not measured: one height" if key in SCALING_KEYS else "not measured")
        out.append(Comparison(first.claim, mu, first.quantity, first.paper, c.text if c else "not in the campaign",
                              corrected, ref_text, difference_sigma(key, value_c, se_c, r.measure.value, err),
                              verdict))
    return out


def table_lines(rows: list[Comparison]) -> list[str]:
    """``rows`` as a Markdown table under HEADER, the paper's sentence beside the first row of each claim."""
    out = ["| " + " | ".join(HEADER) + " |", "|" + "---|" * len(HEADER)]
    previous = None
    for row in rows:
        claim = CLAIMS.get(row.claim)
        said = "" if claim is None else f"*“{claim.quote}”* ({claim.where})"
        said, previous = ("″", previous) if said and said == previous else (said, said)
        mu = row.mu if isinstance(row.mu, str) else f"{row.mu:g}"
        z = f"{row.difference_sigma:+.1f}" if np.isfinite(row.difference_sigma) else "n/a"
        cells = (said, mu, row.quantity, row.paper, row.campaign, row.corrected, row.reference, z, row.verdict)
        out.append("| " + " | ".join(str(c).replace("|", "\\|") for c in cells) + " |")
    return out


def settings_lines(campaign: Runs, reference: Runs, models: dict | None) -> list[str]:
    """One line per side: the runs' settings as the accuracy study's knobs read them."""
    out = []
    for label, runs in (("campaign", campaign), ("paper-scale run", reference)):
        for mu, name in runs.refs.items():
            s = ensemble_run_settings(runs.ensembles[name], models) or {}
            n = _n_mobile(runs, mu)
            out.append(f"- {label}, μ = {mu:g} ({name}): {describe_settings(s) or 'n/a'}; "
                       f"{fmt_number(n, 3)} mobile particles")
    return out




# ----------------------------------------------------------------------------- the report

#: figures of the paper-scale run that the report shows (Fig. 1 drawn from its snapshots, kept as committed)
SHOWN_FIGURES = ("fig1_snapshots", "fig3_strain_rate")


def disagreement_lines(rows: list[Comparison], limit: float = 2.0) -> list[str]:
    """The rows where the paper-scale run and the corrected campaign differ by more than ``limit`` combined errors."""
    far = [r for r in rows if np.isfinite(r.difference_sigma) and abs(r.difference_sigma) > limit]
    if not far:
        return [f"No row differs by more than {limit:g} combined errors.", ""]
    out = [f"{len(far)} of {sum(np.isfinite(r.difference_sigma) for r in rows)} compared rows differ by more than "
           f"{limit:g} combined errors (paper-scale − corrected campaign):", ""]
    out += [f"- μ = {r.mu if isinstance(r.mu, str) else format(r.mu, 'g')}: {r.quantity}: {r.difference_sigma:+.1f}"
            for r in far]
    return out + [""]


def cost_lines(record: dict | None) -> list[str]:
    """The measured cost of each paper-scale scene from ``run.json``'s ``scenes`` (wall, CPU, peak memory), and each
    scene's ``note`` (how it was run: its segments, what was not measured) below the table."""
    scenes = (record or {}).get("scenes", {})
    if not scenes:
        return []
    out = ["| scene | wall time / min | CPU time / h | peak memory / MB | simulated / s | host | load average |",
           "|---|---|---|---|---|---|---|"]
    notes = []
    for name, rec in sorted(scenes.items()):
        out.append(f"| {name} | {fmt_number(rec.get('wall_s', math.nan) / 60, 3)} | "
                   f"{fmt_number(rec.get('cpu_s', math.nan) / 3600, 3)} | {fmt_number(rec.get('peak_rss_mb'), 4)} | "
                   f"{fmt_number(rec.get('simulated_s'), 3)} | {rec.get('host', 'n/a')} | {rec.get('load', 'n/a')} |")
        if rec.get("note"):
            notes.append(f"- {name}: {rec['note']}")
    return out + [""] + (notes + [""] if notes else [])


def write_comparison(report_dir, campaign_dir, models=None, figure_paths=(), benchmarks=(),
                     run_record: dict | None = None, runs: tuple[Runs, Runs] | None = None):
    """Write ``report_dir``/report.md and .html: the comparison of the campaign (``campaign_dir``'s data) with the
    paper-scale runs (``report_dir``'s data), under the accuracy study's ``models`` (dict, path or None);
    ``runs``: the two (campaign, paper-scale) already loaded by ``load_runs``. Written to temporary names and
    moved into place. Returns (md path, html path)."""

    from .report_html import markdown_to_html
    from .timings import timing_lines

    report_dir, campaign_dir = Path(report_dir), Path(campaign_dir)
    if models is not None and not isinstance(models, dict):
        from .study import load_models

        models = load_models(models)
    campaign, reference = runs or (load_runs(campaign_dir), load_runs(report_dir))
    rows = comparison_rows(campaign, reference, models)
    ran = ", ".join(f"μ = {mu:g} ({name})" for mu, name in reference.refs.items())
    lines = ["# ringshear: the reduced chain against a run at the paper's scale", "",
             "The campaign of the reproduction report runs at a reduced scale; the paper-scale runs here use the "
             "paper's quarter ring, rate and duration, one seed each (both runs' settings below). "
             f"Scenes run: {ran or 'none'}. Every claim row of the reproduction report "
             f"([{campaign_dir.name}](../{campaign_dir.name}/report.md)) is set beside the paper-scale run's.", "",
             "## Runs", ""]
    lines += settings_lines(campaign, reference, models) + [""]
    lines += [f"**Errors.** The campaign: its error as the reproduction report gives it (the across-seed SE). The "
              f"paper-scale run: {ONE_SEED_ERROR}. The difference column is (paper-scale − corrected campaign) "
              "over the two errors in quadrature.", "",
              f"**Correction.** {CORRECTION_RULE}. Models: the accuracy study's (reports/accuracy/data/models.json)."
              if models else "**Correction.** No accuracy models given: the campaign is shown as measured.", ""]
    lines += ["## The claims, side by side", ""] + table_lines(rows) + [""]
    lines += ["## Where the two differ", ""] + disagreement_lines(rows)
    shown = [Path(p) for p in figure_paths if Path(p).stem in SHOWN_FIGURES and Path(p).exists()]
    if shown:
        lines += ["## Figures of the paper-scale run", ""]
        lines += [f"![{p.stem}]({p.relative_to(report_dir) if p.is_relative_to(report_dir) else p})" for p in shown]
        lines += [""]
    cost = cost_lines(run_record)
    if cost or benchmarks:
        lines += ["## Cost, measured", ""] + cost + timing_lines(list(benchmarks)) + [""]
    text = "\n".join(lines) + "\n"
    out_md, out_html = report_dir / "report.md", report_dir / "report.html"
    for path, content in ((out_md, text), (out_html, markdown_to_html(text))):
        tmp = path.with_name(f".{path.name}.part")
        tmp.write_text(content)
        tmp.replace(path)
    return out_md, out_html


__all__ = ["CORRECTION_RULE", "Comparison", "Entry", "HEADER", "ONE_SEED_ERROR", "Runs", "SHOWN_FIGURES",
           "comparison_rows", "correction", "cost_lines", "difference_sigma", "disagreement_lines", "height_entries",
           "held_settings", "load_runs", "measured_ranges", "one_seed_error", "run_entries", "settings_lines",
           "table_lines", "write_comparison"]
