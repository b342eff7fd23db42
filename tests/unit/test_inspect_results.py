"""The inspection API on artefacts written here (closed forms of its flattening), and its
one-line errors."""

import numpy as np
import pytest

from scripts.common.h5io import write_h5
from scripts.common.inspect_results import dependencies, frame, load, main, tree
from scripts.common.reuse_map import REUSE_MAP, depends_on


def _gaf_like(path, n=3, n_omega=5):
    omega = np.linspace(0.0, 40.0, n_omega)
    E = (np.arange(n_omega * n * n) + 1j * np.arange(n_omega * n * n) ** 2).reshape(n_omega, n, n)
    write_h5(
        path,
        {
            "mode_id": (np.array([f"m{i}" for i in range(n)]), "1"),
            "omega_rad_s": (omega, "rad/s"),
            "k": (omega * 2.5 / 290.0, "1 (omega L_ref / V)"),
            "E": (E, "m^3"),
        },
        step="identify_gaf",
        params={"gaf": {"k_max": 1.1}},
        adapter=("surrogate", "1.1"),
    )
    return omega, E


def test_frame_flattens_with_axis_labels_and_complex_parts(tmp_path):
    omega, E = _gaf_like(tmp_path / "gaf.h5")
    art = load(tmp_path / "gaf.h5")
    assert art.units["E"] == "m^3" and art.params == {"gaf": {"k_max": 1.1}}
    df = frame(art, "E")
    assert len(df) == E.size
    i, n, m = df["i0"].to_numpy(), df["i1"].to_numpy(), df["i2"].to_numpy()
    np.testing.assert_array_equal(df["re"] + 1j * df["im"], E[i, n, m])
    np.testing.assert_array_equal(df["omega_rad_s"], omega[i])
    assert list(df["mode_id_1"][:3]) == ["m0", "m0", "m0"] and list(df["mode_id_2"][:3]) == [
        "m0",
        "m1",
        "m2",
    ]
    with pytest.raises(ValueError, match=r"dataset = 'nope': not in .* use one of \["):
        frame(art, "nope")


def test_tree_lists_files_with_provenance(tmp_path):
    _gaf_like(tmp_path / "results/aero/M0.8_a1_V270/gaf.h5")
    (tmp_path / "results/stability/reference").mkdir(parents=True)
    (tmp_path / "results/stability/reference/poles.csv").write_text("pole\n1\n")
    df = tree(tmp_path / "results")
    assert list(df["path"]) == ["aero/M0.8_a1_V270/gaf.h5", "stability/reference/poles.csv"]
    row = df.iloc[0]
    assert (row.stage, row.point_or_case, row.step, row.adapter_version) == (
        "aero",
        "M0.8_a1_V270",
        "identify_gaf",
        "1.1",
    )
    assert list(tree(tmp_path / "results", stage="stability")["path"]) == [
        "stability/reference/poles.csv"
    ]
    with pytest.raises(ValueError, match="results = .*: no such directory"):
        tree(tmp_path / "nowhere")


def test_every_step_of_the_reuse_map_depends_on_something():
    steps = set().union(*REUSE_MAP.values())
    assert {"fe_modes", "cfd_unsteady", "identify_gaf", "stability"} <= steps
    for step in steps:
        assert depends_on(step)
    assert depends_on("fe_modes") == ["vehicle: structure", "vehicle: geometry"]
    assert "motion" in depends_on("identify_gaf") and "motion" not in depends_on("cfd_steady")


def test_bad_input_is_one_line(tmp_path, capsys):
    _gaf_like(tmp_path / "gaf.h5")
    assert main(["export", str(tmp_path / "gaf.h5"), "nope"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("lvae-inspect: dataset = 'nope'") and err.count("\n") == 1
    assert main(["show", str(tmp_path / "missing.h5")]) == 1
    assert capsys.readouterr().err.count("\n") == 1
    write_h5(tmp_path / "forces_linearity.h5", {"x": (np.zeros(2), "1")}, step="project_forces")
    assert "stability.use_linearity" in dependencies(tmp_path / "forces_linearity.h5")
    write_h5(tmp_path / "odd.h5", {"x": (np.zeros(2), "1")}, step="not_a_rule")
    with pytest.raises(ValueError, match="step 'not_a_rule' is not in the reuse map"):
        dependencies(tmp_path / "odd.h5")
