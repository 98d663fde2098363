"""The analysis settings: their closed schema and the one home of their defaults.

Contract: ``analysis_schema()`` is the closed JSON schema of the analysis settings
(``analysis/settings.schema.yaml``; the ``analysis:`` section of a workflow config takes it from there),
read once per process and read-only for every caller. ``defaults(*section)`` gives the defaults of a
section (``defaults()``: the coarse-graining keys and the sub-sections; ``defaults("bands")``,
``defaults("scaling")``, ``defaults("convergence")``). ``FIELD_SETTING_KEYS`` are the top-level keys that are
fields of :class:`analysis.fields.FieldSettings` (same names), ``FIELD_SECTION_KEYS`` the keys of sub-sections
that are (``convergence.sub_windows`` -> ``sub_windows``); their defaults and ranges are these.
``field_setting_values(analysis)`` gives the FieldSettings keyword arguments of a config's ``analysis:``
section, both kinds, in sorted order (what the fields job receives). ``check(values, what)``
validates settings against the schema and raises ``ValueError`` naming the key, the value and the
allowed range. ``compare_schema()`` / ``compare_defaults()`` do the same for the accuracy-cost study's
comparison settings (``analysis/study/compare.schema.yaml``). Both are read by the workflow at parse time,
so this module imports nothing heavy.
"""
from __future__ import annotations

import functools
from importlib import resources

import yaml

from simcore.closed_schema import fill_defaults, schema_errors

#: the keys of the analysis section that are fields of analysis.fields.FieldSettings (the same names)
FIELD_SETTING_KEYS = ("t_start", "t_end", "dr", "dz", "method", "kernel_width", "stress_integration",
                      "line_points", "weighting")
#: keys of sub-sections of the analysis section that are fields of FieldSettings: field name -> (section, key)
FIELD_SECTION_KEYS = {"sub_windows": ("convergence", "sub_windows")}


@functools.lru_cache(maxsize=1)
def analysis_schema() -> dict:
    """The closed JSON schema of the analysis settings (a dict), read once per process."""
    return yaml.safe_load(resources.files("analysis").joinpath("settings.schema.yaml").read_text())


@functools.lru_cache(maxsize=1)
def compare_schema() -> dict:
    """The closed schema of the accuracy-cost study's comparison settings (``analysis/study/compare.schema.yaml``;
    the config's ``accuracy_cost.compare``), read once per process."""
    return yaml.safe_load(resources.files("analysis.study").joinpath("compare.schema.yaml").read_text())


def compare_defaults() -> dict:
    """The study's comparison settings by default (``analysis.study.compare.DEFAULTS``)."""
    return fill_defaults(compare_schema(), {})


def _node(section: tuple[str, ...]) -> dict:
    node = analysis_schema()
    for key in section:
        node = node["properties"][key]
    return node


def defaults(*section: str) -> dict:
    """The schema's defaults of ``section`` (``()``: the top level of the analysis settings)."""
    return fill_defaults(_node(section), {})


def field_setting_values(analysis: dict) -> dict:
    """Keyword arguments of :class:`analysis.fields.FieldSettings` from a config's ``analysis:`` section (m, s):
    the ``FIELD_SETTING_KEYS`` and the ``FIELD_SECTION_KEYS``, sorted by name; a sub-section the config lacks
    takes its schema defaults (a top-level key it lacks is a KeyError: the validated config has them all)."""
    values = {key: analysis[key] for key in FIELD_SETTING_KEYS}
    for name, (section, key) in FIELD_SECTION_KEYS.items():
        values[name] = {**defaults(section), **analysis.get(section, {})}[key]
    return dict(sorted(values.items()))


def check(values: dict, what: str, *section: str) -> None:
    """Validate ``values`` (config keys, a part of ``section``) against the schema; ValueError naming each key."""
    node = _node(section)
    known = {k: v for k, v in values.items() if k in node["properties"]}
    errors = schema_errors({**node, "required": []}, known, what)
    if errors:
        raise ValueError("\n".join(errors))
