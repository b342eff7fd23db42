"""What the workflow's parse remembers between `snakemake` calls, in ``.snakemake/lvae/``: a
configuration that passed its schema (``valid-<digest>``, an empty file) and the selected mode
ids of a beam model (``mode_ids-<digest>.json``). Each file is named by a digest of everything
its content depends on, so a changed input finds no file and computes again; a new file of a
kind is written only then.

Bounded: every new file removes the least recently used files of its kind beyond :data:`KEEP`
(a file read is marked used), so a campaign over many configurations (each a new digest) does
not grow the folder without end. A removed file costs one recomputation (the schema check about
50 ms, the mode solve about 0.3 s), never a wrong answer. Nothing here may fail a run: a folder
that cannot be written (read-only) means computing again next time.
"""

from __future__ import annotations

import os
from pathlib import Path

#: files of one kind (the name before its first "-") kept in the folder
KEEP = 64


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


def write_memo(path: str | Path, text: str = "", keep: int | None = None) -> None:
    """Remember ``text`` at ``path`` (atomically: a reader sees the whole file or none), then
    remove the least recently used files of the same kind beyond ``keep`` (:data:`KEEP`)."""
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
        tmp.write_text(text)
        os.replace(tmp, path)
    except OSError:
        return
    prune(path.parent, path.name.split("-", 1)[0], KEEP if keep is None else keep)


def prune(folder: str | Path, kind: str, keep: int) -> list[Path]:
    """Remove the files ``<kind>-*`` of ``folder`` beyond the ``keep`` most recently used
    (modification time, then name); returns what was removed."""
    files = []
    for p in Path(folder).glob(f"{kind}-*"):
        if p.name.endswith(".tmp"):  # another process's file being written
            continue
        try:
            files.append((p.stat().st_mtime_ns, p.name, p))
        except OSError:  # removed meanwhile by another process
            continue
    files.sort(reverse=True)
    removed = []
    for _, _, p in files[keep:]:
        try:
            p.unlink()
            removed.append(p)
        except OSError:
            pass
    return removed
