"""A scene is data: a validated, frozen, hashable description of one run.

Contract: ``load_scene(path_or_dict) -> Scene``. The YAML/dict is checked
against the closed schema ``scene.schema.yaml`` (an unknown key, a wrong type
or a value out of range is a :class:`SceneError` naming the key, the value and
the allowed range), defaults are filled in, cross-field rules are checked
(R_i < R_s < R_o, 360/wedge integer, radius_min <= radius_max, a stable time
step, ...), and the result is a tree of frozen dataclasses.

``Scene.effects`` (an :class:`Effects`) is the compile-time key of the step
kernel: it says which physics is on. Values (k, mu, dt, ...) are run-time
arguments. An effect whose parameter makes it vanish (mu = 0, gamma_n = 0,
f_o = 0, ...) is switched off here, once, so the kernel never carries it.
All quantities are SI.
"""
from __future__ import annotations

import copy
import dataclasses
import hashlib
import json
import math
from importlib import resources
from pathlib import Path
from typing import Any

import jsonschema
import yaml

SCHEMA_VERSION = "1"


class SceneError(ValueError):
    """Invalid scene input; the message names the key, the value and the allowed range."""


def scene_schema() -> dict:
    """The closed JSON schema of a scene (a dict)."""
    text = resources.files("simcore").joinpath("scene.schema.yaml").read_text()
    return yaml.safe_load(text)


def fill_defaults(schema: dict, data: dict) -> dict:
    """Return a copy of ``data`` with every schema default filled in, recursively."""
    out = copy.deepcopy(data) if data is not None else {}
    for key, sub in schema.get("properties", {}).items():
        if key not in out and "default" in sub:
            out[key] = copy.deepcopy(sub["default"])
        if sub.get("type") == "object" and isinstance(out.get(key), dict):
            out[key] = fill_defaults(sub, out[key])
    return out


def range_text(schema: dict) -> str:
    """The allowed values of a JSON-schema node in words ("number, >= 0, <= 100"), for error messages."""
    parts = [str(schema["type"])] if "type" in schema else []
    for word, sym in (("minimum", ">="), ("exclusiveMinimum", ">"), ("maximum", "<="), ("exclusiveMaximum", "<")):
        if word in schema:
            parts.append(f"{sym} {schema[word]}")
    if "enum" in schema:
        parts.append(f"one of {schema['enum']}")
    if "pattern" in schema:
        parts.append(f"matching {schema['pattern']}")
    if schema.get("additionalProperties") is False and "properties" in schema:
        parts.append("known keys: " + ", ".join(sorted(schema["properties"])))
    return ", ".join(parts) or "see the schema"


def validate_against(schema: dict, data: Any, what: str) -> None:
    """Validate ``data`` against ``schema``; raise SceneError with key, value and allowed range."""
    validator = jsonschema.Draft202012Validator(schema)
    errors = sorted(validator.iter_errors(data), key=lambda e: list(e.absolute_path))
    if not errors:
        return
    lines = []
    for err in errors:
        key = ".".join(str(p) for p in err.absolute_path) or "(top level)"
        lines.append(f"{what}: {key} = {err.instance!r}: {err.message}; allowed: {range_text(err.schema)}")
    raise SceneError("\n".join(lines))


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

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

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
        """A copy with whole sections or fields changed, e.g. replace(shear={'duration': 1.0})."""
        d = self.to_dict()
        for key, value in sections.items():
            if isinstance(value, dict):
                d[key].update(value)
            else:
                d[key] = value
        return load_scene(d)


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


def particle_mass(radius: float, density: float) -> float:
    return density * 4.0 / 3.0 * math.pi * radius**3


def shortest_contact_time(scene: Scene) -> float:
    """t_c of two smallest particles (the stiffest, lightest contact; undamped bound), s.

    The undamped value pi sqrt(m_r/k) is used: damping only lengthens contacts,
    and a wall contact (m_r = m) is longer than a pair contact (m_r = m/2).
    """
    mat = scene.material
    m = particle_mass(mat.radius_min, mat.density)
    k = max(mat.k_n, mat.k_t * 3.5)  # tangential oscillation of a rolling contact: omega^2 ~ 3.5 k_t/m_r
    return math.pi * math.sqrt(0.5 * m / k)


def _check_cross_fields(s: dict) -> None:
    g, m, f, sh, nu = s["geometry"], s["material"], s["filling"], s["shear"], s["numerics"]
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
    cutoff = 2.0 * a_max * (1.0 + nu["skin"])
    if round(n_wedges) > 1:
        half_arc = g["R_i"] * math.sin(math.radians(g["wedge_angle_deg"]) / 2.0)
        if half_arc < cutoff:
            raise SceneError(
                f"scene: geometry.wedge_angle_deg = {g['wedge_angle_deg']} is too narrow at R_i = {g['R_i']} m: "
                f"R_i sin(angle/2) = {half_arc:.3g} m must exceed the neighbour cut-off 2 a_max (1 + skin) "
                f"= {cutoff:.3g} m; "
                "allowed: a wider wedge or a larger R_i")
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


def load_scene(source: str | Path | dict) -> Scene:
    """Read, validate and freeze a scene from a YAML path or a dict (see module docstring)."""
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
    validate_against(schema, data, what)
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
    )
    check_time_step(scene)
    check_time_step(scene, scene.numerics.dt * scene.preparation.dt_factor, "preparation.dt_factor * numerics.dt")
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


def scene_from_json(text: str) -> Scene:
    return load_scene(json.loads(text))
