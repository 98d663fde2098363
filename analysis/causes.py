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
rate (``row_rate_term``: per end, signed as measured, in the row's units), and the other knobs' terms are the
study's models (settings without f_o, measured at H = 12 mm, μ = 0.4), so nothing is counted twice. The rate is
applied with its sign, per end: the row's value less the shift (× exp(−shift) for a statistic in ln), its SE
the row's and the rate's in quadrature, re-assessed against the row's tolerance (analysis.verdicts.assess). The
rate carries the value across the edge where the corrected value lies within 2 SE of the tolerance or inside it
(excess − 2 SE <= 0); with the other knobs, where their |bias| bound closes what is left. A rate that moves the
value away from the paper, or moves only an end that was inside the tolerance, explains nothing. The rate alone
carrying it is *measured* at any μ (where H lies within the measured heights); a cause that needs the other
knobs too is measured at μ = 0.4 only, as before. The friction rows ("0.4 − 0") are a difference of two runs
that share every other reduction: their bias is taken to cancel, and only the rate's measured term is counted.
Every line names where each term was measured. A rate term that cannot be used (an end or its SE not finite,
or an SE of 0 for a nonzero shift: every seed moved alike, its precision unknown) is named in the line, and the
causes fall back to the study's models. Without ``rate_scenes`` (or without an entry for the row) the causes are
the study's models' alone, as above.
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
#: rows whose statistic moves against R_c: a = (R_s − R_c)/(R_s x^(5/2)) falls as R_c grows
AGAINST_R_C = frozenset(k for k, statistic in ROW_STATISTIC.items() if statistic == "surface_R_c")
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
                    "where it was measured, and the row's value less it (with its sign, per end) is assessed "
                    "against the tolerance again; the other reductions' terms are the study's models, measured at "
                    f"{STUDY_SCENE} (none for the friction rows, whose two runs share them: their bias cancels).")
UNRESOLVED = Cause("unresolved", True, "the value lies within 2 SE of its tolerance's edge: neither reproduced nor "
                   "refuted at this number of seeds (the seeds that would resolve it are listed above)")


def explain(f: Finding, models: dict | None, settings: dict | None) -> tuple[Cause, str]:
    """(cause, the measured line of the study's reductions or ''), for one finding: an inconclusive one is
    unresolved (its SE, not a cause, keeps it from a verdict); a disagreeing one gets the reductions'
    measured bias when the study measures its quantity, and the table's cause when they do not explain it.
    The study's models are measured at STUDY_SCENE: applied to another μ, an explanation by them is a
    hypothesis, not a measurement. Where ``models["rate_scenes"]`` measured the rate on the row's statistic at
    its μ (and ``f.context["fill_height"]`` and ``settings["f_o"]`` are given), the rate's term is that
    measurement, applied with its sign to the row's value (``f.context["measure"]``), and the other knobs' are
    the study's models (the module docstring); a measured term that cannot be used is named in the line."""
    from .study.predict import RATE_SETTING

    table = TABLE.get(f.key, Cause("physics", False, "not known"))
    if f.verdict == "inconclusive":
        table = UNRESOLVED
    rate = None
    if models is not None and settings and RATE_SETTING in settings:
        rate = row_rate_term(models, f.key, f.context, f.mu, float(settings[RATE_SETTING]))
    if rate is not None and not rate.unusable:
        return _explain_with_rate(f, table, rate, models, settings)
    cause, line = _explain_with_study(f, table, models, settings)
    if rate is not None:
        note = (f"the rate measured on {_statistic_text(f.key, rate)} at {_rate_where(f, rate)} is not used: "
                f"{rate.unusable}" + ("; the rate's term above is the study's model" if line else ""))
        line = f"{line}; {note}" if line else note
    return cause, line


def _explain_with_study(f: Finding, table: Cause, models: dict | None, settings: dict | None) -> tuple[Cause, str]:
    """explain() by the study's models alone (every knob of ``settings``, the rate included)."""
    from .study import bias_bound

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


class RateTerm(NamedTuple):
    """The rate measured on a row's statistic at the row's own scene (``row_rate_term``), in the row's units."""
    shift: tuple          # per end (one, or (low, high)): the row's value at f_o less that at the reference rate,
    #                       signed as measured; ln units for a log statistic (the value moves by exp(shift))
    se: tuple             # per end: the shift's SE, the same units
    statistic: str        # the rate_scenes statistic read (the row's key, or ROW_STATISTIC's)
    factor: float         # from the statistic's units to the row's, signed (row_factor)
    log: bool             # the statistic is in ln (its shift a relative one)
    n: int | None         # the fewest seed pairs of an end used
    bias: object          # the statistic's analysis.study.SceneBias (its own units, heights, holds, entries)
    f_o: float            # the rate the shift is taken at, s-1
    f_o_ref: tuple        # the rates it is taken against, s-1 (the entries' slowest, or the one given)
    unusable: str         # why the term cannot be used ("" where it can)


def row_factor(key: str, context: dict) -> float:
    """From the units of row ``key``'s rate_scenes statistic (ROW_STATISTIC) to the row's, signed: 1 for the
    row's own statistic; for the prefactor rows (AGAINST_R_C) −1 / (R_s (H/R_s)^(5/2)) in m-1 (``context``'s
    R_s and measured H, m), NaN without them."""
    if key not in ROW_STATISTIC:
        return 1.0
    return -STUDY_QUANTITY["prefactor"][1](context) if key in AGAINST_R_C else math.nan


def row_rate_term(models: dict | None, key: str, context: dict, mu, f_o: float,
                  f_o_ref: float | None = None) -> RateTerm | None:
    """The rate's term of row ``key`` at its own scene: analysis.study.scene_rate_bias of the row's statistic
    (ROW_STATISTIC, else the key) at ``context["fill_height"]`` (m) and ``mu`` (the friction entries for a
    string μ, "0.4 − 0"), b(f_o) − b(f_o_ref) (s-1; f_o_ref None: each entry's slowest rate), times
    ``row_factor``: per end the signed shift and its SE in the row's units. None without
    ``models["rate_scenes"]``, a finite fill height or an entry that holds the statistic. A term that cannot be
    used says why in ``unusable``: no factor to the row's units, an end or its SE not finite, or an SE of 0 for
    a nonzero shift (every seed moved alike: its precision is unknown; a zero shift with SE 0, no seed moving
    or the same two rates, is kept)."""
    from .study import scene_rate_bias

    if not models or "rate_scenes" not in models:
        return None
    H = context.get("fill_height")
    if H is None or not math.isfinite(float(H)):
        return None
    statistic = ROW_STATISTIC.get(key, key)
    friction = isinstance(mu, str)
    b = scene_rate_bias(models, statistic, float(H), None if friction else mu, float(f_o), f_o_ref,
                        friction=friction)
    if b is None:
        return None
    factor = row_factor(key, context)
    scenes = models["rate_scenes"]["scenes"]
    stats = [scenes[name]["statistics"][statistic] for name in b.entries]
    ns = [int(e["n"]) for st in stats for e in st["ends"] if e.get("n") is not None]
    n = min(ns) if ns else None
    refs = ((float(f_o_ref),) if f_o_ref is not None else
            tuple(sorted({min(float(r) for r in scenes[name]["f_o"]) for name in b.entries})))
    pairs = "" if n is None else f" ({n} seed pair{'' if n == 1 else 's'})"
    if not math.isfinite(factor):
        why = "its factor to the row's units is not known (no measured H or R_s)"
    elif not all(math.isfinite(v) for v in b.value):
        why = f"an end has no finite shift{pairs}"
    elif not all(math.isfinite(e) for e in b.se):
        why = f"an end's SE is not finite{pairs}"
    elif any(e == 0 and v != 0 for v, e in zip(b.value, b.se, strict=True)):
        why = f"an end's SE is 0 for a nonzero shift{pairs}: every seed moved alike, so its precision is unknown"
    else:
        why = ""
    return RateTerm(tuple(factor * v for v in b.value), tuple(abs(factor) * e for e in b.se), statistic, factor,
                    any(bool(st.get("log")) for st in stats), n, b, float(f_o), refs, why)


def apply_shift(value, shift, log: bool):
    """``value`` (a float, or a (low, high) tuple) less ``shift`` (a float, or one per end), or × exp(−shift)
    for a statistic in ln; a tuple for a tuple."""
    ends = value if isinstance(value, tuple) else (value,)
    shifts = shift if isinstance(shift, tuple) else (shift,)
    if len(shifts) == 1:
        shifts = shifts * len(ends)
    if len(shifts) != len(ends):
        raise ValueError(f"apply_shift: {len(shifts)} shifts for {len(ends)} ends; allowed: one, or one per end")
    out = tuple(float(v) * math.exp(-float(d)) if log else float(v) - float(d)
                for v, d in zip(ends, shifts, strict=True))
    return out if isinstance(value, tuple) else out[0]


class Corrected(NamedTuple):
    """A row's value less the rate's measured shift, re-assessed against its tolerance."""
    value: object         # a float, or (low, high)
    se: float             # the row's SE and the shift's (of the end that sets the distance) in quadrature
    excess: float         # distance beyond the tolerance (analysis.verdicts.assess), the tolerance's metric
    verdict: str


def rate_corrected(key: str, measure, r: RateTerm) -> Corrected | None:
    """``measure`` (the row's analysis.report_rows.Measure) less the rate's shift per end (``apply_shift``), its
    SE hypot(the row's SE (an unknown one counts as 0), the shift's SE of the end farther from the paper's end for
    a range), re-assessed by analysis.verdicts.assess; None without a measure, a tolerance, a finite value, or
    where the shift's ends do not match the value's."""
    from .verdicts import TOLERANCES, assess

    if measure is None or key not in TOLERANCES:
        return None
    ends = measure.value if isinstance(measure.value, tuple) else (measure.value,)
    if len(r.shift) not in (1, len(ends)) or not all(math.isfinite(float(v)) for v in ends):
        return None
    shift = r.shift if len(r.shift) == len(ends) else r.shift * len(ends)
    ses = r.se if len(r.se) == len(ends) else r.se * len(ends)
    value = apply_shift(measure.value, shift if isinstance(measure.value, tuple) else shift[0], r.log)
    paper = measure.paper
    j = 0
    if isinstance(value, tuple) and isinstance(paper, tuple) and len(paper) == len(value):
        j = max(range(len(value)), key=lambda k: abs(value[k] - paper[k]))
    elif isinstance(value, tuple):
        j = max(range(len(ses)), key=lambda k: ses[k])
    own = float(measure.se) if measure.se is not None and math.isfinite(float(measure.se)) else 0.0
    se = math.hypot(own, ses[j])
    _, verdict, excess = assess(key, value, se, paper)
    return Corrected(value, se, excess, verdict)


def _statistic_text(key: str, r: RateTerm) -> str:
    return "this row's statistic" if r.statistic == key else _STATISTIC_TEXT.get(r.statistic, r.statistic)


def _rate_where(f: Finding, r: RateTerm) -> str:
    """'H = 38 mm, μ = 0' (or 'H = 12 and 38 mm, μ = 0.4, linear in H to 25 mm'), with the holds named."""
    mu = f"μ = {f.mu:g}" if isinstance(f.mu, float) else f"μ = {f.mu}"
    hs = r.bias.heights
    where = (f"H = {hs[0] * 1e3:.3g} mm, {mu}" if len(hs) == 1 else
             f"H = {hs[0] * 1e3:.3g} and {hs[1] * 1e3:.3g} mm, {mu}, linear in H to "
             f"{float(f.context['fill_height']) * 1e3:.3g} mm")
    return where + (f"; {r.bias.held}" if r.bias.held else "")


def _corrected_text(key: str, c: Corrected) -> str:
    ends = c.value if isinstance(c.value, tuple) else (c.value,)
    value = "–".join(fmt_number(v, 3) for v in ends)
    where = (f"{fmt_pm_each(c.excess, c.se, 2)} beyond the tolerance" if c.excess > 0 else
             f"inside the tolerance by {fmt_pm_each(-c.excess, c.se, 2)}")
    return f"less the rate's shift the value is {value}, {where}"


def _explain_with_rate(f: Finding, table: Cause, r: RateTerm, models: dict, settings: dict) -> tuple[Cause, str]:
    """explain() where the rate was measured at the finding's own scene (the module docstring)."""
    from .study import bias_bound
    from .study.predict import RATE_SETTING

    b = r.bias
    own = r.statistic == f.key
    stat_text = _statistic_text(f.key, r)
    where = _rate_where(f, r)
    H = float(f.context["fill_height"])
    at_height = b.heights[0] - 1e-9 <= H <= b.heights[-1] + 1e-9
    friction = isinstance(f.mu, str)

    def moved(k):
        text = fmt_pm_each(r.shift[k], r.se[k], 2)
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
    if mapped is not None and models.get("bias") and rest and not friction:
        q, factor_of = mapped
        ob, of = bias_bound(models, rest).get(q), factor_of(f.context)
        if ob is not None and ob.terms and math.isfinite(of) and math.isfinite(ob.se):
            others = (ob, abs(of) * ob.bound, abs(of) * ob.se)
            line += (f"; the other reductions ({describe_settings(rest)}; the accuracy study's models at "
                     f"{STUDY_SCENE}, {STUDY_MEASURED.get(q, q)}) predict |bias| ≤ "
                     f"{fmt_pm_each(others[1], others[2], 2)}")
    line += f", against {fmt_number(abs(f.excess), 2)} beyond the tolerance"
    if friction:        # both runs share every other reduction: its bias cancels in their difference
        line += " (the other reductions are shared by both runs: their bias cancels in the difference)"
    c = rate_corrected(f.key, f.context.get("measure"), r)
    if c is not None and math.isfinite(c.excess):
        line += "; " + _corrected_text(f.key, c)
    if f.verdict == "inconclusive":
        return table, line
    if c is None or not math.isfinite(c.excess):
        return table, line + ": the rate's measured shift cannot be applied to this row's value"
    if c.excess - 2.0 * c.se <= 0:
        text = f"the rate carries it across the edge (measured on {stat_text} at {where})"
        if not at_height:
            text += f" if its effect there holds at H = {H * 1e3:.3g} mm"
        return Cause("reduction", at_height, text), line
    if others is not None and c.excess - others[1] - 2.0 * math.hypot(c.se, others[2]) <= 0:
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


__all__ = ["AGAINST_R_C", "Cause", "Corrected", "Finding", "RATE_SCENES_NOTE", "ROW_STATISTIC", "RateTerm",
           "STUDY_MEASURED", "STUDY_QUANTITY", "TABLE", "apply_shift", "cause_lines", "ensemble_run_settings",
           "explain", "rate_corrected", "row_factor", "row_rate_term", "run_settings"]
