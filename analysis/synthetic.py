"""Synthetic snapshot datasets in the exact snapshot schema of ``simcore.ncio``.

Contract: ``make_synthetic_snapshots(...)`` returns an in-memory xarray Dataset
with every variable of ``simcore.ncio.VARIABLES`` that a shear run writes
(spin only with ``rotation``, stress_moment only with ``friction``), the
schema attributes and a ``scene`` JSON. Mobile particles are placed uniformly
(per unit volume) in the wedge annulus R_i + a < r < R_o − a, a < z < H, with a
prescribed azimuthal velocity field v_phi(r, z) and a prescribed cylindrical
stress; glued particles are added on the bottom with absurd velocities and
moments, so that any leak into the fields shows. ``fcc_positions`` gives the
sites of an FCC crystal in a torus section of the wedge (seam-compatible), and
``snapshots_from_records`` wraps records measured by the engine
(``Simulator.snapshot_record()``) into the same schema. Used by the tests and
the benchmark; not by the pipeline.
"""
from __future__ import annotations

import json
import math

import numpy as np
import xarray as xr

from simcore.ncio import SCHEMA_VERSION, VARIABLES
from simcore.spheres import sphere_mass, sphere_volume

from .cg import cartesian_from_cylindrical


def make_scene_dict(R_i=0.0147, R_s=0.085, R_o=0.110, wedge_angle_deg=90.0, density=2000.0,
                    radius_min=0.5e-3, radius_max=1.5e-3, mu=0.4, f_o=0.01, fill_height=0.037,
                    friction=True, rotation=True) -> dict:
    """A scene dictionary with the keys the analysis reads (geometry, material, effects, filling, shear)."""
    return {
        "name": "synthetic",
        "geometry": {"R_i": R_i, "R_s": R_s, "R_o": R_o, "wedge_angle_deg": wedge_angle_deg},
        "material": {"density": density, "radius_min": radius_min, "radius_max": radius_max, "k_n": 100.0,
                     "gamma_n": 2e-3, "k_t": 12.0, "gamma_t": 5e-4, "mu": mu},
        "effects": {"friction": friction, "rotation": rotation, "normal_damping": True,
                    "tangential_damping": True, "gravity": True, "rough_walls": True, "rotating_walls": True},
        "filling": {"fill_height": fill_height, "n_mobile": None, "packing_fraction_guess": 0.62,
                    "wall_coverage": 0.45, "seed": 1},
        "shear": {"f_o": f_o, "duration": 60.0, "snapshot_interval": 0.1, "energy_interval": 0.01,
                  "checkpoint_interval": 5.0},
    }


def erf_velocity(omega_o: float, R_c: float, W: float, A: float = 0.5, B: float = 0.5):
    """v_phi(r, z) = r Omega_o (A + B erf((r − R_c)/W)), eq. (2), independent of z."""
    from scipy.special import erf

    def v_phi(r, z):
        return r * omega_o * (A + B * erf((r - R_c) / W))

    return v_phi


def uniform_positions(rng, n, R_i, R_o, wedge, height, radius, sampling="random"):
    """Centres uniform per unit volume in the wedge annulus, kept one radius off the walls.

    ``sampling='sobol'`` uses a scrambled Sobol sequence (low discrepancy: cell means of smooth
    fields converge like 1/N instead of 1/sqrt(N)); 'random' uses independent uniforms.
    """
    if sampling == "sobol":
        from scipy.stats import qmc
        u = qmc.Sobol(d=3, scramble=True, seed=rng).random(n)
    elif sampling == "random":
        u = rng.uniform(size=(n, 3))
    else:
        raise ValueError(f"sampling = {sampling!r}, allowed: 'random', 'sobol'")
    lo, hi = (R_i + radius) ** 2, (R_o - radius) ** 2
    r = np.sqrt(lo + u[:, 0] * (hi - lo))
    phi = u[:, 1] * wedge
    z = radius + u[:, 2] * (height - radius)
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)


def make_synthetic_snapshots(n_mobile: int = 5000, n_snapshots: int = 4, *, scene: dict | None = None,
                             seed: int = 0, height: float | None = None, v_phi_fn=None,
                             velocity_noise: float = 0.0, stress_cyl=None, n_glued: int = 50,
                             dt: float = 0.1, t0: float = 0.0, positions=None,
                             sampling: str = "random") -> xr.Dataset:
    """Synthetic snapshots (see module docstring).

    ``stress_cyl``: 3×3 cylindrical tensor σ (Pa); each particle gets the moment
    M_p = R(φ_p)ᵀ σ R(φ_p) V_p/ν̄ (ν̄ the mean volume fraction), so binned stress ≈ σ.
    ``sampling``: 'random' or 'sobol' placement (see ``uniform_positions``).
    ``positions``: optional (n_snapshots, n_mobile, 3) array overriding the random placement.
    """
    scene = scene or make_scene_dict()
    rng = np.random.default_rng(seed)
    g, mat = scene["geometry"], scene["material"]
    wedge = math.radians(g["wedge_angle_deg"])
    height = height if height is not None else scene["filling"]["fill_height"]
    friction, rotation = scene["effects"]["friction"], scene["effects"]["rotation"]
    n_total = n_mobile + n_glued
    radius = rng.uniform(mat["radius_min"], mat["radius_max"], n_total)
    if positions is not None:
        radius[:n_mobile] = 0.5 * (mat["radius_min"] + mat["radius_max"])
    mass = sphere_mass(radius, mat["density"])
    glued = np.zeros(n_total, dtype=np.int8)
    glued[n_mobile:] = 3
    stress_cyl = np.diag([100.0, 90.0, 120.0]) if stress_cyl is None else np.asarray(stress_cyl, dtype=float)
    domain = 0.5 * wedge * ((g["R_o"]) ** 2 - (g["R_i"]) ** 2) * height
    nu_mean = np.sum(sphere_volume(radius[:n_mobile])) / domain

    shape = (n_snapshots, n_total)
    pos = np.zeros(shape + (3,))
    vel = np.zeros(shape + (3,))
    moment9 = np.zeros(shape + (9,))
    for t in range(n_snapshots):
        if positions is not None:
            pos[t, :n_mobile] = positions[t]
        else:
            pos[t, :n_mobile] = uniform_positions(rng, n_mobile, g["R_i"], g["R_o"], wedge, height,
                                                  radius[:n_mobile], sampling)
        rg = np.sqrt(rng.uniform(g["R_i"] ** 2, g["R_o"] ** 2, n_glued))
        pg = rng.uniform(0.0, wedge, n_glued)
        pos[t, n_mobile:] = np.stack([rg * np.cos(pg), rg * np.sin(pg), np.zeros(n_glued)], axis=1)
        x, y, z = pos[t, :, 0], pos[t, :, 1], pos[t, :, 2]
        r, phi = np.hypot(x, y), np.arctan2(y, x)
        vphi = v_phi_fn(r, z) if v_phi_fn is not None else np.zeros(n_total)
        vel[t, :, 0], vel[t, :, 1] = -np.sin(phi) * vphi, np.cos(phi) * vphi
        vel[t, :n_mobile] += velocity_noise * rng.standard_normal((n_mobile, 3))
        vel[t, n_mobile:] = 100.0
        scale = (sphere_volume(radius) / nu_mean)[:, None, None]
        m_cart = cartesian_from_cylindrical(np.broadcast_to(stress_cyl, (n_total, 3, 3)).copy(), phi) * scale
        m_cart[n_mobile:] = 1e9
        moment9[t] = m_cart.reshape(n_total, 9)
    sym_idx = [0, 4, 8, 1, 2, 5]
    moment_sym = 0.5 * (moment9 + moment9.reshape(shape + (3, 3)).transpose(0, 1, 3, 2).reshape(shape + (9,)))
    contacts = rng.integers(4, 9, size=shape).astype(np.int16)
    contacts_wall = np.zeros(shape, dtype=np.int16)
    fabric = np.zeros(shape + (6,))
    fabric[..., 0] = fabric[..., 1] = fabric[..., 2] = contacts / 3.0
    data = {
        "id": (("particle",), np.arange(n_total, dtype=np.int32)),
        "radius": (("particle",), radius), "mass": (("particle",), mass), "glued": (("particle",), glued),
        "time": (("time",), t0 + dt * np.arange(n_snapshots)),
        "position": (("time", "particle", "vec3"), pos), "velocity": (("time", "particle", "vec3"), vel),
        "contacts_particle": (("time", "particle"), contacts),
        "contacts_wall": (("time", "particle"), contacts_wall),
        "fabric": (("time", "particle", "sym6"), fabric),
        "stress_moment_normal": (("time", "particle", "sym6"), moment_sym[..., sym_idx]),
        "overlap_max": (("time",), np.full(n_snapshots, 1e-5)),
    }
    if friction:
        data["stress_moment"] = (("time", "particle", "tens9"), moment9)
    if rotation:
        data["spin"] = (("time", "particle", "vec3"), rng.standard_normal(shape + (3,)) * 0.01)
    return _snapshot_dataset(data, scene)


def _snapshot_dataset(data: dict, scene: dict) -> xr.Dataset:
    """A complete ``ringshear.shear`` Dataset of ``data`` with the schema's units and long names."""
    ds = xr.Dataset(data)
    for name in ds.data_vars:
        ds[name].attrs.update(units=VARIABLES[name].units, long_name=VARIABLES[name].long_name)
    ds.attrs.update(schema_name="ringshear.shear", schema_version=SCHEMA_VERSION, complete=1,
                    scene=json.dumps(scene, sort_keys=True))
    return ds


def fcc_positions(a: float, r_min: float, r_max: float, z_min: float, z_max: float, wedge: float,
                  z0: float = 0.0, c: float | None = None) -> np.ndarray:
    """Centres of an FCC lattice (cubic constant ``a`` in x, y; ``c`` in z, default a) in a torus section.

    Sites (i a/2, j a/2, z0 + k c/2) with i + j + k even, kept where r_min <= r < r_max,
    z_min <= z <= z_max and 0 <= φ < wedge. The axis is a lattice line and the cube axes are x, y, z,
    so for a wedge of 90° (or 180°) the lattice is mapped onto itself by the seam rotation: the
    periodic wedge holds a perfect crystal. Touching spheres have radius a/(2√2) (nearest-neighbour
    distance a/√2, 12 neighbours, ν = π/(3√2) ≈ 0.7405 for c = a).
    """
    c = a if c is None else c
    n_xy = int(math.ceil(2.0 * r_max / a)) + 1
    k_lo, k_hi = int(math.floor(2.0 * (z_min - z0) / c)) - 1, int(math.ceil(2.0 * (z_max - z0) / c)) + 1
    i, j, k = np.meshgrid(np.arange(-n_xy, n_xy + 1), np.arange(-n_xy, n_xy + 1), np.arange(k_lo, k_hi + 1),
                          indexing="ij")
    i, j, k = i.ravel(), j.ravel(), k.ravel()
    even = (i + j + k) % 2 == 0
    x, y, z = 0.5 * a * i[even], 0.5 * a * j[even], z0 + 0.5 * c * k[even]
    r, phi = np.hypot(x, y), np.arctan2(y, x)
    keep = (r >= r_min) & (r < r_max) & (z >= z_min) & (z <= z_max) & (phi >= 0.0) & (phi < wedge)
    return np.stack([x[keep], y[keep], z[keep]], axis=1)


def snapshots_from_records(scene: dict, radius, glued, records, density: float | None = None) -> xr.Dataset:
    """A snapshot Dataset (schema ``ringshear.shear``) from per-snapshot records of the engine.

    ``records``: dicts as ``simcore.simulator.Simulator.snapshot_record()`` returns them (time, position,
    velocity, contacts_particle, contacts_wall, fabric, stress_moment_normal, overlap_max, and
    optionally spin, stress_moment). Masses from ``density`` (default: the scene's material density).
    """
    radius = np.asarray(radius, dtype=float)
    density = float(scene["material"]["density"]) if density is None else float(density)
    n = radius.size
    data = {
        "id": (("particle",), np.arange(n, dtype=np.int32)),
        "radius": (("particle",), radius),
        "mass": (("particle",), sphere_mass(radius, density)),
        "glued": (("particle",), np.asarray(glued, dtype=np.int8)),
        "time": (("time",), np.array([float(rec["time"]) for rec in records])),
        "overlap_max": (("time",), np.array([float(rec["overlap_max"]) for rec in records])),
    }
    for name in ("position", "velocity", "spin", "contacts_particle", "contacts_wall", "fabric",
                 "stress_moment_normal", "stress_moment"):
        if name in records[0]:
            arr = np.stack([np.asarray(rec[name]) for rec in records])
            data[name] = (VARIABLES[name].dims, arr.astype(VARIABLES[name].dtype))
    return _snapshot_dataset(data, scene)
