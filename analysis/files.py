"""The one way to open a ringshear output, and what its attributes say about its run.

Contract: ``open_output(data, stage)`` turns a path (schema checked: ``simcore.ncio.open_checked``) or a
Dataset into a Dataset, reading the small analysis files whole (``EAGER_STAGES``); ``scene_of``,
``mu_of`` and ``fill_height_of`` read a run's scene from its attributes; ``cell_values`` gives a field as
an (r, z) float array. Importing this module registers every analysis file kind (``analysis.schema``), so
``open_output`` checks every stage's variables against its table.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import xarray as xr

from simcore.ncio import open_checked

from . import schema  # noqa: F401  (registers the analysis file kinds)

#: stages whose files are read whole into memory and closed at once (small); others stay lazy (snapshots)
EAGER_STAGES = ("fields", "bands", "ensemble", "scaling")


def open_output(data, stage: str) -> xr.Dataset | None:
    """A ringshear output as a Dataset: passes Datasets and None through, opens paths (schema checked).

    Files of EAGER_STAGES are loaded and closed at once: xarray shares one netCDF4 handle between the
    Datasets of a path, and a lazy one garbage-collected while another still read the handle made the next
    open of that path crash netCDF4 (HDF error or segfault; seen when the figures and the report are made in
    one process, as in the tests)."""
    if data is None or isinstance(data, xr.Dataset):
        return data
    ds = open_checked(Path(data), stage)
    if stage not in EAGER_STAGES:
        return ds
    with ds:
        return ds.load()


def scene_of(ds: xr.Dataset) -> dict:
    """The scene dictionary stored in a dataset's ``scene`` attribute ({} if absent)."""
    text = ds.attrs.get("scene", "")
    return json.loads(text) if text else {}


def mu_of(ds: xr.Dataset) -> float:
    """Friction coefficient of a dataset: attribute ``mu`` or the scene's material.mu (NaN if unknown)."""
    if "mu" in ds.attrs:
        return float(ds.attrs["mu"])
    return float(scene_of(ds).get("material", {}).get("mu", math.nan))


def fill_height_of(ds: xr.Dataset) -> float:
    """Configured fill height (m): attribute ``fill_height`` or the scene's filling.fill_height."""
    if "fill_height" in ds.attrs:
        return float(ds.attrs["fill_height"])
    return float(scene_of(ds).get("filling", {}).get("fill_height", math.nan))


def cell_values(ds: xr.Dataset, name: str) -> np.ndarray:
    """Variable ``name`` as a float array of shape (r, z) (NaN everywhere if absent)."""
    if name not in ds:
        return np.full((ds.sizes["r"], ds.sizes["z"]), np.nan)
    return ds[name].transpose("r", "z").values.astype(float)
