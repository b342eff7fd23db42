"""What the workflow's parse remembers between `snakemake` calls, in ``.snakemake/lvae/``: each
configuration part that passed its schema (``valid-<digest>``, an empty file: the config, the
vehicle, every row of the campaign table) and the selected mode ids of a beam model
(``mode_ids-<digest>.json``). Each file is named by a digest of everything its content depends
on, so a changed input finds no file and computes again; a new file is written only then.

Bounded by age, not by count: a memo read is marked used (its modification time), and the first
new memo a process writes removes the files of its kind not used for :data:`MAX_AGE_S`. A count
would evict a parse's own working set (a campaign of 200 rows validates 200 rows at every
parse); an age never does, and leaves what a month of campaigns used. A removed file costs one
recomputation (a schema check, or the mode solve of about 0.3 s), never a wrong answer. Nothing
here may fail a run: a folder that cannot be written (read-only) means computing again next time.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

#: a memo not used for this long (seconds) is removed by the next process that writes one
MAX_AGE_S = 30 * 86400.0

# (folder, kind) pairs this process has pruned already: once per process, not per new file
_pruned: set[tuple[str, str]] = set()


def read_memo(path: str | Path) -> str | None:
    """The text remembered at ``path`` (marked used now), or None where there is none."""
    path = Path(path)
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError):
        return None
    try:
        os.utime(path)
    except OSError:
        pass
    return text


def write_memo(path: str | Path, text: str = "") -> None:
    """Remember ``text`` at ``path`` atomically (a reader sees the whole file or none); the
    first such write of a process removes the unused files of the same kind (:func:`prune`)."""
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
        tmp.write_text(text)
        os.replace(tmp, path)
    except OSError:
        return
    key = (str(path.parent.resolve()), path.name.split("-", 1)[0])
    if key not in _pruned:
        _pruned.add(key)
        prune(path.parent, key[1], MAX_AGE_S)


def prune(folder: str | Path, kind: str, max_age_s: float, now: float | None = None) -> list:
    """Remove the files ``<kind>-*`` of ``folder`` (a killed writer's ``.tmp`` among them) last
    used more than ``max_age_s`` seconds before ``now``; returns what was removed."""
    now = time.time() if now is None else now
    removed = []
    for p in Path(folder).glob(f"{kind}-*"):
        try:
            if now - p.stat().st_mtime > max_age_s:
                p.unlink()
                removed.append(p)
        except OSError:  # removed meanwhile by another process, or not ours to remove
            pass
    return removed
