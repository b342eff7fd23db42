"""The end of a workflow run (the Snakefile's onsuccess and onerror)."""

from __future__ import annotations

import threading


def cancel_scheduler_timers() -> int:
    """End the run without waiting for Snakemake's idle scheduler timers; returns how many.

    After every scheduling pass with jobs still waiting for a core, Snakemake's job rate
    limiter (--max-jobs-per-timespan, never under 1 s: its parser reads "ms" as minutes) leaves
    a one-second ``threading.Timer`` whose only action is to wake the scheduler again; the
    interpreter waits for those non-daemon threads at exit, so every run that ran jobs ended up
    to 1 s late (a no-op run, which schedules nothing, did not). Called once all jobs are done,
    when there is nothing left for them to wake."""
    timers = [t for t in threading.enumerate() if isinstance(t, threading.Timer)]
    for t in timers:
        t.cancel()
    return len(timers)
