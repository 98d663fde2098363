"""Coarse-grained continuum fields Q(r, z) of a ring-shear run (paper section 3).

Contract: ``ContinuumFields(settings).compute(snapshots)`` averages the mobile
particles (glued == 0) of every snapshot with t_start <= t <= t_end over
azimuth (toroidal cells, see :mod:`analysis.cg`) and over time, and returns
itself; the results are read from properties or ``to_dataset()`` (dims (r, z),
surface variables dim (r,)), which refuse before ``compute``.
``compute_fields(snapshot_path, out_path, settings)`` writes the dataset as a
``ringshear.fields`` NetCDF file.

How each field is made (all sums are kernel-weighted, W_pk rows sum to 1;
bins weight each particle by the fraction of its volume in each cell by default,
``FieldSettings.weighting`` 'volume', or put it whole in its centre's cell, 'centre';
the gauss kernel ignores the weighting):
  per snapshot t and cell k the extensive sums S_tk = Σ_p W_pk q_p of
  q = 1, m, V_p, contacts, m v, m v/r, m v⊗v, V_p fabric, stress moments are
  formed, with vectors and tensors rotated to cylindrical components with each
  particle's azimuth *before* summing. The time average is the mean of S over
  the snapshots; intensive fields are ratios of averaged sums (e.g. v = Σ m v /
  Σ m), so they are mass-weighted over particles and time.
  Stress (eq. 4), two integrations (``FieldSettings.stress_integration``):
  'point' (Lätzel–Luding): σ = (1/V) Σ_p W_pk M_p with M_p the engine's
  per-particle Σ_c f ⊗ l, l = a n, each contact's share put at the particle
  centre; contacts with glued particles are in the mobile particles' M_p.
  'line' (MercuryCG): the normal contacts are rebuilt from positions and radii
  (f_n = k_n δ, :mod:`analysis.contacts`; glued partners, the periodic seam and
  the smooth walls included) and σ_k V_k = Σ_c f_n |b| n ⊗ n ∫_0^1 W(x_i − s b) ds
  with b the branch vector (centre to centre, or centre to wall contact point),
  midpoint rule with ``line_points`` points (:func:`analysis.cg.line_sums`).
  ``sigma_*`` uses normal forces only (paper), with the chosen integration;
  ``sigma_full_*`` (if ``stress_moment`` exists) normal + tangential, always by
  'point': tangential springs are history, not in the positions.
  Kinetic stress Σ m v'v'/V = Σ m v v/V − ρ v̄ v̄ (fluctuations about the
  time-averaged field of the cell).
  With 'line' the file also says how well the rebuilt contacts match the
  engine's: ``line_contacts_per_snapshot`` and ``line_contact_count_mismatch``
  (largest fraction, over the snapshots, of mobile particles whose rebuilt
  particle or wall contact count differs from contacts_particle / contacts_wall;
  0 for a snapshot of the engine).
Standard errors ``<name>_se``: block jackknife over ``n_blocks`` contiguous
time blocks (leave one block out, recompute every field from the sums), so
derived fields (γ̇, I, surface) get errors through the same pipeline.

Time-resolved surface (dim ``window``, :mod:`analysis.convergence`): the window is split into
``FieldSettings.sub_windows`` equal sub-windows and sub-windows of that length are tiled back from
t_start towards t = 0 (``SUB_WINDOW_DEFINITION``: ``window_t0``, ``window_t1``, ``window_time``,
``window_snapshots``, ``window_in_average``). Per sub-window ``v_phi_surface_t`` and ``omega_surface_t``
(window, r) follow the rule of ``v_phi_surface`` applied to that sub-window's average, from five cheap
sums per snapshot and cell (count, mass, volume, m v_phi, m v_phi/r; no contacts, no stresses: the
snapshots before t_start cost one kernel evaluation each), on the window's grid (a particle above it is
lost, a column whose surface lies above it is NaN); ``_se`` by a delete-one jackknife over the
sub-window's snapshots. The sub-windows inside the window reuse its sums, so the window's own variables
are those of a file without sub-windows.
"""
from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from simcore.ncio import provenance_attrs, write_dataset_atomic
from simcore.spheres import sphere_volume

from . import continuum as law
from .convergence import SUB_WINDOW_DEFINITION, tile_sub_windows
from .files import open_output
from .settings import FIELD_SECTION_KEYS, FIELD_SETTING_KEYS, check, defaults
from .cg import (Grid, cylindrical_sym6, cylindrical_tens9,
                 cylindrical_vectors, line_sums, make_grid, make_kernel)
from .contacts import ContactGeometry, rebuild_contacts
from .schema import (MASK_ATTRS, MASK_FEW_PARTICLES, MASK_P_FULL_NONPOSITIVE, MASK_P_NONPOSITIVE,
                     MASK_ZERO_STRAIN_RATE, STRAIN_RATE_DEFINITION, SYM6_NAMES, TENS9_NAMES, annotate)

SURFACE_DEFINITION = ("per r column: bulk nu_b = median of nu over cells with nu >= max(nu)/2; surface height = "
                      "top-most crossing of nu = nu_b/2, linear interpolation between cell centres; v_phi_surface "
                      "= v_phi of the top-most cell with nu >= nu_b/2")
DERIVATIVE_METHOD = ("Sobel-type: domega/dr = central difference in r of omega smoothed across r ({passes} "
                     "mass-weighted NaN-aware 1-2-1 pass(es) in z), domega/dz likewise with smoothing in r "
                     "(one-sided at the grid edges and next to empty cells); dv_phi/dr - v_phi/r = r domega/dr, "
                     "dv_phi/dz = r domega/dz")
STRESS_INTEGRATIONS = ("point", "line")
STRESS_CONVENTION = {
    "point": "sigma = (1/V) sum_p W_pk sum_c f (x) l, l = a n from the centre to the contact point, each contact's "
             "share at the particle centre (point approximation), compressive positive",
    "line": "sigma_* (normal forces): contacts rebuilt from positions and radii, f_n = k_n delta, sigma_k V_k = "
            "sum_c f_n |b| n (x) n int_0^1 W(x_i - s b)_k ds, b the branch vector (centre to centre incl. glued "
            "partners and seam images; centre to wall contact point), midpoint rule with {n_q} points per branch, "
            "compressive positive",
}
WEIGHTING_DEFINITION = {
    "volume": "bins: each particle's weight in a cell is the fraction of its sphere's volume inside the toroidal "
              "cell (Latzel-Luding volume weight, paper eq. 1), by a fixed 48-point equal-volume quadrature of the "
              "ball (4 shells x 12 spiral points, marginals at the ball's quantiles), renormalised over the grid "
              "(rows sum to 1); contact branch points (stress_integration line) are binned by position",
    "centre": "bins: each particle's whole volume, mass and contacts in the cell holding its centre (Heaviside)",
    "none": "gauss: Gaussian kernel of the particle centres; the weighting setting does not apply",
}
UNMASKED = ("n_particles", "rho", "nu")  # extensive densities stay defined (0) in empty cells: mass is conserved
SUB_WINDOW_SE_METHOD = "delete-one jackknife over the snapshots of the sub-window"


def in_window(times: np.ndarray, t_start: float, t_end: float) -> np.ndarray:
    """Which snapshot times lie in [t_start, t_end] (s). A run's times are sums of time steps and carry their
    rounding (a nominal 1.0 s is stored as 0.9999999999999994 or 1.0000000000000007), so both ends are
    widened by 1e-9 relative."""
    tol = 1e-9 * max(1.0, abs(t_start), abs(t_end)) if math.isfinite(t_end) else 1e-9 * max(1.0, abs(t_start))
    return (times >= t_start - tol) & (times <= t_end + tol)


_DEFAULT = {key: defaults()[key] for key in FIELD_SETTING_KEYS}
_DEFAULT.update({name: defaults(section)[key] for name, (section, key) in FIELD_SECTION_KEYS.items()})


@dataclass(frozen=True)
class FieldSettings:
    """What to average and how. Lengths in m, times in s.

    The keys of the analysis settings (``FIELD_SETTING_KEYS``, ``FIELD_SECTION_KEYS``) take their defaults
    and allowed ranges from their schema (:mod:`analysis.settings`): the averaging window t_start .. t_end,
    the cells dr and dz, the method and the Gaussian width, the stress integration, the weighting and the
    number of sub-windows of the time-resolved surface (``convergence.sub_windows``). The rest are the
    averaging's own knobs.
    """

    method: str = _DEFAULT["method"]            # 'bins' (toroidal Heaviside cells) or 'gauss'
    dr: float = _DEFAULT["dr"]                  # radial cell size (adjusted to fit R_o - R_i exactly)
    dz: float = _DEFAULT["dz"]                  # vertical cell size
    kernel_width: float = _DEFAULT["kernel_width"]  # Gaussian width w (method 'gauss'), cut at 3 w
    t_start: float = _DEFAULT["t_start"]        # averaging window; discard the transient before t_start
    t_end: float = _DEFAULT["t_end"]
    z_max: float | None = None    # top of the grid; default: highest mobile particle top in the window
    min_particles: float = 2.0    # cells with fewer (mean per snapshot) particles are NaN
    n_blocks: int = 10            # jackknife blocks for standard errors
    smoothing_passes: int = 1     # binomial passes on omega before differentiating
    stage: str = "shear"          # schema stage of the snapshot file ('ringshear.<stage>')
    stress_integration: str = _DEFAULT["stress_integration"]  # normal stress: 'point' (engine moments at
    #                                                           centres) or 'line' (along the branch vectors)
    line_points: int = _DEFAULT["line_points"]  # midpoint-rule points per branch vector ('line')
    weighting: str = _DEFAULT["weighting"]      # bins: 'volume' (fraction of each sphere per cell, eq. 1) or 'centre'
    sub_windows: int = _DEFAULT["sub_windows"]  # equal sub-windows of the window (time-resolved surface profile)

    @classmethod
    def whole_file(cls, **settings) -> "FieldSettings":
        """Settings that average every snapshot of the file (t_start = 0, t_end = inf), the rest as given."""
        return cls(**{"t_start": 0.0, "t_end": math.inf, **settings})

    def __post_init__(self):
        check({key: getattr(self, key) for key in FIELD_SETTING_KEYS}, "FieldSettings")
        for name, (section, key) in FIELD_SECTION_KEYS.items():
            check({key: getattr(self, name)}, "FieldSettings", section)
        for key in ("dr", "dz", "kernel_width", "t_start"):
            if not math.isfinite(getattr(self, key)):
                raise ValueError(f"FieldSettings: {key} = {getattr(self, key)!r}: allowed: a finite number")
        if not self.t_end >= self.t_start:
            raise ValueError(f"FieldSettings: t_end = {self.t_end!r} s < t_start = {self.t_start!r} s")
        if self.n_blocks < 2:
            raise ValueError(f"FieldSettings.n_blocks = {self.n_blocks!r}, must be >= 2")
        if self.smoothing_passes < 0:
            raise ValueError(f"FieldSettings.smoothing_passes = {self.smoothing_passes!r}, must be >= 0")


def _layout(has_spin: bool, has_full: bool) -> dict[str, slice]:
    sizes = {"n": 1, "m": 1, "vol": 1, "cp": 1, "cw": 1, "mv": 3, "mw": 1, "mvv": 6, "fab": 6, "sn": 6}
    if has_full:
        sizes["sf"] = 9
    if has_spin:
        sizes["spin"] = 3
    out, start = {}, 0
    for key, size in sizes.items():
        out[key] = slice(start, start + size)
        start += size
    return out


class ContinuumFields:
    """Coarse-grained fields in (r, z); freud-like: settings, ``compute(data)``, results."""

    def __init__(self, settings: FieldSettings = FieldSettings()):
        if not isinstance(settings, FieldSettings):
            raise TypeError(f"settings must be a FieldSettings, got {type(settings).__name__}")
        self.settings = settings
        self._result = None

    # --- results -----------------------------------------------------------------------
    def _need(self):
        if self._result is None:
            raise RuntimeError("ContinuumFields: no results yet, call compute(snapshots) first")
        return self._result

    @property
    def grid(self) -> Grid:
        return self._need()["grid"]

    @property
    def values(self) -> dict[str, np.ndarray]:
        """Field arrays (nr, nz) and surface arrays (nr,) by name."""
        return self._need()["values"]

    @property
    def standard_errors(self) -> dict[str, np.ndarray]:
        return self._need()["se"]

    @property
    def mask(self) -> np.ndarray:
        return self._need()["mask"]

    @property
    def mass_total_mobile(self) -> float:
        """Mean over the window's snapshots of the total mobile mass, kg."""
        return self._need()["mass_total"]

    @property
    def mass_on_grid(self) -> float:
        """Σ_k ρ_k V_k over the grid, kg (equals ``mass_total_mobile`` when no particle is outside the grid)."""
        values = self.values
        return float(np.sum(values["rho"] * self.grid.volume))

    @property
    def times(self) -> np.ndarray:
        return self._need()["times"]

    @property
    def sub_windows(self) -> dict | None:
        """The time-resolved surface: arrays by variable name (dim window first; see the module docstring),
        None when no sub-window holds 2 snapshots."""
        return self._need()["windows"]

    # --- computation -------------------------------------------------------------------
    def compute(self, data) -> "ContinuumFields":
        """Average the snapshots in ``data`` (xarray Dataset in the snapshot schema, or a path)."""
        st = self.settings
        ds = open_output(data, st.stage)
        if "scene" not in ds.attrs:
            raise ValueError("snapshot dataset has no 'scene' global attribute")
        scene = json.loads(ds.attrs["scene"])
        geom, mat = scene["geometry"], scene["material"]
        wedge = math.radians(float(geom["wedge_angle_deg"]))
        times_all = np.asarray(ds["time"].values, dtype=float)
        sel = np.flatnonzero(in_window(times_all, st.t_start, st.t_end))
        if sel.size == 0:
            raise ValueError(f"no snapshot with {st.t_start} <= t <= {st.t_end} s; file has t in "
                             f"[{times_all.min() if times_all.size else 'none'}, "
                             f"{times_all.max() if times_all.size else 'none'}] s")
        mobile = np.asarray(ds["glued"].values) == 0
        radius = np.asarray(ds["radius"].values, dtype=float)[mobile]
        mass = np.asarray(ds["mass"].values, dtype=float)[mobile]
        if radius.size == 0:
            raise ValueError("snapshot dataset has no mobile particles (glued == 0)")
        has_spin, has_full = "spin" in ds.variables, "stress_moment" in ds.variables
        layout = _layout(has_spin, has_full)
        nq = max(s.stop for s in layout.values())

        positions_all = np.asarray(ds["position"].isel(time=sel).values, dtype=float)
        positions = positions_all[:, mobile]
        line = st.stress_integration == "line"
        if line:
            radius_all = np.asarray(ds["radius"].values, dtype=float)
            glued_all = np.asarray(ds["glued"].values)
            contact_geom = ContactGeometry.from_scene(scene)
            k_n = float(mat["k_n"])
            line_stats = {"contacts": 0.0, "count_mismatch": 0.0}
        z_top = st.z_max if st.z_max is not None else float(positions[..., 2].max() + radius.max())
        z_bottom = min(0.0, float(positions[..., 2].min()))  # the bottom wall is z = 0
        grid = make_grid(float(geom["R_i"]), float(geom["R_o"]), st.dr, z_bottom, z_top, st.dz, wedge)
        weights_fn = make_kernel(grid, st.method, st.kernel_width, st.weighting)

        vol_p = sphere_volume(radius)
        sums = np.zeros((sel.size, grid.n_cells, nq))
        q = np.zeros((radius.size, nq))
        q[:, layout["n"]] = 1.0
        q[:, layout["m"]] = mass[:, None]
        q[:, layout["vol"]] = vol_p[:, None]
        for j, t in enumerate(sel):
            snap = ds.isel(time=int(t))
            pos = positions[j]
            r, phi = np.hypot(pos[:, 0], pos[:, 1]), np.arctan2(pos[:, 1], pos[:, 0])
            v = cylindrical_vectors(np.asarray(snap["velocity"].values, dtype=float)[mobile], phi)
            q[:, layout["cp"]] = np.asarray(snap["contacts_particle"].values, dtype=float)[mobile, None]
            q[:, layout["cw"]] = np.asarray(snap["contacts_wall"].values, dtype=float)[mobile, None]
            q[:, layout["mv"]] = mass[:, None] * v
            q[:, layout["mw"]] = (mass * v[:, 1] / np.where(r > 0, r, np.inf))[:, None]
            q[:, layout["mvv"]] = mass[:, None] * np.stack(
                [v[:, 0] ** 2, v[:, 1] ** 2, v[:, 2] ** 2, v[:, 0] * v[:, 1], v[:, 0] * v[:, 2], v[:, 2] * v[:, 1]],
                axis=1)
            q[:, layout["fab"]] = vol_p[:, None] * cylindrical_sym6(
                np.asarray(snap["fabric"].values, dtype=float)[mobile], phi)
            q[:, layout["sn"]] = cylindrical_sym6(
                np.asarray(snap["stress_moment_normal"].values, dtype=float)[mobile], phi)
            if has_full:
                q[:, layout["sf"]] = cylindrical_tens9(
                    np.asarray(snap["stress_moment"].values, dtype=float)[mobile], phi)
            if has_spin:
                q[:, layout["spin"]] = cylindrical_vectors(np.asarray(snap["spin"].values, dtype=float)[mobile], phi)
            weights = weights_fn(r, pos[:, 2], radius)
            sums[j] = weights.T @ q
            if line:
                cs = rebuild_contacts(positions_all[j], radius_all, glued_all, contact_geom, k_n)
                sums[j][:, layout["sn"]] = line_sums(weights_fn, grid.n_cells, cs.origin, cs.branch,
                                                     cs.moment_sym6(), st.line_points)
                cp_re, cw_re = cs.counts(radius_all.size)
                differ = (cp_re[mobile] != q[:, layout["cp"]][:, 0]) | (cw_re[mobile] != q[:, layout["cw"]][:, 0])
                line_stats["contacts"] += cs.n / sel.size
                line_stats["count_mismatch"] = max(line_stats["count_mismatch"], float(differ.mean()))

        consts = {"d0": 2.0 * float(radius.mean()), "density": float(mat["density"])}
        values, mask = _derive(sums.mean(axis=0), grid, layout, consts, st)
        se = _jackknife(sums, grid, layout, consts, st)
        tiles = tile_sub_windows(times_all, st.t_start, st.t_end, st.sub_windows)
        cheap = {int(t): sums[j][:, _cheap_columns(layout)] for j, t in enumerate(sel)}
        for t in sorted({int(i) for m in tiles.members for i in m} - set(cheap)):
            snap = ds.isel(time=t)
            cheap[t] = _cheap_sums(np.asarray(snap["position"].values, dtype=float)[mobile],
                                   np.asarray(snap["velocity"].values, dtype=float)[mobile], mass, vol_p, radius,
                                   weights_fn)
        windows = _window_surfaces(tiles, cheap, grid, st.min_particles) if tiles.n else None
        self._result = {
            "grid": grid, "values": values, "se": se, "mask": mask, "times": times_all[sel],
            "mass_total": float(mass.sum()), "consts": consts, "scene_json": ds.attrs["scene"],
            "packing": {k: v for k, v in ds.attrs.items() if k.startswith("packing_")},
            "geom": geom, "omega_o": 2.0 * math.pi * float(scene["shear"]["f_o"]),
            "line_stats": line_stats if line else None, "windows": windows, "window_length": tiles.length,
        }
        return self

    def to_dataset(self) -> xr.Dataset:
        """The fields as an xarray Dataset: dims (r, z) (surface variables (r,)), units and long_name set."""
        res = self._need()
        grid, st = res["grid"], self.settings
        data = {"volume": (("r", "z"), grid.volume)}
        for name, arr in res["values"].items():
            dims = ("r", "z") if arr.ndim == 2 else ("r",)
            data[name] = (dims, arr)
            data[name + "_se"] = (dims, res["se"][name])
        data["mask"] = (("r", "z"), res["mask"].astype(np.int8))
        for name, arr in (res["windows"] or {}).items():
            data[name] = (("window", "r") if arr.ndim == 2 else ("window",), arr)
        ds = xr.Dataset(data, coords={"r": grid.r, "z": grid.z})
        annotate(ds, "fields")   # units and long_name of every variable, r and z too, from the schema table
        ds["mask"].attrs.update(MASK_ATTRS)
        geom = res["geom"]
        ds.attrs.update({
            **res["packing"],  # the packing's settling record (simcore.shear.packing_record)
            "method": st.method, "kernel_width": st.kernel_width if st.method == "gauss" else 0.0,
            "weighting": st.weighting if st.method == "bins" else "none",
            "weighting_definition": WEIGHTING_DEFINITION[st.weighting if st.method == "bins" else "none"],
            "dr": grid.dr, "dz": grid.dz, "settings": json.dumps(asdict(st), default=str),
            "window_start": float(res["times"][0]), "window_end": float(res["times"][-1]),
            "n_snapshots": int(res["times"].size), "d0": res["consts"]["d0"],
            "material_density": res["consts"]["density"], "Omega_o": res["omega_o"],
            "R_i": float(geom["R_i"]), "R_s": float(geom["R_s"]), "R_o": float(geom["R_o"]),
            "wedge_angle_deg": float(geom["wedge_angle_deg"]),
            "mass_total_mobile": res["mass_total"], "mass_on_grid": self.mass_on_grid,
            "strain_rate_definition": STRAIN_RATE_DEFINITION,
            "derivative_method": DERIVATIVE_METHOD.format(passes=st.smoothing_passes),
            "stress_integration": st.stress_integration,
            "stress_integration_full": "point",
            "stress_line_points": st.line_points if st.stress_integration == "line" else 0,
            "stress_convention": STRESS_CONVENTION[st.stress_integration].format(n_q=st.line_points)
                                 + "; sigma_* normal forces only (paper eq. 4), sigma_full_* normal + tangential "
                                 "by the point approximation from the engine's stress_moment (tangential springs "
                                 "are not in the positions, so they cannot be rebuilt); tau_full, p_full from the "
                                 "symmetric part",
            "coordination": "C counts contacts with particles (mobile and glued); C_walls adds smooth-wall contacts",
            "surface_definition": SURFACE_DEFINITION,
            "standard_error_method": "block jackknife over contiguous time blocks of snapshots",
            "sub_windows": st.sub_windows, "sub_window_length": res["window_length"],
            "sub_window_definition": SUB_WINDOW_DEFINITION,
            "sub_window_standard_error_method": SUB_WINDOW_SE_METHOD,
            "scene": res["scene_json"],
        })
        if res["line_stats"] is not None:
            ds.attrs["line_contacts_per_snapshot"] = res["line_stats"]["contacts"]
            ds.attrs["line_contact_count_mismatch"] = res["line_stats"]["count_mismatch"]
        return ds


def _derive(mean_sums: np.ndarray, grid: Grid, layout: dict, consts: dict, st: FieldSettings):
    """All fields from time-averaged sums (n_cells, nq). Returns (values, mask)."""
    nr, nz = grid.shape
    s = mean_sums.reshape(nr, nz, -1)
    vol = grid.volume
    n, m = s[..., layout["n"]][..., 0], s[..., layout["m"]][..., 0]
    few = n < st.min_particles
    out = {"n_particles": n, "rho": m / vol, "nu": s[..., layout["vol"]][..., 0] / vol}
    v = law.safe_ratio(s[..., layout["mv"]], m[..., None])
    out["v_r"], out["v_phi"], out["v_z"] = v[..., 0], v[..., 1], v[..., 2]
    omega = law.safe_ratio(s[..., layout["mw"]][..., 0], m)
    out["omega"] = omega
    out["C"] = law.safe_ratio(s[..., layout["cp"]][..., 0], n)
    out["C_walls"] = law.safe_ratio(s[..., layout["cp"]][..., 0] + s[..., layout["cw"]][..., 0], n)
    fab = s[..., layout["fab"]] / vol[..., None]
    for i, c in enumerate(SYM6_NAMES):
        out[f"F_{c}"] = fab[..., i]
    out["trF"] = fab[..., 0] + fab[..., 1] + fab[..., 2]
    out["g2"] = law.safe_ratio(out["trF"], out["nu"] * out["C"])
    out["g2_walls"] = law.safe_ratio(out["trF"], out["nu"] * out["C_walls"])
    if "spin" in layout:
        spin = law.safe_ratio(s[..., layout["spin"]], n[..., None])
        out["spin_r"], out["spin_phi"], out["spin_z"] = spin[..., 0], spin[..., 1], spin[..., 2]
    gd, d1, d2, theta, gd_zero = law.strain_rate(np.where(few, np.nan, omega), grid.r, grid.z, m,
                                                 st.smoothing_passes)
    out.update(gamma_dot=gd, d1=d1, d2=d2, theta=theta)
    sig = s[..., layout["sn"]] / vol[..., None]
    for i, c in enumerate(SYM6_NAMES):
        out[f"sigma_{c}"] = sig[..., i]
    out["p"] = law.pressure(sig[..., 0], sig[..., 1], sig[..., 2])
    out["tau"] = law.shear_stress(sig[..., 3], sig[..., 5])
    out["tau_over_p"] = law.safe_ratio(out["tau"], out["p"])
    out["I"] = law.inertial_number(gd, out["p"], consts["d0"], consts["density"])
    out["viscosity"] = law.safe_ratio(out["tau"], gd)
    kin = s[..., layout["mvv"]] / vol[..., None]
    rho = out["rho"]
    pairs = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (2, 1)]
    for i, (a, b) in enumerate(pairs):
        out[f"sigma_kin_{SYM6_NAMES[i]}"] = kin[..., i] - rho * v[..., a] * v[..., b]
    mask = np.where(few, MASK_FEW_PARTICLES, 0) | np.where(out["p"] <= 0, MASK_P_NONPOSITIVE, 0) \
        | np.where(gd_zero, MASK_ZERO_STRAIN_RATE, 0)
    if "sf" in layout:
        full = s[..., layout["sf"]] / vol[..., None]
        for i, c in enumerate(TENS9_NAMES):
            out[f"sigma_full_{c}"] = full[..., i]
        out["p_full"] = law.pressure(full[..., 0], full[..., 4], full[..., 8])
        out["tau_full"] = law.shear_stress(0.5 * (full[..., 1] + full[..., 3]), 0.5 * (full[..., 5] + full[..., 7]))
        out["tau_over_p_full"] = law.safe_ratio(out["tau_full"], out["p_full"])
        out["I_full"] = law.inertial_number(gd, out["p_full"], consts["d0"], consts["density"])
        out["viscosity_full"] = law.safe_ratio(out["tau_full"], gd)
        mask |= np.where(out["p_full"] <= 0, MASK_P_FULL_NONPOSITIVE, 0)
    for name in out:
        arr = np.where(np.isfinite(out[name]), out[name], np.nan)
        out[name] = arr if name in UNMASKED else np.where(few, np.nan, arr)
    out["surface_height"], (out["v_phi_surface"], out["omega_surface"]) = _at_surface(out["nu"], grid.z,
                                                                                    out["v_phi"], out["omega"])
    return out, mask


def _at_surface(nu: np.ndarray, z: np.ndarray, *profiles: np.ndarray):
    """(surface height (nr,) in m, [each (nr, nz) profile in the top-most cell with nu >= half the bulk value,
    NaN where the column has none]): ``SURFACE_DEFINITION``, one rule for the window and its sub-windows."""
    height, top = law.free_surface(nu, z)
    idx, ok = np.arange(nu.shape[0]), top >= 0
    return height, [np.where(ok, p[idx, np.maximum(top, 0)], np.nan) for p in profiles]


def _cheap_columns(layout: dict) -> list[int]:
    """Columns of the full per-snapshot sums that the sub-windows use: count, mass, volume, m v_phi, m v_phi/r."""
    return [layout["n"].start, layout["m"].start, layout["vol"].start, layout["mv"].start + 1, layout["mw"].start]


def _cheap_sums(position, velocity, mass, vol_p, radius, weights_fn) -> np.ndarray:
    """(n_cells, 5) sums of one snapshot's mobile particles: count, mass (kg), volume (m3), m v_phi (kg m s-1),
    m v_phi/r (kg s-1), kernel-weighted as the window's (``_cheap_columns`` of its sums)."""
    r, phi = np.hypot(position[:, 0], position[:, 1]), np.arctan2(position[:, 1], position[:, 0])
    v_phi = cylindrical_vectors(velocity, phi)[:, 1]
    q = np.stack([np.ones_like(mass), mass, vol_p, mass * v_phi, mass * v_phi / np.where(r > 0, r, np.inf)],
                 axis=1)
    return weights_fn(r, position[:, 2], radius).T @ q


def _surface_profiles(mean_sums: np.ndarray, grid: Grid, min_particles: float) -> tuple[np.ndarray, np.ndarray]:
    """v_phi_surface (m s-1) and omega_surface (rad s-1), (nr,), from averaged cheap sums (n_cells, 5): the
    values ``_derive`` gives from the same sums (few-particle cells NaN, nu unmasked)."""
    s = mean_sums.reshape(*grid.shape, -1)
    n, m = s[..., 0], s[..., 1]
    few = n < min_particles
    nu = s[..., 2] / grid.volume
    nu = np.where(np.isfinite(nu), nu, np.nan)
    v_phi, omega = (np.where(few | ~np.isfinite(a), np.nan, a)
                    for a in (law.safe_ratio(s[..., 3], m), law.safe_ratio(s[..., 4], m)))
    return tuple(_at_surface(nu, grid.z, v_phi, omega)[1])


def _window_surfaces(tiles, cheap: dict, grid: Grid, min_particles: float) -> dict[str, np.ndarray]:
    """The time-resolved surface of the sub-windows ``tiles`` (analysis.convergence.SubWindows) from the cheap
    sums of their snapshots (snapshot index -> (n_cells, 5)): the window variables and the profiles with their
    delete-one jackknife SE over each sub-window's snapshots (NaN with fewer than 2)."""
    out = {name: np.full((tiles.n, grid.shape[0]), np.nan)
           for name in ("v_phi_surface_t", "v_phi_surface_t_se", "omega_surface_t", "omega_surface_t_se")}
    for w, members in enumerate(tiles.members):
        sums = np.stack([cheap[int(i)] for i in members])
        n = sums.shape[0]
        value = _surface_profiles(sums.mean(axis=0), grid, min_particles)
        total = sums.sum(axis=0)
        reps = [_surface_profiles((total - sums[i]) / (n - 1), grid, min_particles) for i in range(n)] \
            if n >= 2 else []
        for k, name in enumerate(("v_phi_surface_t", "omega_surface_t")):
            out[name][w] = value[k]
            if reps:
                stack = np.stack([rep[k] for rep in reps])
                out[name + "_se"][w] = np.sqrt((n - 1) / n * np.sum((stack - stack.mean(axis=0)) ** 2, axis=0))
    out.update(window_t0=tiles.t0, window_t1=tiles.t1, window_time=tiles.time, window_snapshots=tiles.n_snapshots,
               window_in_average=tiles.in_average.astype(np.int8))
    return out


def _jackknife(sums: np.ndarray, grid: Grid, layout: dict, consts: dict, st: FieldSettings) -> dict:
    """Block-jackknife standard errors of every field; NaN with fewer than 2 snapshots."""
    nt = sums.shape[0]
    nb = min(st.n_blocks, nt)
    edges = np.linspace(0, nt, nb + 1).astype(int)
    total = sums.sum(axis=0)
    reps = []
    if nb >= 2:
        for b in range(nb):
            left = total - sums[edges[b]:edges[b + 1]].sum(axis=0)
            reps.append(_derive(left / (nt - (edges[b + 1] - edges[b])), grid, layout, consts, st)[0])
    if not reps:
        ref = _derive(sums.mean(axis=0), grid, layout, consts, st)[0]
        return {name: np.full(arr.shape, np.nan) for name, arr in ref.items()}
    se = {}
    for name in reps[0]:
        stack = np.stack([rep[name] for rep in reps])
        se[name] = np.sqrt((nb - 1) / nb * np.sum((stack - stack.mean(axis=0)) ** 2, axis=0))
    return se


def compute_fields(snapshot_path, out_path, settings: FieldSettings = FieldSettings(),
                   config_hash: str = "") -> Path:
    """Compute the fields of ``snapshot_path`` and write them to ``out_path`` (schema ringshear.fields)."""
    fields = ContinuumFields(settings).compute(snapshot_path)
    ds = fields.to_dataset()
    scene_json = ds.attrs.pop("scene")
    return write_dataset_atomic(ds, out_path, provenance_attrs("fields", scene_json, inputs=[snapshot_path],
                                                               config_hash=config_hash))
