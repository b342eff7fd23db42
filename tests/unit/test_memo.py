"""scripts/common/memo.py: the parse's memo files in .snakemake/lvae/ keep a parse's whole working
set, lose what went unused for MAX_AGE_S, and never fail a run."""

import os
import time
from pathlib import Path

import pytest

import scripts.common.memo as memo_mod
from scripts.common.config_check import validate
from scripts.common.memo import MAX_AGE_S, prune, read_memo, write_memo

SCHEMA = Path(__file__).resolve().parents[2] / "workflow/schemas/config.schema.yaml"
DAY = 86400.0


@pytest.fixture(autouse=True)
def _fresh_process(monkeypatch):
    """Each test as a new process: nothing pruned yet."""
    monkeypatch.setattr(memo_mod, "_pruned", set())


def _age(path, seconds_ago: float) -> None:
    t = time.time() - seconds_ago
    os.utime(path, (t, t))


def test_write_then_read_and_missing(tmp_path):
    memo = tmp_path / "lvae" / "mode_ids-abc.json"
    assert read_memo(memo) is None
    write_memo(memo, '["m07_pitch"]')
    assert read_memo(memo) == '["m07_pitch"]'
    write_memo(tmp_path / "lvae" / "valid-abc")
    assert read_memo(tmp_path / "lvae" / "valid-abc") == ""  # an empty memo is one, not None
    assert not list((tmp_path / "lvae").glob("*.tmp"))


def test_unused_memos_go_used_ones_stay(tmp_path):
    old, used, young = (tmp_path / f"valid-{n}" for n in ("old", "used", "young"))
    for p in (old, used, young):
        p.touch()
    _age(old, MAX_AGE_S + DAY)
    _age(used, MAX_AGE_S + DAY)
    _age(young, MAX_AGE_S - DAY)
    assert read_memo(used) == ""  # a read marks it used: now
    other = tmp_path / "mode_ids-x.json"  # another kind: pruned apart, by its own writes
    other.write_text("[]")
    _age(other, MAX_AGE_S + DAY)
    stale_tmp, live_tmp = tmp_path / "valid-a.1.tmp", tmp_path / "valid-b.2.tmp"
    stale_tmp.touch()
    live_tmp.touch()
    _age(stale_tmp, MAX_AGE_S + DAY)  # a killed writer's
    write_memo(tmp_path / "valid-new")
    names = {p.name for p in tmp_path.iterdir()}
    assert names == {"valid-used", "valid-young", "valid-new", "mode_ids-x.json", live_tmp.name}


def test_prune_runs_once_per_process_and_kind(tmp_path, monkeypatch):
    calls = []
    monkeypatch.setattr(memo_mod, "prune", lambda *a: calls.append(a[1:3]) or [])
    for i in range(5):
        write_memo(tmp_path / f"valid-{i}")
    write_memo(tmp_path / "mode_ids-0.json", "[]")
    assert calls == [("valid", MAX_AGE_S), ("mode_ids", MAX_AGE_S)]


def test_prune_by_explicit_time(tmp_path):
    (tmp_path / "valid-1").touch()
    now = time.time()
    assert prune(tmp_path, "valid", 10.0, now=now) == []
    assert prune(tmp_path, "valid", 10.0, now=now + 11.0) == [tmp_path / "valid-1"]


def test_read_only_folder_is_not_an_error(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        write_memo(ro / "valid-x")  # nothing raised; root may write anyway
        if os.geteuid() != 0:
            assert read_memo(ro / "valid-x") is None
    finally:
        ro.chmod(0o700)


def test_a_parse_keeps_its_whole_working_set(tmp_path, monkeypatch):
    """A campaign of many rows validates each row at every parse: none of their memos is
    evicted by the others (a count bound would), so the second parse validates nothing."""
    memo = tmp_path / "memo"
    rows = [{"selection": {"n_modes": n}} for n in range(1, 301)]
    for r in rows:
        validate(dict(r), SCHEMA, memo_dir=memo)
    assert len(list(memo.glob("valid-*"))) == 300
    monkeypatch.setattr(memo_mod, "_pruned", set())  # the next parse, a new process
    import jsonschema

    def no_validation(*a, **k):
        raise AssertionError("validated again")

    monkeypatch.setattr(jsonschema, "Draft202012Validator", no_validation)
    for r in rows:
        validate(dict(r), SCHEMA, memo_dir=memo)
    assert len(list(memo.glob("valid-*"))) == 300
