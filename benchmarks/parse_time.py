"""Parse time of the workflow: what every `snakemake` call (each dry run, and each SLURM job,
which parses the Snakefile again) spends before its first job, and the share of it taken by the
one linear-algebra step at parse time, the beam's eigen-solve that gives the mode ids
(workflow/rules/common.smk). That solve runs on one BLAS thread (threadpoolctl); the baseline,
measured in the same run, is the same solve on all of OpenBLAS's threads, as before. Figures are
printed as ratios (the machine is shared); every pair is timed interleaved, --repeat times, and
the median and the worst are given: spinning threads show in the spread more than in the best.

    .venv/bin/python benchmarks/parse_time.py [--repeat 5] [--load 0]

``--load N`` runs N busy processes beside the measurement (a SLURM node or a laptop whose cores
other jobs use): there OpenBLAS's threads spin against them.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import statistics
import subprocess
import sys
import time
from pathlib import Path

import yaml
from threadpoolctl import threadpool_info, threadpool_limits

from scripts.structure.structure import selected_mode_ids

ROOT = Path(__file__).resolve().parents[1]


def _busy(stop):
    x = 0
    while not stop.is_set():
        x += 1


def _solve(structure, selection, threads):
    with threadpool_limits(limits=threads, user_api="blas"):
        t = time.perf_counter()
        ids = selected_mode_ids(structure, selection)
        return time.perf_counter() - t, ids


def _dry_run():
    t = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "snakemake", "-n", "--quiet"],
        cwd=ROOT,
        check=True,
        capture_output=True,
    )
    return time.perf_counter() - t


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--load", type=int, default=0, help="busy processes beside the measurement")
    args = ap.parse_args(argv)
    config = yaml.safe_load((ROOT / "config/config.yaml").read_text())
    vehicle = yaml.safe_load((ROOT / config["vehicle"]).read_text())
    structure, selection = vehicle["structure"], config["selection"]
    all_threads = max(i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas")
    stop = mp.Event()
    workers = [mp.Process(target=_busy, args=(stop,), daemon=True) for _ in range(args.load)]
    for w in workers:
        w.start()
    try:
        one, many, dry = [], [], []
        for _ in range(args.repeat):
            t1, ids1 = _solve(structure, selection, 1)
            tn, idsn = _solve(structure, selection, all_threads)
            assert ids1 == idsn, (ids1, idsn)  # the same modes either way
            one.append(t1)
            many.append(tn)
            dry.append(_dry_run())
    finally:
        stop.set()
        for w in workers:
            w.join()
    med = statistics.median
    print(f"beam eigen-solve at parse time, {args.load} busy processes beside, {args.repeat} runs:")
    print(f"  on {all_threads} BLAS threads (baseline)       median 1.00, worst 1.00")
    print(
        f"  on 1 BLAS thread (the workflow's)   median {med(one) / med(many):.2f}, "
        f"worst {max(one) / max(many):.2f} of the baseline's"
    )
    print(
        f"`snakemake -n` of the default campaign (median {med(dry) / med(many):.1f} x the "
        f"baseline solve): the solve on 1 thread is {med(one) / med(dry):.2f} of it"
    )


if __name__ == "__main__":
    main()
