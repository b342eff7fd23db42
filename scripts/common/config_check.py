"""Configuration checks: JSON-schema validation with defaults and one-line errors.

Used by the Snakefile at parse time (so a bad value stops the run before any job) and by tests.
"""

from __future__ import annotations

import copy
import functools
import hashlib
import json
import re
from pathlib import Path

import yaml

from scripts.common.memo import read_memo, write_memo

# libyaml's loader where PyYAML has it (ten times faster on the schemas, read at every parse)
_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


@functools.lru_cache(maxsize=8)
def _schema_of(path: str, mtime_ns: int, size: int) -> dict:
    """A schema file read once per process (and again when it changes on disk)."""
    return yaml.load(Path(path).read_text(), Loader=_LOADER)


def load_schema(schema_path: str | Path) -> dict:
    """The schema at ``schema_path``: a copy of the one read once per process."""
    st = Path(schema_path).stat()
    return copy.deepcopy(_schema_of(str(schema_path), st.st_mtime_ns, st.st_size))


def fill_defaults(schema: dict, node: dict) -> None:
    for key, sub in schema.get("properties", {}).items():
        if key not in node and "default" in sub:
            d = sub["default"]
            node[key] = dict(d) if isinstance(d, dict) else (list(d) if isinstance(d, list) else d)
        if isinstance(node.get(key), dict) and sub.get("type") == "object":
            fill_defaults(sub, node[key])
        elif isinstance(node.get(key), list) and sub.get("items", {}).get("type") == "object":
            for item in node[key]:
                if isinstance(item, dict):
                    fill_defaults(sub["items"], item)


_YAML_TYPES = {
    "integer": lambda v: isinstance(v, int) and not isinstance(v, bool),
    "number": lambda v: isinstance(v, (int, float)) and not isinstance(v, bool),
    "boolean": lambda v: isinstance(v, bool),
    "array": lambda v: isinstance(v, list),
    "object": lambda v: isinstance(v, dict),
    "null": lambda v: v is None,
}


def _read_text(text: str):
    """A string read as YAML, as a user means it: only true/false are booleans (not YAML 1.1's
    yes/no/on/off), a number YAML 1.1 reads as text (2e-1) is a number; ``text`` itself where it
    reads as nothing else."""
    try:
        parsed = yaml.safe_load(text)
    except yaml.YAMLError:
        return text
    if isinstance(parsed, bool) and text.strip().lower() not in ("true", "false"):
        return text
    if isinstance(parsed, str) and text.strip().lower() not in ("nan", "inf", "-inf"):
        try:
            return float(text)
        except ValueError:
            return text
    return parsed


def _string_fits(value: str, sub: dict) -> bool:
    """Whether a string is a value ``sub`` admits as a string (its enum and pattern)."""
    if "enum" in sub and value not in sub["enum"]:
        return False
    return "pattern" not in sub or re.search(sub["pattern"], value) is not None


def _parsed(value, sub: dict):
    """``value`` read as YAML when it is a string where ``sub`` wants another type and reads as
    a value of an admissible type, else as is (the schema then says what is wrong with it)."""
    types = sub.get("type", [])
    types = [types] if isinstance(types, str) else list(types)
    if not isinstance(value, str) or not types or ("string" in types and _string_fits(value, sub)):
        return value
    parsed = _read_text(value)
    return parsed if any(_YAML_TYPES.get(t, lambda v: False)(parsed) for t in types) else value


def _parse_free(node):
    """Free-form mappings (adapter options, a time law's parameters): every string read as a
    YAML scalar, list or mapping, as Snakemake reads a top-level ``--config`` value."""
    if isinstance(node, dict):
        for key, value in node.items():
            node[key] = _parse_free(value)
        return node
    if isinstance(node, list):
        return [_parse_free(v) for v in node]
    if not isinstance(node, str):
        return node
    parsed = _read_text(node)
    return _parse_free(parsed) if isinstance(parsed, (dict, list)) else parsed


def _free_form(sub: dict) -> bool:
    types = sub.get("type", [])
    return "object" in ([types] if isinstance(types, str) else types) and not sub.get("properties")


def _parse_strings(schema: dict, node: dict) -> None:
    """Read as YAML the strings where the schema wants a number, boolean, list or mapping.

    Snakemake hands nested ``--config key={a: 4}`` values over as strings ('4', and list
    items too); a string that reads as a value of an admissible type becomes that value, any
    other stays as it is (and the schema says what is wrong with it).
    """
    for key, sub in schema.get("properties", {}).items():
        if key not in node:
            continue
        node[key] = value = _parsed(node[key], sub)
        types = sub.get("type", [])
        types = [types] if isinstance(types, str) else list(types)
        if isinstance(value, dict) and _free_form(sub):
            extra = sub.get("additionalProperties")
            if isinstance(extra, dict) and _free_form(extra):
                for v in value.values():  # e.g. cfd.options: a free mapping per adapter
                    _parse_free(v)
            elif extra is not False:
                _parse_free(value)
        elif isinstance(value, dict) and "object" in types:
            _parse_strings(sub, value)
        elif isinstance(value, list) and isinstance(sub.get("items"), dict):
            item_schema = sub["items"]
            for i, item in enumerate(value):
                value[i] = item = _parsed(item, item_schema)
                if isinstance(item, dict):
                    _parse_strings(item_schema, item)


def _plain(node) -> bool:
    """Whether ``node`` is made of what YAML and JSON read (mappings with text keys, lists,
    text, numbers, booleans, null) only: what JSON writes back as the same value."""
    if isinstance(node, dict):
        return all(isinstance(k, str) and _plain(v) for k, v in node.items())
    if isinstance(node, list):
        return all(_plain(v) for v in node)
    return node is None or isinstance(node, (str, int, float, bool))


@functools.lru_cache(maxsize=8)
def _schema_digest(path: str, mtime_ns: int, size: int) -> bytes:
    """sha256 of a schema file's bytes, read once per process (as ``_schema_of``)."""
    return hashlib.sha256(Path(path).read_bytes()).digest()


def _memo_key(schema_path: str | Path, data: dict) -> str | None:
    """A digest of the schema file's bytes and of ``data`` (canonical JSON), or None where
    JSON could not tell ``data`` from another value (a tuple, a date, a key not text)."""
    if not _plain(data):
        return None
    try:
        text = json.dumps(data, sort_keys=True, allow_nan=True)
    except (TypeError, ValueError):
        return None
    st = Path(schema_path).stat()
    h = hashlib.sha256(_schema_digest(str(schema_path), st.st_mtime_ns, st.st_size))
    h.update(text.encode())
    return h.hexdigest()[:32]


def validate(
    data: dict,
    schema_path: str | Path,
    what: str = "config",
    parse_strings: bool = False,
    memo_dir: str | Path | None = None,
) -> dict:
    """Fill defaults and validate ``data`` in place; raise ValueError naming field and value.

    ``parse_strings``: read as YAML the strings where the schema wants another type (for the
    workflow's configuration, which nested ``--config`` values reach as strings; a file's
    quoted string stays a string elsewhere).

    ``memo_dir``: where a passed validation is remembered (an empty file named by the digest of
    the schema file and of the data with its defaults filled; scripts/common/memo.py, which
    removes what went unused for a month): the same data against the same schema is then not
    validated again. jsonschema (about 50 ms to import) is imported only when a validation
    runs; the workflow calls this at every start (a no-op rerun, a dry run, each SLURM job),
    once for the config, the vehicle and each row of the campaign table. A failed validation
    is never remembered: its error shows every time."""
    schema = load_schema(schema_path)
    if parse_strings:
        _parse_strings(schema, data)
    fill_defaults(schema, data)
    key = _memo_key(schema_path, data) if memo_dir is not None else None
    memo = Path(memo_dir) / f"valid-{key}" if key else None
    if memo is not None and read_memo(memo) is not None:
        return data
    import jsonschema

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
    if memo is not None:
        write_memo(memo)  # a read-only working directory: validate again next time
    return data


def mesh_study_plan(
    study: dict | None,
    mesh: dict,
    mode_ids: list[str],
    case_points: dict[str, str],
    reference_case: str,
    adapter: str = "surrogate",
    adapter_options: dict | None = None,
) -> dict | None:
    """The mesh study of ``config.mesh_study`` (validated by the schema) resolved against the
    campaign: the CFD point, the entries, their driving modes in the order first drawn, and
    every mesh's ``mesh:`` values (the campaign's with the mesh's overrides) and, for su2, its
    volume-mesh overrides. None when there is no study.

    Raises
    ------
    ValueError
        One line naming the field, the value and the fix.
    """
    if study is None:
        return None
    case = study.get("case") or reference_case
    if case not in case_points:
        raise ValueError(
            f"config.mesh_study.case = {case!r}: not a case of the campaign; use one of "
            f"{list(case_points)}"
        )
    entries = [[str(n), str(m)] for n, m in study["entries"]]
    for i, entry in enumerate(entries):
        unknown = [mid for mid in entry if mid not in mode_ids]
        if unknown:
            raise ValueError(
                f"config.mesh_study.entries[{i}] = {entry!r}: {unknown[0]!r} is not a selected "
                f"mode; use ids of {list(mode_ids)}"
            )
    if len({tuple(e) for e in entries}) != len(entries):
        raise ValueError(
            f"config.mesh_study.entries = {entries!r}: an entry is given twice; give each once"
        )
    names = [m["name"] for m in study["meshes"]]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise ValueError(
            f"config.mesh_study.meshes: names {twice} given twice; give every mesh its own name"
        )
    if adapter == "su2" and (adapter_options or {}).get("mesh_file"):
        raise ValueError(
            f"config.mesh_study with cfd.options.su2.mesh_file = "
            f"{adapter_options['mesh_file']!r}: a user's volume mesh is one mesh; remove "
            "mesh_file (the workflow then meshes each study mesh) or the mesh study"
        )
    meshes = {}
    for m in study["meshes"]:
        if m.get("volume_mesh") and adapter != "su2":
            raise ValueError(
                f"config.mesh_study.meshes[{m['name']}].volume_mesh = {m['volume_mesh']!r}: "
                f"only the su2 adapter meshes a volume (adapter {adapter!r}); remove it"
            )
        meshes[m["name"]] = {
            "mesh": {**mesh, **(m.get("mesh") or {})},
            "volume_mesh": dict(m.get("volume_mesh") or {}),
        }
    driving = list(dict.fromkeys(m for _, m in entries))
    return {
        "case": case,
        "point": case_points[case],
        "entries": entries,
        "driving_modes": driving,
        "meshes": meshes,
    }
