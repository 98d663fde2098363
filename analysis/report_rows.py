"""The claim rows of the reproduction report: each of the paper's claims, the sentence it rests on, ringshear's
readings of it and their verdicts.

Contract: ``report_rows(mu, ens, scaling, ...)`` gives, for one friction coefficient, the ``Row`` of every reading
of every claim of ``analysis.claims.CLAIMS`` with scope 'mu' (and 'frictional' for μ > 0): reading | paper |
ringshear (± SE, n) | deviation | tolerance | verdict, and the claim's key. ``friction_rows(refs, scalings, ...)``
gives the claims that compare μ = 0.4 with μ = 0. A claim's first reading is its primary one (fixed here, not
chosen by its result); ``claim_verdicts(rows)`` makes one verdict per claim (``analysis.claims.claim_verdict``).
``table_lines(rows)`` writes rows as a Markdown table with the paper's sentence beside the first reading of each
claim. Every number is an ensemble mean over the seeds of a value measured per run; its SE is the across-seed SE
when n >= 2, else the within-run SE, which the row says understates the scatter (``fmt_stat``, ``seeds_note``).
Scaling rows use the scaling fits' errors (``analysis.scaling``). The paper's values come from ``analysis.paper``,
the tolerances and verdicts from ``analysis.verdicts``. A trailing † marks a row that the run's reduced scale makes
not comparable, ‡ a row built on runs whose surface band was not stationary over the averaging window.
Inconclusive rows are collected as ``Unresolved`` for the list of claims more seeds would resolve, every row as an
``analysis.causes.Finding`` for the report's causes (its context holds the ``Measure``, the radius R_s, the measured
H and the nominal ``fill_height``, m). ``row_measures(mu, ens)`` and ``friction_row_measures(e0, e4)`` give
{row key: Measure} alone. Nothing here writes the report.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import xarray as xr

from . import ensemble as E
from .causes import Finding
from .claims import CLAIMS, claim_verdict
from .files import fill_height_of
from .number_format import fmt_number, fmt_pm
from .paper import (BETA_EXPERIMENT, GAMMA_DOT_BAND, PAPER, STRESS_STRAIN_ANGLE_DEG, TAU_OVER_P_PEAK_P,
                    band_threshold, fig2_threshold, paper_scale, rate_scale)
from .report_stats import stat_difference
from .verdicts import assess, deviation, not_comparable, range_agreement, reduction_kinds, seeds_to_resolve


class Row(NamedTuple):
    quantity: str      # the reading: what ringshear measures
    paper: str         # the paper's value
    value: str         # ringshear's value ± SE (n)
    deviation: str
    tolerance: str
    verdict: str       # with † (not comparable at this scale) and ‡ (not stationary) where they apply
    claim: str = ""    # key of analysis.claims.CLAIMS


TABLE_HEADER = ("the paper says", "reading", "paper", "ringshear (± SE, n seeds)", "deviation", "tolerance",
                "verdict")
WITHIN_RUN_NOTE = "within-run SE, understates the scatter"
MARKS = (" †", " ‡")
#: rows whose definition carries a known systematic of the size of the deviation (analysis.causes gives it)
KNOWN_SYSTEMATIC = {"g2": "C's size weighting alone moves g2 by about this much (see the causes)"}
#: the plateau criteria over which γ̇_c is given as a range (the relative deviation from the plateau)
GAMMA_DOT_C_CRITERIA = {0.1: "gamma_dot_c_paper_dev10", 0.2: "gamma_dot_c_paper_dev20",
                        0.3: "gamma_dot_c_paper_dev30"}


class Measure(NamedTuple):
    """What a row's verdict was assessed on (``analysis.verdicts.assess``), kept in its finding's context."""
    value: float | tuple   # the value, or (low, high) for a range row
    se: float              # its SE in the units the row's tolerance reads (log units for γ̇_c)
    paper: object          # the paper's value the tolerance compares with (None for a sign test)
    n: int                 # seeds


class Unresolved(tuple):
    """(mu, quantity, n, seeds that would resolve it or None, SE, distance from the tolerance's edge)."""


def bare_verdict(verdict: str) -> str:
    """The verdict without its marks † and ‡."""
    for mark in MARKS:
        verdict = verdict.replace(mark, "")
    return verdict


def seeds_note(st: E.Stat) -> str:
    """' (n = 3)', or ' (n = 1: within-run SE, …)' where the SE is not across seeds; '' without a value."""
    if st.n == 0:
        return ""
    return f" (n = {st.n})" if st.across_seeds else f" (n = {st.n}: {WITHIN_RUN_NOTE})"


def fmt_stat(st: E.Stat, digits: int = 3) -> str:
    """'mean ± SE (n = …)' of an ensemble's ``Stat``, saying when the SE is within one run."""
    return fmt_pm(st.mean, st.se, digits) + seeds_note(st)


def per_seed(ens: xr.Dataset | None, name: str) -> tuple[np.ndarray, np.ndarray]:
    """(values, within-run SEs) of quantity ``name`` per seed (NaN arrays where the ensemble lacks it)."""
    n = int(ens.sizes.get("seed", 1)) if ens is not None else 0
    if ens is None or f"{name}_per_seed" not in ens:
        return np.full(n, math.nan), np.full(n, math.nan)
    se = ens[f"{name}_per_seed_se"].values if f"{name}_per_seed_se" in ens else np.full(n, math.nan)
    return np.asarray(ens[f"{name}_per_seed"].values, float), np.asarray(se, float)


def seed_stat(values, run_se=None) -> E.Stat:
    """The ``Stat`` of per-seed ``values`` (a quantity derived per seed, e.g. a difference of two measures)."""
    v = np.asarray(values, float)
    st = E.seed_statistics(v, None if run_se is None else np.asarray(run_se, float))
    mean, se, n, sd, rse = (float(st[k]) for k in ("mean", "se", "n", "sd", "run_se"))
    across = bool(n >= 2 and np.isfinite(se))
    return E.Stat(mean, se if across else rse, int(n), sd, rse, across)


def _stationary_note(unsteady: bool) -> str:
    return " ‡" if unsteady else ""


class _Rows:
    """Collects rows, their findings and the unresolved ones (see report_rows)."""

    def __init__(self, mu, kinds, unresolved, findings, context):
        self.mu, self.kinds, self.unresolved, self.findings, self.context = mu, kinds, unresolved, findings, context
        self.rows: list[Row] = []

    def add(self, claim, key, quantity, paper_text, value_text, dev_text, value, se, ref, n=0, unsteady=False,
            verdict=None, excess=None):
        tol, ver, exc = assess(key, value, se, ref)
        if verdict is not None:
            ver, exc = verdict, (exc if excess is None else excess)
        marks = (" †" if not_comparable(key, self.kinds) else "") + _stationary_note(unsteady)
        self.rows.append(Row(quantity, paper_text, value_text, dev_text, tol, ver + marks, claim))
        if self.findings is not None:
            value_1 = value if not isinstance(value, tuple) else math.nan
            self.findings.append(Finding(self.mu, key, quantity, ver, exc,
                                         dict(self.context, value=value_1, measure=Measure(value, se, ref, n))))
        if ver == "inconclusive" and self.unresolved is not None:
            self.unresolved.append(Unresolved((self.mu, quantity, n, seeds_to_resolve(exc, se, n) if n >= 2 else None,
                                               se, exc)))


def beyond(st: E.Stat, bound: float, unit: str = "", scale: float = 1.0) -> str:
    """'-0.012 m-1 from 0 (3.1 SE)': the value's distance from a bound and its size in SEs."""
    if not np.isfinite(st.mean):
        return "not measured"
    d = (st.mean - bound) * scale
    text = f"{fmt_number(d, 2)}{unit} from {fmt_number(bound * scale)}"
    if np.isfinite(st.se) and st.se > 0:
        text += f" ({abs(st.mean - bound) / st.se:.1f} SE)"
    return text


# ----------------------------------------------------------------------------- per friction coefficient

def report_rows(mu: float, ens: xr.Dataset | None, scaling: xr.Dataset | None,
                config_summary: dict | None = None, unresolved: list | None = None,
                findings: list | None = None, unsteady: dict | None = None) -> list[Row]:
    """The rows of every claim of scope 'mu' (and 'frictional' for μ > 0) for one friction coefficient, from its
    reference ensemble ``ens`` and its ``scaling`` (see the module contract). ``unsteady``: {'reference': bool,
    'scaling': bool}, whether the reference ensemble (or a height of the scaling) has a seed whose surface band
    was not stationary: its rows are marked ‡."""
    paper = PAPER.get(float(mu), PAPER[0.4 if mu > 0.2 else 0.0])
    kinds = reduction_kinds(config_summary)
    flags = dict(unsteady or {})
    context = {"R_s": float(ens.attrs.get("R_s", math.nan)) if ens is not None else math.nan,
               "H": E.stat(ens, "H_measured").mean if ens is not None else math.nan,
               "fill_height": fill_height_of(ens) if ens is not None else math.nan}
    out = _Rows(float(mu), kinds, unresolved, findings, context)
    if ens is not None:
        _field_rows(out, mu, ens, paper, bool(flags.get("reference")))
    if scaling is not None:
        _scaling_rows(out, scaling, paper, bool(flags.get("scaling")))
    return out.rows


def _field_rows(out: _Rows, mu: float, ens: xr.Dataset, paper: dict, unsteady: bool) -> None:
    st = lambda name: E.stat(ens, name)  # noqa: E731
    add = lambda *a, **k: out.add(*a, unsteady=unsteady, **k)  # noqa: E731
    if st("window_cells").n > 0:
        win = f" (window ×{paper_scale(ens):.3g}, {fmt_number(st('window_cells').mean, 3)} cells)"
        for key, name in (("nu", "ν"), ("C", "C")):
            lo, hi = st(f"{key}_min"), st(f"{key}_max")
            se = max(lo.se, hi.se) if np.isfinite(lo.se) and np.isfinite(hi.se) else math.nan
            add(f"{key}_range", key, f"{name} range" + win, f"{paper[key][0]}–{paper[key][1]}",
                f"{fmt_number(lo.mean)}–{fmt_number(hi.mean)} (SE of an end ~{fmt_number(se, 2)}){seeds_note(lo)}",
                range_agreement(lo.mean, hi.mean, *paper[key]), (lo.mean, hi.mean), se, paper[key], lo.n)
        g2 = st("g2")
        add("g2", "g2", "g2 = trF/(νC), least squares through 0 in the window", f"≈ {paper['g2']}", fmt_stat(g2),
            deviation(g2.mean, g2.se, paper["g2"], systematic=KNOWN_SYSTEMATIC["g2"]), g2.mean, g2.se,
            paper["g2"], g2.n)
        for key, name in (("nu", "ν"), ("C", "C"), ("trF", "trF")):
            s = st(f"{key}_dz_slope")
            add("decrease_with_height", f"{key}_dz", f"slope d{name}/dz over the window cells / m-1", "< 0",
                fmt_stat(s), beyond(s, 0.0), s.mean, s.se, None, s.n)
        for key, name in (("nu", "ν"), ("C", "C"), ("trF", "trF")):
            s = st(f"{key}_band_contrast")
            add("lower_in_band", f"{key}_band", f"{name} in the band − {name} outside it (window cells)", "< 0",
                fmt_stat(s), beyond(s, 0.0), s.mean, s.se, None, s.n)
        s = st("p_dz_slope")
        add("pressure_trF", "p_dz", "slope dp/dz over the window cells / Pa m-1", "< 0", fmt_stat(s), beyond(s, 0.0),
            s.mean, s.se, None, s.n)
        s = st("p_trF_spearman")
        add("pressure_trF", "p_trF", "rank correlation of p and trF over the window cells", "> 0", fmt_stat(s),
            beyond(s, 0.0), s.mean, s.se, None, s.n)
    if st("band_cells").n > 0:
        _band_rows(out, mu, ens, paper, add)
    _band_shape_rows(out, mu, ens, paper, add)


def _band_rows(out: _Rows, mu: float, ens: xr.Dataset, paper: dict, add) -> None:
    st = lambda name: E.stat(ens, name)  # noqa: E731
    thr = band_threshold(ens)
    band = (f" (γ̇ > {thr:.3g} s-1, 7 mm below the surface and 10 mm from the walls; "
            f"{fmt_number(st('band_cells').mean, 3)} cells)")
    ref = paper["tau_over_p"]
    v, psi, raw = st("tau_over_p"), st("psi_deg"), st("tau_over_p_unmasked")
    extra = f"; ψ = {fmt_number(psi.mean, 3)}°" if np.isfinite(psi.mean) else ""
    if np.isfinite(raw.mean):
        extra += f"; with the surface layer and the walls: {fmt_number(raw.mean, 3)}"
    add("tau_over_p", "tau_over_p", "mean |τ|/p over the band" + band, f"≈ {ref:g} (ψ ≈ {paper['psi_deg']:g}°)",
        fmt_stat(v) + extra, deviation(v.mean, v.se, ref), v.mean, v.se, ref, v.n)
    m = st("mu_eff")
    add("tau_over_p", "mu_eff", "μ_eff of |τ| = μ_eff p through 0 over the band (Fig. 4's line)", f"{ref:g}",
        fmt_stat(m), deviation(m.mean, m.se, ref), m.mean, m.se, ref, m.n)
    h = st("plateau_tau_over_p")
    add("tau_over_p", "tau_over_p_high_rate",
        f"median |τ|/p of the interior cells with γ̇ ≥ {fig2_threshold(ens):.3g} s-1 (“as long as the strain rate "
        "is large enough”)", f"≈ {ref:g}", fmt_stat(h), deviation(h.mean, h.se, ref), h.mean, h.se, ref, h.n)
    _gamma_dot_c_row(out, ens, add)
    s = st("tau_over_p_peak_p")
    se_log = s.se / s.mean if s.mean > 0 else math.nan
    add("tau_over_p_variation", "tau_peak_p", "p of the largest median |τ|/p over the band's p bins / Pa",
        f"{TAU_OVER_P_PEAK_P:g} Pa", fmt_stat(s) + f"; spread of the bin medians "
        f"{fmt_number(st('tau_over_p_p_variation').mean * 100, 2)} % of their mean", deviation(s.mean, s.se,
                                                                                           TAU_OVER_P_PEAK_P),
        s.mean, se_log, TAU_OVER_P_PEAK_P, s.n)
    rho_i, _ = per_seed(ens, "tau_over_p_I_spearman")
    rho_p, _ = per_seed(ens, "tau_over_p_p_spearman")
    d = seed_stat(np.abs(rho_i) - np.abs(rho_p))
    add("tau_over_p_variation", "tau_I_vs_p", "|rank corr. of |τ|/p with I| − |with p| over the band",
        "< 0 (“less clearly with I”)", fmt_stat(d) + f"; with p {fmt_number(np.nanmean(rho_p), 2)}, with I "
        f"{fmt_number(np.nanmean(rho_i), 2)}", beyond(d, 0.0), d.mean, d.se, None, d.n)
    target = paper["viscosity_exponent"]
    cells = f"{fmt_number(st('viscosity_cells').mean, 3)} cells"
    for key, name, text in (
            ("viscosity_1var", "viscosity_exponent", "slope of ln(|τ|/γ̇) against ln I over the band (what Fig. 6 "
                                                     "plots)"),
            ("viscosity", "viscosity_I_exponent_joint", f"exponent of I at fixed p, joint fit on ln I and ln p "
                                                        f"({cells}); by eq. (6) it is −1 + ∂ln(|τ|/p)/∂ln I"),
            ("viscosity_columns", "viscosity_column_slope", "median slope along the columns of cells vertically "
                                                            "above each other (Fig. 6's solid lines)")):
        v = st(name)
        dev = deviation(v.mean, v.se, target)
        if key == "viscosity":
            dev += f"; corr(ln I, ln p) = {fmt_number(st('viscosity_corr_logI_logp').mean, 2)}"
        add("viscosity_I", key, text, "≈ −1 (∝ I^-1)", fmt_stat(v), dev, v.mean, v.se, target, v.n)
    target = paper["viscosity_p_exponent"]
    for key, name, text in (
            ("viscosity_p", "viscosity_p_exponent", "slope of ln(|τ|/γ̇) against ln p over the band"),
            ("viscosity_p_joint", "viscosity_p_exponent_joint", "exponent of p at fixed I, joint fit; by eq. (6) "
                                                                "it is ½ + ∂ln(|τ|/p)/∂ln p")):
        v = st(name)
        add("viscosity_p", key, text, "1 (∝ p)", fmt_stat(v), deviation(v.mean, v.se, target), v.mean, v.se,
            target, v.n)
    s = st("stress_strain_angle_deg")
    lo, hi = STRESS_STRAIN_ANGLE_DEG
    add("stress_colinear", "stress_angle", "median axis angle between (σ_rφ, σ_zφ) and (d1, d2) over the band / °",
        f"a few degrees ({lo:g}–{hi:g}°)", fmt_stat(s), deviation(s.mean, s.se, (lo + hi) / 2), s.mean, s.se,
        (lo + hi) / 2, s.n)
    s = st("stress_strain_angle_rate_spearman")
    add("stress_colinear", "stress_angle_rate", "rank correlation of that angle with γ̇ over the band",
        "< 0 (more co-linear at larger rate)", fmt_stat(s), beyond(s, 0.0), s.mean, s.se, None, s.n)
    s = st("tilt_centre_minus_Rc_deg")
    add("tilt_centre", "tilt_centre", "θ at the band centre − the angle of the centre line, arctan(−dR_c/dz), "
        "median over heights / °", "0 (γ̂ normal to the centre line)",
        fmt_stat(s) + f"; θ at the centre {fmt_number(st('tilt_centre_deg').mean, 3)}°, of the line "
        f"{fmt_number(st('tilt_from_Rc_deg').mean, 3)}°", beyond(s, 0.0, "°"), s.mean, s.se, 0.0, s.n)
    s = st("tilt_band_deg")
    add("tilt_horizontal", "tilt_horizontal", "median θ = arccos(d1/γ̇) over the band / °", "between 5° and 85°",
        fmt_stat(s), beyond(s, 45.0, "°"), s.mean, s.se, 45.0, s.n)
    if mu > 0:
        for key, name, text in (("spin", "spin_gamma_angle_deg", "median axis angle between the mean spin "
                                 "(ω_r, ω_z) and γ̂ over the band / °"),
                                ("spin_rel", "spin_gamma_angle_rel_deg", "the same with the local rotation removed, "
                                 "(ω_r, ω_z − Ω(r, z)) / °")):
            s = st(name)
            add("spin", key, text, "≈ 0 (parallel to γ̂)", fmt_stat(s), beyond(s, 30.0, "°"), s.mean, s.se, None,
                s.n)


def _gamma_dot_c_row(out: _Rows, ens: xr.Dataset, add) -> None:
    """γ̇_c over the plateau criteria 0.1–0.3: a range; a verdict only where every criterion and every seed agree."""
    s = rate_scale(ens)
    per, verdicts, missing = {}, [], []
    for crit, name in GAMMA_DOT_C_CRITERIA.items():
        values, _ = per_seed(ens, name)
        n_all = values.size
        ok = np.isfinite(values) & (values > 0)
        logs = np.log(values[ok])
        if ok.sum() == 0:
            per[crit] = (math.nan, math.nan, 0, n_all)
            verdicts.append("not measured")
            missing.append(f"criterion {crit:g}: no seed has an onset")
            continue
        g = float(np.exp(logs.mean()))
        se = float(logs.std(ddof=1) / math.sqrt(ok.sum())) if ok.sum() >= 2 else math.nan
        per[crit] = (g, se, int(ok.sum()), n_all)
        verdicts.append(assess("gamma_dot_c", g, se, GAMMA_DOT_BAND)[1])
        if ok.sum() < n_all:
            missing.append(f"criterion {crit:g}: {n_all - int(ok.sum())} of {n_all} seeds without an onset")
    finite = [v[0] for v in per.values() if np.isfinite(v[0])]
    if not finite:
        add("gamma_dot_c", "gamma_dot_c", "γ̇_c, onset of the |τ|/p plateau / s-1", f"≈ {GAMMA_DOT_BAND}",
            "no onset at any criterion", "not measured", math.nan, math.nan, GAMMA_DOT_BAND)
        return
    text = "; ".join(f"{c:g}: {fmt_pm(g, g * se if np.isfinite(se) else math.nan)} (n = {n} of {n_all})"
                     for c, (g, se, n, n_all) in per.items() if np.isfinite(g))
    value = f"{fmt_number(min(finite))}–{fmt_number(max(finite))} over the criteria 0.1–0.3 ({text})"
    g20, se20, n20, _ = per[0.2]
    definite = set(verdicts)
    if missing:
        verdict, why = "inconclusive", "; ".join(missing)
    elif len(definite) == 1 and next(iter(definite)) in ("agrees", "disagrees"):
        verdict, why = next(iter(definite)), "every criterion gives the same verdict"
    elif definite <= {"agrees", "inconclusive"} or definite <= {"disagrees", "inconclusive"}:
        verdict, why = "inconclusive", "the seeds' scatter leaves a criterion within 2 SE of the tolerance's edge"
    else:
        verdict, why = "inconclusive", "the criterion decides: " + ", ".join(
            f"{c:g} {v}" for c, v in zip(GAMMA_DOT_C_CRITERIA, verdicts, strict=True))
    rate = " (÷ f_o/0.01 s-1)" if s != 1 else ""
    add("gamma_dot_c", "gamma_dot_c", f"γ̇_c, onset of the |τ|/p plateau / s-1{rate}, geometric mean over seeds",
        f"≈ {GAMMA_DOT_BAND}", value, deviation(g20, g20 * se20 if np.isfinite(se20) else math.nan, GAMMA_DOT_BAND)
        + f" at criterion 0.2; {why}", g20, se20, GAMMA_DOT_BAND, n20, verdict=verdict)


def _band_shape_rows(out: _Rows, mu: float, ens: xr.Dataset, paper: dict, add) -> None:
    st = lambda name: E.stat(ens, name)  # noqa: E731
    if mu == 0:
        for name in ("A", "B"):
            v, med = st(f"surface_{name}"), st(f"{name}_median_z")
            note = "" if v.n > 0 else " (no usable surface fit)"
            add("A_B", name, f"{name} of eq. (2), surface fit{note}", "0.51 ± 0.01",
                fmt_stat(v) + f"; median over the usable heights {fmt_number(med.mean)}",
                deviation(v.mean, v.se, 0.51, 0.01), v.mean, v.se, paper[name][0], v.n)
    s = st("shift_fraction_half_height")
    add("shift_deep", "shift_deep", "(R_s − R_c) at half the height / (R_s − R_c) at the surface", "> 0.5",
        fmt_stat(s), beyond(s, 0.5), s.mean, s.se, None, s.n)
    s = st("surface_dip")
    add("surface_dip", "surface_dip", "surface height within W of R_c − elsewhere (≥ 10 mm from the walls) / mm",
        "< 0", fmt_pm(s.mean * 1e3, s.se * 1e3) + seeds_note(s), beyond(s, 0.0, " mm", 1e3), s.mean, s.se, None, s.n)


def _scaling_rows(out: _Rows, scaling: xr.Dataset, paper: dict, unsteady: bool) -> None:
    """The rows of the scaling fits: the experimental law (β with a free prefactor, a = 1), the paper's 80 / 90 %
    (the prefactor, with a free offset, the paper's mean deviation) and the width's exponent."""
    get = lambda k: float(scaling[k]) if k in scaling else math.nan  # noqa: E731
    add = lambda *a, **k: out.add(*a, unsteady=unsteady, **k)  # noqa: E731
    n_used = int(scaling["n_used"]) if "n_used" in scaling else 0
    n_H = int(scaling.sizes.get("H", n_used))
    n_seeds = int(scaling["n_seeds"].min()) if "n_seeds" in scaling and scaling.sizes.get("H", 0) else 0
    across = bool(int(scaling["errors_across_seeds"].min())) if "errors_across_seeds" in scaling and n_H else False
    src = f"n = {n_seeds}" + ("" if across else f": {WITHIN_RUN_NOTE}") + f"; {n_used} of {n_H} heights"
    ci = lambda k: f"[95 % CI {fmt_number(get(k + '_ci_low'))}, {fmt_number(get(k + '_ci_high'))}]"  # noqa: E731
    bf = get("beta_free")
    add("experimental_law", "beta_free", "β of (R_s−R_c)/R_s = a (H/R_s)^β, prefactor a free, measured H",
        "5/2 (experiment)", f"{fmt_number(bf)} {ci('beta_free')} ({src}); with a fixed at 1: "
        f"{fmt_number(get('beta'))}", deviation(bf, get("beta_free_se"), BETA_EXPERIMENT), bf, get("beta_free_se"),
        BETA_EXPERIMENT, n_seeds)
    a, a_se = get("prefactor"), get("prefactor_se")
    share = _largest_share(scaling)
    add("experiment_prefactor", "prefactor_law", "prefactor a of (R_s−R_c)/R_s = a (H/R_s)^(5/2), against the "
        "experimental law",
        "1 (the experimental law)", f"{fmt_number(a)} {ci('prefactor')} ({src})", deviation(a, a_se, 1.0), a, a_se,
        1.0, n_seeds)
    target = paper["prefactor"]
    add("prefactor", "prefactor", "prefactor a of (R_s−R_c)/R_s = a (H/R_s)^(5/2), against the paper's reading",
        f"≈ {target:g} (“{target * 100:.0f} % agreement”)", f"{fmt_number(a)} {ci('prefactor')} ({src}){share}",
        deviation(a, a_se, target), a, a_se, target, n_seeds)
    ao, ao_se = get("prefactor_offset_fit"), get("prefactor_offset_fit_se")
    add("prefactor", "prefactor_offset", "a of (R_s−R_c)/R_s = δ + a (H/R_s)^(5/2), offset δ free (the band "
        "does not start at R_s)", f"≈ {target:g}", f"{fmt_number(ao)} {ci('prefactor_offset_fit')}, δ = "
        f"{fmt_pm(get('offset'), get('offset_se'))}, χ²_red = {fmt_number(get('offset_chi2_red'), 2)} ({src})",
        deviation(ao, ao_se, target), ao, ao_se, target, n_seeds)
    ag, ag_se = get("agreement_above_bin"), get("agreement_above_bin_se")
    n_ag = int(scaling["n_agreement_above_bin"]) if "n_agreement_above_bin" in scaling else 0
    hs = ([f"{float(h) * 1e3:.3g}" for h, u in zip(scaling["H"].values, scaling["above_bin"].values, strict=True)
           if u] if "above_bin" in scaling else [])
    add("prefactor", "agreement", f"the paper's agreement, 1 − mean |relative deviation of the shift|, over the "
        f"{n_ag} heights whose expected shift exceeds a bin (H = {', '.join(hs) or 'none'} mm)",
        f"{paper['agreement'] * 100:.0f} %",
        "n/a" if not np.isfinite(ag) else f"{ag * 100:.0f}" + (f" ± {ag_se * 100:.2g}" if np.isfinite(ag_se) else "")
        + f" % ({src}; every height: {fmt_number(get('agreement_all_heights') * 100, 2)} %)",
        "not measured" if not np.isfinite(ag) else f"{(ag - paper['agreement']) * 100:+.0f} points",
        ag, ag_se, paper["agreement"], n_seeds)
    al = get("alpha")
    add("width_linear", "alpha", "α of W = c H^α", "≈ 1 (almost linear)", f"{fmt_number(al)} {ci('alpha')} ({src})",
        deviation(al, get("alpha_se"), paper["alpha"]), al, get("alpha_se"), paper["alpha"], n_seeds)


def _largest_share(scaling: xr.Dataset) -> str:
    """'; largest share of one height in the fit: 31 % (H = 16.2 mm)' from the scaling's prefactor_weight."""
    if "prefactor_weight" not in scaling or not scaling.sizes.get("H", 0):
        return ""
    w = np.nan_to_num(scaling["prefactor_weight"].values.astype(float))
    i = int(np.argmax(w))
    return f"; largest share of one height: {w[i] * 100:.0f} % (H = {float(scaling['H'].values[i]) * 1e3:.3g} mm)"


# ----------------------------------------------------------------------------- friction

def friction_rows(refs: dict[float, xr.Dataset], scalings: dict | None = None, unresolved: list | None = None,
                  findings: list | None = None, config_summary: dict | None = None,
                  unsteady: dict | None = None) -> list[Row]:
    """The claims that compare μ = 0.4 with μ = 0, from the two reference ensembles (equal particle number, as the
    paper compares) and, for the band's inward shift at equal measured H, the two scalings' prefactors. Each row's
    value is the difference μ = 0.4 minus μ = 0 (or the reverse, so that the paper's direction is negative), its
    SE the two SEs in quadrature. ``unsteady``: {'reference': bool, 'scaling': bool} as in report_rows."""
    e0, e4 = refs.get(0.0), refs.get(0.4)
    if e0 is None or e4 is None:
        return []
    flags = dict(unsteady or {})
    out = _Rows("0.4 − 0", reduction_kinds(config_summary), unresolved, findings,
                {"R_s": float(e4.attrs.get("R_s", math.nan)), "fill_height": fill_height_of(e4)})
    add = lambda *a, **k: out.add(*a, unsteady=bool(flags.get("reference")), **k)  # noqa: E731

    def diff(name, unit="", scale=1.0, negate=False):
        s0, s4 = E.stat(e0, name), E.stat(e4, name)
        d, se = stat_difference(s0, s4)
        d = -d if negate else d
        n = min(s0.n, s4.n)
        across = s0.across_seeds and s4.across_seeds
        src = f"n = {s0.n}, {s4.n}" + ("" if across else f": {WITHIN_RUN_NOTE}")
        sig = f"; {abs(d) / se:.1f} SE" if np.isfinite(d) and se > 0 else ""
        both = f"μ = 0.4: {fmt_number(s4.mean * scale)}{unit}, μ = 0: {fmt_number(s0.mean * scale)}{unit}"
        return d, se, n, both, f"{fmt_pm((-d if negate else d) * scale, se * scale)}{unit} ({src}{sig})"

    d, se, n, both, text = diff("g2")
    add("g2_friction", "g2_friction", "g2(0.4) − g2(0)", "0 (“not at all affected”)", both, text, d, se, 0.0, n)
    for key, name, label in (("nu", "nu_window_mean", "ν"), ("C", "C_window_mean", "C"),
                             ("trF", "trF_window_mean", "trF")):
        d, se, n, both, text = diff(name)
        add("smaller_with_friction", f"{key}_friction", f"{label}(0.4) − {label}(0), window means", "< 0", both,
            text, d, se, None, n)
    d, se, n, both, text = diff("surface_W", " mm", 1e3)
    add("narrower", "narrower", "W(0.4) − W(0), surface, equal particle number", "< 0", both, text, d, se, None, n)
    d, se, n, both, text = diff("surface_R_c", " mm", 1e3)
    add("inward", "inward", "R_c(0.4) − R_c(0), surface, equal particle number", "< 0", both, text, d, se, None, n)
    s0, s4 = (scalings or {}).get(0.0), (scalings or {}).get(0.4)
    if s0 is not None and s4 is not None and "prefactor" in s0 and "prefactor" in s4:
        a0, a4 = float(s0["prefactor"]), float(s4["prefactor"])
        se = math.hypot(float(s0["prefactor_se"]), float(s4["prefactor_se"]))
        sig = f"; {abs(a4 - a0) / se:.1f} SE" if np.isfinite(a4 - a0) and se > 0 else ""
        out.add("inward", "inward_prefactor", "a(0.4) − a(0) of the 5/2-law fits, equal measured H", "> 0",
                f"μ = 0.4: {fmt_number(a4)}, μ = 0: {fmt_number(a0)}", f"{fmt_pm(a4 - a0, se)}{sig}", a0 - a4, se,
                None, 0, unsteady=bool(flags.get("scaling")))
    d, se, n, both, text = diff("H_measured", " mm", 1e3, negate=True)
    add("taller_with_friction", "taller", "H(0.4) − H(0), measured, equal particle number", "> 0", both, text, d,
        se, None, n)
    for name in ("A", "B"):
        d, se, n, both, text = diff(f"surface_{name}")
        add("A_B_friction", f"{name}_friction", f"{name}(0.4) − {name}(0), surface fits", "< 0", both, text, d, se,
            None, n)
    return out.rows


qualitative_rows = friction_rows   # the name the friction rows had


# ----------------------------------------------------------------------------- what the verdicts read

def _measures(findings: list) -> dict[str, Measure]:
    out: dict[str, Measure] = {}
    for f in findings:
        if f.key in out:
            raise ValueError(f"row key {f.key!r} appears twice; each row's key must be its own")
        out[f.key] = f.context["measure"]
    return out


def row_measures(mu: float, ens: xr.Dataset) -> dict[str, Measure]:
    """{row key: Measure} of every row of ``report_rows(mu, ens, None)``: what each verdict is assessed on
    (the value, or (low, high) for a range; γ̇_c the geometric mean over seeds at criterion 0.2). The scaling rows
    are absent: they need several heights."""
    findings: list = []
    report_rows(mu, ens, None, findings=findings)
    return _measures(findings)


def friction_row_measures(e0: xr.Dataset, e4: xr.Dataset) -> dict[str, Measure]:
    """{row key: Measure} of every row of ``friction_rows({0: e0, 0.4: e4}, None)`` (each a difference μ = 0.4
    minus μ = 0 of the two ensembles' means, or its reverse); the scalings' row (inward_prefactor) is absent."""
    findings: list = []
    friction_rows({0.0: e0, 0.4: e4}, None, findings=findings)
    return _measures(findings)


# ----------------------------------------------------------------------------- claims and tables

def claim_verdicts(rows: list[Row]) -> list[tuple[str, str]]:
    """[(claim key, verdict)] of the claims of ``rows`` in their order, one per claim (primary reading first)."""
    by_claim: dict[str, list[str]] = {}
    for row in rows:
        by_claim.setdefault(getattr(row, "claim", ""), []).append(bare_verdict(row[5]))
    return [(key, claim_verdict(v)) for key, v in by_claim.items()]


def table_lines(rows: list[Row]) -> list[str]:
    """``rows`` as a Markdown table under TABLE_HEADER: the paper's sentence beside the first reading of each claim
    (″ below it, while the sentence stays the same), bars in the cells escaped."""
    out = ["| " + " | ".join(TABLE_HEADER) + " |", "|" + "---|" * len(TABLE_HEADER)]
    previous = None
    for row in rows:
        claim = CLAIMS.get(getattr(row, "claim", ""))
        said = "" if claim is None else (f"*“{claim.quote}”* ({claim.where})"
                                         + ("" if claim.counted else " — shown, not counted"))
        if said and said == previous:
            said, previous = "″", said          # the same sentence as the row above: a reading of it, or its twin
        else:
            previous = said
        cells = (said,) + tuple(row[:6])
        out.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    return out


__all__ = ["GAMMA_DOT_C_CRITERIA", "Measure", "Row", "TABLE_HEADER", "Unresolved", "WITHIN_RUN_NOTE", "bare_verdict",
           "claim_verdicts", "fmt_stat", "friction_row_measures", "friction_rows", "per_seed", "qualitative_rows",
           "report_rows", "row_measures", "seed_stat", "seeds_note", "table_lines"]
