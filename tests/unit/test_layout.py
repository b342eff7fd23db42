"""The layout of scripts/ (README, section Layout): one package per rules file, the steps of a
rule in its file's package, imports between stages only from upstream, no private names used
across modules, no module much past 700 lines."""

import ast
import re
from pathlib import Path

from scripts.common.in_process import steps_in_rules

ROOT = Path(__file__).resolve().parents[2]
SCRIPTS = ROOT / "scripts"
RULES = ROOT / "workflow" / "rules"

#: stages in DAG order; a stage may import from common and from the stages before it
ORDER = [
    "structure",
    "mesh",
    "cfd",
    "aero",
    "stability",
    "flutter",
    "sensitivity",
    "figures",
    "mesh_study",
]
#: rules files with no step script of their own (the SU2 volume mesh runs cfd_adapters code)
NO_STEPS = {"su2"}
MAX_LINES = 800  # "about 700" (issue 9); the largest module, fe_import.py, has 756


def _modules(*folders):
    for folder in folders:
        yield from sorted(p for p in (ROOT / folder).rglob("*.py"))


def _imports(path: Path):
    tree = ast.parse(path.read_text(), filename=str(path))
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and not node.level:
            yield node.module, [a.name for a in node.names]
        elif isinstance(node, ast.Import):
            for a in node.names:
                yield a.name, []


def test_one_package_per_rules_file_and_each_step_in_its_stage():
    stages = {p.stem for p in RULES.glob("*.smk")} - {"common"}
    packages = {p.name for p in SCRIPTS.iterdir() if (p / "__init__.py").is_file()}
    assert packages == (stages - NO_STEPS) | {"common"}
    assert set(ORDER) == stages - NO_STEPS
    assert [p.name for p in SCRIPTS.glob("*.py")] == ["__init__.py"]
    for smk in RULES.glob("*.smk"):
        if smk.stem == "common":
            continue
        text = smk.read_text()
        scripts = re.findall(r'^\s+"\.\./\.\./(scripts/[^"]+)"', text, re.M)
        # a step run in Snakemake's process (scripts/common/in_process.py) is named as a module
        scripts += [f"{m.replace('.', '/')}.py" for m in steps_in_rules(text)]
        assert (smk.stem in NO_STEPS) == (not scripts), smk.name
        for s in scripts:
            assert s.startswith(f"scripts/{smk.stem}/"), f"{smk.name} runs {s}"
            assert (ROOT / s).is_file(), s


def test_stages_import_only_from_common_and_upstream():
    rank = {s: i for i, s in enumerate(ORDER)}
    bad = []
    for path in _modules("scripts"):
        own = path.parent.name
        for module, _ in _imports(path):
            parts = module.split(".")
            if parts[0] != "scripts" or len(parts) < 2 or parts[1] in (own, "__version__"):
                continue
            other = parts[1]
            if own == "common" or (other != "common" and rank[other] > rank[own]):
                bad.append(f"{path.relative_to(ROOT)} imports {module}")
    assert not bad, bad


def test_no_private_names_across_modules():
    bad = []
    for path in _modules("scripts", "cfd_adapters", "benchmarks", "examples", "workflow"):
        for module, names in _imports(path):
            if module.split(".")[0] not in ("scripts", "cfd_adapters"):
                continue
            private = [n for n in names if n.startswith("_") and not n.startswith("__")]
            if private:
                bad.append(f"{path.relative_to(ROOT)}: {private} from {module}")
    assert not bad, bad


def test_no_module_much_past_700_lines():
    sizes = {
        str(p.relative_to(ROOT)): len(p.read_text().splitlines())
        for p in _modules("scripts", "cfd_adapters")
    }
    assert {p: n for p, n in sizes.items() if n > MAX_LINES} == {}


def test_no_import_circle():
    """The project's modules import each other without a circle (module-level imports and
    those inside functions alike: a deferred import still ties the two modules together)."""
    names = {}
    for path in _modules("scripts", "cfd_adapters"):
        rel = path.relative_to(ROOT).with_suffix("")
        names[".".join(rel.parts[:-1] if rel.name == "__init__" else rel.parts)] = path
    graph = {
        mod: {
            m
            for module, imported in _imports(path)
            for m in (module, *(f"{module}.{n}" for n in imported))
            if m in names and m != mod and not mod.startswith(f"{m}.")
        }
        for mod, path in names.items()
    }
    state: dict[str, int] = {}

    def visit(mod, stack):
        state[mod] = 1
        for dep in graph[mod]:
            if state.get(dep) == 1:
                raise AssertionError(" -> ".join([*stack, mod, dep]))
            if dep not in state:
                visit(dep, [*stack, mod])
        state[mod] = 2

    for mod in sorted(graph):
        if mod not in state:
            visit(mod, [])
