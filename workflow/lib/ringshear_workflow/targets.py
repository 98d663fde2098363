"""The files ``rule all`` asks for, and the paths of every stage's products.

Contract: ``targets(config)`` lists every product of every stage up to config
``run_until`` (analysis.products.STAGES); the ``*_path`` helpers are the one
spelling of each product's path, used by the rules and by ``targets``.
"""
from __future__ import annotations

from analysis.products import FIGURE_NAMES, STAGE_NAMES, STAGES

from .grid import ensemble_names, groups, scene_names


def scene_path(scene: str, stage: str) -> str:
    """results/<scene>/<stage>.nc of a per-scene stage (packing, shear, fields, bands)."""
    return f"results/{scene}/{stage}.nc"


def ensemble_path(ensemble: str) -> str:
    return f"results/ensemble/{ensemble}.nc"


def scaling_path(group: str) -> str:
    return f"results/scaling/{group}.nc"


def figure_paths(suffix: str = "png") -> list[str]:
    return [f"reports/figures/{name}.{suffix}" for name in FIGURE_NAMES]


REPORT_PATHS = ["reports/report.md", "reports/report.html"]


def targets(config: dict) -> list[str]:
    """The files ``rule all`` asks for: every stage up to ``run_until``."""
    until = STAGE_NAMES.index(config["run_until"])
    out: list[str] = []
    for stage in STAGES[: until + 1]:
        if stage.per == "scene":
            out += [scene_path(n, stage.name) for n in scene_names(config)]
        elif stage.per == "ensemble":
            out += [ensemble_path(e) for e in ensemble_names(config)]
        elif stage.per == "group":
            out += [scaling_path(g) for g in groups(config)]
        elif stage.name == "figures":
            out += figure_paths()
        elif stage.name == "report":
            out += REPORT_PATHS
    return out
