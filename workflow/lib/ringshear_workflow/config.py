"""Validation of the workflow config: closed schema, grid blocks, partial scenes, cross-key rules.

Contract: ``validate_config(config, schema)`` checks the workflow config
against the closed ``workflow/schemas/config.schema.yaml``, each grid block
against its ``$defs/grid_block``, the partial scenes against simcore's scene
schema, the reserved keys and override names, every assembled scene with
``simcore.scene.load_scene`` (which carries the engine's own cross-field rules,
such as intervals that are whole multiples of dt), and the averaging window;
it fills the defaults and returns the copy, or raises :class:`ConfigError`
naming every broken key, its value and the allowed range.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from .errors import STRING_NUMBER_HINT, ConfigError
from .grid import ensembles, grid, grid_blocks
from .scenes import RESERVED_OWNERS, RESERVED_SCENE_KEYS, full_scene

#: the workflow config's schema, beside this package (workflow/schemas/)
CONFIG_SCHEMA = Path(__file__).resolve().parents[2] / "schemas" / "config.schema.yaml"


def _schema_errors(schema: dict, data: Any, what: str, prefix: tuple = ()) -> list[str]:
    from simcore.closed_schema import SchemaError, schema_errors

    try:
        return schema_errors(schema, data, what, prefix, string_number_hint=STRING_NUMBER_HINT)
    except SchemaError as exc:  # the schema itself is broken
        raise ConfigError(str(exc)) from exc


def _schema_parts() -> dict:
    """The config schema's sections that live with the code that reads them: ``$ref`` placeholder -> schema."""
    from analysis.settings import analysis_schema, compare_schema

    return {"analysis/settings.schema.yaml": analysis_schema, "analysis/study/compare.schema.yaml": compare_schema}


def _spliced(node, parts: dict):
    if isinstance(node, dict):
        if set(node) == {"$ref"} and node["$ref"] in parts:
            return parts[node["$ref"]]()
        return {key: _spliced(value, parts) for key, value in node.items()}
    return node


def load_schema(path: str | Path = CONFIG_SCHEMA) -> dict:
    """The workflow config's closed schema, with the sections that live with their code put in
    (``{$ref: analysis/settings.schema.yaml}``: the analysis settings; the study's comparison settings)."""
    return _spliced(yaml.safe_load(Path(path).read_text()), _schema_parts())


def _grid_errors(schema: dict, config: dict) -> list[str]:
    block_schema = schema["$defs"]["grid_block"]
    g = config["grid"]
    if isinstance(g, list):
        return [e for i, b in enumerate(g) for e in _schema_errors(block_schema, b, "config", ("grid", i))]
    return _schema_errors(block_schema, g, "config", ("grid",))


def _reserved_errors(where: str, partial: dict) -> list[str]:
    errors = []
    for key in RESERVED_SCENE_KEYS:
        node = partial
        for part in key:
            node = node.get(part, None) if isinstance(node, dict) else None
        if node is not None:
            owner = RESERVED_OWNERS.get(key[0], "grid:")
            errors.append(f"config {where}: {'.'.join(key)} = {node!r}: allowed: not set here, it is set by {owner}")
    return errors


#: keys a config may no longer set: path -> why, and what to do instead
REMOVED_KEYS = {
    ("accuracy_cost", "compare", "gamma_dot_fraction"): (
        "removed: it was never read; the study's band is the paper's, the cells with gamma_dot above "
        "0.02 s-1 x f_o/0.01 s-1 (analysis.paper.band_threshold). Delete the key"),
}


def _removed_key_errors(config: dict) -> list[str]:
    errors = []
    for path, why in REMOVED_KEYS.items():
        node = config
        for key in path[:-1]:
            node = node.get(key) if isinstance(node, dict) else None
        if isinstance(node, dict) and path[-1] in node:
            errors.append(f"config: {'.'.join(path)} = {node[path[-1]]!r}: {why}")
    return errors


def validate_config(config: dict, schema: dict | str | Path = CONFIG_SCHEMA, check_scenes: bool = True) -> dict:
    """Validate the workflow config and return a copy with defaults filled in.

    Checks, in order: the closed config schema and each grid block;
    scene_defaults and each scene_override against simcore's scene schema
    (partial scenes); reserved keys in them; override names on the grid (an
    ensemble or a scene); every assembled scene with ``simcore.scene.load_scene``
    (cross-field rules, time step, intervals); the averaging window inside every
    scene's shearing time. All problems of a step are reported together, each
    naming its key.
    """
    if isinstance(schema, (str, Path)):
        schema = load_schema(schema)
    if not isinstance(config, dict):
        raise ConfigError(f"config: top level must be a mapping, got {type(config).__name__}")
    errors = _removed_key_errors(config) or _schema_errors(schema, config, "config")
    if not errors:
        errors = _grid_errors(schema, config)
    if errors:
        raise ConfigError("\n".join(errors))
    from simcore.closed_schema import fill_defaults

    cfg = fill_defaults(schema, config)
    names = list(grid(cfg))
    if not check_scenes:
        return cfg

    from simcore.scene import SceneError, scene_schema

    sschema = scene_schema()
    partials = [("scene_defaults", cfg["scene_defaults"])]
    partials += [(f"scene_overrides.{n}", p) for n, p in cfg["scene_overrides"].items()]
    for where, partial in partials:
        errors += _schema_errors(sschema, partial, f"config {where}")
        errors += _reserved_errors(where, partial)
    known = set(names) | set(ensembles(cfg))
    for n in cfg["scene_overrides"]:
        if n not in known:
            errors.append(f"config scene_overrides: {n!r}: not an ensemble or scene of the grid; allowed: "
                          f"{', '.join(ensembles(cfg))} (all seeds) or {', '.join(names)} (one seed)")
    if errors:
        raise ConfigError("\n".join(errors))

    a = cfg["analysis"]
    if not a["t_start"] < a["t_end"]:
        errors.append(f"config analysis: t_start = {a['t_start']} s, t_end = {a['t_end']} s: "
                      "allowed: t_start < t_end")
    for n in names:
        try:
            scene = full_scene(cfg, n)
        except SceneError as exc:
            errors.append(f"config scene {n} (scene_defaults + grid + scene_overrides): {exc}")
            continue
        if a["t_end"] > scene.shear.duration + 1e-12:
            errors.append(f"config analysis.t_end = {a['t_end']} s: allowed: <= shear.duration = "
                          f"{scene.shear.duration} s of scene {n}")
    if errors:
        raise ConfigError("\n".join(errors))
    return cfg


def describe_grid(config: dict) -> str:
    """One line: how many scenes, ensembles and seeds a validated config runs."""
    ens = ensembles(config)
    seeds = sorted({s for b in grid_blocks(config) for s in b.get("seeds", [1])})
    return (f"{len(grid(config))} scenes in {len(ens)} ensembles (H, mu), seeds {seeds}, "
            f"{max(len(v) for v in ens.values())} at most per ensemble")
