"""Measuring one study point: the quantities the study compares, from the point's files.

Contract: ``measure_point(fields, bands, shear, ...)`` reads one point's ``ringshear.fields`` /
``ringshear.bands`` datasets (or paths) and its shear file and returns the measured
:data:`QUANTITIES` with standard errors (``<q>_se``), plus the largest overlap and the
energy-balance error; ``point_seconds`` its cost from the Snakemake benchmark files
(analysis.timings). Cell averages take ``se = sqrt(sum se^2)/n`` (cells treated as independent).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..timings import read_benchmark


@dataclass(frozen=True)
class Quantity:
    """A compared quantity: units and long name (the accuracy file's rows), its tolerance's settings key,
    and whether the tolerance is relative to the reference's value."""
    units: str
    long_name: str
    tolerance: str
    relative: bool


QUANTITIES: dict[str, Quantity] = {
    "R_c": Quantity("m", "surface shear-band centre R_c (erf fit, eq. 2)", "tol_R_c", False),
    "W": Quantity("m", "surface shear-band width W (erf fit, eq. 2)", "tol_W", False),
    "tau_over_p": Quantity("1", "band |tau|/p (mu_eff): mean over cells with gamma_dot above a fraction of its "
                                "maximum", "tol_tau_over_p", True),
    "nu": Quantity("1", "bulk volume fraction: mean over interior cells", "tol_nu", False),
    "C": Quantity("1", "bulk coordination number: mean over interior cells", "tol_C", False),
}


def point_seconds(path, column: str = "s") -> float:
    """Seconds in ``column`` of a Snakemake benchmark file (``s``: wall, ``cpu_time``: CPU), mean over its
    repeats (analysis.timings.read_benchmark); nan if the file is missing."""
    rec = read_benchmark(path)
    return math.nan if rec is None else float(rec[column])


def cell_mean(values, se, select) -> tuple[float, float]:
    """Mean of ``values`` over the finite selected cells and its standard error sqrt(sum se^2)/n."""
    values, select = np.asarray(values, float), np.asarray(select, bool)
    se = np.full_like(values, np.nan) if se is None else np.asarray(se, float)
    ok = select & np.isfinite(values)
    n = int(ok.sum())
    if n == 0:
        return math.nan, math.nan
    s = se[ok]
    err = float(np.sqrt(np.sum(s[np.isfinite(s)] ** 2)) / n) if np.any(np.isfinite(s)) else math.nan
    return float(values[ok].mean()), err


def band_cells(gamma_dot, fraction: float) -> np.ndarray:
    """Cells with gamma_dot > fraction * max(gamma_dot) (NaN cells excluded)."""
    g = np.asarray(gamma_dot, float)
    if not np.any(np.isfinite(g)):
        return np.zeros(g.shape, bool)
    with np.errstate(invalid="ignore"):
        return np.isfinite(g) & (g > fraction * np.nanmax(g))


def interior_cells(r, z, surface_height, R_i: float, R_o: float, margin: float) -> np.ndarray:
    """Cells (r, z) at least ``margin`` from the cylinders, the bottom and the free surface of their column."""
    r, z, h = np.asarray(r, float), np.asarray(z, float), np.asarray(surface_height, float)
    rr, zz = np.meshgrid(r, z, indexing="ij")
    hh = np.broadcast_to(h[:, None], rr.shape)
    with np.errstate(invalid="ignore"):
        return (rr >= R_i + margin) & (rr <= R_o - margin) & (zz >= margin) & np.isfinite(hh) & (zz <= hh - margin)


def energy_balance_error(time, kinetic, potential, elastic, wall_work, dissipated, t_max: float = math.inf) -> float:
    """|W - D - dE| / |W| between the first record and the last with time <= t_max (W, D cumulative)."""
    t = np.asarray(time, float)
    keep = np.flatnonzero(t <= t_max + 1e-12)
    if keep.size < 2:
        return math.nan
    i, j = keep[0], keep[-1]
    e = np.asarray(kinetic, float) + np.asarray(potential, float) + np.asarray(elastic, float)
    w = float(np.asarray(wall_work, float)[j] - np.asarray(wall_work, float)[i])
    d = float(np.asarray(dissipated, float)[j] - np.asarray(dissipated, float)[i])
    if not (abs(w) > 0 and math.isfinite(w)):
        return math.nan
    return abs(w - d - float(e[j] - e[i])) / abs(w)


def _open(data, stage):
    import xarray as xr

    if isinstance(data, xr.Dataset):
        return data
    from simcore.ncio import open_checked

    return open_checked(Path(data), stage)


def measure_point(fields, bands, shear=None, *, t_max: float = math.inf, gamma_dot_fraction: float = 0.5,
                  interior_margin: float = 0.006) -> dict:
    """Quantities (with ``_se``) of one point, its largest overlap and energy-balance error, from its files."""
    f, b = _open(fields, "fields"), _open(bands, "bands")
    out: dict = {}
    for q in ("R_c", "W"):
        usable = int(b["surface_usable"].values) if "surface_usable" in b else 1
        out[q] = float(b[f"surface_{q}"].values) if usable else math.nan
        out[q + "_se"] = float(b[f"surface_{q}_se"].values) if usable else math.nan
    se = lambda name: f[name + "_se"].values if name + "_se" in f else None  # noqa: E731
    out["tau_over_p"], out["tau_over_p_se"] = cell_mean(f["tau_over_p"].values, se("tau_over_p"),
                                                        band_cells(f["gamma_dot"].values, gamma_dot_fraction))
    inner = interior_cells(f["r"].values, f["z"].values, f["surface_height"].values, float(f.attrs["R_i"]),
                           float(f.attrs["R_o"]), interior_margin)
    for q in ("nu", "C"):
        out[q], out[q + "_se"] = cell_mean(f[q].values, se(q), inner)
    out["n_band_cells"] = int(band_cells(f["gamma_dot"].values, gamma_dot_fraction).sum())
    out["n_interior_cells"] = int(inner.sum())
    if shear is not None:
        s = _open(shear, "shear")
        t = s["time"].values
        ov = s["overlap_max"].values[t <= t_max + 1e-12] if "overlap_max" in s else np.array([])
        out["overlap_max"] = float(np.nanmax(ov)) if ov.size else math.nan
        mobile = s["glued"].values == 0
        out["overlap_rel"] = out["overlap_max"] / float(np.min(s["radius"].values[mobile]))
        names = ("energy_time", "kinetic_energy", "potential_energy", "elastic_energy", "wall_work",
                 "dissipated_energy")
        out["energy_error"] = (energy_balance_error(*(s[n].values for n in names), t_max=t_max)
                               if all(n in s for n in names) else math.nan)
        n = int(s.attrs.get("n_mobile", 0)) + int(s.attrs.get("n_glued", 0))
        steps = float(s.attrs.get("particle_steps_per_second", math.nan)) * float(s.attrs.get("wall_seconds", math.nan))
        out["n_particles"] = n
        out["particle_steps_run"] = steps
        out["shear_wall_seconds"] = float(s.attrs.get("wall_seconds", math.nan))
    return out
