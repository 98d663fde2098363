"""Reproduction report: the paper's numbers next to the ones ringshear measures, over seed ensembles.

Contract: ``write_report`` lays out, as one Markdown table per friction
coefficient (and a plain HTML copy), quantity | paper | ringshear (± SE, n) |
deviation | tolerance | verdict, under a header with the run's configuration,
the number of seeds, the (H, mu) ensembles and the stages' wall times. Every
number is an ensemble mean (``analysis.ensemble``: each quantity measured per
seed, then averaged); its SE is the across-seed SE when n >= 2, else the
within-run SE, which the row says understates the scatter. Verdicts within
2 SE of the tolerance's edge are listed with the number of seeds that would
resolve them (``verdicts.seeds_to_resolve``). The pieces live one concept per
module: ``analysis.paper_measures`` measures the paper's quantities (the
paper's values are its ``PAPER``), ``analysis.ensemble`` aggregates the seeds,
``analysis.scaling`` fits R_c(H), W(H), ``analysis.verdicts`` judges, and
``analysis.timings`` reads the Snakemake benchmark files. Nothing here reads a
simulation result that was not passed in.
"""
from __future__ import annotations

import html
import math
import re
from pathlib import Path

import numpy as np
import xarray as xr

from . import ensemble as E
from .files import fill_height_of, mu_of, open_output, scene_of
from .paper import (BETA_EXPERIMENT, GAMMA_DOT_BAND, PAPER, PAPER_MU, PAPER_N_MOBILE, band_threshold, paper_scale,
                    rate_scale)
from .paper_measures import (
    PLATEAU_ONSET_DEFINITION, VISCOSITY_JOINT_DEFINITION, reference_scenes,
)
from .causes import Finding, cause_lines, run_settings
from .scaling import AGREEMENT_DEFINITION, PREFACTOR_DEFINITION
from .timings import timing_lines
from .verdicts import (
    RESOLVE_RULE, VERDICT_RULE, assess, deviation, fmt_number, fmt_pm, not_comparable, range_agreement,
    SEEDS_ESTIMATE_LIMIT, reduced_scale_notes, reduction_kinds, seeds_to_resolve, tolerance_notes,
)



# ----------------------------------------------------------------------------- rows

Row = tuple[str, str, str, str, str, str]  # quantity, paper, ringshear ± SE (n), deviation, tolerance, verdict
TABLE_HEADER = ("quantity", "paper", "ringshear (± SE, n seeds)", "deviation", "tolerance", "verdict")
WITHIN_RUN_NOTE = "within-run SE, understates the scatter"


class Unresolved(tuple):
    """(mu, quantity, n, seeds that would resolve it or None, SE, distance from the tolerance's edge)."""


def _n_text(st: E.Stat) -> str:
    if st.n == 0:
        return ""
    return f" (n = {st.n})" if st.across_seeds else f" (n = {st.n}: {WITHIN_RUN_NOTE})"


def _pm(st: E.Stat, digits: int = 3, scale: float = 1.0) -> str:
    return fmt_pm(st.mean * scale, st.se * scale, digits) + _n_text(st)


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
                f"{fmt_number(lo.mean)}–{fmt_number(hi.mean)} (SE of an end ~{fmt_number(se, 2)}){_n_text(lo)}",
                range_agreement(lo.mean, hi.mean, *paper[key]), (lo.mean, hi.mean), se, paper[key], lo.n)
        g2 = st("g2")
        add("g2", "g2 = trF/(νC), fit through 0", f"≈ {paper['g2']}", _pm(g2),
            deviation(g2.mean, g2.se, paper["g2"]), g2.mean, g2.se, paper["g2"], g2.n)
        s = rate_scale(ens)
        lg, plateau = st("ln_gamma_dot_c_paper"), st("plateau_tau_over_p")
        g = math.exp(lg.mean) if np.isfinite(lg.mean) else math.nan
        bound = bool(int(ens["gamma_dot_c_bound_any"])) if "gamma_dot_c_bound_any" in ens else False
        add("gamma_dot_c", "γ̇_c, onset of the |τ|/p plateau / s-1" + (" (÷ f_o/0.01 s-1)" if s != 1 else ""),
            f"≈ {GAMMA_DOT_BAND}",
            ("≤ " if bound else "") + fmt_pm(g, g * lg.se) + _n_text(lg)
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
            add(key, q, (f"≈ {ref:g}" if ref_text is None else f"{ref}"), _pm(v), deviation(v.mean, v.se, ref),
                v.mean, v.se, ref, v.n)
        vj, corr = st("viscosity_I_exponent_joint"), st("viscosity_corr_logI_logp")
        add("viscosity", f"exponent of |τ|/γ̇ against I at fixed p (joint fit on ln I, ln p; "
                         f"{fmt_number(st('viscosity_cells').mean, 3)} cells)", "≈ −1 (∝ I^-1)", _pm(vj),
            deviation(vj.mean, vj.se, paper["viscosity_exponent"]) + f"; corr(ln I, ln p) = {fmt_number(corr.mean, 2)}",
            vj.mean, vj.se, paper["viscosity_exponent"], vj.n)
        v1 = st("viscosity_exponent")
        add("viscosity_1var", "slope of |τ|/γ̇ against I alone (Fig. 6; confounded by p)", "≈ −1 (∝ I^-1)", _pm(v1),
            deviation(v1.mean, v1.se, paper["viscosity_exponent"]), v1.mean, v1.se, paper["viscosity_exponent"],
            v1.n, tol_key="viscosity")
        vp = st("viscosity_p_exponent")
        add("viscosity_p", "exponent of |τ|/γ̇ against p alone in the band", "1 (∝ p)", _pm(vp),
            deviation(vp.mean, vp.se, paper["viscosity_p_exponent"]), vp.mean, vp.se, paper["viscosity_p_exponent"],
            vp.n)
    if ens is not None:
        for name in ("A", "B"):
            v = st(f"surface_{name}")
            note = "" if v.n > 0 else " (no usable surface fit)"
            add(name, f"{name} of eq. (2), surface{note}", "0.51 ± 0.01", _pm(v), deviation(v.mean, v.se, 0.51, 0.01),
                v.mean, v.se, paper[name][0], v.n)
        am, bm = st("A_median_z"), st("B_median_z")
        worst = max((am, bm), key=lambda x: abs(x.mean - paper["A"][0]) if np.isfinite(x.mean) else -1)
        add("AB", "A, B median over usable heights", "0.51 ± 0.01",
            f"{fmt_number(am.mean)}, {fmt_number(bm.mean)}{_n_text(am)}",
            deviation(worst.mean, worst.se, paper["A"][0]) + " (the farther of the two)", worst.mean, worst.se,
            paper["A"][0], worst.n)
        H = st("H_measured")
        add("H", "H measured", f"{paper['H']} m", fmt_pm(H.mean, H.se) + " m" + _n_text(H),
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


AGREEMENT_SE_DEFINITION = ("SE of agreement (b): sqrt(sum over its heights of (SE of the shift / expected shift)^2) / "
                           "n, the SE of a mean of independent heights, each |relative deviation| moving one for one "
                           "with its shift (delta method; the SE of the shift is that of R_c, across seeds)")


def agreement_se(scaling: xr.Dataset) -> float:
    """The SE of agreement (b) from the per-height SEs of the shift (AGREEMENT_SE_DEFINITION)."""
    need = ("agreement_resolved", "shift_se", "shift_law")
    if not all(k in scaling for k in need):
        return math.nan
    use = scaling["agreement_resolved"].values.astype(bool)
    if not use.any():
        return math.nan
    rel = scaling["shift_se"].values[use] / scaling["shift_law"].values[use]
    return float(np.sqrt(np.sum(rel ** 2)) / use.sum())


def _table(rows) -> list[str]:
    out = ["| " + " | ".join(TABLE_HEADER) + " |", "|" + "---|" * len(TABLE_HEADER)]
    out += ["| " + " | ".join(c.replace("|", "\\|") for c in row) + " |" for row in rows]
    return out


# ----------------------------------------------------------------------------- friction

def _by_height(ensembles: dict) -> dict[float, dict[float, xr.Dataset]]:
    """{nominal H: {mu: ensemble}}."""
    out: dict = {}
    for ds in ensembles.values():
        out.setdefault(round(fill_height_of(ds), 12), {})[mu_of(ds)] = ds
    return dict(sorted(out.items()))


def friction_shifts(ensembles: dict) -> list[tuple[float, E.Stat, E.Stat, float, float]]:
    """Per nominal H with both mu = 0 and 0.4: (H, R_c(0), R_c(0.4), R_c(0.4) − R_c(0), its SE) from the
    ensemble means and their ``stat`` SEs (across seeds when n >= 2)."""
    out = []
    for H, by_mu in _by_height(ensembles).items():
        if 0.0 in by_mu and 0.4 in by_mu:
            r0, r4 = E.stat(by_mu[0.0], "surface_R_c"), E.stat(by_mu[0.4], "surface_R_c")
            out.append((H, r0, r4, r4.mean - r0.mean, math.hypot(r0.se, r4.se)))
    return out


def _qualitative_rows(refs: dict[float, xr.Dataset], unresolved: list | None = None,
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
        diff, se = s4.mean - s0.mean, math.hypot(s0.se, s4.se)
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


def _shift_lines(ensembles: dict, scaling: dict | None = None) -> list[str]:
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
    k0, k4 = (scaling or {}).get(0.0), (scaling or {}).get(0.4)
    if k0 is not None and k4 is not None and "prefactor" in k0 and "prefactor" in k4:
        a0, a4 = float(k0["prefactor"]), float(k4["prefactor"])
        se = math.hypot(float(k0["prefactor_se"]), float(k4["prefactor_se"]))
        sig = f", {abs(a4 - a0) / se:.1f} SE" if se > 0 else ""
        out += ["At the same **measured** H (the 5/2-law fits use it; the frictional packing is looser, so the same "
                f"particles fill a higher layer): a(0.4) − a(0) = {fmt_pm(a4 - a0, se)}{sig}, a > 0 of the "
                "difference meaning a band further inward with friction. The paper compares equal particle "
                "numbers, i.e. the rows above; this line is not a verdict.", ""]
    return out


# ----------------------------------------------------------------------------- header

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
    out = ["| (H, μ) | μ | H set / m | H measured / m (± SE, n) | seeds | N mobile | used for |",
           "|---|---|---|---|---|---|---|"]
    for n in names:
        ds = ensembles[n]
        H, N = E.stat(ds, "H_measured"), E.stat(ds, "n_mobile")
        role = "tables, Figs. 1–6, scaling" if n in refs.values() else "scaling"
        seeds = ", ".join(str(int(s)) for s in np.atleast_1d(ds["seed"].values))
        out.append(f"| {n} | {mu_of(ds):g} | {fmt_number(fill_height_of(ds))} | {_pm(H, 4)} | {seeds} | "
                   f"{fmt_number(N.mean, 5)} | {role} |")
    return out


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
        key = row[-1].removesuffix(" †")
        counts[key] = counts.get(key, 0) + 1
    plural = {"agrees": "agree", "disagrees": "disagree", "inconclusive": "inconclusive",
              "not measured": "not measured"}
    daggers = sum(row[-1].endswith("†") for row in rows)
    text = ", ".join(f"{counts[k]} {k if counts[k] == 1 else v}" for k, v in plural.items() if counts.get(k))
    return text + (f"; {daggers} of them marked † (not comparable at this scale)" if daggers else "")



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
                 benchmarks=None, accuracy_models=None, run_record: dict | None = None) -> tuple[Path, Path]:
    """Write the reproduction report ``out_md`` (Markdown) and ``out_md`` with suffix .html.

    ``ensembles``: (H, mu) id (``H0.02_mu0.4``) -> ringshear.ensemble (Dataset or path); ``scaling_by_mu``:
    mu -> ringshear.scaling; ``figure_paths``: PNG paths to show; ``config_summary``: see
    ``reduced_scale_notes`` (N is filled in from the reference ensembles when absent); ``benchmarks``: Snakemake
    benchmark files results/benchmarks/<stage>/<job>.tsv. The numbers of the tables come from the reference
    ensemble of each mu (``reference_scenes``: fill height closest to 0.037 m × R_o/0.110).
    ``accuracy_models``: the accuracy study's models.json (path or dict), which ``analysis.causes`` uses to
    measure how much of each unreproduced claim the run's reductions explain (without it, the causes are the
    table's hypotheses); ``run_record``: the measured cost of the whole run (``wall_s``, ``cpu_s``,
    ``command``, ``load``; e.g. reports/reproduction/data/run.json), shown in the header.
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
    sections, all_rows, unresolved, findings = [], [], [], []
    for mu in sorted(set(refs) | set(scaling) | set(PAPER_MU)):
        name = refs.get(mu)
        e, s = (ens.get(name) if name else None), scaling.get(mu)
        lines = [f"## μ = {mu:g}" + (f" (reference ensemble {name})" if name else ""), ""]
        if e is None and s is None:
            sections += lines + [f"No ringshear output for μ = {mu:g}: nothing to compare.", ""]
            continue
        rows = report_rows(mu, e, s, c, unresolved, findings)
        all_rows += rows
        lines += _table(rows) + [""]
        if s is not None and "H" in s.coords:
            excl = [f"H = {float(h):.4g} m: {str(r)}" for h, r, u in zip(s["H"].values, s["reason"].values,
                                                                         s["used"].values, strict=True) if not u]
            if excl:
                lines += ["Heights excluded from the scaling fits:", ""] + [f"- {x}" for x in excl] + [""]
            lines += [f"Scaling errors: {s.attrs.get('error_source', 'n/a')}; {s.attrs.get('ci_method', '')}.", ""]
        sections += lines
    qual = _qualitative_rows({mu: ens[name] for mu, name in refs.items()}, unresolved, findings)
    if qual:
        all_rows += qual
        sections += ["## Friction: qualitative findings", ""] + _table(qual) + [""]
    sections += _shift_lines(ens, scaling)
    ref_ds = ens.get(refs.get(0.4) or next(iter(refs.values()), ""))
    sections += cause_lines(findings, models, _run_settings(ref_ds, models))

    title = "reduced-scale reproduction" if notes else "reproduction"
    n_text, seeds = _seed_counts(ens) if ens else ("0", [])
    lines = [f"# ringshear: {title} of Luding, “The effect of friction on wide shear bands”", ""]
    if notes:
        lines += ["**This run is reduced-scale**: every number below is indicative; rows marked † are not "
                  "comparable with the paper (reasons below).", ""]
    lines += [f"**Seeds per (H, μ): {n_text}** (packing seeds {', '.join(map(str, seeds)) or 'n/a'}). Every "
              "number is the mean over the seeds of the value measured in each run; ± is the SE across seeds "
              "(sd/√n) where n ≥ 2, else the within-run SE, which understates the scatter between seeds.", ""]
    geom = ", ".join(fmt_number(c.get("geometry", {}).get(k, math.nan)) for k in ("R_i", "R_s", "R_o"))
    lines += ["## Run configuration", "", "| setting | this run | paper |", "|---|---|---|",
              f"| geometry R_i, R_s, R_o / m | {geom} | 0.0147, 0.085, 0.110 |",
              f"| wedge / ° | {c.get('wedge_angle_deg', 'n/a')} | 90 |",
              f"| N mobile (reference ensembles) | {c.get('N', 'n/a')} | {PAPER_N_MOBILE} |",
              f"| seeds per (H, μ) | {n_text} | 1 |",
              f"| duration / s | {c.get('duration', 'n/a')} | > 50 |",
              f"| averaging window / s | {_averaging(ens, refs)} | larger times, typically 40–60 snapshots |",
              f"| dt / s | {c.get('dt', 'n/a')} | n/a |",
              f"| f_o / s-1 | {c.get('f_o', 'n/a')} | 0.01 |", ""]
    table = _ensemble_lines(ens, refs)
    if table:
        lines += ["Ensembles:", ""] + table + [""]
    if run_record:
        lines += [_run_record_line(run_record), ""]
    timing = timing_lines(benchmarks)
    if timing:
        lines += ["Wall time of every stage, from the Snakemake benchmark files of the jobs that made these results "
                  "(results/benchmarks/<stage>/; a job shorter than Snakemake's sampling interval has no CPU or "
                  "memory record; the report job's own time is not known while it is written):", ""]
        lines += timing + [""]
    if notes:
        lines += ["Why this run is not comparable with the paper in every row (rows marked †):", ""]
        lines += [f"- {n}" for n in notes] + [""]
    else:
        lines += ["The run is at the paper's scale; every row is comparable.", ""]
    lines += ["Window of Fig. 2: 0.03 ≤ r ≤ 0.10 m, 0.005 ≤ z ≤ 0.030 m times R_o/0.110, and at least 7 mm "
              "(times R_o/0.110) below the local free surface and 10 mm from the inner cylinder (the paper's "
              "window ends 7 mm below its surface and 10 mm from its outer wall); "
              "band: γ̇ > 0.02 s-1 times f_o/0.01 s-1 (the paper's γ̇_c; γ̇ is the tensor norm of eq. (3)). "
              "Within one run, the SE of cell means treats cells as independent.",
              "", f"Definition of the measured {PLATEAU_ONSET_DEFINITION}.",
              "", f"Viscosity exponent: {VISCOSITY_JOINT_DEFINITION}.",
              "", "Scaling: H is the measured fill height (mean over seeds of the median free-surface height).",
              "", f"Agreement (a), prefactor (analysis/scaling.py): {PREFACTOR_DEFINITION}.",
              "", f"Agreement (b), the paper's definition (analysis/scaling.py): {AGREEMENT_DEFINITION}; "
              f"{AGREEMENT_SE_DEFINITION}.", "",
              f"Verdicts ({VERDICT_RULE}); tolerances:", ""]
    lines += [f"- {t}" for t in tolerance_notes()] + [""]
    if all_rows:
        lines += [f"Verdicts over all rows: {_verdict_counts(all_rows)}.", ""]
    lines += _unresolved_lines(unresolved)
    lines += sections
    figs = [Path(p) for p in (figure_paths or [])]
    if figs:
        lines += ["## Figures", ""]
        for p in figs:
            rel = _relative(p, out_md.parent)
            lines += [f"![{p.stem}]({rel})", ""]
            cap = p.with_suffix(".rst")
            if cap.exists():
                lines += [cap.read_text().strip().replace("\\|", "|"), ""]  # the .rst escapes bars
    out_md.parent.mkdir(parents=True, exist_ok=True)
    out_md.write_text("\n".join(lines) + "\n")
    out_html = out_md.with_suffix(".html")
    out_html.write_text(markdown_to_html("\n".join(lines)))
    return out_md, out_html


def _load_models(models) -> dict | None:
    if models is None or isinstance(models, dict):
        return models
    import json

    return json.loads(Path(models).read_text())


def _run_settings(ds: xr.Dataset | None, models: dict | None) -> dict | None:
    """The accuracy study's knob values of the run of reference ensemble ``ds`` (analysis.causes.run_settings)."""
    if ds is None or models is None:
        return None
    window = (float(ds.attrs.get("window_start", math.nan)), float(ds.attrs.get("window_end", math.nan)),
              int(ds.attrs.get("n_snapshots", 0)))
    fields = E.fields_view(ds)
    r = fields["r"].values if "r" in fields.coords else np.array([])
    return run_settings(scene_of(ds), window, models, float(np.median(np.diff(r))) if r.size > 1 else None)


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


def markdown_to_html(text: str) -> str:
    """The small Markdown subset of the report (headings, tables, lists, images, bold) as HTML."""
    out, in_table, in_list = ["<!DOCTYPE html><html><head><meta charset='utf-8'><title>ringshear report</title>"
                              "<style>table{border-collapse:collapse}td,th{border:1px solid #999;padding:2px 6px}"
                              "</style></head><body>"], False, False

    def inline(s):
        s = html.escape(s.replace("\\|", "|"))
        return re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", s)

    for line in text.splitlines():
        if in_table and not line.startswith("|"):
            out.append("</table>")
            in_table = False
        if in_list and not line.startswith("- "):
            out.append("</ul>")
            in_list = False
        if line.startswith("#"):
            level = len(line) - len(line.lstrip("#"))
            out.append(f"<h{level}>{inline(line.lstrip('#').strip())}</h{level}>")
        elif line.startswith("|"):
            cells = [c.strip() for c in re.split(r"(?<!\\)\|", line.strip())[1:-1]]
            if all(set(c) <= set("-") and c for c in cells):
                continue
            tag = "th" if not in_table else "td"
            if not in_table:
                out.append("<table>")
                in_table = True
            out.append("<tr>" + "".join(f"<{tag}>{inline(c)}</{tag}>" for c in cells) + "</tr>")
        elif line.startswith("- "):
            if not in_list:
                out.append("<ul>")
                in_list = True
            out.append(f"<li>{inline(line[2:])}</li>")
        elif m := re.match(r"!\[(.*?)\]\((.*?)\)", line):
            out.append(f"<p><img src='{html.escape(m.group(2))}' alt='{html.escape(m.group(1))}' width='800'></p>")
        elif line.strip():
            out.append(f"<p>{inline(line)}</p>")
    out.append("</table>" if in_table else "")
    out.append("</ul>" if in_list else "")
    out.append("</body></html>")
    return "\n".join(out) + "\n"
