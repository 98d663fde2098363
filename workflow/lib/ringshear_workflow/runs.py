"""A run: what the per-run rules (prepare, shear, fields, bands) make under results/<run>/.

Contract: a run is a grid scene (``H0.02_mu0.4_s2``) or a point of the
accuracy-cost study at one seed (``acc_dt20_s2``); ONE set of rules serves both, and these
functions answer, per run, what its jobs depend on:

- ``run_scene_json(config, run, stage)``: the canonical scene JSON of a prepare or shear job;
- ``packing_of(config, run)`` / ``shear_run_of(config, run)``: whose packing its
  shear run starts from and whose shear run its fields analyse (a study point
  may reuse the reference's; a grid scene uses its own);
- ``run_field_settings(config, run)``: the coarse-graining settings of its fields;
- ``run_mem_mb`` / ``run_runtime_minutes``: its cluster resources (``resources``).
"""
from __future__ import annotations

import re

from .names import SCENE_RE
from .resources import scene_mem_mb, scene_runtime_minutes
from .scenes import field_settings, full_scene, scene_json, stage_scene_json
from .study_runs import STUDY
from .targets import scene_path

#: regex of the ``{run}`` wildcard: a grid scene or a study point
RUN_RE = rf"(?:{SCENE_RE}|{STUDY.STUDY_RUN_RE})"


def is_study_point(run: str) -> bool:
    return re.fullmatch(STUDY.STUDY_RUN_RE, run) is not None


def _scene(config: dict, run: str):
    return STUDY.full_scene(config, run) if is_study_point(run) else full_scene(config, run)


def run_scene_json(config: dict, run: str, stage: str) -> str:
    """Canonical JSON of the scene a ``stage`` ('prepare' or 'shear') job of ``run`` depends on."""
    if is_study_point(run):
        return STUDY.scene_json(config, run, stage)
    return scene_json(config, run, stage)


def packing_of(config: dict, run: str) -> str:
    """The packing file the shear run of ``run`` starts from."""
    return scene_path(STUDY.packing_point(config, run) if is_study_point(run) else run, "packing")


def shear_run_of(config: dict, run: str) -> str:
    """The shear-run file the fields of ``run`` are computed from."""
    return scene_path(STUDY.shear_point(config, run) if is_study_point(run) else run, "shear")


def run_field_settings(config: dict, run: str) -> dict:
    """Keyword arguments of analysis.fields.FieldSettings of ``run``."""
    return STUDY.field_settings(config, run) if is_study_point(run) else field_settings(config)


def run_mem_mb(config: dict, run: str, stage: str) -> int:
    return scene_mem_mb(_scene(config, run), stage)


def run_runtime_minutes(config: dict, run: str, stage: str, threads: int) -> int:
    return scene_runtime_minutes(_scene(config, run), stage, threads)


__all__ = ["RUN_RE", "is_study_point", "packing_of", "run_field_settings", "run_mem_mb", "run_runtime_minutes",
           "run_scene_json", "shear_run_of", "stage_scene_json"]
