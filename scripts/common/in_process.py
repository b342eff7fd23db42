"""Short steps run inside Snakemake's own process instead of a Python process each.

A ``script:`` job starts a Python interpreter, Snakemake's preamble (which imports Snakemake)
and the step's imports (numpy, h5py, the project's modules) before it does a few tenths of a
second of work; for the projection, the GAF identification, the mode selection, the surface mesh
and the sensitivity summary that start-up is most of the job. A rule whose body is

    run:
        run_step("scripts.aero.identify_gaf", input, output, params, log)

calls the same step's ``main(snakemake)`` in a thread of Snakemake's local executor, where every
import is done once (with ``force-use-threads``, profiles/default; without it Snakemake starts a
process for a ``run:`` job, as for a script). On a cluster (profiles/slurm) these rules are local
rules, run the same way by the Snakemake that submits the jobs (which uses threads with a remote
executor); in a SLURM group job Snakemake would start one more Snakemake process for each
``run:`` job (measured: 2.0 s a job on the default campaign). The step's inputs, outputs, params
and log reach it exactly as through ``script:``, so its code and its ``code`` param (the stage's
code hash) are the same either way. Steps that run a user's code or an external solver (the
CFD, the mode mapping) or draw figures (matplotlib's state is per process) stay ``script:``
jobs.

Logging: in Snakemake's process the root logger and ``sys.excepthook`` are Snakemake's, and two
steps may run at once. Each step's records go to its own log file through a handler that takes
the records of the step's thread only; the step's own ``setup_logging`` call
(scripts/common/logs.py) does nothing in such a thread (it is wrapped here once, rather than
changed there: every stage imports that module, so a change of it would change every stage's
code hash and rerun every campaign's CFD). A failed step writes its traceback to its log and
raises :class:`StepError` with the error's first line and the log's path.
"""

from __future__ import annotations

import functools
import importlib
import logging
import re
import threading
from types import SimpleNamespace

import scripts.common.logs as logs

#: the records' format of logs.setup_logging
FORMAT = "%(asctime)s %(name)s %(levelname)s %(message)s"

#: a rule's call of :func:`run_step`, as the rules files write it
_RULE_CALL = re.compile(r'run_step\("([\w.]+)", input, output, params, log\)')

_step = threading.local()
_install_lock = threading.Lock()


class StepError(RuntimeError):
    """A step run in Snakemake's process failed: its error's first line and its log's path."""


def _wrap_setup_logging() -> None:
    """Make ``logs.setup_logging`` do nothing in a thread of :func:`run_step` (once)."""
    with _install_lock:
        if getattr(logs.setup_logging, "_in_process_wrapper", False):
            return
        original = logs.setup_logging

        @functools.wraps(original)
        def setup_logging(snakemake, capture_console: bool = False) -> None:
            if getattr(_step, "log", None) is None:
                return original(snakemake, capture_console)
            if capture_console:
                raise StepError(
                    "a step that captures the console (an external solver's) cannot run in "
                    "Snakemake's process: give its rule script:, not run_step"
                )

        setup_logging._in_process_wrapper = True
        logs.setup_logging = setup_logging


class _ThisThread(logging.Filter):
    def __init__(self, ident: int):
        super().__init__()
        self.ident = ident

    def filter(self, record: logging.LogRecord) -> bool:
        return record.thread == self.ident


def run_step(module: str, input, output, params, log) -> None:
    """Run ``module``'s ``main(snakemake)`` here, in this thread, as a ``script:`` job would."""
    _wrap_setup_logging()
    step = importlib.import_module(module)
    logs_ = list(log or [])
    handler: logging.Handler = (
        logging.FileHandler(logs_[0], mode="w") if logs_ else logging.StreamHandler()
    )
    handler.setFormatter(logging.Formatter(FORMAT))
    handler.addFilter(_ThisThread(threading.get_ident()))
    root = logging.getLogger()
    if root.level > logging.INFO:  # the level setup_logging gives a step in its own process
        root.setLevel(logging.INFO)
    root.addHandler(handler)
    _step.log = logs_[0] if logs_ else "<stderr>"
    try:
        step.main(SimpleNamespace(input=input, output=output, params=params, log=log))
    except Exception as err:
        logging.getLogger(__name__).error("failed", exc_info=True)
        first = str(err).splitlines()[0] if str(err) else type(err).__name__  # as logs.py's
        raise StepError(f"{type(err).__name__}: {first} (log: {_step.log})") from None
    finally:
        _step.log = None
        root.removeHandler(handler)
        handler.close()


def steps_in_rules(text: str) -> list[str]:
    """The step modules a rules file (its text) runs through :func:`run_step`."""
    return _RULE_CALL.findall(text)
