"""Statistics of the report beyond one ensemble's mean ± SE: differences of ensembles, friction shifts.

Contract: ``stat_difference(a, b)`` is b − a of two ensembles' ``analysis.ensemble.Stat`` with its SE (the
two SEs in quadrature: the ensembles are independent runs); ``friction_shifts(ensembles)`` gives, per
configured fill height with both μ = 0 and μ = 0.4, the shift of the surface band centre R_c(0.4) − R_c(0)
and its SE (the SE of the paper's agreement is the scaling fits', ``analysis.scaling``). Each SE is the
ensembles' ``Stat`` SE: across seeds when n >= 2, else within the run. Numbers only: the claim rows
(``analysis.report_rows``) and the report's sections (``analysis.report``) write them.
"""
from __future__ import annotations

import math

import xarray as xr

from . import ensemble as E
from .files import fill_height_of, mu_of



def stat_difference(a: E.Stat, b: E.Stat) -> tuple[float, float]:
    """(b − a, its SE): the means' difference, the SEs in quadrature (independent ensembles)."""
    return b.mean - a.mean, math.hypot(a.se, b.se)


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
            out.append((H, r0, r4, *stat_difference(r0, r4)))
    return out


__all__ = ["friction_shifts", "stat_difference"]
