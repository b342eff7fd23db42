"""The code a stage runs, from the imports of its step scripts."""

from pathlib import Path

from scripts.code_hash import code_hash, import_closure

ROOT = Path(__file__).resolve().parents[2]


def _names(roots):
    return {str(p.relative_to(ROOT)) for p in import_closure(roots, ROOT)}


def test_closure_follows_imports_through_libraries():
    cfd = _names(["scripts/cfd_unsteady.py", "cfd_adapters/su2.py"])
    # su2.py imports the worker, which imports su2_io; none of them is named by a rule
    for f in (
        "cfd_adapters/su2_worker.py",
        "cfd_adapters/su2_io.py",
        "cfd_adapters/contract.py",
        "scripts/motion.py",
        "scripts/artefacts.py",
        "scripts/h5io.py",
        "scripts/logs.py",
        "scripts/__init__.py",
        "cfd_adapters/__init__.py",
    ):
        assert f in cfd, f
    assert "scripts/flutter.py" not in cfd
    stab = _names(["scripts/stability.py"])
    assert {"scripts/case_system.py", "scripts/flutter.py", "scripts/pk.py"} <= stab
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
    st = _names(["scripts/fe_modes.py", "scripts/select_modes.py"])
    for f in (
        "scripts/structure.py",
        "scripts/beam_model.py",
        "scripts/thrust.py",
        "scripts/modal_data.py",
        "scripts/mode_classification.py",
        "scripts/mode_selection.py",
        "scripts/structure_config.py",
        "scripts/fe_import.py",
        "scripts/nastran_files.py",
        "scripts/neutral_file.py",
    ):
        assert f in st, f
    # the mesh stage reads modes.h5 through the data model
    assert "scripts/modal_data.py" in _names(["scripts/modes_on_surface.py"])
