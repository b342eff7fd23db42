"""Configuration checks: nested ``--config`` values arrive as strings and are read as YAML where
the schema wants another type; errors name the field, the value and the fix."""

from pathlib import Path

import pytest

from scripts.config_check import validate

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
