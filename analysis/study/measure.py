"""Measuring one run of a study point: the quantities the study compares, and what the run cost.

Contract: ``measure_run(fields, bands, shear, ...)`` reads one run's ``ringshear.fields`` /
``ringshear.bands`` datasets (or paths) and its shear file and returns the measured
:data:`QUANTITIES` with their within-run standard errors (``<q>_se``), plus the largest overlap,
the energy-balance error, the particle count and the particle-steps of the shear run. The band
quantities use the definitions of the seed ensembles (analysis.paper_measures: mu_eff of Fig. 4
and the band's median inertial number over the cells with gamma_dot > 0.02 s-1 x f_o / 0.01 s-1;
g2 of the paper's window), the bulk ones the interior cells (``interior_cells``). ``run_cost``
sums a run's job costs: CPU seconds from each output's ``job_cpu_seconds`` (simcore.ncio.job_usage:
the whole job, start-up included), wall seconds from Snakemake's benchmark files (their
``cpu_time`` is sampled and misses up to the last half minute of a job, so it is not used).
Cell averages take ``se = sqrt(sum se^2)/n`` (cells treated as independent).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..schema import ACCURACY_QUANTITIES
from ..timings import read_benchmark


@dataclass(frozen=True)
class Quantity:
    """A compared quantity: units and long name (the accuracy file's rows), its tolerance's settings key
    ('' for a quantity reported only), and whether the tolerance is relative to the reference's value."""
    units: str
    long_name: str
    tolerance: str
    relative: bool
    symbol: str


#: the compared quantities: tolerance settings key ('' for reported only), relative or absolute, symbol;
#: units and long names from the accuracy file's schema (analysis.schema.ACCURACY_QUANTITIES)
_STUDY_TERMS = {"R_c": ("tol_R_c", False, "R_c"), "W": ("tol_W", False, "W"), "mu_eff": ("tol_mu_eff", True, "μ_eff"),
                "nu": ("tol_nu", False, "ν"), "C": ("tol_C", False, "C"), "g2": ("tol_g2", True, "g₂"),
                "I_band": ("", False, "I")}
QUANTITIES: dict[str, Quantity] = {q: Quantity(*ACCURACY_QUANTITIES[q], *_STUDY_TERMS[q]) for q in ACCURACY_QUANTITIES}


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


def interior_cells(r, z, surface_height, R_i: float, R_o: float, margin: float) -> np.ndarray:
    """Cells (r, z) at least ``margin`` from the cylinders, the bottom and the free surface of their column."""
    r, z, h = np.asarray(r, float), np.asarray(z, float), np.asarray(surface_height, float)
    rr, zz = np.meshgrid(r, z, indexing="ij")
    hh = np.broadcast_to(h[:, None], rr.shape)
    with np.errstate(invalid="ignore"):
        return (rr >= R_i + margin) & (rr <= R_o - margin) & (zz >= margin) & np.isfinite(hh) & (zz <= hh - margin)


def measure_run(fields, bands, shear=None, *, t_max: float = math.inf, interior_margin: float = 0.006) -> dict:
    """Quantities (with ``_se``) of one run, its largest overlap, energy-balance residual
    (``simcore.energy``), particle count and particle-steps, from its files."""
    from simcore.energy import energy_balance, has_energy_records

    from ..files import cell_values, open_output
    from ..paper_measures import band_friction, in_band, paper_window_stats

    f, b = open_output(fields, "fields"), open_output(bands, "bands")
    out: dict = {}
    usable = int(b["surface_usable"].values) if "surface_usable" in b else 1
    for q in ("R_c", "W"):
        out[q] = float(b[f"surface_{q}"].values) if usable else math.nan
        out[q + "_se"] = float(b[f"surface_{q}_se"].values) if usable else math.nan
    # the study's band is the whole band above the threshold (interior=False): its models were fitted so, and the
    # window's 7 mm margins leave no band in the small scenes of its smoke configuration
    bf = band_friction(f, interior=False)
    out["mu_eff"], out["mu_eff_se"] = bf.mu_eff, bf.mu_eff_se
    ws = paper_window_stats(f)
    out["g2"], out["g2_se"] = ws.g2, ws.g2_se
    p, inertial = cell_values(f, "p"), cell_values(f, "I")
    band = in_band(f, interior=False) & np.isfinite(p) & (p > 0) & np.isfinite(inertial)
    out["I_band"] = float(np.median(inertial[band])) if band.any() else math.nan
    out["I_band_se"] = math.nan
    se = lambda name: f[name + "_se"].values if name + "_se" in f else None  # noqa: E731
    inner = interior_cells(f["r"].values, f["z"].values, f["surface_height"].values, float(f.attrs["R_i"]),
                           float(f.attrs["R_o"]), interior_margin)
    for q in ("nu", "C"):
        out[q], out[q + "_se"] = cell_mean(f[q].values, se(q), inner)
    out["n_band_cells"] = int(bf.n_cells)
    out["n_interior_cells"] = int(inner.sum())
    if shear is not None:
        s = open_output(shear, "shear")
        t = s["time"].values
        ov = s["overlap_max"].values[t <= t_max + 1e-12] if "overlap_max" in s else np.array([])
        out["overlap_max"] = float(np.nanmax(ov)) if ov.size else math.nan
        mobile = s["glued"].values == 0
        out["overlap_rel"] = out["overlap_max"] / float(np.min(s["radius"].values[mobile]))
        out["energy_error"] = energy_balance(s, t_max).residual if has_energy_records(s) else math.nan
        n = int(s.attrs.get("n_mobile", 0)) + int(s.attrs.get("n_glued", 0))
        out["n_particles"] = n
        out["particle_steps_run"] = n * round(float(t[-1] - t[0]) / float(s.attrs["dt"]))
        out["shear_wall_seconds"] = float(s.attrs.get("wall_seconds", math.nan))
        out["n_snapshots"] = int(np.sum(t <= t_max + 1e-12))
        # the shear job's fixed cost: its wall time outside the stepping loop (start-up, kernels, files)
        out["shear_overhead_seconds"] = float(s.attrs.get("job_wall_seconds", math.nan)) - out["shear_wall_seconds"]
    return out


def job_seconds(output, benchmark) -> tuple[float, float]:
    """(CPU seconds, wall seconds) of the job that wrote ``output``: ``job_cpu_seconds`` of the file and
    ``s`` of its Snakemake benchmark (falling back on the file's ``job_wall_seconds``); NaN if unknown."""
    import netCDF4

    cpu = wall_attr = math.nan
    try:
        with netCDF4.Dataset(output) as ds:
            cpu = float(getattr(ds, "job_cpu_seconds", math.nan))
            wall_attr = float(getattr(ds, "job_wall_seconds", math.nan))
    except OSError:
        pass
    wall = point_seconds(benchmark)
    return cpu, (wall if math.isfinite(wall) else wall_attr)


def run_cost(cost_parts) -> dict:
    """A run's cost from its (output, benchmark, factor) parts: total CPU and wall seconds, and per stage."""
    import json

    import netCDF4

    stages = ("prepare", "shear", "fields", "bands")
    out = {"cpu_time": 0.0, "wall_time": 0.0, "prepare_particle_steps": math.nan}
    try:   # the settling's particle-steps: particles x settle time / its time step
        with netCDF4.Dataset(cost_parts[0][0]) as ds:
            scene = json.loads(ds.getncattr("scene"))
            dt = float(scene["numerics"]["dt"]) * float(scene.get("preparation", {}).get("dt_factor", 1.0))
            n = int(ds.getncattr("n_mobile")) + int(ds.getncattr("n_glued"))
            out["prepare_particle_steps"] = n * float(ds.getncattr("settle_time")) / dt
    except (OSError, AttributeError, KeyError, ValueError):
        pass
    for stage, (output, bench, factor) in zip(stages, cost_parts, strict=True):
        cpu, wall = job_seconds(output, bench)
        out[f"cpu_{stage}"] = cpu * factor
        out["cpu_time"] += cpu * factor
        out["wall_time"] += wall * factor
    return out
