"""``ringshear validate``: is a YAML file a valid scene? The engine's words for the workflow's files.

Contract: ``validate_yaml_file(path) -> str`` loads a scene file with every rule of
:func:`simcore.scene.load_scene` and returns the line that says it is valid; anything else (missing,
not YAML, empty, a workflow config, neither) is a :class:`NotAScene` naming the file, what it is and
what was expected, and for a workflow config the command that checks one. ``classify_yaml`` tells a
scene from a workflow config by its top-level keys. The engine cannot import the workflow, so the
workflow config's top-level keys are named here (``WORKFLOW_CONFIG_KEYS``; a test holds them equal
to the workflow schema's). Printing is the caller's (``simcore.cli``).
"""
from __future__ import annotations

import shlex
from pathlib import Path

#: top-level keys of a workflow config (workflow/schemas/config.schema.yaml)
WORKFLOW_CONFIG_KEYS = ("grid", "scene_defaults", "scene_overrides", "analysis", "threads", "run_until",
                        "accuracy_cost")
#: the command that validates a workflow config (the workflow's ``validate`` target)
CONFIG_VALIDATE_COMMAND = "python -m ringshear_workflow validate {path}"


class NotAScene(ValueError):
    """The file is not a valid scene; the message names the file and what was expected."""


def _expected(scene_keys) -> str:
    return (f"expected a scene (a mapping with the top-level sections {', '.join(scene_keys)}; all optional) "
            f"or a workflow config (top-level keys {', '.join(WORKFLOW_CONFIG_KEYS)}; 'grid' required)")


def classify_yaml(data) -> str:
    """What a parsed YAML file is: 'scene', 'config', 'empty' or 'neither'.

    A mapping with a scene section, or the empty mapping, is a scene (an unknown key among scene
    sections is then the scene's error, naming the key); one with workflow-config keys and no scene
    section is a config.
    """
    from simcore.scene import scene_schema

    if data is None:
        return "empty"
    if not isinstance(data, dict):
        return "neither"
    keys = set(data)
    if not keys or keys & set(scene_schema()["properties"]):
        return "scene"
    return "config" if keys & set(WORKFLOW_CONFIG_KEYS) else "neither"


def validate_yaml_file(path: Path) -> str:
    """The line saying that ``path`` is a valid scene; NotAScene (or SceneError for a scene's own errors)."""
    import yaml

    from simcore.scene import load_scene, scene_schema

    if not path.is_file():
        raise NotAScene(f"{path}: file not found")
    try:
        data = yaml.safe_load(path.read_text())
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        raise NotAScene(f"{path}: not valid YAML: {exc}") from exc
    kind = classify_yaml(data)
    expected = _expected(list(scene_schema()["properties"]))
    if kind == "empty":
        raise NotAScene(f"{path}: empty (no YAML content), not valid; {expected}")
    if kind == "config":
        raise NotAScene(f"{path}: a workflow config (top-level keys {', '.join(data)}), not a scene; "
                        "ringshear validate checks scenes. Validate the config with: "
                        + CONFIG_VALIDATE_COMMAND.format(path=shlex.quote(str(path))))
    if kind == "neither":
        what = f"top-level keys {', '.join(map(str, data))}" if isinstance(data, dict) else \
            f"top level is a {type(data).__name__}"
        raise NotAScene(f"{path}: neither a scene nor a workflow config ({what}); {expected}")
    scene = load_scene(path)  # schema, cross-field rules and the shear run's interval rule
    return f"{path}: valid scene {scene.name!r} (hash {scene.hash}; effects on: {' '.join(scene.effects.names_on())})"
