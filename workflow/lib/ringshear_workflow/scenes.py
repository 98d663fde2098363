"""Per-job scenes and analysis settings: what each job depends on, as ONE canonical string.

Contract:
- ``scene_dict(config, name)``: the partial scene of one grid scene:
  ``scene_defaults``, then the grid's (name, H, mu, seed), then the override of
  its ensemble (``H0.02_mu0.4``: every seed), then the override of the scene
  itself (``H0.02_mu0.4_s2``: that seed only);
- ``scene_json(config, name, stage)``: the canonical JSON of the validated
  scene that a job of ``stage`` ('prepare' or 'shear') depends on, passed as
  ONE ``params`` value, so a change of any value of that scene (and only of
  that scene) reruns its jobs;
- ``field_settings`` / ``band_settings`` / ``scaling_settings`` /
  ``ensemble_settings``: the keyword arguments of the analysis stages from
  config ``analysis``; ``digest`` the hash of a job's params written into its
  output as ``config_hash``.

A scene as plain data (``deep_merge``, ``drop_none``, ``canonical_json``,
``PREPARE_SECTIONS``) is analysis.scene_dicts, shared with the accuracy study.
"""
from __future__ import annotations

import hashlib
import json

from analysis.scene_dicts import PREPARE_SECTIONS, canonical_json, deep_merge, drop_none

from .errors import ConfigError
from .grid import grid
from .names import ensemble_name

#: keys a scene override may not set: the grid owns them, ``threads:`` owns threads
RESERVED_SCENE_KEYS = (("name",), ("filling", "fill_height"), ("filling", "seed"), ("material", "mu"),
                       ("numerics", "threads"))
#: who sets each reserved key (for the error message)
RESERVED_OWNERS = {"name": "the scene-name formatter", "numerics": "threads:"}


def scene_dict(config: dict, name: str) -> dict:
    """The partial scene of one grid scene: defaults, grid values, ensemble override, scene override."""
    g = grid(config)
    if name not in g:
        raise ConfigError(f"scene {name!r}: not on the grid; allowed: {', '.join(g)}")
    h, mu, seed = g[name]
    scene = deep_merge(config.get("scene_defaults", {}),
                       {"name": name, "filling": {"fill_height": h, "seed": seed}, "material": {"mu": mu}})
    overrides = config.get("scene_overrides", {})
    scene = deep_merge(scene, overrides.get(ensemble_name(h, mu), {}))
    return deep_merge(scene, overrides.get(name, {}))


def full_scene(config: dict, name: str):
    """The validated simcore Scene of one grid scene (``simcore.scene.load_scene``)."""
    from simcore.scene import load_scene

    return load_scene(scene_dict(config, name))


def stage_scene_json(scene, stage: str) -> str:
    """Canonical JSON of the part of a validated Scene that a job of ``stage`` depends on.

    'shear' is the whole scene with its defaults filled in (Scene.to_json());
    'prepare' leaves out the shear section, so a change of shearing time or rate
    reruns the shear run but not the packing.
    """
    full = drop_none(json.loads(scene.to_json()))
    if stage == "prepare":
        full = {k: v for k, v in full.items() if k in PREPARE_SECTIONS}
    elif stage != "shear":
        raise ValueError(f"stage {stage!r}: allowed: 'prepare', 'shear'")
    return canonical_json(full)


def scene_json(config: dict, name: str, stage: str) -> str:
    """Canonical JSON of the scene of grid scene ``name`` that a ``stage`` job depends on (stage_scene_json)."""
    return stage_scene_json(full_scene(config, name), stage)


def job_scene(scene_json_text: str, threads: int, **load_options):
    """The Scene a job runs: the scene from params, with numerics.threads set to the job's threads.

    Threads are how to run, not what to compute, so they are not in the params string
    (a change of ``threads:`` reruns nothing). ``load_options`` go to ``load_scene``.
    """
    from simcore.scene import load_scene

    data = json.loads(scene_json_text)
    data.setdefault("numerics", {})["threads"] = int(threads)
    return load_scene(data, **load_options)


def field_settings(config: dict) -> dict:
    """Keyword arguments of ``analysis.fields.FieldSettings`` from config ``analysis`` (m, s): the same names, and
    the sub-sections' keys the fields use (``analysis.settings.field_setting_values``)."""
    from analysis.settings import field_setting_values

    return field_setting_values(config["analysis"])


def band_settings(config: dict) -> dict:
    """Keyword arguments of ``analysis.bands.compute_bands`` (config ``analysis.bands``)."""
    return dict(sorted(config["analysis"]["bands"].items()))


def scaling_settings(config: dict) -> dict:
    """Keyword arguments of ``analysis.scaling.compute_scaling`` (config ``analysis.scaling``)."""
    return dict(sorted(config["analysis"]["scaling"].items()))


def digest(*values: str) -> str:
    """sha256 (16 hex digits) of a job's params: written into its output as ``config_hash``."""
    h = hashlib.sha256()
    for v in values:
        h.update(str(v).encode() + b"\0")
    return h.hexdigest()[:16]
