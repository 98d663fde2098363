"""A scene as plain data (the dict ``simcore.scene.load_scene`` reads): merged, without null leaves, ONE string.

Contract: ``deep_merge(base, update)`` is a partial scene (or config) with another merged over it,
``drop_none`` a tree without its null leaves, ``canonical_json`` the one spelling of such a tree as a
string (sorted keys, no spaces: what a job's params compare), and :data:`PREPARE_SECTIONS` the scene
sections a packing depends on. The workflow (ringshear_workflow.scenes) and the accuracy study
(analysis.study.layout) build their scenes with these; standard library only.
"""
from __future__ import annotations

import copy
import json
from typing import Any

#: scene sections that the packing depends on (the shear section does not)
PREPARE_SECTIONS = ("name", "geometry", "material", "effects", "filling", "preparation", "numerics")


def canonical_json(data: Any) -> str:
    return json.dumps(data, sort_keys=True, separators=(",", ":"))


def deep_merge(base: dict, update: dict) -> dict:
    """A copy of ``base`` with ``update`` merged in, nested mappings merged, everything else replaced."""
    out = copy.deepcopy(base)
    for key, value in update.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = deep_merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def drop_none(tree):
    """``tree`` without null leaves (filling.n_mobile = None means "not given"; load_scene refuses it)."""
    if isinstance(tree, dict):
        return {k: drop_none(v) for k, v in tree.items() if v is not None}
    return tree
