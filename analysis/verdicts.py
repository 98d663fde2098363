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

def deviation(value: float, se: float, paper: float, paper_se: float = 0.0) -> str:
    """'+12 % (1.3 σ)': relative deviation from the paper's value and its size in combined standard errors."""
    if not (np.isfinite(value) and np.isfinite(paper)):
        return "not measured"
    rel = (value - paper) / paper * 100 if paper != 0 else math.nan
    text = f"{rel:+.0f} %" if np.isfinite(rel) else f"{value - paper:+.3g}"
    sig = math.hypot(se if np.isfinite(se) else math.nan, paper_se)
    if np.isfinite(sig) and sig > 0:
        text += f" ({abs(value - paper) / sig:.1f} σ)"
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
    "H": {"geometry"}, "R_c": {"geometry"}, "W": {"geometry"}, "viscosity": {"rate"}, "viscosity_p": {"rate"},
    "gamma_dot_c": {"rate"}, "viscosity_1var": {"rate"},
    "beta": {"geometry"}, "prefactor": {"geometry"}, "alpha": {"geometry"}, "agreement": {"geometry"},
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
    'sign' the difference has the sign the paper states (value 0). ``why`` is shown in the report.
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
        if self.kind == "factor":
            if not (value > 0 and paper > 0):
                return math.nan, se
            return abs(math.log(value / paper)) - math.log(self.value), se
        d = abs(value - paper)
        return d - (self.value * abs(paper) if self.kind == "rel" else self.value), se


VERDICT_RULE = ("agrees: ringshear's value lies inside the tolerance around the paper's by at least 2 standard "
                "errors; disagrees: outside it by more than 2 SE; inconclusive: within 2 SE of its edge (an unknown "
                "SE counts as 0)")

#: row key -> tolerance; the paper's values it is applied to are those of PAPER
TOLERANCES = {
    "nu": Tolerance("range", 0.25, "ranges of ν and C: each end within a quarter of the paper's span"),
    "C": Tolerance("range", 0.25, "ranges of ν and C: each end within a quarter of the paper's span"),
    "g2": Tolerance("rel", 0.10, "values the paper gives as approximate (“≈”, 1–2 digits): 10 %"),
    "tau_over_p": Tolerance("rel", 0.10, "values the paper gives as approximate (“≈”, 1–2 digits): 10 %"),
    "psi": Tolerance("rel", 0.10, "values the paper gives as approximate (“≈”, 1–2 digits): 10 %"),
    "mu_eff": Tolerance("rel", 0.10, "values the paper gives as approximate (“≈”, 1–2 digits): 10 %"),
    "H": Tolerance("rel", 0.10, "values the paper gives as approximate (“≈”, 1–2 digits): 10 %"),
    "gamma_dot_c": Tolerance("factor", 2.0, "γ̇_c: a factor 2, one strain-rate class of Fig. 3 (classes a factor "
                                           "2 apart)"),
    "viscosity": Tolerance("abs", 0.25, "exponents: ± 0.25, which tells −1 from −2 (the two slopes of Fig. 6) and "
                                        "5/2 from 2 or 3"),
    "viscosity_p": Tolerance("abs", 0.25, "exponents: ± 0.25, which tells −1 from −2 (the two slopes of Fig. 6) "
                                          "and 5/2 from 2 or 3"),
    "beta": Tolerance("abs", 0.25, "exponents: ± 0.25, which tells −1 from −2 (the two slopes of Fig. 6) and 5/2 "
                                   "from 2 or 3"),
    "alpha": Tolerance("abs", 0.25, "exponents: ± 0.25, which tells −1 from −2 (the two slopes of Fig. 6) and 5/2 "
                                    "from 2 or 3"),
    "A": Tolerance("abs", 0.02, "A, B: ± 0.02, twice the paper's own ± 0.01"),
    "B": Tolerance("abs", 0.02, "A, B: ± 0.02, twice the paper's own ± 0.01"),
    "AB": Tolerance("abs", 0.02, "A, B: ± 0.02, twice the paper's own ± 0.01"),
    "prefactor": Tolerance("abs", 0.20, "prefactor a of the 5/2 law: ± 0.2, the deviation of the band shift that "
                                        "the paper's own 80 % agreement (μ = 0) leaves"),
    "agreement": Tolerance("abs", 0.10, "agreement with experiment: ± 10 points, the step between the paper's 80 % "
                                        "and 90 %", label="± 10 points"),
    "narrower": Tolerance("sign", 0.0, "friction's effect on the band: the sign of the difference"),
    "inward": Tolerance("sign", 0.0, "friction's effect on the band: the sign of the difference"),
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
