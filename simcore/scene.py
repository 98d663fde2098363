"""A scene is data: a validated, frozen, hashable description of one run.

Contract: ``load_scene(path_or_dict) -> Scene``. The YAML/dict is checked
against the closed schema ``scene.schema.yaml`` (an unknown key, a wrong type
or a value out of range is a :class:`SceneError` naming the key, the value and
the allowed range), defaults are filled in, cross-field rules are checked
(R_i < R_s < R_o, 360/wedge integer, radius_min <= radius_max, a periodic
wedge wide enough for the neighbour cut-off of the shearing skin,
a stable time step, snapshot and energy intervals a whole number of steps,
...), and the result is a tree of frozen dataclasses.

The interval rule is the shear run's (:func:`shear_steps` gives its step
counts), checked here so that every entry point (the CLI, the workflow, a
test) refuses such a scene before anything is computed. A probe scene whose
dt is fitted later (the accuracy study derives dt from t_c,min of a scene
loaded first) says so by name: ``load_scene(..., unfitted_intervals=True)``;
such a scene keeps that permission through :meth:`Scene.replace`, and
``run_shear`` still refuses it while its intervals do not fit.

``Scene.effects`` (an :class:`Effects`) is the compile-time key of the step
kernel: it says which physics is on. Values (k, mu, dt, ...) are run-time
arguments. An effect whose parameter makes it vanish (mu = 0, gamma_n = 0,
f_o = 0, ...) is switched off here, once, so the kernel never carries it.
All quantities are SI.
"""
from __future__ import annotations

import copy
import dataclasses
import functools
import hashlib
import json
import math
from importlib import resources
from pathlib import Path

import yaml

from simcore.closed_schema import SchemaError, fill_defaults, validate_against
from simcore.spheres import sphere_mass


class SceneError(SchemaError):
    """Invalid scene input; the message names the key, the value and the allowed range."""


@functools.lru_cache(maxsize=1)
def scene_schema() -> dict:
    """The closed JSON schema of a scene (a dict), read once per process; read-only for every caller."""
    text = resources.files("simcore").joinpath("scene.schema.yaml").read_text()
    return yaml.safe_load(text)


@dataclasses.dataclass(frozen=True)
class Geometry:
    R_i: float
    R_s: float
    R_o: float
    wedge_angle_deg: float

    @property
    def wedge_angle(self) -> float:
        """Opening angle of the wedge, rad."""
        return math.radians(self.wedge_angle_deg)


@dataclasses.dataclass(frozen=True)
class Material:
    density: float
    radius_min: float
    radius_max: float
    k_n: float
    gamma_n: float
    k_t: float
    gamma_t: float
    mu: float


@dataclasses.dataclass(frozen=True)
class Effects:
    """Which physics is compiled in. Hashable: the key of the kernel cache."""

    friction: bool = True
    rotation: bool = True
    normal_damping: bool = True
    tangential_damping: bool = True
    gravity: bool = True
    rough_walls: bool = True
    rotating_walls: bool = True

    def names_on(self) -> list[str]:
        return [f.name for f in dataclasses.fields(self) if getattr(self, f.name)]


@dataclasses.dataclass(frozen=True)
class Filling:
    fill_height: float
    n_mobile: int | None
    packing_fraction_guess: float
    wall_coverage: float
    seed: int


@dataclasses.dataclass(frozen=True)
class Preparation:
    damping_factor: float
    max_time: float
    ke_ratio: float
    dt_factor: float
    skin: float
    stability_margin: float
    insertion_layers_gap: float


@dataclasses.dataclass(frozen=True)
class Shear:
    f_o: float
    duration: float
    snapshot_interval: float
    energy_interval: float
    checkpoint_interval: float

    @property
    def omega_o(self) -> float:
        """Angular velocity of the rotating parts, Omega_o = 2 pi f_o, rad s-1."""
        return 2.0 * math.pi * self.f_o


@dataclasses.dataclass(frozen=True)
class Numerics:
    dt: float
    dt_max_fraction: float
    allow_unstable_dt: bool
    skin: float
    threads: int
    reorder_every: int
    reorder_min_mobile: int


@dataclasses.dataclass(frozen=True)
class Scene:
    name: str
    geometry: Geometry
    material: Material
    effects: Effects
    filling: Filling
    preparation: Preparation
    shear: Shear
    numerics: Numerics
    #: loaded with ``load_scene(..., unfitted_intervals=True)``: the intervals need not fit dt yet.
    #: How the scene was loaded, not what it computes: left out of to_dict, to_json, hash and ==.
    unfitted_intervals: bool = dataclasses.field(default=False, compare=False)

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d.pop("unfitted_intervals")
        return d

    def to_json(self) -> str:
        """Canonical JSON (sorted keys): stored in every output file."""
        return json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"))

    @property
    def hash(self) -> str:
        """Hash of what is computed (numerics.threads, a how-to-run setting, is left out)."""
        d = self.to_dict()
        d["numerics"].pop("threads")
        return hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest()[:16]

    def replace(self, **sections) -> "Scene":
        """A copy with whole sections or fields changed, e.g. replace(shear={'duration': 1.0}).

        The copy is validated like a new scene; it keeps this scene's ``unfitted_intervals``.
        """
        d = self.to_dict()
        for key, value in sections.items():
            if isinstance(value, dict):
                d[key].update(value)
            else:
                d[key] = value
        return load_scene(d, unfitted_intervals=self.unfitted_intervals)


def steps_for(duration: float, dt: float) -> int:
    """Number of steps of size dt in duration (rounded to the nearest integer)."""
    return int(math.floor(duration / dt + 0.5))


#: shear intervals that must be a whole number of time steps (the checkpoint interval is rounded instead)
FITTED_INTERVALS = ("snapshot_interval", "energy_interval")


@dataclasses.dataclass(frozen=True)
class ShearSteps:
    """Step counts of a shear run: its length and its record intervals, in steps of numerics.dt."""

    total: int       # shear.duration / dt, rounded
    snapshot: int    # shear.snapshot_interval / dt, exact
    energy: int      # shear.energy_interval / dt, exact
    checkpoint: int  # shear.checkpoint_interval / dt rounded down to whole snapshots, at least one snapshot


def _interval_error(where: str, what: str, interval: float, dt: float) -> str | None:
    n = steps_for(interval, dt)
    if n >= 1 and abs(n * dt - interval) <= 1e-6 * interval:
        return None
    lo = math.floor(interval / dt)
    near = [lo, lo + 1] if lo >= 1 else [1]
    return (f"{where}: shear.{what} = {interval} s must be a whole multiple of numerics.dt = {dt} s "
            f"(it is {interval / dt:.6g} steps); allowed: n dt for an integer n >= 1, e.g. "
            + " or ".join(f"{k * dt:.6g} s" for k in near))


def interval_errors(scene: "Scene", where: str = "scene") -> list[str]:
    """The shear run's interval rule as messages that start with ``where`` (empty: none broken):
    the snapshot and energy intervals are whole multiples of numerics.dt (:data:`FITTED_INTERVALS`)."""
    dt = scene.numerics.dt
    errors = (_interval_error(where, what, getattr(scene.shear, what), dt) for what in FITTED_INTERVALS)
    return [e for e in errors if e is not None]


def shear_steps(scene: "Scene") -> ShearSteps:
    """The step counts of the shear run of ``scene``; SceneError while its intervals do not fit dt.

    The checkpoint interval need not fit: it is rounded down to a whole number of snapshot
    intervals (at least one), so that a checkpoint always falls on a snapshot.
    """
    errors = interval_errors(scene)
    if errors:
        how = (" (the scene was loaded with unfitted_intervals=True; fit numerics.dt or the intervals "
               "before shearing it)" if scene.unfitted_intervals else "")
        raise SceneError(f"scene {scene.name}: cannot be sheared{how}:\n" + "\n".join(errors))
    sh, dt = scene.shear, scene.numerics.dt
    every_snap = steps_for(sh.snapshot_interval, dt)
    return ShearSteps(total=steps_for(sh.duration, dt), snapshot=every_snap,
                      energy=steps_for(sh.energy_interval, dt),
                      checkpoint=max(every_snap, (steps_for(sh.checkpoint_interval, dt) // every_snap) * every_snap))


def contact_time(k: float, gamma: float, m_r: float) -> float:
    """Duration of a linear spring-dashpot contact, t_c = pi / sqrt(k/m_r - (gamma/2m_r)^2), s.

    Returns inf for an over-damped contact.
    """
    w2 = k / m_r - (gamma / (2.0 * m_r)) ** 2
    return math.pi / math.sqrt(w2) if w2 > 0 else math.inf


def restitution(k: float, gamma: float, m_r: float) -> float:
    """Normal restitution coefficient e_n = exp(-gamma t_c / 2 m_r) of the linear spring-dashpot, 1."""
    tc = contact_time(k, gamma, m_r)
    return 0.0 if math.isinf(tc) else math.exp(-gamma * tc / (2.0 * m_r))


def shortest_contact_time(scene: Scene) -> float:
    """t_c of two smallest particles (the stiffest, lightest contact; undamped bound), s.

    The undamped value pi sqrt(m_r/k) is used: damping only lengthens contacts,
    and a wall contact (m_r = m) is longer than a pair contact (m_r = m/2).
    """
    mat = scene.material
    m = sphere_mass(mat.radius_min, mat.density)
    k = max(mat.k_n, mat.k_t * 3.5)  # tangential oscillation of a rolling contact: omega^2 ~ 3.5 k_t/m_r
    return math.pi * math.sqrt(0.5 * m / k)


def neighbour_cutoff(radius_max: float, skin: float) -> float:
    """The neighbour cut-off that the wedge-size rule uses, 2 a_max (1 + skin), m (skin in units of a_max).

    It bounds the Verlet list's largest pair distance 2 a_max + skin a_max (simcore.neighbours) from above.
    """
    return 2.0 * radius_max * (1.0 + skin)


def smallest_inner_radius(wedge_angle_deg: float, radius_max: float, skin: float) -> float:
    """The R_i from which on a periodic wedge holds the rule R_i sin(angle/2) >= neighbour_cutoff, m."""
    return neighbour_cutoff(radius_max, skin) / math.sin(math.radians(wedge_angle_deg) / 2.0)


def _check_wedge_size(g: dict, a_max: float, skins: dict) -> None:
    """Periodic images: R_i sin(angle/2) must exceed the neighbour cut-off of every skin in use
    (``skins``: field name -> skin in units of a_max), so that at most one image of a partner is in range."""
    half_arc = g["R_i"] * math.sin(math.radians(g["wedge_angle_deg"]) / 2.0)
    for field, skin in skins.items():
        cutoff = neighbour_cutoff(a_max, skin)
        if half_arc < cutoff:
            largest_skin = half_arc / (2.0 * a_max) - 1.0
            raise SceneError(
                f"scene: geometry.wedge_angle_deg = {g['wedge_angle_deg']} is too narrow at R_i = {g['R_i']} m "
                f"for {field} = {skin}: R_i sin(angle/2) = {half_arc:.3g} m must exceed the neighbour cut-off "
                f"2 a_max (1 + skin) = {cutoff:.3g} m; allowed: a wider wedge, R_i >= "
                f"{smallest_inner_radius(g['wedge_angle_deg'], a_max, skin):.4g} m"
                + (f", or {field} <= {largest_skin:.3g}" if largest_skin > 0 else ""))


def _check_cross_fields(s: dict) -> None:
    g, m, f, sh, num = s["geometry"], s["material"], s["filling"], s["shear"], s["numerics"]
    if not g["R_i"] < g["R_s"] < g["R_o"]:
        raise SceneError(
            f"scene: geometry R_i = {g['R_i']}, R_s = {g['R_s']}, R_o = {g['R_o']}: "
            "allowed: 0 < R_i < R_s < R_o (m)")
    n_wedges = 360.0 / g["wedge_angle_deg"]
    if abs(n_wedges - round(n_wedges)) > 1e-9 or round(n_wedges) < 1:
        raise SceneError(
            f"scene: geometry.wedge_angle_deg = {g['wedge_angle_deg']}: allowed: 360/n degrees for an integer n "
            "(90, 60, 45, 30, 15, ...)")
    if m["radius_min"] > m["radius_max"]:
        raise SceneError(
            f"scene: material.radius_min = {m['radius_min']} > radius_max = {m['radius_max']}: "
            "allowed: radius_min <= radius_max (m)")
    a_max = m["radius_max"]
    if round(n_wedges) > 1:
        # both Verlet lists: the shearing one (numerics.skin) and the settling one (preparation.skin)
        _check_wedge_size(g, a_max, {"numerics.skin": num["skin"], "preparation.skin": s["preparation"]["skin"]})
    if g["R_o"] - g["R_i"] < 4.0 * a_max:
        raise SceneError(
            f"scene: geometry R_o - R_i = {g['R_o'] - g['R_i']:.3g} m: allowed: at least 4 radius_max "
            f"= {4 * a_max:.3g} m")
    if f.get("n_mobile") is None and f["fill_height"] > 5.0 * g["R_o"]:
        raise SceneError(
            f"scene: filling.fill_height = {f['fill_height']}: allowed: <= 5 R_o = {5 * g['R_o']:.3g} m "
            "(the cell is open at the top but the insertion region is bounded)")
    if sh["snapshot_interval"] > sh["duration"]:
        raise SceneError(
            f"scene: shear.snapshot_interval = {sh['snapshot_interval']}: allowed: <= shear.duration = "
            f"{sh['duration']} s")


def _effective_effects(req: dict, mat: dict, shear: dict) -> dict:
    eff = dict(req)
    eff["friction"] = req["friction"] and mat["mu"] > 0 and mat["k_t"] > 0
    # without tangential forces no torque acts: spins never change
    eff["rotation"] = req["rotation"] and eff["friction"]
    eff["normal_damping"] = req["normal_damping"] and mat["gamma_n"] > 0
    eff["tangential_damping"] = req["tangential_damping"] and eff["friction"] and mat["gamma_t"] > 0
    eff["rotating_walls"] = req["rotating_walls"] and shear["f_o"] > 0
    return eff


def load_scene(source: str | Path | dict, *, unfitted_intervals: bool = False) -> Scene:
    """Read, validate and freeze a scene from a YAML path or a dict (see module docstring).

    ``unfitted_intervals=True``: a probe scene whose snapshot and energy intervals need not be whole
    multiples of numerics.dt yet (every other rule holds); ``run_shear`` refuses it until they are.
    """
    if isinstance(source, (str, Path)):
        path = Path(source)
        if not path.is_file():
            raise SceneError(f"scene file {path}: not found")
        try:
            data = yaml.safe_load(path.read_text())
        except yaml.YAMLError as exc:
            raise SceneError(f"scene file {path}: not valid YAML: {exc}") from exc
        if data is None:
            data = {}
        what = f"scene {path}"
    else:
        data, what = source, "scene"
    if not isinstance(data, dict):
        raise SceneError(f"{what}: top level must be a mapping, got {type(data).__name__}")
    data = copy.deepcopy(data)
    schema = scene_schema()
    validate_against(schema, data, what, SceneError)
    full = fill_defaults(schema, data)
    _check_cross_fields(full)
    full["effects"] = _effective_effects(full["effects"], full["material"], full["shear"])
    scene = Scene(
        name=full["name"],
        geometry=Geometry(**full["geometry"]),
        material=Material(**full["material"]),
        effects=Effects(**full["effects"]),
        filling=Filling(**{"n_mobile": None, **full["filling"]}),
        preparation=Preparation(**full["preparation"]),
        shear=Shear(**full["shear"]),
        numerics=Numerics(**full["numerics"]),
        unfitted_intervals=bool(unfitted_intervals),
    )
    check_time_step(scene)
    check_settling_step(scene)
    errors = [] if unfitted_intervals else interval_errors(scene, what)
    if errors:
        raise SceneError("\n".join(errors))
    return scene


def check_time_step(scene: Scene, dt: float | None = None, what: str = "numerics.dt") -> None:
    """Refuse a time step above dt_max_fraction * t_c,min unless allow_unstable_dt is set."""
    dt = scene.numerics.dt if dt is None else dt
    tc = shortest_contact_time(scene)
    limit = scene.numerics.dt_max_fraction * tc
    if dt > limit and not scene.numerics.allow_unstable_dt:
        raise SceneError(
            f"scene: {what} = {dt:.4g} s is above the stability limit: the shortest contact duration "
            f"t_c,min = {tc:.4g} s (two particles of radius_min), dt/t_c,min = {dt / tc:.3g}; "
            f"allowed: dt <= numerics.dt_max_fraction * t_c,min = {limit:.4g} s "
            "(or set numerics.allow_unstable_dt: true)")


def check_settling_step(scene: Scene) -> None:
    """Refuse a settling step above preparation.stability_margin x the step at which the settling's damped
    contacts grow (simcore.stability: the settling needs stability, not a collision's accuracy), unless
    allow_unstable_dt is set."""
    from simcore.stability import settling_step_limit

    dt = scene.numerics.dt * scene.preparation.dt_factor
    limit = settling_step_limit(scene)
    allowed = scene.preparation.stability_margin * limit
    if dt > allowed and not scene.numerics.allow_unstable_dt:
        raise SceneError(
            f"scene: preparation.dt_factor * numerics.dt = {dt:.4g} s is too large for settling: the contacts of "
            f"two radius_min particles, damped {scene.preparation.damping_factor:g}x while settling, grow above "
            f"dt = {limit:.4g} s (simcore.stability); allowed: dt_factor * dt <= preparation.stability_margin "
            f"({scene.preparation.stability_margin:g}) x {limit:.4g} = {allowed:.4g} s, i.e. preparation.dt_factor "
            f"<= {allowed / scene.numerics.dt:.3g} (or a smaller preparation.damping_factor, or "
            "numerics.allow_unstable_dt: true)")


def scene_from_json(text: str) -> Scene:
    return load_scene(json.loads(text))
