"""The mode ids remembered between `snakemake` calls (workflow/rules/common.smk, _mode_ids): the
beam's eigen-solve at parse time is done once per structure, selection and structure code, and a
change of any of them, or a damaged cache file, solves again."""

import json

from workflow_helpers import planned_jobs, snakemake, workflow_copy

EIGHTH_MODE = "mode_m17_yaw"  # the default selection's last mode; absent with n_modes: 4


def _dry(run_dir, *extra, snakefile=None, check=True):
    args = ["-n", "--directory", str(run_dir), *extra]
    if snakefile is not None:
        args = ["--snakefile", str(snakefile), *args]
    return snakemake(*args, check=check)


def _plan(out):
    return {rule: sorted(outputs) for rule, outputs in planned_jobs(out).items()}


def _cache_files(run_dir):
    return sorted((run_dir / ".snakemake" / "lvae").glob("mode_ids-*.json"))


def test_mode_ids_are_remembered_and_follow_their_inputs(tmp_path):
    run = tmp_path / "run"
    run.mkdir()
    first = _dry(run).stdout
    assert EIGHTH_MODE in first
    plan = _plan(first)
    (cached,) = _cache_files(run)
    assert len(json.loads(cached.read_text())) == 8
    assert _plan(_dry(run).stdout) == plan  # read from the cache: the same plan

    # another selection is another key: 4 modes, never the 8 remembered
    four = _dry(run, "--config", "selection={n_modes: 4}").stdout
    assert EIGHTH_MODE not in four and "mode_m10_pitch" in four
    assert len(_cache_files(run)) == 2

    # a damaged file is solved again and rewritten
    cached.write_text("{not json")
    assert _plan(_dry(run).stdout) == plan
    assert len(json.loads(cached.read_text())) == 8

    # a bad selection is refused on every call, never remembered
    for _ in range(2):
        bad = _dry(run, "--config", "selection={n_modes: 0}", check=False)
        assert bad.returncode != 0 and "n_modes" in bad.stderr
    assert len(_cache_files(run)) == 2


def test_an_edit_of_the_structure_code_solves_again(tmp_path):
    """The key holds the code of the structure stage (its import closure): an edit of a module
    that selected_mode_ids runs, here scripts/structure/mode_selection.py in a copy of the
    workflow, is a new key."""
    run = tmp_path / "run"
    run.mkdir()
    snakefile = workflow_copy(tmp_path)
    _dry(run, snakefile=snakefile)
    before = _cache_files(run)
    sel = tmp_path / "scripts" / "structure" / "mode_selection.py"
    sel.write_text(sel.read_text() + "\n# edited\n")
    _dry(run, snakefile=snakefile)
    after = _cache_files(run)
    assert len(before) == 1 and len(after) == 2 and before[0] in after
