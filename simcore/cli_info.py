"""``ringshear info``: a look inside any ringshear NetCDF file, as lines of text.

Contract: ``file_info(path) -> list[str]``: stage, schema name and version,
completeness, scene, provenance (code version, config hash, inputs with their
checksums), snapshots, energy records, dimensions and variables (with units
and dtype) of a packing, shear, fields or bands file. A file that is missing,
truncated, corrupt or not a ringshear file is a ``NetCDFSchemaError`` naming
it. Printing is the caller's (``simcore.cli``).
"""
from __future__ import annotations

import json
from pathlib import Path


def _scene_lines(text: str) -> list[str]:
    try:
        s = json.loads(text)
    except (TypeError, ValueError):
        return ["  (scene attribute is not JSON)"]
    g, m, f, sh, num = (s.get(k, {}) for k in ("geometry", "material", "filling", "shear", "numerics"))
    eff = [k for k, v in s.get("effects", {}).items() if v]
    return [f"scene: {s.get('name')}",
            f"  geometry: R_i = {g.get('R_i')} m, R_s = {g.get('R_s')} m, R_o = {g.get('R_o')} m, "
            f"wedge = {g.get('wedge_angle_deg')} deg",
            f"  material: radius {m.get('radius_min')} .. {m.get('radius_max')} m, density {m.get('density')} "
            f"kg m-3, mu = {m.get('mu')}, k_n = {m.get('k_n')} N m-1",
            "  filling: " + (f"n_mobile = {f.get('n_mobile')}" if f.get("n_mobile") is not None
                             else f"target fill_height = {f.get('fill_height')} m") + f", seed = {f.get('seed')}",
            f"  shear: f_o = {sh.get('f_o')} Hz, duration = {sh.get('duration')} s, snapshots every "
            f"{sh.get('snapshot_interval')} s",
            f"  numerics: dt = {num.get('dt')} s",
            f"  effects on: {' '.join(eff) if eff else '(none)'}"]


def file_info(path) -> list[str]:
    """Lines describing a ringshear NetCDF file; raises NetCDFSchemaError naming the file."""
    import netCDF4
    import numpy as np

    from simcore import ncio

    path = Path(path)
    if not path.is_file():
        raise ncio.NetCDFSchemaError(f"{path}: file not found")
    try:
        ds = netCDF4.Dataset(path, "r")
    except OSError as exc:
        raise ncio.NetCDFSchemaError(f"{path}: not a readable NetCDF file (truncated or corrupt?): {exc}") from exc
    try:
        ds.set_auto_mask(False)
        attrs = {k: ds.getncattr(k) for k in ds.ncattrs()}
        name = attrs.get("schema_name")
        if not isinstance(name, str) or not name.startswith("ringshear."):
            raise ncio.NetCDFSchemaError(f"{path}: not a ringshear file (schema_name is {name!r})")
        stage = name.split(".", 1)[1]
        complete = int(attrs.get("complete", 0)) == 1
        version = str(attrs.get("schema_version"))
        lines = [f"file: {path}",
                 f"stage: {stage} (schema {name}, version {version}"
                 f"{'' if version == ncio.SCHEMA_VERSION else ', this code reads ' + ncio.SCHEMA_VERSION})",
                 f"complete: {'yes' if complete else 'NO (the run that wrote it did not finish)'}"]
        if "scene" in attrs:
            lines += _scene_lines(attrs["scene"])
            if "scene_hash" in attrs:
                lines.append(f"  scene hash: {attrs['scene_hash']}")
        try:
            inputs = json.loads(attrs.get("inputs", "{}") or "{}")
        except ValueError:
            inputs = attrs.get("inputs")
        lines += ["provenance:",
                  f"  code version: {attrs.get('code_version', '?')}",
                  f"  created: {attrs.get('created', '?')}",
                  f"  config hash: {attrs.get('config_hash') or '(none: run outside the workflow)'}"]
        if isinstance(inputs, dict):
            lines.append("  inputs:" + ("" if inputs else " (none)"))
            lines += [f"    {p} sha256 {h[:16]}" for p, h in inputs.items()]
        else:
            lines.append(f"  inputs: {inputs}")
        if "package_versions" in attrs:
            lines.append(f"  packages: {attrs['package_versions']}")
        for key in ("n_mobile", "n_glued", "fill_height", "dt", "omega_o", "effects_on", "wall_seconds",
                    "particle_steps_per_second", "resumed", "window_start", "window_end", "n_snapshots"):
            if key in attrs:
                lines.append(f"  {key}: {attrs[key]}")
        if "time" in ds.variables and ds["time"].dimensions == ("time",):
            t = np.asarray(ds["time"][:], dtype=float)
            lines.append(f"snapshots: {t.size}" + (f", t = {t.min():g} .. {t.max():g} s" if t.size else ""))
        if "energy_time" in ds.variables:
            te = np.asarray(ds["energy_time"][:], dtype=float)
            lines.append(f"energy records: {te.size}" + (f", t = {te.min():g} .. {te.max():g} s" if te.size else ""))
        dims = ", ".join(f"{d} = {len(v)}{' (unlimited)' if v.isunlimited() else ''}" for d, v in ds.dimensions.items())
        lines += [f"dimensions: {dims}", "variables:"]
        width = max((len(v) for v in ds.variables), default=0)
        for vname, var in ds.variables.items():
            units = var.getncattr("units") if "units" in var.ncattrs() else "-"
            lines.append(f"  {vname:<{width}}  ({', '.join(var.dimensions)})  [{units}]  {var.dtype}")
    except ncio.NetCDFSchemaError:
        raise
    except (RuntimeError, OSError, ValueError, KeyError, IndexError) as exc:
        raise ncio.NetCDFSchemaError(f"{path}: cannot be read (truncated or corrupt?): {exc}") from exc
    finally:
        ds.close()
    return lines
