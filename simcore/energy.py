"""The energy balance of a run: the work of the moving walls against dissipation and the change of energy.

Contract: ``energy_balance(records, t_max)`` reads the energy records of a run (a netCDF4 or xarray
Dataset or a dict of arrays with the names of ``ENERGY_SERIES``) and returns an :class:`EnergyBalance`
between the first record and the last with ``energy_time <= t_max``:

    W = wall work, D = dissipated energy, dE = change of kinetic + potential + elastic energy (J),
    residual = |W - D - dE| / max(|W|, |D|, |dE|)  (1).

The largest of the three is the scale: over a short run from a fresh packing the wall work W is small
next to the dissipation D and the release of elastic and potential energy dE, and a residual relative to
W alone would read large; over a long shear run W dominates and the residual is relative to W. The
residual is NaN with fewer than two records or when all three vanish.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

#: the energy records a run writes (simcore.ncio), all cumulative or instantaneous in J; energy_time in s
ENERGY_SERIES = ("energy_time", "kinetic_energy", "potential_energy", "elastic_energy", "wall_work",
                 "dissipated_energy")


class EnergyBalance(NamedTuple):
    work: float         # W, J
    dissipated: float   # D, J
    change: float       # dE, J
    residual: float     # |W - D - dE| / max(|W|, |D|, |dE|), 1


def has_energy_records(records) -> bool:
    """Whether ``records`` holds every series of ``ENERGY_SERIES`` (a run without energy tracking does not)."""
    return all(name in records for name in ENERGY_SERIES)


def energy_balance(records, t_max: float = math.inf) -> EnergyBalance:
    """W, D, dE and the residual between the first energy record and the last at ``energy_time <= t_max``.

    ``records`` maps the names of ``ENERGY_SERIES`` to arrays (a netCDF4.Dataset, an xarray.Dataset or a
    dict); without ``energy_time`` every record counts.
    """
    def series(name):
        return np.asarray(records[name][:], dtype=float)

    e = series("kinetic_energy") + series("potential_energy") + series("elastic_energy")
    w, d = series("wall_work"), series("dissipated_energy")
    keep = (np.flatnonzero(series("energy_time") <= t_max + 1e-12) if "energy_time" in records
            else np.arange(e.size))
    if keep.size < 2:
        return EnergyBalance(math.nan, math.nan, math.nan, math.nan)
    i, j = keep[0], keep[-1]
    W, D, dE = float(w[j] - w[i]), float(d[j] - d[i]), float(e[j] - e[i])
    scale = max(abs(W), abs(D), abs(dE))
    residual = abs(W - D - dE) / scale if scale > 0 and math.isfinite(scale) else math.nan
    return EnergyBalance(W, D, dE, residual)
