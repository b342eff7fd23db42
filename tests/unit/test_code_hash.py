"""The code a stage runs, from the imports of its step scripts."""

import functools
from pathlib import Path

from scripts.common.code_hash import code_hash, import_closure

ROOT = Path(__file__).resolve().parents[2]


def _names(roots):
    return {str(p.relative_to(ROOT)) for p in import_closure(roots, ROOT)}


def test_closure_follows_imports_through_libraries():
    cfd = _names(["scripts/cfd/cfd_unsteady.py", "cfd_adapters/su2.py"])
    # su2.py imports the worker, which imports su2_io; none of them is named by a rule
    for f in (
        "cfd_adapters/su2_worker.py",
        "cfd_adapters/su2_io.py",
        "cfd_adapters/contract.py",
        "scripts/cfd/motion.py",
        "scripts/common/artefacts.py",
        "scripts/common/h5io.py",
        "scripts/common/logs.py",
        "scripts/__init__.py",
        "cfd_adapters/__init__.py",
    ):
        assert f in cfd, f
    assert "scripts/stability/flutter.py" not in cfd
    stab = _names(["scripts/stability/stability.py"])
    assert {
        "scripts/stability/case_system.py",
        "scripts/stability/flutter.py",
        "scripts/stability/pk.py",
    } <= stab
    assert "cfd_adapters/su2_worker.py" not in stab


def test_hash_changes_with_an_imported_module(tmp_path):
    (tmp_path / "scripts").mkdir()
    (tmp_path / "scripts" / "__init__.py").write_text("")
    (tmp_path / "scripts" / "step.py").write_text("from scripts import lib\nfrom .other import x\n")
    (tmp_path / "scripts" / "lib.py").write_text("A = 1\n")
    (tmp_path / "scripts" / "other.py").write_text("x = 1\n")
    h0 = code_hash(["scripts/step.py"], tmp_path)
    (tmp_path / "scripts" / "lib.py").write_text("A = 2\n")
    h1 = code_hash(["scripts/step.py"], tmp_path)
    (tmp_path / "scripts" / "other.py").write_text("x = 2\n")
    h2 = code_hash(["scripts/step.py"], tmp_path)
    assert len({h0, h1, h2}) == 3


def test_structure_stage_covers_every_module_it_runs():
    """The structural stage's steps reach the stick model, thrust softening, the FE-mode data
    model, the classification, the selection, the config checks and both FE formats through
    their imports: an edit to any of them changes the stage's code hash."""
    st = _names(["scripts/structure/fe_modes.py", "scripts/structure/select_modes.py"])
    for f in (
        "scripts/structure/structure.py",
        "scripts/structure/beam_model.py",
        "scripts/structure/thrust.py",
        "scripts/structure/modal_data.py",
        "scripts/structure/mode_classification.py",
        "scripts/structure/mode_selection.py",
        "scripts/structure/structure_config.py",
        "scripts/structure/fe_import.py",
        "scripts/structure/nastran_files.py",
        "scripts/structure/neutral_file.py",
    ):
        assert f in st, f
    # the mesh stage reads modes.h5 through the data model
    assert "scripts/structure/modal_data.py" in _names(["scripts/mesh/modes_on_surface.py"])


def test_the_line_scan_finds_every_import_the_syntax_tree_has(monkeypatch):
    """The fast scan of import lines gives every name the whole module's syntax tree gives (a
    docstring line that reads as an import may add one, never remove one), and the same closure
    of every step script of the workflow."""
    from scripts.common import code_hash as ch

    files = sorted(ROOT.glob("scripts/*.py")) + sorted(ROOT.glob("cfd_adapters/*.py"))
    for f in files:
        assert ch.imported_names_by_ast(f, ROOT) <= ch._imported_names(f, ROOT), f
    steps = [str(p.relative_to(ROOT)) for p in files]
    fast = {s: import_closure([s], ROOT) for s in steps}
    monkeypatch.setattr(ch, "_imported_names", functools.cache(ch.imported_names_by_ast))
    assert {s: import_closure([s], ROOT) for s in steps} == fast


def test_the_line_scan_reads_every_form_of_import(tmp_path):
    from scripts.common.code_hash import _imported_names

    (tmp_path / "scripts").mkdir()
    f = tmp_path / "scripts" / "step.py"
    f.write_text(
        '"""A docstring: from the nose to the base, import is a word here."""\n'
        "import numpy as np, scripts.a\n"
        "from scripts.b import (\n    x,  # comment (with parentheses)\n    y,\n)\n"
        "from scripts.c import \\\n    z\n"
        "def f():\n    from . import d\n    if True:\n        import scripts.e\n"
        "s = 'import not_a_module'  # inside a string on a code line: not a statement start\n"
    )
    names = _imported_names(f, tmp_path)
    assert {"numpy", "scripts.a", "scripts.b.x", "scripts.b.y", "scripts.c.z"} <= names
    assert {"scripts.d", "scripts.e"} <= names
    assert "not_a_module" not in names
