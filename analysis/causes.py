"""Why a claim is not reproduced: the cause of every verdict other than "agrees", measured where it can be.

Contract: ``report_rows`` (analysis.report_rows) records a :class:`Finding` per row; ``cause_lines(findings,
models, settings)`` writes, for each finding that does not agree, its cause in one of three kinds —

* ``reduction``: this run differs from the paper's (rate, wedge, time step, duration, window, particle
  count); say which and by how much;
* ``definition``: the quantity is defined or measured differently from the paper's; say how;
* ``physics``: a real difference in the physics —

and whether the cause is *measured* or a *hypothesis*; an inconclusive finding is ``unresolved`` (its SE
keeps it from a verdict), with the reductions' measured bias beside it. The measured part is the accuracy study's
(reports/accuracy/data/models.json, analysis.study.bias_bound): the bias that the run's reductions
(rate, wedge, dt, window start, window snapshots, cell size; each measured against the study reference
at the paper's f_o = 0.01 s-1) predict for the quantity, compared with how far the value lies outside its
tolerance. Reductions that can carry the value across the edge (|bias| + 2 SE >= the excess) explain it
(measured); otherwise the table's cause of that row is given, marked a hypothesis unless it is a
definition that the report itself measures (the viscosity exponent at fixed p). The study was measured
at H = 12 mm and μ = 0.4: every line says so.

Where ``models["rate_scenes"]`` holds the rate measured on a row's own statistic (its key, or ROW_STATISTIC's)
at the row's μ (analysis.study.scene_rate_bias: linear in H between measured heights, held beyond them), the
rate's term is that measurement at the row's nominal fill height and the run's f_o against the scene's slowest
rate, and the other knobs' terms are the study's models (settings without f_o, measured at H = 12 mm,
μ = 0.4), so nothing is counted twice. The rate alone carrying the value across the edge is *measured* at
any μ (where H lies within the measured heights); a cause that needs the other knobs too is measured at
μ = 0.4 only, as before. Every line names where each term was measured. Without ``rate_scenes`` (or without
an entry for the row) the causes are the study's models' alone, as above.
"""
from __future__ import annotations

import math
from typing import NamedTuple

from .number_format import fmt_number, fmt_pm_each


class Finding(NamedTuple):
    mu: float | str       # the friction coefficient, or "0.4 − 0" for the friction rows
    key: str              # the row's TOLERANCES key
    quantity: str         # the row's quantity text
    verdict: str          # agrees, disagrees, inconclusive, not measured
    excess: float         # distance beyond the tolerance's edge (analysis.verdicts.assess), the value's units
    context: dict         # what a cause needs of the row (e.g. the reference ensemble's H)


class Cause(NamedTuple):
    kind: str             # reduction, definition, physics
    measured: bool        # False: a hypothesis
    text: str


#: per row key: the study quantity whose bias models measure it, and the factor from that quantity's units
#: to the row's (a callable of the finding's context)
STUDY_QUANTITY = {
    "mu_eff": ("mu_eff", lambda c: 1.0),
    "tau_over_p": ("mu_eff", lambda c: 1.0),
    "tau_over_p_high_rate": ("mu_eff", lambda c: 1.0),
    "nu": ("nu", lambda c: 1.0),
    "C": ("C", lambda c: 1.0),
    # a = (R_s − R_c)/R_s / (H/R_s)^(5/2): dR_c moves a by −dR_c / (R_s (H/R_s)^(5/2)) at the reference H
    "prefactor": ("R_c", lambda c: 1.0 / (c["R_s"] * (c["H"] / c["R_s"]) ** 2.5) if c.get("H") else math.nan),
    "prefactor_law": ("R_c", lambda c: 1.0 / (c["R_s"] * (c["H"] / c["R_s"]) ** 2.5) if c.get("H") else math.nan),
    "narrower": ("W", lambda c: math.sqrt(2.0)),   # a difference of two runs: twice the variance
    "inward": ("R_c", lambda c: math.sqrt(2.0)),
}

#: rows whose statistic in models["rate_scenes"] is not the row's own key: the prefactor rows read the surface
#: band centre, a = (R_s − R_c)/R_s / (H/R_s)^(5/2) falling as R_c grows (STUDY_QUANTITY["prefactor"]'s factor)
ROW_STATISTIC = {"prefactor": "surface_R_c", "prefactor_law": "surface_R_c", "prefactor_height": "surface_R_c"}
#: how the accuracy study measures each of its quantities (analysis.study.measure), said beside its models
STUDY_MEASURED = {"mu_eff": "the unmasked band", "nu": "interior means", "C": "interior means",
                  "R_c": "the surface erf fit", "W": "the surface erf fit"}
_STATISTIC_TEXT = {"surface_R_c": "the surface band centre R_c", "surface_W": "the surface band width W"}

#: the cause of a row that the run's measured reductions do not explain (or that the study cannot measure)
_SCATTER = Cause("physics", False, "the effect is smaller than the scatter between seeds at this scale")
_NOISE = Cause("reduction", False, "noise per cell: a 2.5 mm toroidal bin of this run's wedge holds wedge/90° of the "
               "paper's particles, averaged over fewer snapshots than the paper's 40–60, and a statistic over cells "
               "(a range, a median angle, a rank correlation) carries each cell's scatter")
_RATE_RHEOLOGY = Cause("physics", False, "the stress ratio of a μ(I) rheology grows with the inertial number; the band "
                       "here is at I of order 1e-2, the paper's at about 1e-3")
TABLE = {
    "nu": Cause("reduction", False, "noise per cell: the range of cell values widens with each cell's scatter; a "
                "2.5 mm toroidal bin of this run's wedge holds wedge/90° of the paper's particles, averaged over "
                "fewer snapshots than the paper's 40–60"),
    "C": Cause("reduction", False, "the rate and the noise per cell: C falls with the inertial number in the band "
               "(../shared/PHYSICS.md: about 6 at I < 1e-3, 4.5 at I > 1e-2), and a range of cell values widens "
               "with each cell's scatter"),
    "g2": Cause("definition", False, "C counts every contact of a particle and grows with its size (3.0 below a "
                "= 0.75 mm, 8.3 above 1.25 mm); the fabric weights each particle by its volume, and the size "
                "weighting alone gives ⟨a³C⟩/(⟨a³⟩⟨C⟩) = 1.28 for this size distribution (../shared/PHYSICS.md). "
                "The paper's 1.1 may count C without rattlers or without the size weighting"),
    "gamma_dot_c": Cause("definition", False, "ringshear finds the onset of the |τ|/p plateau by a criterion (its "
                         "range is in the row); the paper reads γ̇_c off its Fig. 5, and calls it possibly \"an "
                         "artefact due to the statistical fluctuations\""),
    "tau_over_p": _RATE_RHEOLOGY,
    "mu_eff": _RATE_RHEOLOGY,
    "tau_over_p_high_rate": _RATE_RHEOLOGY,
    "tau_peak_p": _NOISE,
    "tau_I_vs_p": Cause("reduction", False, "the rate: at f_o = 0.05 s-1 the band spans a wider range of I, over which "
                        "a μ(I) rheology makes |τ|/p vary with I"),
    "viscosity": Cause("physics", False, "by eq. (6) the exponent of I at fixed p is −1 + ∂ln(|τ|/p)/∂ln I: a "
                       "μ(I) that grows with I makes it less negative than −1"),
    "viscosity_1var": Cause("definition", True, "the slope over all band cells mixes the variation with I and with "
                            "p, which are anti-correlated across the band's cells (the correlation is in the joint "
                            "row)"),
    "viscosity_columns": Cause("definition", False, "along a column of cells p and γ̇ change together (p with depth, "
                               "γ̇ across the band), so the slope is that of both"),
    "viscosity_p": Cause("definition", False, "the one-variable slope against p absorbs the variation with I"),
    "viscosity_p_joint": Cause("physics", True, "by eq. (6) the exponent of p at fixed I is ½ + ∂ln(|τ|/p)/∂ln p: "
                               "1 needs |τ|/p to grow as p^(1/2), which it does not (the |τ|/p rows)"),
    "A": Cause("definition", False, "the paper fits A and B of eq. (2) free; ringshear fits them to the "
               "seed's angular velocity profile at the surface, in 2.5 mm bins"),
    "B": Cause("definition", False, "as A"),
    "beta_free": Cause("physics", False, "the band's centre shifts with H differently from the experiment's law in "
                       "this geometry, or the band has not reached its steady position within the window"),
    "alpha": Cause("definition", False, "the paper calls the width \"almost linear\" in H without a fit; the "
                   "experiment finds W ∝ H^(2/3) (Fenistein et al. 2004), the tolerance is around 1"),
    "prefactor": Cause("physics", False, "the band's centre follows the 5/2 law with another prefactor in this "
                       "geometry, or has not reached its steady position within the window (see the convergence)"),
    "prefactor_offset": Cause("physics", False, "as the prefactor"),
    "prefactor_law": Cause("physics", False, "as the prefactor: the paper itself finds 80–90 % of the law"),
    "agreement": Cause("definition", True, "the paper's figure is its mean relative deviation over 9 heights with "
                       "one run each; here over the heights whose expected shift exceeds a bin (named in the row)"),
    "narrower": _SCATTER, "inward": _SCATTER, "inward_prefactor": _SCATTER, "taller": _SCATTER,
    "A_friction": _SCATTER, "B_friction": _SCATTER, "g2_friction": _SCATTER,
    "nu_friction": _SCATTER, "C_friction": _SCATTER, "trF_friction": _SCATTER,
    "nu_dz": _NOISE, "C_dz": _NOISE, "trF_dz": _NOISE, "nu_band": _NOISE, "C_band": _NOISE, "trF_band": _NOISE,
    "p_dz": _NOISE, "p_trF": _NOISE, "stress_angle_rate": _NOISE,
    "surface_dip": Cause("definition", False, "the surface height is where ν falls to half its bulk value in each "
                         "radial column; the band dilates its column and agitates its top layer, which spreads that "
                         "fall over a thicker layer and can move the half-density point up, while the paper reads "
                         "the filling height off its snapshots"),
    "shift_deep": Cause("physics", False, "the band's centre line R_c(z) bends inward in the upper half in this "
                        "geometry, or has not reached its steady shape within the window"),
    "tilt_centre": Cause("definition", False, "θ is computed from the smoothed gradient of ω on 2.5 mm cells, the "
                         "centre line from the erf fits per height: both carry the cells' resolution"),
    "tilt_horizontal": Cause("physics", False, "the shear planes are (nearly) vertical or horizontal in the band"),
    "spin": Cause("physics", False, "a particle's mean spin follows half the local vorticity, which lies in the "
                  "shear plane (normal to both the flow and γ̂), not along γ̂"),
    "spin_rel": Cause("physics", False, "as the spin: with the local rotation removed, half the vorticity of the "
                      "shear is normal to γ̂"),
    "stress_angle": _NOISE,
}


def run_settings(scene: dict, window: tuple[float, float, int], models: dict, bin_size: float | None) -> dict:
    """The study knobs' values of a run: wedge, dt as t_c,min / dt (t_c,min of the study's material, scaled
    by sqrt(k_n)), f_o, the window's start in the study's time at its f_o (the strain kept), its snapshots,
    the cell size and k_n; from the run's scene (simcore Scene as a dict) and window (start, end, n)."""
    ref = models["reference"]
    g, sh, num, mat = (scene.get(k, {}) for k in ("geometry", "shear", "numerics", "material"))
    t_c = ref["dt"] / ref["dt_over_tc"] * math.sqrt(float(ref["settings"]["k_n"]) / float(mat.get("k_n", math.nan)))
    f_o = float(sh.get("f_o", math.nan))
    out = {"wedge_angle_deg": float(g.get("wedge_angle_deg", math.nan)), "dt_fraction": t_c / float(num["dt"]),
           "f_o": f_o, "t_start": window[0] * f_o / float(ref["settings"]["f_o"]),
           "window_snapshots": float(window[2]), "k_n": float(mat.get("k_n", math.nan))}
    if bin_size is not None:
        out["bin_size"] = float(bin_size)
    return {k: v for k, v in out.items() if math.isfinite(v)}


def ensemble_run_settings(ds, models: dict | None) -> dict | None:
    """The study knobs' values (``run_settings``) of the runs of ensemble ``ds`` (a ringshear.ensemble
    Dataset): its scene, its averaging window and its radial cell size; None without ``ds`` or ``models``."""
    import numpy as np

    from . import ensemble as E
    from .files import scene_of

    if ds is None or models is None:
        return None
    window = (float(ds.attrs.get("window_start", math.nan)), float(ds.attrs.get("window_end", math.nan)),
              int(ds.attrs.get("n_snapshots", 0)))
    fields = E.fields_view(ds)
    r = fields["r"].values if fields is not None and "r" in fields.coords else np.array([])
    return run_settings(scene_of(ds), window, models, float(np.median(np.diff(r))) if r.size > 1 else None)


def describe_settings(s: dict) -> str:
    parts = []
    if "f_o" in s:
        parts.append(f"f_o = {s['f_o']:g} s-1")
    if "wedge_angle_deg" in s:
        parts.append(f"{s['wedge_angle_deg']:g}° wedge")
    if "dt_fraction" in s:
        parts.append(f"dt = t_c,min/{s['dt_fraction']:.3g}")
    if "window_snapshots" in s:
        parts.append(f"{s['window_snapshots']:.0f} snapshots")
    return ", ".join(parts)


#: the scene of the accuracy study (config/accuracy.yaml): its models are measured there only
STUDY_SCENE = "H = 12 mm, μ = 0.4"
STUDY_MU = 0.4
#: the causes' intro where the rate was measured at the rows' own scenes (models["rate_scenes"])
RATE_SCENES_NOTE = (" Where the accuracy study measured the rate on a row's own statistic at the row's own H and μ "
                    "(its rate scenes, seed-paired), the rate's term is that measurement, named in the line with "
                    "where it was measured; the other reductions' terms are the study's models, measured at "
                    f"{STUDY_SCENE}.")
UNRESOLVED = Cause("unresolved", True, "the value lies within 2 SE of its tolerance's edge: neither reproduced nor "
                   "refuted at this number of seeds (the seeds that would resolve it are listed above)")


def explain(f: Finding, models: dict | None, settings: dict | None) -> tuple[Cause, str]:
    """(cause, the measured line of the study's reductions or ''), for one finding: an inconclusive one is
    unresolved (its SE, not a cause, keeps it from a verdict); a disagreeing one gets the reductions'
    measured bias when the study measures its quantity, and the table's cause when they do not explain it.
    The study's models are measured at STUDY_SCENE: applied to another μ, an explanation by them is a
    hypothesis, not a measurement. Where ``models["rate_scenes"]`` measured the rate on the row's statistic at
    its μ (and ``f.context["fill_height"]`` and ``settings["f_o"]`` are given), the rate's term is that
    measurement and the other knobs' are the study's models (the module docstring)."""
    from .study import bias_bound

    table = TABLE.get(f.key, Cause("physics", False, "not known"))
    if f.verdict == "inconclusive":
        table = UNRESOLVED
    rate = _row_rate(f, models, settings)
    if rate is not None:
        return _explain_with_rate(f, table, rate, models, settings)
    mapped = STUDY_QUANTITY.get(f.key)
    if mapped is None or models is None or not settings:
        return table, ""
    q, factor_of = mapped
    b = bias_bound(models, settings).get(q)
    factor = factor_of(f.context)
    if b is None or not math.isfinite(factor) or not math.isfinite(b.se):
        return table, ""
    bound, signed, se = (abs(factor) * b.bound, factor * b.signed, abs(factor) * b.se)
    largest = max(b.terms.items(), key=lambda kv: abs(kv[1][0]))[0] if b.terms else "none"
    line = (f"the run's reductions ({describe_settings(settings)}; the accuracy study's models, measured at "
            f"{STUDY_SCENE}) predict |bias| ≤ {fmt_pm_each(bound, se, 2)} "
            f"(signed {fmt_number(signed, 2)}; largest: {largest}), against {fmt_number(abs(f.excess), 2)} "
            "beyond the tolerance")
    if f.verdict == "inconclusive":
        return table, line
    same_scene = isinstance(f.mu, float) and f.mu == STUDY_MU
    if math.isfinite(f.excess) and bound + 2.0 * se >= abs(f.excess):
        knobs = ", ".join(k for k, (v, _) in sorted(b.terms.items(), key=lambda kv: -abs(kv[1][0]))
                          if abs(v) >= 0.1 * b.bound) or largest
        where = "" if same_scene else f" if their effect at {STUDY_SCENE} holds here"
        return Cause("reduction", same_scene, f"the reductions can carry it across the edge ({knobs}){where}"), line
    return table, line + ": the measured reductions do not explain it"


class _RowRate(NamedTuple):
    """The rate measured at a finding's own scene (scene_rate_bias), in the row's units."""
    bias: object          # analysis.study.SceneBias of the statistic
    statistic: str        # the rate_scenes statistic read (the row's key, or ROW_STATISTIC's)
    factor: float         # from the statistic's units to the row's (1 for the row's own statistic)
    log: bool             # the statistic is in ln (its bias a relative one)
    n: int | None         # the fewest seed pairs of an end used
    f_o: float            # the run's rate, s-1
    f_o_ref: tuple        # the entries' slowest rates, s-1


def _row_rate(f: Finding, models: dict | None, settings: dict | None) -> _RowRate | None:
    """The rate measured on the finding's statistic at its nominal fill height (context ``fill_height``, m) and
    μ, at settings' f_o against each entry's slowest rate; None without rate_scenes, an entry, f_o or the fill
    height, or where an end or its SE is not finite."""
    from .study import scene_rate_bias

    if models is None or not settings or "rate_scenes" not in models or "f_o" not in settings:
        return None
    H = f.context.get("fill_height")
    if H is None or not math.isfinite(float(H)):
        return None
    statistic = ROW_STATISTIC.get(f.key, f.key)
    friction = isinstance(f.mu, str)
    b = scene_rate_bias(models, statistic, float(H), None if friction else f.mu, float(settings["f_o"]),
                        friction=friction)
    if b is None or not all(math.isfinite(v) for v in b.value + b.se):
        return None
    if statistic == f.key:
        factor = 1.0
    else:   # the prefactor rows: a falls as R_c grows
        factor = -STUDY_QUANTITY["prefactor" if f.key == "prefactor_height" else f.key][1](f.context)
    if not math.isfinite(factor):
        return None
    scenes = models["rate_scenes"]["scenes"]
    stats = [scenes[name]["statistics"][statistic] for name in b.entries]
    ns = [int(e["n"]) for st in stats for e in st["ends"] if e.get("n") is not None]
    refs = tuple(sorted({min(float(r) for r in scenes[name]["f_o"]) for name in b.entries}))
    return _RowRate(b, statistic, factor, any(bool(st.get("log")) for st in stats), min(ns) if ns else None,
                    float(settings["f_o"]), refs)


def _rate_where(f: Finding, r: _RowRate) -> str:
    """'H = 38 mm, μ = 0' (or 'H = 12 and 38 mm, μ = 0.4, linear in H to 25 mm'), with the holds named."""
    mu = f"μ = {f.mu:g}" if isinstance(f.mu, float) else f"μ = {f.mu}"
    hs = r.bias.heights
    where = (f"H = {hs[0] * 1e3:.3g} mm, {mu}" if len(hs) == 1 else
             f"H = {hs[0] * 1e3:.3g} and {hs[1] * 1e3:.3g} mm, {mu}, linear in H to "
             f"{float(f.context['fill_height']) * 1e3:.3g} mm")
    return where + (f"; {r.bias.held}" if r.bias.held else "")


def _explain_with_rate(f: Finding, table: Cause, r: _RowRate, models: dict, settings: dict) -> tuple[Cause, str]:
    """explain() where the rate was measured at the finding's own scene (the module docstring)."""
    from .study import bias_bound
    from .study.predict import RATE_SETTING

    b = r.bias
    i = max(range(len(b.value)), key=lambda k: abs(b.value[k]))
    rate_b, rate_se = abs(r.factor * b.value[i]), abs(r.factor) * b.se[i]
    own = r.statistic == f.key
    stat_text = "this row's statistic" if own else _STATISTIC_TEXT.get(r.statistic, r.statistic)
    where = _rate_where(f, r)
    H = float(f.context["fill_height"])
    at_height = b.heights[0] - 1e-9 <= H <= b.heights[-1] + 1e-9

    def moved(k):
        text = fmt_pm_each(r.factor * b.value[k], abs(r.factor) * b.se[k], 2)
        return text + ("" if own else f" ({stat_text} by {fmt_pm_each(b.value[k], b.se[k], 2)})")

    it = "its logarithm" if r.log else "it"
    ends = (f"{it} by {moved(0)}" if len(b.value) == 1 else
            f"the low end by {moved(0)} and the high end by {moved(1)}" + (" in ln" if r.log else ""))
    refs = "/".join(f"{x:g}" for x in r.f_o_ref)
    pairs = "" if r.n is None else f", {r.n} seed pairs"
    line = f"the rate (f_o = {r.f_o:g} against {refs} s-1{pairs}; measured on {stat_text} at {where}) moves {ends}"

    others = None
    mapped = STUDY_QUANTITY.get(f.key)
    rest = {k: v for k, v in settings.items() if k != RATE_SETTING}
    if mapped is not None and models.get("bias") and rest:
        q, factor_of = mapped
        ob, of = bias_bound(models, rest).get(q), factor_of(f.context)
        if ob is not None and ob.terms and math.isfinite(of) and math.isfinite(ob.se):
            others = (ob, abs(of) * ob.bound, abs(of) * ob.se)
            line += (f"; the other reductions ({describe_settings(rest)}; the accuracy study's models at "
                     f"{STUDY_SCENE}, {STUDY_MEASURED.get(q, q)}) predict |bias| ≤ "
                     f"{fmt_pm_each(others[1], others[2], 2)}")
    line += f", against {fmt_number(abs(f.excess), 2)} beyond the tolerance"
    if f.verdict == "inconclusive":
        return table, line
    exc = f.excess
    if math.isfinite(exc) and rate_b + 2.0 * rate_se >= abs(exc):
        text = f"the rate carries it across the edge (measured on {stat_text} at {where})"
        if not at_height:
            text += f" if its effect there holds at H = {H * 1e3:.3g} mm"
        return Cause("reduction", at_height, text), line
    together = others is not None and rate_b + others[1] + 2.0 * math.hypot(rate_se, others[2]) >= abs(exc)
    if math.isfinite(exc) and together:
        ob = others[0]
        knobs = ["rate"] + [k for k, (v, _) in sorted(ob.terms.items(), key=lambda kv: -abs(kv[1][0]))
                            if abs(v) >= 0.1 * ob.bound and abs(v) > 0]
        same_scene = isinstance(f.mu, float) and f.mu == STUDY_MU
        cond = "" if same_scene else f" if their effect at {STUDY_SCENE} holds here"
        text = (f"the rate and the other reductions can carry it across the edge ({', '.join(knobs)}; the rate "
                f"measured on {stat_text} at {where}){cond}")
        return Cause("reduction", same_scene and at_height, text), line
    return table, (line + ": the measured reductions do not explain it (the rate measured on "
                   f"{stat_text} at {'its own H and μ' if at_height else where})")


def cause_lines(findings: list[Finding], models: dict | None, settings: dict | None,
                settings_by_mu: dict | None = None) -> list[str]:
    """The report's section of causes, one line per finding that was measured and does not agree.
    ``settings``: the run's study settings (``run_settings``); ``settings_by_mu``: those of each μ's reference
    ensemble (μ -> settings), used for the findings of that μ (the others: ``settings``)."""
    todo = [f for f in findings if f.verdict not in ("agrees", "not measured")]
    if not todo:
        return []
    out = ["## Why the claims that are not reproduced are not",
           "", "Every verdict other than *agrees*. A disagreeing one gets its cause: a **reduction** of this run "
           "against the paper's (which, and by how much), a **definition** that differs from the paper's (how), "
           "or the **physics**; *measured* where the accuracy study (reports/accuracy/) or this report measures "
           "it, else a *hypothesis*. An inconclusive one is **unresolved**: its across-seed SE, not a cause, "
           "keeps it from a verdict; the reductions' measured bias is given beside it."
           + ("" if models is not None else " (No accuracy-study models were given: every cause is from the "
                                             "table of analysis/causes.py.)")
           + (RATE_SCENES_NOTE if models is not None and "rate_scenes" in models else ""), ""]
    for f in todo:
        own = settings_by_mu.get(f.mu) if settings_by_mu else None
        cause, line = explain(f, models, own if own else settings)
        mu = f"μ = {f.mu:g}" if isinstance(f.mu, float) else f"μ = {f.mu}"
        status = "" if cause is UNRESOLVED else (", measured" if cause.measured else ", hypothesis")
        out.append(f"- {mu}, {f.quantity} ({f.verdict}): **{cause.kind}**{status}: {cause.text}"
                   + (f". Measured: {line}." if line else "."))
    return out + [""]


__all__ = ["Cause", "Finding", "RATE_SCENES_NOTE", "ROW_STATISTIC", "STUDY_MEASURED", "STUDY_QUANTITY", "TABLE",
           "cause_lines", "ensemble_run_settings", "explain", "run_settings"]
