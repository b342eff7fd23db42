"""The end of a run: Snakemake's idle scheduler timers are cancelled, not waited for."""

import threading

from scripts.common.run_end import cancel_scheduler_timers


def test_pending_timers_are_cancelled_and_never_fire():
    fired = []
    timers = [threading.Timer(30.0, fired.append, args=(i,)) for i in range(3)]
    other = threading.Thread(target=threading.Event().wait, args=(0.05,))
    for t in (*timers, other):
        t.start()
    assert cancel_scheduler_timers() >= 3
    for t in timers:
        t.join(timeout=2.0)  # a cancelled timer's thread ends at once, not after 30 s
        assert not t.is_alive()
    other.join()
    assert fired == []
