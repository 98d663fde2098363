"""Comparison with the paper: deviations, tolerances and verdicts of the report's rows.

Contract: ``judge(key, value, se, paper)`` compares one measured quantity with the
paper's value under the row's ``TOLERANCES`` entry and returns (tolerance text,
verdict) by ``VERDICT_RULE`` (``assess`` adds the distance beyond the tolerance);
``seeds_to_resolve`` estimates how many seeds would turn an inconclusive verdict
into a definite one; ``reduction_kinds`` / ``not_comparable`` say which
rows a reduced-scale run cannot compare. The tolerances are ours and
``tolerance_notes`` states why each was chosen.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


from .paper import PAPER_DURATION, PAPER_F_O, PAPER_N_MOBILE, PAPER_R_O


# ----------------------------------------------------------------------------- comparison

def deviation(value: float, se: float, paper: float, paper_se: float = 0.0, systematic: str = "") -> str:
    """'+12 % (1.3 SE)': relative deviation from the paper's value and its size in combined standard errors; where
    the definition carries a known systematic of that size (``systematic``, a phrase naming it), the phrase instead
    of the SE count, which would read the systematic as significance."""
    if not (np.isfinite(value) and np.isfinite(paper)):
        return "not measured"
    rel = (value - paper) / paper * 100 if paper != 0 else math.nan
    text = f"{rel:+.0f} %" if np.isfinite(rel) else f"{value - paper:+.3g}"
    sig = math.hypot(se if np.isfinite(se) else math.nan, paper_se)
    if systematic:
        text += f"; {systematic}: no SE count"
    elif np.isfinite(sig) and sig > 0:
        text += f" ({abs(value - paper) / sig:.1f} SE)"
    return text


def range_agreement(lo: float, hi: float, paper_lo: float, paper_hi: float) -> str:
    """How a measured range [lo, hi] relates to the paper's: inside / overlaps / disjoint."""
    if not (np.isfinite(lo) and np.isfinite(hi)):
        return "not measured"
    if paper_lo <= lo and hi <= paper_hi:
        return "inside the paper's range"
    if lo <= paper_lo and paper_hi <= hi:
        return "contains the paper's range (wider)"
    if hi < paper_lo or lo > paper_hi:
        return "disjoint from the paper's range"
    return f"overlaps ({100 * (min(hi, paper_hi) - max(lo, paper_lo)) / (paper_hi - paper_lo):.0f} % of the paper's)"


def reduction_kinds(config_summary: dict | None) -> dict[str, str]:
    """How a run differs from the paper's: kind ('geometry', 'wedge', 'N', 'duration', 'rate') -> sentence;
    empty when it is at the paper's scale.

    ``config_summary`` keys (all optional): geometry {R_i, R_s, R_o} (m), wedge_angle_deg, N (mobile particles),
    duration (s), dt (s), f_o (s-1). dt is shown in the report but does not change comparability by itself.
    """
    c = config_summary or {}
    kinds = {}
    R_o = float(c.get("geometry", {}).get("R_o", PAPER_R_O))
    if not math.isclose(R_o, PAPER_R_O, rel_tol=1e-3):
        kinds["geometry"] = (f"geometry scaled by R_o/0.110 = {R_o / PAPER_R_O:.3g} with particles of the paper's "
                             "size: absolute lengths (H, R_c, W) are not comparable; the window is scaled; the band "
                             "exponents (β, α) and the agreement feel the cell-to-grain ratio")
    wedge = c.get("wedge_angle_deg")
    if wedge is not None and not math.isclose(float(wedge), 90.0):
        kinds["wedge"] = f"wedge {float(wedge):g}° instead of the paper's quarter ring (90°)"
    N = c.get("N")
    if N is not None and int(N) < PAPER_N_MOBILE / 2:
        kinds["N"] = (f"N = {int(N)} mobile particles instead of about {PAPER_N_MOBILE}: fewer particles per cell, "
                      "the ranges of ν and C widen with noise")
    dur = c.get("duration")
    if dur is not None and float(dur) < PAPER_DURATION:
        kinds["duration"] = (f"duration {float(dur):g} s instead of more than {PAPER_DURATION:g} s: the averages "
                             "may include the transient and are not converged; every number is indicative only")
    f_o = c.get("f_o")
    if f_o is not None and not math.isclose(float(f_o), PAPER_F_O, rel_tol=1e-3):
        kinds["rate"] = (f"f_o = {float(f_o):g} s-1 instead of {PAPER_F_O:g} s-1: strain-rate thresholds are scaled "
                         f"by {float(f_o) / PAPER_F_O:.3g}; I and |τ|/γ̇ are not comparable in absolute value")
    return kinds


def reduced_scale_notes(config_summary: dict | None) -> list[str]:
    """The sentences of ``reduction_kinds`` (empty list at the paper's scale)."""
    return list(reduction_kinds(config_summary).values())


#: which reductions make which rows not comparable (row key -> kinds); 'duration' affects every row
NOT_COMPARABLE_UNDER = {
    "viscosity": {"rate"}, "viscosity_p": {"rate"}, "viscosity_1var": {"rate"}, "viscosity_columns": {"rate"},
    "viscosity_p_joint": {"rate"}, "gamma_dot_c": {"rate"}, "tau_I_vs_p": {"rate"},
    "beta_free": {"geometry"}, "prefactor": {"geometry"}, "prefactor_offset": {"geometry"},
    "prefactor_law": {"geometry"}, "alpha": {"geometry"}, "agreement": {"geometry"}, "shift_deep": {"geometry"},
    "narrower": {"geometry"}, "inward": {"geometry"}, "inward_prefactor": {"geometry"}, "taller": {"geometry"},
}


def not_comparable(row_key: str, kinds) -> bool:
    """Whether the row ``row_key`` is not comparable with the paper under the reductions ``kinds``."""
    kinds = set(kinds)
    return "duration" in kinds or bool(NOT_COMPARABLE_UNDER.get(row_key, set()) & kinds)


# ----------------------------------------------------------------------------- tolerances and verdicts

@dataclass(frozen=True)
class Tolerance:
    """How far ringshear's value may lie from the paper's and still agree with it.

    ``kind``: 'rel' |v - p| <= value |p|; 'abs' |v - p| <= value; 'factor' max(v/p, p/v) <= value;
    'range' both ends of the measured range within value x (the paper's span) of the paper's ends;
    'sign' the difference has the sign the paper states (the value passed is the one the paper says is
    negative); 'below' / 'above' the value lies below / above the bound ``value``. ``why`` is shown in the report.
    """

    kind: str
    value: float
    why: str
    label: str = ""   # text of the tolerance column instead of the default

    def text(self, paper=None) -> str:
        if self.label:
            return self.label
        if self.kind == "rel":
            return f"± {self.value * 100:g} %"
        if self.kind == "abs":
            return f"± {self.value:g}"
        if self.kind == "factor":
            return f"× or ÷ {self.value:g}"
        if self.kind == "range":
            span = (paper[1] - paper[0]) if paper is not None else math.nan
            return f"ends ± {self.value * span:.2g}" if np.isfinite(span) else f"ends ± {self.value:g} of the span"
        if self.kind == "below":
            return f"< {self.value:g}"
        if self.kind == "above":
            return f"> {self.value:g}"
        return "sign"

    def excess(self, value, se: float, paper) -> tuple[float, float]:
        """(distance beyond the tolerance, its standard error), both in the metric of ``kind``; <= 0: inside.

        'range': ``value`` and ``paper`` are (low, high), ``se`` the SE of one end; 'sign': ``value`` is the
        difference the paper says is negative (``paper`` unused)."""
        se = float(se) if se is not None and np.isfinite(se) else math.nan
        if self.kind == "range":
            lo, hi = value
            d = max(abs(lo - paper[0]), abs(hi - paper[1]))
            return d - self.value * (paper[1] - paper[0]), se
        if self.kind == "sign":
            return float(value), se
        if self.kind == "below":
            return float(value) - self.value, se
        if self.kind == "above":
            return self.value - float(value), se
        if self.kind == "factor":
            if not (value > 0 and paper > 0):
                return math.nan, se
            return abs(math.log(value / paper)) - math.log(self.value), se
        d = abs(value - paper)
        return d - (self.value * abs(paper) if self.kind == "rel" else self.value), se


VERDICT_RULE = ("agrees: ringshear's value lies inside the tolerance around the paper's by at least 2 standard "
                "errors; disagrees: outside it by more than 2 SE; inconclusive: within 2 SE of its edge (an unknown "
                "SE counts as 0)")

_APPROX = "values the paper gives as approximate (“≈”, 1–2 digits): 10 %"
_EXPONENT = "exponents: ± 0.25, which tells −1 from −2 (the two slopes of Fig. 6) and 5/2 from 2 or 3"
_RANGE = "ranges of ν and C: each end within a quarter of the paper's span"
_AB = "A, B: ± 0.02, twice the paper's own ± 0.01"
_PREFACTOR = ("prefactor a of the 5/2 law: ± 0.05, half the step between the paper's 80 % (μ = 0), its 90 % (μ = 0.4) "
              "and the experimental law's 100 %, so that the three are told apart")
_SIGN = "a direction the paper states (decreases, smaller, larger, correlated): the sign of the value"
_ANGLE_PARALLEL = "“parallel within the rather strong fluctuations”: an axis angle below 30°"

#: row key -> tolerance; the paper's values it is applied to are those of PAPER
TOLERANCES = {
    "nu": Tolerance("range", 0.25, _RANGE),
    "C": Tolerance("range", 0.25, _RANGE),
    "g2": Tolerance("rel", 0.10, _APPROX),
    "tau_over_p": Tolerance("rel", 0.10, _APPROX),
    "mu_eff": Tolerance("rel", 0.10, _APPROX),
    "tau_over_p_high_rate": Tolerance("rel", 0.10, _APPROX),
    "gamma_dot_c": Tolerance("factor", 2.0, "γ̇_c: a factor 2, one strain-rate class of Fig. 3 (classes a factor "
                                           "2 apart), at every plateau criterion from 0.1 to 0.3"),
    "tau_peak_p": Tolerance("factor", 2.0, "the pressure of the |τ|/p maximum: a factor 2 (the p bins are a factor "
                                           "1.5–2 wide)"),
    "tau_I_vs_p": Tolerance("below", 0.0, "“less clearly with I”: |rank correlation with I| − |rank correlation "
                                          "with p| < 0"),
    "viscosity_1var": Tolerance("abs", 0.25, _EXPONENT),
    "viscosity": Tolerance("abs", 0.25, _EXPONENT),
    "viscosity_columns": Tolerance("abs", 0.25, _EXPONENT),
    "viscosity_p": Tolerance("abs", 0.25, _EXPONENT),
    "viscosity_p_joint": Tolerance("abs", 0.25, _EXPONENT),
    "beta_free": Tolerance("abs", 0.25, _EXPONENT),
    "alpha": Tolerance("abs", 0.25, _EXPONENT),
    "A": Tolerance("abs", 0.02, _AB),
    "B": Tolerance("abs", 0.02, _AB),
    "prefactor": Tolerance("abs", 0.05, _PREFACTOR),
    "prefactor_offset": Tolerance("abs", 0.05, _PREFACTOR),
    "prefactor_law": Tolerance("abs", 0.05, _PREFACTOR),
    "agreement": Tolerance("abs", 0.05, "the paper's agreement with experiment: ± 5 points, half the step between its "
                                        "80 %, 90 % and 100 %", label="± 5 points"),
    "nu_dz": Tolerance("sign", 0.0, _SIGN), "C_dz": Tolerance("sign", 0.0, _SIGN),
    "trF_dz": Tolerance("sign", 0.0, _SIGN),
    "nu_band": Tolerance("sign", 0.0, _SIGN), "C_band": Tolerance("sign", 0.0, _SIGN),
    "trF_band": Tolerance("sign", 0.0, _SIGN),
    "p_dz": Tolerance("sign", 0.0, _SIGN), "p_trF": Tolerance("above", 0.0, _SIGN),
    "shift_deep": Tolerance("above", 0.5, "“the inwards shift takes place deep in the bulk”: more than half of the "
                                          "surface's shift reached at half the height"),
    "surface_dip": Tolerance("sign", 0.0, _SIGN),
    "tilt_centre": Tolerance("abs", 10.0, "angles the paper states without a number: ± 10°"),
    "tilt_horizontal": Tolerance("abs", 40.0, "“tilted from the horizontal”: θ between 5° and 85°, neither a "
                                              "vertical nor a horizontal shear plane"),
    "spin": Tolerance("below", 30.0, _ANGLE_PARALLEL),
    "spin_rel": Tolerance("below", 30.0, _ANGLE_PARALLEL),
    "stress_angle": Tolerance("abs", 4.5, "“a few degrees”: 1–10°"),
    "stress_angle_rate": Tolerance("sign", 0.0, _SIGN),
    "g2_friction": Tolerance("abs", 0.055, "“not at all affected by friction”: g2 of the two μ within 5 % of the "
                                           "paper's 1.1 of each other"),
    "nu_friction": Tolerance("sign", 0.0, _SIGN), "C_friction": Tolerance("sign", 0.0, _SIGN),
    "trF_friction": Tolerance("sign", 0.0, _SIGN),
    "narrower": Tolerance("sign", 0.0, _SIGN),
    "inward": Tolerance("sign", 0.0, _SIGN),
    "inward_prefactor": Tolerance("sign", 0.0, _SIGN),
    "taller": Tolerance("sign", 0.0, _SIGN),
    "A_friction": Tolerance("sign", 0.0, _SIGN), "B_friction": Tolerance("sign", 0.0, _SIGN),
}


def verdict(excess: float, se: float = math.nan) -> str:
    """'agrees' / 'disagrees' / 'inconclusive' / 'not measured' for a distance beyond the tolerance (VERDICT_RULE)."""
    if excess is None or not np.isfinite(excess):
        return "not measured"
    margin = 2.0 * (se if se is not None and np.isfinite(se) else 0.0)
    if excess + margin <= 0:
        return "agrees"
    return "disagrees" if excess - margin > 0 else "inconclusive"


def assess(key: str, value, se: float, paper) -> tuple[str, str, float]:
    """(tolerance text, verdict, distance beyond the tolerance) of row ``key`` (TOLERANCES) for ``value`` ± ``se``."""
    tol = TOLERANCES[key]
    finite = all(np.isfinite(v) for v in (value if isinstance(value, tuple) else (value,)))
    if not finite:
        return tol.text(paper), "not measured", math.nan
    excess, se = tol.excess(value, se, paper)
    return tol.text(paper), verdict(excess, se), excess


def judge(key: str, value, se: float, paper) -> tuple[str, str]:
    """(tolerance text, verdict) of row ``key`` (TOLERANCES) for ringshear's ``value`` ± ``se``."""
    return assess(key, value, se, paper)[:2]


RESOLVE_RULE = ("seeds that would resolve an inconclusive verdict: the SE across seeds falls as 1/sqrt(n), so n' = "
                "ceil(n (2 SE / |distance from the tolerance's edge|)^2), SE and n the measured ones")


#: an estimate above this many seeds is reported as "more than": the value sits (almost) on the tolerance's edge
SEEDS_ESTIMATE_LIMIT = 100


def seeds_to_resolve(excess: float, se: float, n: int) -> int | None:
    """Seeds after which 2 SE < |excess| (RESOLVE_RULE), from the across-seed ``se`` of ``n`` seeds, at most
    SEEDS_ESTIMATE_LIMIT + 1 (read: more than the limit); None when it cannot be estimated (no across-seed SE,
    n < 2, or the value on the tolerance's edge to rounding)."""
    if n is None or n < 2 or not (np.isfinite(excess) and np.isfinite(se)) or se <= 0 or abs(excess) <= 1e-9 * se:
        return None
    return min(SEEDS_ESTIMATE_LIMIT + 1, max(n + 1, math.ceil(n * (2.0 * se / abs(excess)) ** 2)))


def tolerance_notes() -> list[str]:
    """The distinct reasons of TOLERANCES, in table order."""
    return list(dict.fromkeys(t.why for t in TOLERANCES.values()))
