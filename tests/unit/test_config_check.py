"""Configuration checks: nested ``--config`` values arrive as strings and are read as YAML where
the schema wants another type; errors name the field, the value and the fix."""

from pathlib import Path

import pytest

from scripts.common.config_check import validate

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = ROOT / "workflow/schemas/config.schema.yaml"


def test_nested_config_strings_are_read_as_yaml():
    # what `snakemake --config "selection={n_modes: 4}"` and friends hand over
    cfg = {
        "selection": {"n_modes": "4", "include": "[m07_pitch]", "max_frequency_hz": "null"},
        "motion": {"amplitude": "0.5", "record_s": "2e-1"},
        "gaf": {"linearity": {"amplitude_factor": "3"}},
    }
    validate(cfg, SCHEMA, parse_strings=True)
    assert cfg["selection"]["n_modes"] == 4 and cfg["selection"]["include"] == ["m07_pitch"]
    assert cfg["selection"]["max_frequency_hz"] is None
    assert cfg["motion"]["amplitude"] == 0.5 and cfg["motion"]["record_s"] == 0.2
    assert cfg["gaf"]["linearity"]["amplitude_factor"] == 3


def test_a_string_that_is_no_value_still_fails_with_one_line():
    with pytest.raises(ValueError) as err:
        validate({"selection": {"n_modes": "four"}}, SCHEMA, parse_strings=True)
    msg = str(err.value)
    assert msg.startswith("config.selection.n_modes = 'four': ") and "\n" not in msg


def test_strings_stay_strings_where_the_schema_wants_one():
    cfg = {"cfd": {"adapter": "123"}}
    validate(cfg, SCHEMA, parse_strings=True)
    assert cfg["cfd"]["adapter"] == "123"


def test_only_true_and_false_are_booleans_and_files_keep_their_strings():
    cfg = {"stability": {"use_linearity": "true"}}
    validate(cfg, SCHEMA, parse_strings=True)
    assert cfg["stability"]["use_linearity"] is True
    with pytest.raises(ValueError, match="use_linearity = 'yes'"):
        validate({"stability": {"use_linearity": "yes"}}, SCHEMA, parse_strings=True)
    with pytest.raises(ValueError, match="n_modes = '4'"):
        validate({"selection": {"n_modes": "4"}}, SCHEMA)  # a quoted string in a file


def test_free_form_options_and_list_items_are_read_as_yaml():
    # `--config "cfd={options: {surrogate: {crossflow_eta: 0.5}}}"`, a sweep given inline, and
    # a user law's parameters: mappings the schema does not spell out, and list items
    cfg = {
        "cfd": {"options": {"su2": {"steady": {"max_iter": "400", "residual_minval": "-8"}}}},
        "motion": {"parameters": {"omega": "2e+1", "label": "pulse", "on": "yes"}},
        "sweeps": [{"name": "mach", "parameter": "mach", "values": ["0.8", "0.85", "0.9"]}],
    }
    validate(cfg, SCHEMA, parse_strings=True)
    assert cfg["cfd"]["options"]["su2"]["steady"] == {"max_iter": 400, "residual_minval": -8}
    assert cfg["motion"]["parameters"] == {"omega": 20.0, "label": "pulse", "on": "yes"}
    assert cfg["sweeps"][0]["values"] == [0.8, 0.85, 0.9]


STUDY = {
    "entries": [["m07_pitch", "m07_pitch"], ["m09_pitch", "m07_pitch"]],
    "meshes": [{"name": "A", "mesh": {"axial_spacing_m": 0.3}}, {"name": "B"}],
}
MESH = {"axial_spacing_m": 0.15, "n_circumferential": 32, "nose_cells": 12}
IDS = ["m07_pitch", "m08_yaw", "m09_pitch"]
POINTS = {"reference": "M0.855_a1_V287.03", "mach_0.875": "M0.875_a1_V293.744"}


def test_mesh_study_plan_resolves_meshes_point_and_driving_modes():
    from scripts.common.config_check import mesh_study_plan

    assert mesh_study_plan(None, MESH, IDS, POINTS, "reference") is None
    cfg = {"mesh_study": dict(STUDY)}
    validate(cfg, SCHEMA)
    plan = mesh_study_plan(cfg["mesh_study"], MESH, IDS, POINTS, "reference")
    assert plan["point"] == "M0.855_a1_V287.03" and plan["driving_modes"] == ["m07_pitch"]
    assert plan["meshes"]["A"]["mesh"] == {**MESH, "axial_spacing_m": 0.3}
    assert plan["meshes"]["B"]["mesh"] == MESH and list(plan["meshes"]) == ["A", "B"]
    other = mesh_study_plan({**STUDY, "case": "mach_0.875"}, MESH, IDS, POINTS, "reference")
    assert other["point"] == "M0.875_a1_V293.744"


@pytest.mark.parametrize(
    "change,field",
    [
        ({"entries": [["m07_pitch", "m99_yaw"]]}, "config.mesh_study.entries[0] = "),
        ({"case": "nocase"}, "config.mesh_study.case = 'nocase'"),
        ({"meshes": [{"name": "A"}, {"name": "A"}]}, "config.mesh_study.meshes: names ['A']"),
        ({"entries": [["m07_pitch", "m07_pitch"]] * 2}, "config.mesh_study.entries = "),
        (
            {"meshes": [{"name": "A", "volume_mesh": {"size": 1}}, {"name": "B"}]},
            "config.mesh_study.meshes[A].volume_mesh",
        ),
    ],
)
def test_a_bad_mesh_study_fails_with_one_line_naming_field_and_fix(change, field):
    from scripts.common.config_check import mesh_study_plan

    with pytest.raises(ValueError) as err:
        mesh_study_plan({**STUDY, **change}, MESH, IDS, POINTS, "reference")
    msg = str(err.value)
    assert (
        msg.startswith(field)
        and "\n" not in msg
        and ("use" in msg or "give" in msg or "remove" in msg)
    )


@pytest.mark.parametrize(
    "study,field",
    [
        ({"entries": [["m07_pitch"]], "meshes": [{"name": "A"}, {"name": "B"}]}, "entries.0"),
        ({"entries": [["a", "b"]], "meshes": [{"name": "A"}]}, "meshes"),
        ({"entries": [["a", "b"]], "meshes": [{"name": "A/B"}, {"name": "B"}]}, "meshes.0.name"),
        (
            {
                "entries": [["a", "b"]],
                "meshes": [{"name": "A", "mesh": {"axial_spacing_m": -1}}, {"name": "B"}],
            },
            "meshes.0.mesh.axial_spacing_m",
        ),
    ],
)
def test_a_mesh_study_of_the_wrong_form_fails_in_the_schema(study, field):
    with pytest.raises(ValueError) as err:
        validate({"mesh_study": study}, SCHEMA)
    assert str(err.value).startswith(f"config.mesh_study.{field}") and "\n" not in str(err.value)


def test_the_mesh_study_su2_volume_mesh_of_a_user_file_is_refused():
    from scripts.common.config_check import mesh_study_plan

    with pytest.raises(ValueError, match=r"^config.mesh_study with cfd.options.su2.mesh_file"):
        mesh_study_plan(STUDY, MESH, IDS, POINTS, "reference", "su2", {"mesh_file": "v.su2"})


def test_a_passed_validation_is_remembered_and_a_failed_one_never(tmp_path, monkeypatch):
    import jsonschema

    memo = tmp_path / "memo"
    first = validate({"selection": {"n_modes": 4}}, SCHEMA, memo_dir=memo)
    assert len(list(memo.glob("valid-*"))) == 1
    # the same data again: remembered, so no validator is built (one that would fail)

    def refuse(*args, **kwargs):
        raise AssertionError("validated again")

    monkeypatch.setattr(jsonschema, "Draft202012Validator", refuse)
    again = validate({"selection": {"n_modes": 4}}, SCHEMA, memo_dir=memo)
    assert again == first  # the defaults filled as in a validation
    # other data is validated
    with pytest.raises(AssertionError, match="validated again"):
        validate({"selection": {"n_modes": 5}}, SCHEMA, memo_dir=memo)
    monkeypatch.undo()
    # a failure leaves no memo and fails every time
    for _ in range(2):
        with pytest.raises(ValueError, match=r"^config\.selection\.n_modes = 'four'"):
            validate({"selection": {"n_modes": "four"}}, SCHEMA, memo_dir=memo)
    assert len(list(memo.glob("valid-*"))) == 1
    # the same data against a changed schema file is validated again
    schema = tmp_path / "config.schema.yaml"
    n_modes = "n_modes: {type: integer, minimum: "
    schema.write_text(SCHEMA.read_text().replace(n_modes + "1,", n_modes + "10,"))
    assert schema.read_text() != SCHEMA.read_text()
    with pytest.raises(ValueError, match=r"^config\."):
        validate({"selection": {"n_modes": 4}}, schema, memo_dir=memo)


def test_data_json_cannot_tell_apart_is_not_remembered(tmp_path):
    memo = tmp_path / "memo"
    # a tuple writes as a list in JSON, but is no array to the schema
    with pytest.raises(ValueError, match=r"^config\.selection\.include"):
        validate({"selection": {"include": ("m07_pitch",)}}, SCHEMA, memo_dir=memo)
    validate({"selection": {"include": ["m07_pitch"]}}, SCHEMA, memo_dir=memo)
    with pytest.raises(ValueError, match=r"^config\.selection\.include"):
        validate({"selection": {"include": ("m07_pitch",)}}, SCHEMA, memo_dir=memo)
