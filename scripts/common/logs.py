"""Logging of workflow steps: everything a step says goes to its Snakemake log file."""

from __future__ import annotations

import logging
import os
import sys


def setup_logging(snakemake, capture_console: bool = False) -> None:
    """Send the root logger to ``snakemake.log[0]`` (and stderr when there is no log).

    With ``capture_console`` the process's own standard output and error (file descriptors 1
    and 2, inherited by its child processes) go to the same file, appended: what an external
    solver prints, through C/C++ streams that Python does not see (SU2's console), lands in the
    job's log and never on the terminal of ``snakemake``, where parallel jobs would interleave.
    """
    handlers: list[logging.Handler] = [logging.StreamHandler()]
    logs = list(getattr(snakemake, "log", []) or [])
    if logs:
        open(logs[0], "w").close()
        handlers = [logging.FileHandler(logs[0], mode="a")]
        if capture_console:
            sys.stdout.flush()
            sys.stderr.flush()
            terminal = os.fdopen(os.dup(2), "w")
            fd = os.open(logs[0], os.O_WRONLY | os.O_APPEND)
            os.dup2(fd, 1)
            os.dup2(fd, 2)
            os.close(fd)
        else:
            terminal = sys.stderr
        # a failed step: its traceback to the log, its one line on the terminal
        sys.excepthook = _one_line_on(terminal, logs[0])
    logging.basicConfig(
        level=logging.INFO,
        format="%(asctime)s %(name)s %(levelname)s %(message)s",
        handlers=handlers,
        force=True,
    )


def _one_line_on(terminal, log_path: str):
    """An excepthook: the traceback to the log, the error's one line to the terminal."""

    def hook(kind, exc, tb):
        logging.getLogger("step").error("failed", exc_info=(kind, exc, tb))
        first = str(exc).splitlines()[0] if str(exc) else kind.__name__
        terminal.write(f"{kind.__name__}: {first} (log: {log_path})\n")
        terminal.flush()

    return hook
