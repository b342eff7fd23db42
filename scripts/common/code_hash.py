"""The code a workflow step runs, found from its imports, and a hash of it.

Snakemake's ``code`` trigger sees only a rule's own script; a step that imports a library
module must rerun when that module changes. :func:`import_closure` follows the ``import`` and
``from ... import`` statements of the project's own packages (``scripts``, ``cfd_adapters``),
recursively, from the step scripts of a stage, so the list cannot drift from the code; modules
imported by name at run time (a CFD adapter from the registry) are given as roots.
"""

from __future__ import annotations

import ast
import functools
import hashlib
import re
from collections.abc import Iterable
from pathlib import Path

PACKAGES = ("scripts", "cfd_adapters")


@functools.cache
def _module_file(base: Path, name: str) -> Path | None:
    parts = name.split(".")
    for cand in (base.joinpath(*parts).with_suffix(".py"), base.joinpath(*parts, "__init__.py")):
        if cand.is_file():
            return cand
    return None


# the start of an import statement at the start of a line (also one nested in a function body)
_IMPORT_LINE = re.compile(r"^[ \t]*(?:import[ \t]+[\w.]|from[ \t]+[\w.]+[ \t]+import\b)", re.M)


def _import_statements(text: str) -> list[ast.stmt]:
    """The import statements of a module's source, parsed one by one: each line that starts
    one, with its parenthesised or backslash-continued tail. The whole module is not parsed (a
    few milliseconds a file, and the workflow hashes every stage's closure at each start-up).
    A docstring line that reads as an import counts as one: a file too many, never one less."""
    found: list[ast.stmt] = []
    for m in _IMPORT_LINE.finditer(text):
        start = m.start()
        end = text.find("\n", start)
        end = len(text) if end < 0 else end
        line = text[start:end]
        if "(" in line.split("#", 1)[0]:
            while ")" not in line.split("#", 1)[0] and end < len(text):  # the closing line
                nxt = text.find("\n", end + 1)
                end, line = (len(text) if nxt < 0 else nxt), text[end + 1 : nxt]
        else:
            while line.rstrip().endswith("\\") and end < len(text):
                nxt = text.find("\n", end + 1)
                end = len(text) if nxt < 0 else nxt
                line = text[start:end]
        try:
            tree = ast.parse(text[start:end].strip())
        except SyntaxError:
            continue  # prose in a docstring, not code
        found.extend(n for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom)))
    return found


def _names_of(statements: Iterable[ast.stmt], package: list[str]) -> frozenset[str]:
    names: set[str] = set()
    for node in statements:
        if isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                stem = package[: len(package) - node.level + 1]
                module = ".".join([*stem, node.module] if node.module else stem)
            else:
                module = node.module or ""
            names.add(module)
            names.update(f"{module}.{a.name}" for a in node.names)
    return frozenset(names)


@functools.cache
def _imported_names(path: Path, base: Path) -> frozenset[str]:
    """Dotted names imported by ``path`` (absolute, or relative resolved against its package);
    read once per process, as the stages' closures share most of their files."""
    package = list(path.relative_to(base).with_suffix("").parts[:-1])
    return _names_of(_import_statements(path.read_text()), package)


def imported_names_by_ast(path: Path, base: Path) -> frozenset[str]:
    """The same names from the whole module's syntax tree (slower): the check of
    :func:`_import_statements` (tests/unit/test_code_hash.py)."""
    tree = ast.parse(Path(path).read_text(), filename=str(path))
    package = list(Path(path).relative_to(base).with_suffix("").parts[:-1])
    imports = (n for n in ast.walk(tree) if isinstance(n, (ast.Import, ast.ImportFrom)))
    return _names_of(imports, package)


def import_closure(roots: Iterable[str | Path], base: str | Path) -> list[Path]:
    """Every project file the ``roots`` (paths relative to ``base``) run: the roots, the
    modules of ``PACKAGES`` they import, recursively, and those modules' package ``__init__``."""
    base = Path(base)
    stack = [base / r for r in roots]
    seen: set[Path] = set()
    while stack:
        f = stack.pop()
        if f in seen:
            continue
        seen.add(f)
        for name in _imported_names(f, base):
            parts = name.split(".")
            if parts[0] not in PACKAGES:
                continue
            for i in range(1, len(parts) + 1):  # the package __init__s run too
                mod = _module_file(base, ".".join(parts[:i]))
                if mod is not None and mod not in seen:
                    stack.append(mod)
    return sorted(seen)


def code_hash(roots: Iterable[str | Path], base: str | Path) -> str:
    """Hash of the contents (and relative names) of the import closure of ``roots``."""
    base = Path(base)
    h = hashlib.sha256()
    for f in import_closure(roots, base):
        h.update(str(f.relative_to(base)).encode())
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


def file_hash(path: str | Path) -> str:
    """sha256 of one file's content: code outside the project that a stage runs (a user's
    adapter or time law), which :func:`code_hash` cannot follow."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()
