"""The claim rows of the reproduction report: each of the paper's claims beside ringshear's number and a verdict.

Contract: ``report_rows(mu, ens, scaling, ...)`` gives, for one friction coefficient, one ``Row`` per claim:
quantity | paper | ringshear (± SE, n) | deviation | tolerance | verdict (``TABLE_HEADER``), from its
reference ensemble (``analysis.ensemble``: each quantity measured per seed, then averaged) and its scaling
fits; ``qualitative_rows(refs, ...)`` the rows of friction's effect on the band (μ = 0.4 against μ = 0);
``table_lines(rows)`` writes rows as a Markdown table. Every number is an ensemble mean; its SE is the
across-seed SE when n >= 2, else the within-run SE, which the row says understates the scatter
(``fmt_stat``, ``seeds_note``). The paper's values come from ``analysis.paper``, the tolerances and the
verdicts from ``analysis.verdicts``; a trailing † marks a row that the run's reduced scale makes not
comparable. Inconclusive rows are collected as ``Unresolved`` for the report's list of claims more seeds
would resolve, every row as an ``analysis.causes.Finding`` for the report's causes. Nothing here writes
the report.
"""
from __future__ import annotations

import math

import numpy as np
import xarray as xr

from . import ensemble as E
from .causes import Finding
from .number_format import fmt_number, fmt_pm
from .paper import BETA_EXPERIMENT, GAMMA_DOT_BAND, PAPER, band_threshold, paper_scale, rate_scale
from .report_stats import agreement_se, stat_difference
from .verdicts import (
    assess, deviation, not_comparable, range_agreement, reduction_kinds, seeds_to_resolve,
)

Row = tuple[str, str, str, str, str, str]  # quantity, paper, ringshear ± SE (n), deviation, tolerance, verdict
TABLE_HEADER = ("quantity", "paper", "ringshear (± SE, n seeds)", "deviation", "tolerance", "verdict")
WITHIN_RUN_NOTE = "within-run SE, understates the scatter"


class Unresolved(tuple):
    """(mu, quantity, n, seeds that would resolve it or None, SE, distance from the tolerance's edge)."""


def seeds_note(st: E.Stat) -> str:
    """' (n = 3)', or ' (n = 1: within-run SE, …)' where the SE is not across seeds; '' without a value."""
    if st.n == 0:
        return ""
    return f" (n = {st.n})" if st.across_seeds else f" (n = {st.n}: {WITHIN_RUN_NOTE})"


def fmt_stat(st: E.Stat, digits: int = 3) -> str:
    """'mean ± SE (n = …)' of an ensemble's ``Stat``, saying when the SE is within one run."""
    return fmt_pm(st.mean, st.se, digits) + seeds_note(st)


def report_rows(mu: float, ens: xr.Dataset | None, scaling: xr.Dataset | None,
                config_summary: dict | None = None, unresolved: list | None = None,
                findings: list | None = None) -> list[Row]:
    """Rows (quantity, paper, ringshear ± SE (n), deviation, tolerance, verdict) for one friction coefficient
    from its reference ensemble ``ens`` and its ``scaling``; tolerances of TOLERANCES, verdicts of
    ``verdict`` with the ``E.stat`` SE; a trailing † marks a row that the reduced scale of the run makes not
    comparable. Inconclusive rows are appended to ``unresolved`` (``Unresolved``) when it is given, every row
    to ``findings`` (``analysis.causes.Finding``) when it is given."""
    paper = PAPER.get(float(mu), PAPER[0.4 if mu > 0.2 else 0.0])
    kinds = reduction_kinds(config_summary)
    rows: list[Row] = []

    context = {"R_s": float(ens.attrs.get("R_s", math.nan)) if ens is not None else math.nan,
               "H": E.stat(ens, "H_measured").mean if ens is not None else math.nan}

    def add(key, q, p, v, dev, value, se, ref, n=0, tol_key=None):
        tol, ver, excess = assess(tol_key or key, value, se, ref)
        rows.append((q, p, v, dev, tol, ver + (" †" if not_comparable(key, kinds) else "")))
        if findings is not None:
            value_1 = value if not isinstance(value, tuple) else math.nan
            findings.append(Finding(float(mu), key, q, ver, excess, dict(context, value=value_1)))
        if ver == "inconclusive" and unresolved is not None:
            across = n >= 2
            unresolved.append(Unresolved((mu, q, n, seeds_to_resolve(excess, se, n) if across else None, se,
                                          excess)))

    st = (lambda name: E.stat(ens, name)) if ens is not None else None  # noqa: E731
    if ens is not None and st("window_cells").n > 0:
        scale = paper_scale(ens)
        win = f" (window ×{scale:.3g}, {fmt_number(st('window_cells').mean, 3)} cells)"
        for key, name in (("nu", "ν"), ("C", "C")):
            lo, hi = st(f"{key}_min"), st(f"{key}_max")
            se = max(lo.se, hi.se) if np.isfinite(lo.se) and np.isfinite(hi.se) else math.nan
            add(key, f"{name} range" + win, f"{paper[key][0]}–{paper[key][1]}",
                f"{fmt_number(lo.mean)}–{fmt_number(hi.mean)} (SE of an end ~{fmt_number(se, 2)}){seeds_note(lo)}",
                range_agreement(lo.mean, hi.mean, *paper[key]), (lo.mean, hi.mean), se, paper[key], lo.n)
        g2 = st("g2")
        add("g2", "g2 = trF/(νC), fit through 0", f"≈ {paper['g2']}", fmt_stat(g2),
            deviation(g2.mean, g2.se, paper["g2"]), g2.mean, g2.se, paper["g2"], g2.n)
        s = rate_scale(ens)
        lg, plateau = st("ln_gamma_dot_c_paper"), st("plateau_tau_over_p")
        g = math.exp(lg.mean) if np.isfinite(lg.mean) else math.nan
        bound = bool(int(ens["gamma_dot_c_bound_any"])) if "gamma_dot_c_bound_any" in ens else False
        add("gamma_dot_c", "γ̇_c, onset of the |τ|/p plateau / s-1" + (" (÷ f_o/0.01 s-1)" if s != 1 else ""),
            f"≈ {GAMMA_DOT_BAND}",
            ("≤ " if bound else "") + fmt_pm(g, g * lg.se) + seeds_note(lg)
            + f" (geometric mean over seeds; plateau |τ|/p = {fmt_number(plateau.mean)})",
            deviation(g, g * lg.se, GAMMA_DOT_BAND) + ("; upper bound: the plateau reaches the slowest class"
                                                       if bound else ""),
            g, lg.se, GAMMA_DOT_BAND, lg.n)
        thr = band_threshold(ens)
        band = f" (γ̇ > {thr:.3g} s-1, {fmt_number(st('band_cells').mean, 3)} cells)"
        for key, q, p_key, ref_text in (("tau_over_p", "|τ|/p in the band" + band, "tau_over_p", None),
                                        ("psi", "ψ = arcsin(|τ|/p) / °", "psi_deg", None),
                                        ("mu_eff", "μ_eff, |τ| = μ_eff p fit (Fig. 4)", "tau_over_p", "")):
            v = st({"psi": "psi_deg"}.get(key, key))
            ref = paper[p_key]
            add(key, q, (f"≈ {ref:g}" if ref_text is None else f"{ref}"), fmt_stat(v), deviation(v.mean, v.se, ref),
                v.mean, v.se, ref, v.n)
        vj, corr = st("viscosity_I_exponent_joint"), st("viscosity_corr_logI_logp")
        add("viscosity", f"exponent of |τ|/γ̇ against I at fixed p (joint fit on ln I, ln p; "
                         f"{fmt_number(st('viscosity_cells').mean, 3)} cells)", "≈ −1 (∝ I^-1)", fmt_stat(vj),
            deviation(vj.mean, vj.se, paper["viscosity_exponent"]) + f"; corr(ln I, ln p) = {fmt_number(corr.mean, 2)}",
            vj.mean, vj.se, paper["viscosity_exponent"], vj.n)
        v1 = st("viscosity_exponent")
        add("viscosity_1var", "slope of |τ|/γ̇ against I alone (Fig. 6; confounded by p)", "≈ −1 (∝ I^-1)", fmt_stat(v1),
            deviation(v1.mean, v1.se, paper["viscosity_exponent"]), v1.mean, v1.se, paper["viscosity_exponent"],
            v1.n, tol_key="viscosity")
        vp = st("viscosity_p_exponent")
        add("viscosity_p", "exponent of |τ|/γ̇ against p alone in the band", "1 (∝ p)", fmt_stat(vp),
            deviation(vp.mean, vp.se, paper["viscosity_p_exponent"]), vp.mean, vp.se, paper["viscosity_p_exponent"],
            vp.n)
    if ens is not None:
        for name in ("A", "B"):
            v = st(f"surface_{name}")
            note = "" if v.n > 0 else " (no usable surface fit)"
            add(name, f"{name} of eq. (2), surface{note}", "0.51 ± 0.01", fmt_stat(v),
                deviation(v.mean, v.se, 0.51, 0.01), v.mean, v.se, paper[name][0], v.n)
        am, bm = st("A_median_z"), st("B_median_z")
        worst = max((am, bm), key=lambda x: abs(x.mean - paper["A"][0]) if np.isfinite(x.mean) else -1)
        add("AB", "A, B median over usable heights", "0.51 ± 0.01",
            f"{fmt_number(am.mean)}, {fmt_number(bm.mean)}{seeds_note(am)}",
            deviation(worst.mean, worst.se, paper["A"][0]) + " (the farther of the two)", worst.mean, worst.se,
            paper["A"][0], worst.n)
        H = st("H_measured")
        add("H", "H measured", f"{paper['H']} m", fmt_pm(H.mean, H.se) + " m" + seeds_note(H),
            deviation(H.mean, H.se, paper["H"]), H.mean, H.se, paper["H"], H.n)
    if scaling is not None:
        _scaling_rows(scaling, paper, add)
    return rows


def _scaling_rows(scaling, paper, add) -> None:
    """The rows of the scaling fits (β, α, the prefactor a, the agreement), through ``add`` of report_rows."""
    get = lambda k: float(scaling[k]) if k in scaling else math.nan  # noqa: E731
    n_used = int(scaling["n_used"]) if "n_used" in scaling else 0
    n_H = int(scaling.sizes.get("H", n_used))
    n_seeds = int(scaling["n_seeds"].min()) if "n_seeds" in scaling and scaling.sizes.get("H", 0) else 0
    across = bool(int(scaling["errors_across_seeds"].min())) if "errors_across_seeds" in scaling and n_H else False
    src = f"n = {n_seeds}" + ("" if across else f": {WITHIN_RUN_NOTE}")
    beta, lo, hi = get("beta"), get("beta_ci_low"), get("beta_ci_high")
    inside = ("5/2 inside the 95 % CI" if lo <= BETA_EXPERIMENT <= hi else "5/2 outside the 95 % CI") \
        if np.isfinite(lo) and np.isfinite(hi) else "CI n/a"
    add("beta", f"β of (R_s−R_c)/R_s = (H/R_s)^β, measured H ({n_used} of {n_H} heights)", "5/2 (experiment)",
        f"{fmt_number(beta)} [95 % CI {fmt_number(lo)}, {fmt_number(hi)}] ({src})",
        inside if np.isfinite(beta) else "not measured", beta, get("beta_se"), paper["beta"], n_seeds)
    a, alo, ahi = get("alpha"), get("alpha_ci_low"), get("alpha_ci_high")
    add("alpha", "α of W ∝ H^α", "≈ 1 (almost linear)", f"{fmt_number(a)} [95 % CI {fmt_number(alo)}, "
        f"{fmt_number(ahi)}] ({src})", deviation(a, get("alpha_se"), paper["alpha"]), a, get("alpha_se"),
        paper["alpha"], n_seeds)
    k, klo, khi = get("prefactor"), get("prefactor_ci_low"), get("prefactor_ci_high")
    add("prefactor", "agreement (a): prefactor a of (R_s−R_c)/R_s = a (H/R_s)^(5/2)", "1 (experimental law)",
        f"{fmt_number(k)} [95 % CI {fmt_number(klo)}, {fmt_number(khi)}] ({src})",
        ("1 inside the 95 % CI" if klo <= 1 <= khi else "1 outside the 95 % CI") if np.isfinite(klo) else "CI n/a",
        k, get("prefactor_se"), 1.0, n_seeds)
    ag, n_ag = get("agreement"), int(scaling["n_agreement"]) if "n_agreement" in scaling else 0
    hs = [f"{float(h) * 1e3:.3g}" for h, u in zip(scaling["H"].values, scaling["agreement_resolved"].values,
                                                    strict=True) if u] if "agreement_resolved" in scaling else []
    ag_se = agreement_se(scaling)
    add("agreement", f"agreement (b): with (H/R_s)^(5/2), paper's definition over the {n_ag} heights whose "
        f"shift exceeds 2 SE (H = {', '.join(hs) or 'none'} mm)", f"{paper['agreement'] * 100:.0f} %",
        "n/a" if not np.isfinite(ag) else f"{ag * 100:.0f}" + (f" ± {ag_se * 100:.2g}" if np.isfinite(ag_se) else "")
        + f" % ({src}" + ("" if np.isfinite(ag_se) else "; no SE") + "; all heights: "
        f"{fmt_number(get('agreement_all_heights') * 100, 2)} %)",
        "not measured" if not np.isfinite(ag) else f"{(ag - paper['agreement']) * 100:+.0f} points",
        ag, ag_se, paper["agreement"], n_seeds)


def table_lines(rows: list[Row]) -> list[str]:
    """``rows`` as a Markdown table under TABLE_HEADER, bars in the cells escaped."""
    out = ["| " + " | ".join(TABLE_HEADER) + " |", "|" + "---|" * len(TABLE_HEADER)]
    out += ["| " + " | ".join(c.replace("|", "\\|") for c in row) + " |" for row in rows]
    return out


def qualitative_rows(refs: dict[float, xr.Dataset], unresolved: list | None = None,
                     findings: list | None = None) -> list[Row]:
    """'Frictional band narrower and further inward' from the surface fits of the two reference ensembles:
    the difference (μ = 0.4 minus μ = 0) of the means must be negative; its SE combines their SEs, and the
    deviation column gives its significance |difference| / SE."""
    e0, e4 = refs.get(0.0), refs.get(0.4)
    if e0 is None or e4 is None:
        return []
    rows = []
    for key, name, what in (("narrower", "W", "band with friction narrower (surface W)"),
                            ("inward", "R_c", "band with friction further inward (surface R_c)")):
        s0, s4 = E.stat(e0, f"surface_{name}"), E.stat(e4, f"surface_{name}")
        diff, se = stat_difference(s0, s4)
        tol, ver, excess = assess(key, diff, se, None)
        n = min(s0.n, s4.n)
        across = s0.across_seeds and s4.across_seeds
        src = f"n = {s0.n}, {s4.n}" + ("" if across else f": {WITHIN_RUN_NOTE}")
        sig = f"; {abs(diff) / se:.1f} SE" if np.isfinite(diff) and se > 0 else ""
        rows.append((what, "yes", f"{name}(0.4) = {fmt_number(s4.mean)} m, {name}(0) = {fmt_number(s0.mean)} m",
                     "not measured" if not np.isfinite(diff) else
                     f"{name}(0.4) − {name}(0) = {fmt_pm(diff * 1e3, se * 1e3)} mm ({src}{sig})", tol, ver))
        if ver == "inconclusive" and unresolved is not None:
            unresolved.append(Unresolved(("0.4 − 0", what, n, seeds_to_resolve(excess, se, n) if across else None,
                                          se, excess)))
        if findings is not None:
            findings.append(Finding("0.4 − 0", key, what, ver, excess,
                                    {"R_s": float(e4.attrs.get("R_s", math.nan))}))
    return rows


__all__ = ["Row", "TABLE_HEADER", "Unresolved", "WITHIN_RUN_NOTE", "fmt_stat", "qualitative_rows", "report_rows",
           "seeds_note", "table_lines"]
