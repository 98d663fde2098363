"""A closed JSON schema: validation whose every error names the key, the value and the allowed range.

Contract: ``schema_errors(schema, data, what)`` returns one line per violation ("what: key = value:
message; allowed: number, >= 0, <= 100"), sorted by key; ``validate_against`` raises
:class:`SchemaError` (or a subclass the caller names) with all of them; ``fill_defaults`` returns a
copy of the data with every default of the schema filled in; ``range_text`` words a schema node's
allowed values. Validators are built once per schema object (``validator``), so callers that keep
their schema (the scene schema, the workflow config's) pay for it once per process. Used by the
scene (:mod:`simcore.scene`) and by the workflow's config. Schemas are read-only for everyone.
"""
from __future__ import annotations

import copy
from typing import Any

import jsonschema

#: appended to an error whose value is a string that reads as a number
STRING_NUMBER_HINT = " (a string: YAML reads 1e-3 as a string; write 1.0e-3)"


class SchemaError(ValueError):
    """Data that a closed schema refuses; the message names the key, the value and the allowed range."""


_VALIDATORS: dict[int, tuple[dict, jsonschema.Draft202012Validator]] = {}


def validator(schema: dict) -> jsonschema.Draft202012Validator:
    """The Draft 2020-12 validator of ``schema``, built once per schema object."""
    entry = _VALIDATORS.get(id(schema))
    if entry is None or entry[0] is not schema:
        if len(_VALIDATORS) > 64:  # schemas made on the fly (tests): keep the cache small
            _VALIDATORS.clear()
        entry = _VALIDATORS[id(schema)] = (schema, jsonschema.Draft202012Validator(schema))
    return entry[1]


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


def _looks_numeric(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def schema_errors(schema: dict, data: Any, what: str, prefix: tuple = (),
                  string_number_hint: str = STRING_NUMBER_HINT) -> list[str]:
    """One line per violation of ``schema`` by ``data``, each naming key (after ``prefix``), value and range."""
    try:
        found = sorted(validator(schema).iter_errors(data), key=lambda e: [str(p) for p in e.absolute_path])
    except TypeError as exc:  # a bound of the schema itself is not a number
        raise SchemaError(
            f"{what}: the schema has a non-numeric bound ({exc}); PyYAML reads 1.0e5 as a string, "
            "write 1.0e+5 in the schema") from exc
    lines = []
    for err in found:
        key = ".".join(str(p) for p in (*prefix, *err.absolute_path)) or "(top level)"
        value = err.instance
        hint = string_number_hint if isinstance(value, str) and _looks_numeric(value) else ""
        lines.append(f"{what}: {key} = {value!r}: {err.message}; allowed: {range_text(err.schema)}{hint}")
    return lines


def validate_against(schema: dict, data: Any, what: str, error: type[SchemaError] = SchemaError) -> None:
    """Validate ``data`` against ``schema``; raise ``error`` listing every violation (``schema_errors``)."""
    lines = schema_errors(schema, data, what)
    if lines:
        raise error("\n".join(lines))


def fill_defaults(schema: dict, data: dict) -> dict:
    """Return a copy of ``data`` with every schema default filled in, recursively."""
    out = copy.deepcopy(data) if data is not None else {}
    for key, sub in schema.get("properties", {}).items():
        if key not in out and "default" in sub:
            out[key] = copy.deepcopy(sub["default"])
        if sub.get("type") == "object" and isinstance(out.get(key), dict):
            out[key] = fill_defaults(sub, out[key])
    return out
