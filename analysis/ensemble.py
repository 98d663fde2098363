"""Seed ensembles: the runs of one (H, mu) with different packing seeds, aggregated.

Contract: ``ensemble_dataset(bands, fields)`` takes one ``ringshear.bands`` and
one ``ringshear.fields`` dataset (or path) per seed, in the same order, and
returns a dataset with a ``seed`` dimension; ``compute_ensemble`` writes it as
``ringshear.ensemble``. For every quantity that the scaling, the figures and the
report use (``ENSEMBLE_SCALARS`` and the profiles ``ENSEMBLE_PROFILES`` of
``analysis.schema``) it holds

  ``<q>_per_seed`` (and ``<q>_per_seed_se``, the within-run SE of that run),
  ``<q>_mean``, ``<q>_sd`` (n − 1 dof), ``<q>_se`` = sd/√n (across seeds,
  NaN for n < 2), ``<q>_n`` and ``<q>_run_se`` (mean within-run SE),

over the seeds whose value is valid (finite; band parameters only from usable
fits). The per-run values are ``seed_quantities``: the band measures over the one band
selection ``analysis.paper_measures.in_band`` (interior cells above the threshold) and the
paper's further claims from the groups of ``analysis.claim_measures`` (defined in its
``MEASURE_DEFINITIONS``; carried quantities of the bands file NaN where it has none). The
rows of the file kind ``ensemble`` (simcore.ncio's one table) are generated in
``analysis.schema`` from those three tables and the statistics kept of each. The
fields the figures read (``ENSEMBLE_FIELDS``) are averaged cell by cell:
``field_<f>_mean``, ``field_<f>_se`` (across seeds), ``field_<f>_n``,
``field_<f>_run_se``, on the union of the seeds' (r, z) grids; a seed without a field (spin
without rotation) gives NaN there.
``fields_view`` / ``bands_view`` turn an ensemble back into a fields-like and
a bands-like dataset (means, with the across-seed SE as ``_se``, the
within-run one where n = 1), so that the per-run measures and figures apply to
the averaged fields. ``stat(ens, q)`` is the value a verdict uses. ``seed_subset(ens, seeds)`` is the
ensemble of some of its seeds, every statistic recomputed from their per-seed values (no fields).

n = 1 works: the across-seed SE is NaN, the attribute ``single_seed`` is 1
and ``stat`` falls back on the within-run SE, saying so. A seed given no
fields (None) has NaN field quantities (only the test fixture does this).
"""
from __future__ import annotations

import json
import math
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from simcore.ncio import provenance_attrs, write_dataset_atomic

from .convergence import convergence_arrays
from .files import mu_of, open_output, scene_of
from .claim_measures import (
    carried_from_bands, depth_measures, onset_measures, plateau_onsets, spin_measures, stress_measures,
    structure_measures, tilt_measures, unmasked_measures, viscosity_column_measures,
)
from .paper_measures import (
    PLATEAU_DEVIATION, band_friction, band_shape, measured_height, mobile_count, paper_window_stats,
    viscosity_exponent, viscosity_joint, viscosity_pressure_exponent,
)
from .schema import ENSEMBLE_FIELDS, ENSEMBLE_SCALARS, FIELDS, annotate

ENSEMBLE_DEFINITION = ("per (H, mu): each quantity measured per seed (packing seed filling.seed), then mean, "
                       "standard deviation (n - 1 dof), across-seed SE = sd/sqrt(n) and n over the seeds with a "
                       "valid value (band parameters: usable fits only), beside the mean within-run SE; fields "
                       "averaged cell by cell over the seeds")
#: attributes of the first seed's fields (or bands) kept on the ensemble
KEEP_ATTRS = ("Omega_o", "R_i", "R_s", "R_o", "wedge_angle_deg", "d0", "material_density", "method",
              "window_start", "window_end", "n_snapshots")
NAN = math.nan


# ----------------------------------------------------------------------------- statistics

def seed_statistics(values, run_se=None, valid=None) -> dict[str, np.ndarray]:
    """mean, sd, se (= sd/sqrt(n), NaN for n < 2), n and run_se over axis 0 (the seeds) of ``values``.

    ``valid`` (bool, same shape) restricts the seeds; non-finite values never count. ``run_se``: within-run
    SEs of the same shape, averaged over the valid seeds that have one."""
    v = np.asarray(values, dtype=float)
    ok = np.isfinite(v) if valid is None else (np.asarray(valid, bool) & np.isfinite(v))
    n = ok.sum(axis=0)
    with warnings.catch_warnings(), np.errstate(invalid="ignore", divide="ignore"):
        warnings.simplefilter("ignore", RuntimeWarning)
        x = np.where(ok, v, 0.0)
        mean = np.where(n > 0, x.sum(axis=0) / np.maximum(n, 1), NAN)
        dev = np.where(ok, v - mean, 0.0)
        sd = np.where(n >= 2, np.sqrt((dev ** 2).sum(axis=0) / np.maximum(n - 1, 1)), NAN)
        se = sd / np.sqrt(np.maximum(n, 1))
        if run_se is None:
            rse = np.full(np.shape(mean), NAN)
        else:
            r = np.asarray(run_se, dtype=float)
            okr = ok & np.isfinite(r)
            nr = okr.sum(axis=0)
            rse = np.where(nr > 0, np.where(okr, r, 0.0).sum(axis=0) / np.maximum(nr, 1), NAN)
    return {"mean": mean, "sd": sd, "se": se, "n": n.astype(np.int32), "run_se": rse}


@dataclass(frozen=True)
class Stat:
    """The value of one ensemble quantity as a verdict uses it."""

    mean: float
    se: float          # across-seed SE when n >= 2, else the within-run SE
    n: int
    sd: float          # across-seed standard deviation (NaN for n < 2)
    run_se: float      # mean within-run SE
    across_seeds: bool  # whether ``se`` is the across-seed SE

    @property
    def source(self) -> str:
        return (f"n = {self.n}, SE across seeds" if self.across_seeds else
                f"n = {self.n}, within-run SE (understates the scatter between seeds)")


def stat(ens: xr.Dataset, name: str) -> Stat:
    """``Stat`` of quantity ``name`` of an ensemble (NaNs if the quantity is absent)."""
    if f"{name}_mean" not in ens:
        return Stat(NAN, NAN, 0, NAN, NAN, False)
    get = lambda suffix: float(ens[f"{name}_{suffix}"])  # noqa: E731
    n = int(ens[f"{name}_n"])
    across = bool(n >= 2 and np.isfinite(get("se")))
    return Stat(get("mean"), get("se") if across else get("run_se"), n, get("sd"), get("run_se"), across)


def se_note(n_seeds: int) -> str:
    """The ensemble's ``se_note`` attribute for ``n_seeds`` seeds: what its SEs are."""
    if n_seeds == 1:
        return ("one seed: the across-seed SEs are NaN; verdicts use the within-run SE, which understates the "
                "scatter between seeds")
    return "across-seed SE = sd/sqrt(n) over the seeds"


# ----------------------------------------------------------------------------- per seed

def _seed_of(ds: xr.Dataset | None) -> int | None:
    seed = scene_of(ds).get("filling", {}).get("seed") if ds is not None else None
    return None if seed is None else int(seed)


def seed_quantities(bands: xr.Dataset, fields: xr.Dataset | None) -> dict[str, tuple[float, float]]:
    """Every quantity of ENSEMBLE_SCALARS of one run: name -> (value, within-run SE; NaN where none).

    Band parameters from usable fits only; the band measures over ``analysis.paper_measures.in_band`` (the interior
    cells above the threshold); the paper's further claims from the groups of ``analysis.claim_measures`` (their
    definitions in its MEASURE_DEFINITIONS). Without fields, only the bands' quantities are finite."""
    out = {name: (NAN, NAN) for name in ENSEMBLE_SCALARS}
    usable = bool(int(bands.get("surface_usable", 0)))
    for p in ("R_c", "W", "A", "B"):
        v = float(bands[f"surface_{p}"]) if f"surface_{p}" in bands else NAN
        se = float(bands[f"surface_{p}_se"]) if f"surface_{p}_se" in bands else NAN
        out[f"surface_{p}"] = (v, se) if usable else (NAN, NAN)
    bs = band_shape(bands)
    out["A_median_z"], out["B_median_z"] = (bs.A_median_z, NAN), (bs.B_median_z, NAN)
    out["H_measured"] = measured_height(fields, bands)
    out.update(carried_from_bands(bands))
    out.update(depth_measures(fields, bands))
    if fields is None:
        return out
    ws = paper_window_stats(fields)
    out.update(nu_min=(ws.nu_min, ws.nu_se), nu_max=(ws.nu_max, ws.nu_se), C_min=(ws.C_min, ws.C_se),
               C_max=(ws.C_max, ws.C_se), g2=(ws.g2, ws.g2_se), window_cells=(ws.n_cells, NAN))
    bf = band_friction(fields)
    out.update(tau_over_p=(bf.tau_over_p, bf.tau_over_p_se), psi_deg=(bf.psi_deg, bf.psi_deg_se),
               mu_eff=(bf.mu_eff, bf.mu_eff_se), band_cells=(bf.n_cells, NAN))
    onsets = plateau_onsets(fields)
    po = onsets[PLATEAU_DEVIATION]
    ln_g = math.log(po.gamma_dot_c_paper) if po.gamma_dot_c_paper > 0 else NAN
    out.update(gamma_dot_c=(po.gamma_dot_c, po.gamma_dot_c * po.se_log),
               gamma_dot_c_paper=(po.gamma_dot_c_paper, po.gamma_dot_c_paper * po.se_log),
               ln_gamma_dot_c_paper=(ln_g, po.se_log),
               gamma_dot_c_bound=(float(po.bound) if np.isfinite(po.gamma_dot_c) else NAN, NAN),
               plateau_tau_over_p=(po.plateau, NAN))
    ve, ve_se, _ = viscosity_exponent(fields)
    vp, vp_se, _ = viscosity_pressure_exponent(fields)
    vj = viscosity_joint(fields)
    out.update(viscosity_exponent=(ve, ve_se), viscosity_p_exponent=(vp, vp_se),
               viscosity_I_exponent_joint=(vj.I_exponent, vj.I_exponent_se),
               viscosity_p_exponent_joint=(vj.p_exponent, vj.p_exponent_se),
               viscosity_corr_logI_logp=(vj.corr_logI_logp, NAN), viscosity_cells=(vj.n_cells, NAN))
    out.update(unmasked_measures(fields))
    out.update(onset_measures(onsets))
    out.update(viscosity_column_measures(fields))
    out.update(tilt_measures(fields, bands))
    out.update(spin_measures(fields))
    out.update(structure_measures(fields))
    out.update(stress_measures(fields))
    n_mob = mobile_count(fields)
    out["n_mobile"] = (float(n_mob) if n_mob is not None else NAN, NAN)
    settled = int(fields.attrs.get("packing_settled", -1))  # -1: a run from before the record was kept
    out["packing_settled"] = (float(settled) if settled in (0, 1) else NAN, NAN)
    return out


# ----------------------------------------------------------------------------- the ensemble

def _union(datasets, dim) -> np.ndarray:
    arrays = [d[dim].values for d in datasets if d is not None and dim in d.coords]
    return np.unique(np.concatenate(arrays)) if arrays else np.zeros(0)


def _stack(datasets, names, coords: dict) -> dict[str, np.ndarray]:
    """(seed, *dims) arrays of ``names`` on the grid ``coords`` (NaN where a seed lacks a cell or a variable)."""
    dims = tuple(coords)
    out = {}
    for name in names:
        rows = []
        for d in datasets:
            if d is None or name not in d:
                rows.append(np.full(tuple(coords[k].size for k in dims), NAN))
                continue
            var = d[name].astype(float)
            var = var.reindex({k: coords[k] for k in var.dims}).transpose(*[k for k in dims if k in var.dims])
            rows.append(var.values)
        out[name] = np.stack(rows)
    return out


def _add_stats(data: dict, name: str, dims: tuple, values, run_se, valid=None) -> None:
    st = seed_statistics(values, run_se, valid)
    data[f"{name}_per_seed"] = (("seed",) + dims, np.asarray(values, float))
    data[f"{name}_per_seed_se"] = (("seed",) + dims, np.asarray(run_se, float))
    for key in ("mean", "sd", "se", "n", "run_se"):
        data[f"{name}_{key}"] = (dims, st[key])


def ensemble_dataset(bands, fields) -> xr.Dataset:
    """The ensemble of one (H, mu): ``bands`` and ``fields`` one per seed, same order (see the module contract)."""
    bands = [open_output(b, "bands") for b in bands]
    fields = [open_output(f, "fields") for f in fields] if fields is not None else [None] * len(bands)
    if not bands or len(fields) != len(bands):
        raise ValueError(f"ensemble: {len(bands)} bands and {len(fields)} fields files; need one of each per seed, "
                         "at least one seed")
    mus = {mu_of(b) for b in bands}
    H_set = {float(b.attrs.get("fill_height", NAN)) for b in bands}
    if len(mus) > 1 or len(H_set) > 1:
        raise ValueError(f"ensemble: seeds of different scenes, mu = {sorted(mus)}, fill_height = {sorted(H_set)} m; "
                         "one (H, mu) per ensemble")
    seeds = [_seed_of(f if f is not None else b) for b, f in zip(bands, fields, strict=True)]
    if any(s is None for s in seeds):
        seeds = list(range(len(bands)))
    if len(set(seeds)) != len(seeds):
        raise ValueError(f"ensemble: seeds {seeds} repeat; each run of an ensemble needs its own filling.seed")
    data: dict = {}
    per = [seed_quantities(b, f) for b, f in zip(bands, fields, strict=True)]
    for name in ENSEMBLE_SCALARS:
        _add_stats(data, name, (), [p[name][0] for p in per], [p[name][1] for p in per])
    data["surface_usable_per_seed"] = (("seed",), np.array([int(b.get("surface_usable", 0)) for b in bands],
                                                           np.int8))
    bound = data["gamma_dot_c_bound_per_seed"][1]
    data["gamma_dot_c_bound_any"] = ((), np.int8(np.nansum(bound) > 0))
    for seed, b, f in zip(seeds, bands, fields, strict=True):
        if f is not None and not (b.sizes["z"] == f.sizes["z"] and np.allclose(b["z"].values, f["z"].values)):
            raise ValueError(f"ensemble: seed {seed}: the bands' heights z ({b.sizes['z']}) are not its fields' cell "
                             f"centres ({f.sizes['z']}); the bands must be fitted to these fields")
    # profiles over z (the bands' z are the fields' cell centres): valid where that seed's fit at z is usable
    z = np.union1d(_union(bands, "z"), _union(fields, "z"))
    prof = _stack(bands, ["R_c", "W", "A", "B", "R_c_se", "W_se", "A_se", "B_se", "usable"], {"z": z})
    usable_z = np.nan_to_num(prof["usable"], nan=0).astype(bool)
    for p in ("R_c", "W", "A", "B"):
        _add_stats(data, f"{p}_z", ("z",), prof[p], prof[p + "_se"], usable_z)
    data["usable_z_per_seed"] = (("seed", "z"), usable_z.astype(np.int8))
    coords = {"seed": np.array(seeds, np.int32), "z": z}
    if any(f is not None for f in fields):
        coords["r"] = _union(fields, "r")
        for f in ENSEMBLE_FIELDS:
            dims = FIELDS.var(f).dims
            grid = _stack(fields, [f, f + "_se"], {k: coords[k] for k in dims})
            st = seed_statistics(grid[f], grid[f + "_se"])
            for key in ("mean", "se", "n", "run_se"):
                data[f"field_{f}_{key}"] = (dims, st[key])
    data.update(convergence_arrays(bands, seeds))   # the surface band per sub-window of every seed
    data["n_seeds"] = ((), np.int32(len(seeds)))
    out = xr.Dataset(data, coords=coords)
    annotate(out, "ensemble")
    first = next((f for f in fields if f is not None), bands[0])
    out.attrs.update({k: first.attrs[k] for k in KEEP_ATTRS if k in first.attrs})
    out.attrs.update(mu=next(iter(mus)), fill_height=next(iter(H_set)), seeds=json.dumps(seeds),
                     n_seeds=len(seeds), single_seed=int(len(seeds) == 1),
                     scenes=json.dumps([str(b.attrs.get("scene_hash", "")) for b in bands]),
                     ensemble_definition=ENSEMBLE_DEFINITION,
                     se_note=se_note(len(seeds)))
    if "scene" in first.attrs:
        out.attrs["scene"] = first.attrs["scene"]
    return out


def compute_ensemble(bands_paths, fields_paths, out_path, *, config_hash: str = "") -> Path:
    """Aggregate the seeds of one (H, mu) (one bands and one fields path per seed, same order) and write
    ``out_path`` (ringshear.ensemble)."""
    bands_paths = [Path(p) for p in bands_paths]
    fields_paths = [None if p is None else Path(p) for p in fields_paths]
    out = ensemble_dataset(bands_paths, fields_paths)
    scene_json = out.attrs.pop("scene", None)
    inputs = bands_paths + [p for p in fields_paths if p is not None]
    return write_dataset_atomic(out, out_path, provenance_attrs("ensemble", scene_json, inputs=inputs,
                                                                config_hash=config_hash))


def seed_subset(ens: xr.Dataset, seeds) -> xr.Dataset:
    """The ensemble ``ens`` cut to ``seeds`` (values of the ``seed`` coordinate, i.e. packing seeds, in the order
    given), its statistics recomputed over those seeds; not a rebuild from their runs.

    Every variable on ``seed`` is selected on it. For every ``<q>_per_seed`` that has a ``<q>_mean``, the
    ``<q>_mean``, ``_sd``, ``_se``, ``_n`` and ``_run_se`` present are recomputed from it (and its
    ``<q>_per_seed_se``, where present) with ``seed_statistics``, a (seed, z) profile valid where
    ``usable_z_per_seed`` is, as ``ensemble_dataset`` does; the other per-seed records (``usable_z_per_seed``,
    ``surface_usable_per_seed``, the sub-window ``*_t_per_seed``) are only selected, and variables without a
    ``seed`` dimension that are no such statistic (the sub-windows' times) are kept as they were.
    ``gamma_dot_c_bound_any`` and ``n_seeds`` follow the subset. The cell-by-cell fields ``field_*`` are dropped
    (they cannot be recomputed without the runs), and with them the coordinates only they used (``r``); the
    ``z`` grid stays the union over all of the ensemble's seeds. Attributes: ``seeds``, ``n_seeds``,
    ``single_seed`` and ``se_note`` follow the subset, and ``scenes`` (the scene hashes) where it lists one per
    seed of ``ens`` (else it is kept as it was); every other attribute is kept as it was, among them ``scene``
    (the first seed of ``ens``, which may not be in the subset), the window ``window_*`` and ``n_snapshots``,
    R_s, Omega_o, R_o, fill_height (which fix the rows' rate- and size-scaled thresholds) and the provenance
    (``inputs``, ``created``, ...), which name every seed's files. Raises ValueError for no seed, a repeated seed
    or a seed the ensemble does not hold."""
    have = [int(s) for s in ens["seed"].values]
    chosen = [int(s) for s in seeds]
    unknown = [s for s in chosen if s not in have]
    if not chosen or unknown or len(set(chosen)) != len(chosen):
        why = f"unknown seeds {unknown}" if unknown else "none or repeated"
        raise ValueError(f"seed_subset: seeds = {chosen}: {why}; allowed: distinct seeds of the ensemble, {have}")
    out = ens.drop_vars([v for v in ens.data_vars if str(v).startswith("field_")])
    used = {d for name, v in out.variables.items() if name not in out.coords for d in v.dims}
    out = out.drop_vars([c for c in out.coords if c != "seed" and c not in used])
    out = out.sel(seed=chosen).load()
    var = out.variables                      # plain Variables: reading them builds no DataArray
    usable_z = var["usable_z_per_seed"].values.astype(bool) if "usable_z_per_seed" in var else None
    new: dict = {}                           # assigned at once: one merge, not one per variable

    def replace(name, data):
        new[name] = xr.Variable(var[name].dims, np.asarray(data).astype(var[name].dtype), var[name].attrs)

    for key in list(out.data_vars):
        name = str(key)[:-len("_per_seed")] if str(key).endswith("_per_seed") else None
        if name is None or f"{name}_mean" not in var:
            continue
        run_se = var[f"{name}_per_seed_se"].values if f"{name}_per_seed_se" in var else None
        valid = usable_z if (var[key].dims == ("seed", "z") and usable_z is not None) else None
        st = seed_statistics(var[key].values, run_se, valid)
        for stat_name in ("mean", "sd", "se", "n", "run_se"):
            if f"{name}_{stat_name}" in var:
                replace(f"{name}_{stat_name}", st[stat_name])
    if "gamma_dot_c_bound_any" in var and "gamma_dot_c_bound_per_seed" in var:
        replace("gamma_dot_c_bound_any", np.nansum(var["gamma_dot_c_bound_per_seed"].values) > 0)
    if "n_seeds" in var:
        replace("n_seeds", len(chosen))
    out = out.assign(new)
    scenes = json.loads(ens.attrs["scenes"]) if "scenes" in ens.attrs else None
    out.attrs.update(seeds=json.dumps(chosen), n_seeds=len(chosen), single_seed=int(len(chosen) == 1),
                     se_note=se_note(len(chosen)))
    if scenes is not None and len(scenes) == len(have):
        out.attrs["scenes"] = json.dumps([scenes[have.index(s)] for s in chosen])
    return out


# ----------------------------------------------------------------------------- views

def _view_attrs(ens: xr.Dataset) -> dict:
    attrs = dict(ens.attrs)
    attrs["ensemble_n_seeds"] = int(ens.attrs.get("n_seeds", ens.sizes.get("seed", 1)))
    return attrs


def fields_view(ens: xr.Dataset) -> xr.Dataset | None:
    """A fields-like dataset of the seed-averaged fields: ``<f>`` the mean, ``<f>_se`` the across-seed SE
    (the mean within-run SE where fewer than 2 seeds have the cell); None without fields."""
    if "field_nu_mean" not in ens:
        return None
    data = {}
    for f in ENSEMBLE_FIELDS:
        if f"field_{f}_mean" not in ens:
            continue
        m, se, n, rse = (ens[f"field_{f}_{k}"] for k in ("mean", "se", "n", "run_se"))
        data[f] = m
        data[f + "_se"] = xr.where(n >= 2, se, rse)
    return xr.Dataset(data, coords={k: ens[k] for k in ("r", "z")}, attrs=_view_attrs(ens))


def bands_view(ens: xr.Dataset) -> xr.Dataset:
    """A bands-like dataset of the ensemble means: surface_* and the profiles R_c, W, A, B (z) with their
    ``stat`` SEs, usable where at least one seed's fit was usable, surface_height_median = mean measured H."""
    data = {}
    n_surface = int(ens["surface_R_c_n"])
    for p in ("R_c", "W", "A", "B"):
        s = stat(ens, f"surface_{p}")
        data[f"surface_{p}"], data[f"surface_{p}_se"] = s.mean, s.se
        n = ens[f"{p}_z_n"]
        data[p] = ens[f"{p}_z_mean"]
        data[p + "_se"] = xr.where(n >= 2, ens[f"{p}_z_se"], ens[f"{p}_z_run_se"])
    data["usable"] = (ens["R_c_z_n"] > 0).astype(np.int8)
    data["surface_usable"] = np.int8(n_surface > 0)
    data["surface_reason"] = "" if n_surface > 0 else "no seed with a usable surface fit"
    data["surface_height_median"] = float(ens["H_measured_mean"])
    return xr.Dataset(data, coords={"z": ens["z"]}, attrs=_view_attrs(ens))
