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


def validate(data: dict, schema_path: str | Path, what: str = "config") -> dict:
    """Fill defaults and validate ``data`` in place; raise ValueError naming field and value."""
    schema = yaml.safe_load(Path(schema_path).read_text())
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
