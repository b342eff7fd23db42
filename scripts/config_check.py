"""Configuration checks: JSON-schema validation with defaults and one-line errors.

Used by the Snakefile at parse time (so a bad value stops the run before any job) and by tests.
"""

from __future__ import annotations

from pathlib import Path

import jsonschema
import yaml


def _fill_defaults(schema: dict, node: dict) -> None:
    for key, sub in schema.get("properties", {}).items():
        if key not in node and "default" in sub:
            d = sub["default"]
            node[key] = dict(d) if isinstance(d, dict) else (list(d) if isinstance(d, list) else d)
        if isinstance(node.get(key), dict) and sub.get("type") == "object":
            _fill_defaults(sub, node[key])
        elif isinstance(node.get(key), list) and sub.get("items", {}).get("type") == "object":
            for item in node[key]:
                if isinstance(item, dict):
                    _fill_defaults(sub["items"], item)


_YAML_TYPES = {
    "integer": lambda v: isinstance(v, int) and not isinstance(v, bool),
    "number": lambda v: isinstance(v, (int, float)) and not isinstance(v, bool),
    "boolean": lambda v: isinstance(v, bool),
    "array": lambda v: isinstance(v, list),
    "object": lambda v: isinstance(v, dict),
    "null": lambda v: v is None,
}


def _parse_strings(schema: dict, node: dict) -> None:
    """Read as YAML the strings where the schema wants a number, boolean, list or mapping.

    Snakemake hands nested ``--config key={a: 4}`` values over as strings ('4'); a string that
    reads as a value of an admissible type becomes that value, any other stays as it is (and
    the schema says what is wrong with it).
    """
    for key, sub in schema.get("properties", {}).items():
        value = node.get(key)
        types = sub.get("type", [])
        types = [types] if isinstance(types, str) else list(types)
        if isinstance(value, str) and any(t != "string" for t in types) and "string" not in types:
            try:
                parsed = yaml.safe_load(value)
            except yaml.YAMLError:
                parsed = value
            if isinstance(parsed, bool) and value.strip().lower() not in ("true", "false"):
                parsed = value  # YAML 1.1's yes/no/on/off are no booleans here
            if isinstance(parsed, str) and "number" in types:  # YAML 1.1 reads 2e-1 as text
                try:
                    parsed = float(value)
                except ValueError:
                    pass
            if any(_YAML_TYPES.get(t, lambda v: False)(parsed) for t in types):
                node[key] = value = parsed
        if isinstance(value, dict) and "object" in types:
            _parse_strings(sub, value)
        elif isinstance(value, list) and isinstance(sub.get("items"), dict):
            item_schema = sub["items"]
            for item in value:
                if isinstance(item, dict):
                    _parse_strings(item_schema, item)


def validate(
    data: dict, schema_path: str | Path, what: str = "config", parse_strings: bool = False
) -> dict:
    """Fill defaults and validate ``data`` in place; raise ValueError naming field and value.

    ``parse_strings``: read as YAML the strings where the schema wants another type (for the
    workflow's configuration, which nested ``--config`` values reach as strings; a file's
    quoted string stays a string elsewhere)."""
    schema = yaml.safe_load(Path(schema_path).read_text())
    if parse_strings:
        _parse_strings(schema, data)
    _fill_defaults(schema, data)
    validator = jsonschema.Draft202012Validator(schema)
    errors = sorted(validator.iter_errors(data), key=lambda e: list(e.absolute_path))
    if errors:
        e = errors[0]
        field = ".".join([what, *map(str, e.absolute_path)])
        if e.validator == "additionalProperties":
            raise ValueError(
                f"{field}: {e.message}; remove or rename it (see {Path(schema_path).name})"
            )
        desc = e.schema.get("description", "")
        hint = f" ({desc})" if desc else ""
        raise ValueError(
            f"{field} = {e.instance!r}: {e.message}{hint}; fix it (see {Path(schema_path).name})"
        )
    return data
