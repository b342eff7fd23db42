"""Steps run in Snakemake's process (scripts/common/in_process.py): each step's records in its
own log while two run at once, Snakemake's root logger and excepthook left alone, a failure in
one line with its traceback in the log, and the rules that use it."""

import importlib
import logging
import re
import sys
import threading
from pathlib import Path

import pytest

import scripts.common.logs as logs
from scripts.common.in_process import StepError, run_step, steps_in_rules

ROOT = Path(__file__).resolve().parents[2]

FAKE_STEP = """
import logging
import threading

BARRIER = threading.Barrier(2, timeout=10)


def main(snakemake):
    from scripts.common.logs import setup_logging

    setup_logging(snakemake)
    log = logging.getLogger(snakemake.params.logger)
    BARRIER.wait()  # both steps are inside main: their records interleave
    for i in range(200):
        log.info("%s record %d", snakemake.params.name, i)
    if snakemake.params.fail:
        raise ValueError(f"{snakemake.params.name}: broken input\\nsecond line")
    with open(snakemake.output[0], "w") as f:
        f.write(snakemake.input[0])
"""


class Params(dict):
    __getattr__ = dict.__getitem__


@pytest.fixture
def fake_step(tmp_path, monkeypatch):
    (tmp_path / "fake_step_module.py").write_text(FAKE_STEP)
    monkeypatch.syspath_prepend(str(tmp_path))
    sys.modules.pop("fake_step_module", None)
    yield importlib.import_module("fake_step_module")
    sys.modules.pop("fake_step_module", None)


def _run_two(tmp_path, fail_b=False):
    errors = {}

    def target(name, fail):
        try:
            run_step(
                "fake_step_module",
                [f"input of {name}"],
                [str(tmp_path / f"{name}.out")],
                Params(name=name, logger=f"logger_{name}", fail=fail),
                [str(tmp_path / f"{name}.log")],
            )
        except Exception as err:  # noqa: BLE001 - the test looks at it
            errors[name] = err

    threads = [
        threading.Thread(target=target, args=("a", False)),
        threading.Thread(target=target, args=("b", fail_b)),
    ]
    for t in threads:
        t.start()
    for t in threads:
        t.join(30)
    return errors


def test_two_steps_at_once_each_log_only_its_own_records(tmp_path, fake_step):
    root = logging.getLogger()
    handlers, hook = list(root.handlers), sys.excepthook
    assert _run_two(tmp_path) == {}
    for name, other in (("a", "b"), ("b", "a")):
        text = (tmp_path / f"{name}.log").read_text()
        assert text.count(f"{name} record") == 200
        assert f"{other} record" not in text
        assert (tmp_path / f"{name}.out").read_text() == f"input of {name}"
    # the step's setup_logging configured nothing of the process's own
    assert root.handlers == handlers
    assert sys.excepthook is hook


def test_a_failed_step_is_one_line_with_its_traceback_in_its_log(tmp_path, fake_step):
    errors = _run_two(tmp_path, fail_b=True)
    assert list(errors) == ["b"]
    err = errors["b"]
    assert isinstance(err, StepError)
    assert str(err) == f"ValueError: b: broken input (log: {tmp_path / 'b.log'})"
    log = (tmp_path / "b.log").read_text()
    assert "Traceback" in log and "second line" in log
    assert not (tmp_path / "b.out").exists()
    assert "Traceback" not in (tmp_path / "a.log").read_text()


def test_setup_logging_outside_a_step_still_configures_its_process(tmp_path, fake_step):
    assert _run_two(tmp_path) == {}  # the wrapper is installed
    assert getattr(logs.setup_logging, "_in_process_wrapper", False)
    root = logging.getLogger()
    handlers, level, hook = list(root.handlers), root.level, sys.excepthook
    log = tmp_path / "own.log"
    try:
        logs.setup_logging(type("S", (), {"log": [str(log)]})())
        logging.getLogger("own").info("in its own process")
        assert "in its own process" in log.read_text()
    finally:
        for h in root.handlers:
            h.close()
        root.handlers[:] = handlers
        root.setLevel(level)
        sys.excepthook = hook


def test_a_step_that_captures_the_console_is_refused(tmp_path, monkeypatch):
    (tmp_path / "console_step.py").write_text(
        "def main(snakemake):\n"
        "    from scripts.common.logs import setup_logging\n"
        "    setup_logging(snakemake, capture_console=True)\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.raises(StepError, match="captures the console"):
        run_step("console_step", [], [], Params(), [str(tmp_path / "c.log")])


def test_the_rules_run_in_process_are_short_steps_with_a_main():
    """Every run_step of the workflow names a step module with main(snakemake); none of the CFD,
    the mode mapping (a user's code) or the figures (matplotlib) runs in Snakemake's process."""
    calls = []
    for smk in sorted((ROOT / "workflow/rules").glob("*.smk")):
        text = smk.read_text()
        calls += steps_in_rules(text)
        # every call is of the one form steps_in_rules reads
        assert text.count("run_step(") == len(steps_in_rules(text)), smk.name
    assert set(calls) == {
        "scripts.aero.project_forces",
        "scripts.aero.identify_gaf",
        "scripts.aero.linearity",
        "scripts.mesh.surface_mesh",
        "scripts.structure.select_modes",
        "scripts.sensitivity.sensitivity_summary",
    }
    for module in set(calls):
        assert callable(importlib.import_module(module).main)
    profile = (ROOT / "profiles/default/config.yaml").read_text()
    assert re.search(r"^force-use-threads: true$", profile, re.M)
