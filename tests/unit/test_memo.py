"""scripts/common/memo.py: the parse's memo files in .snakemake/lvae/ stay bounded, keep what is
used, and never fail a run."""

import os
import time
from pathlib import Path

from scripts.common.config_check import validate
from scripts.common.memo import prune, read_memo, write_memo

SCHEMA = Path(__file__).resolve().parents[2] / "workflow/schemas/config.schema.yaml"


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


def test_new_memo_removes_the_least_recently_used_of_its_kind(tmp_path):
    for i in range(6):
        write_memo(tmp_path / f"valid-{i}", keep=4)
        _age(tmp_path / f"valid-{i}", 100 - i)  # valid-0 the oldest
    # the other kind is counted apart and left alone
    write_memo(tmp_path / "mode_ids-x.json", "[]", keep=4)
    _age(tmp_path / "mode_ids-x.json", 1000)
    kept = sorted(p.name for p in tmp_path.glob("valid-*"))
    # each write pruned to 4 before the next: 6 written, the 2 oldest at their time gone
    assert len(kept) == 4
    # a read marks a memo used: the oldest left survives the next prune, the next oldest goes
    oldest = min(tmp_path.glob("valid-*"), key=lambda p: p.stat().st_mtime)
    assert read_memo(oldest) == ""
    write_memo(tmp_path / "valid-new", keep=4)
    names = {p.name for p in tmp_path.glob("valid-*")}
    assert oldest.name in names and "valid-new" in names and len(names) == 4
    assert (tmp_path / "mode_ids-x.json").is_file()


def test_prune_skips_files_being_written(tmp_path):
    for i in range(3):
        (tmp_path / f"valid-{i}").touch()
        _age(tmp_path / f"valid-{i}", 10 + i)
    (tmp_path / "valid-9.1234.tmp").touch()
    _age(tmp_path / "valid-9.1234.tmp", 1000)
    removed = prune(tmp_path, "valid", keep=1)
    assert sorted(p.name for p in removed) == ["valid-1", "valid-2"]
    assert (tmp_path / "valid-9.1234.tmp").is_file() and (tmp_path / "valid-0").is_file()


def test_read_only_folder_is_not_an_error(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        write_memo(ro / "valid-x")  # nothing written, nothing raised
        if os.geteuid() != 0:  # root writes anyway
            assert read_memo(ro / "valid-x") is None
    finally:
        ro.chmod(0o700)


def test_validation_memo_is_bounded(tmp_path, monkeypatch):
    memo = tmp_path / "memo"
    for n in range(1, 8):
        validate({"selection": {"n_modes": n}}, SCHEMA, memo_dir=memo)
    assert len(list(memo.glob("valid-*"))) == 7  # under the default bound
    monkeypatch.setattr("scripts.common.memo.KEEP", 3)
    validate({"selection": {"n_modes": 9}}, SCHEMA, memo_dir=memo)
    assert len(list(memo.glob("valid-*"))) == 3
    # the newest is among them, and is a hit: no second file for the same data
    validate({"selection": {"n_modes": 9}}, SCHEMA, memo_dir=memo)
    assert len(list(memo.glob("valid-*"))) == 3
