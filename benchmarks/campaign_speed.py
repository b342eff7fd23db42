"""Speed of the workflow as a user meets it (issue 11, item 3): the default campaign cold, a
rerun with nothing to do, a density-only change of one case, and the dry run of a campaign of
many flight points; each beside baselines measured in the same run on the same machine:

* ``floor``: Snakemake's own start-up, a dry run of a Snakefile with one empty rule (what any
  call of ``snakemake`` costs before it reads this workflow);
* ``one job``: a Snakefile with one rule whose script imports numpy and h5py and writes one
  HDF5 file (what each job of a workflow costs at least: a Python process and its imports).

    .venv/bin/python benchmarks/campaign_speed.py [--points 200] [--cores 2] [--repeats 5]
        [--skip-cold] [--keep DIR]

The cold run also gives the CPU time of each rule's jobs (summed over its jobs), recorded by a
``sitecustomize`` module put on the jobs' PYTHONPATH for this run only: where the time goes.

Wall times are in seconds and CPU times (user + system, this process's children) too; the
ratios to the baselines are what carries from one machine to another. The table goes to
stdout and to benchmarks/results/campaign_speed.txt.
"""

from __future__ import annotations

import argparse
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd

from scripts.common.in_process import steps_in_rules

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "benchmarks/results/campaign_speed.txt"

FLOOR_SNAKEFILE = "rule all:\n    output: 'done.txt'\n    shell: 'touch {output}'\n"
ONE_JOB_SNAKEFILE = "rule all:\n    output: 'one.h5'\n    script: 'one_job.py'\n"
ONE_JOB_SCRIPT = (
    "import h5py\nimport numpy as np\n\n"
    "with h5py.File(snakemake.output[0], 'w') as f:\n    f['x'] = np.arange(10.0)\n"
)


# recorded in every Python process of the cold run (the job scripts): its script and CPU time
USAGE_HOOK = """
import atexit, os, resource, sys


def _usage():
    r = resource.getrusage(resource.RUSAGE_SELF)
    name = os.path.basename(sys.argv[0]) if sys.argv and sys.argv[0] else "?"
    with open(os.environ["CAMPAIGN_SPEED_USAGE"], "a") as f:
        f.write(f"{name}\\t{r.ru_utime + r.ru_stime:.3f}\\n")


atexit.register(_usage)
"""


def _per_rule(usage: Path) -> list[tuple[str, int, float]]:
    """(script, jobs, CPU s) of the jobs of the cold run, most CPU first (Snakemake writes each
    job's script as .snakemake/scripts/tmpXXXX.<script>.py)."""
    acc: dict[str, list] = {}
    for line in usage.read_text().splitlines():
        name, cpu = line.rsplit("\t", 1)
        name = re.sub(r"^tmp\w+\.", "", name)
        if name in ("__main__.py", "-c", "?"):
            continue  # Snakemake itself, or a child that is no job script
        a = acc.setdefault(name, [0, 0.0])
        a[0] += 1
        a[1] += float(cpu)
    return sorted(((n, k, c) for n, (k, c) in acc.items()), key=lambda r: -r[2])


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _snakemake(*args, cwd, snakefile=ROOT / "Snakefile", env=None) -> tuple[float, float, str]:
    """(wall s, CPU s, output) of one ``snakemake`` command."""
    cmd = [sys.executable, "-m", "snakemake", "--snakefile", str(snakefile), *args]
    env = {**os.environ, **(env or {}), "HDF5_USE_FILE_LOCKING": "FALSE"}
    cpu, t = _children_cpu(), time.perf_counter()
    res = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, env=env)
    wall, cpu = time.perf_counter() - t, _children_cpu() - cpu
    if res.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{res.stderr[-3000:]}")
    return wall, cpu, res.stdout + res.stderr


def _median_run(runs: list[tuple[float, float, str]]) -> tuple[float, float, str]:
    """The run of median wall time (the lower middle one of an even count)."""
    return sorted(runs, key=lambda r: r[0])[(len(runs) - 1) // 2]


def _steps(out: str) -> int:
    """Jobs a run executed (Snakemake's last ``i of n steps`` line), 0 for nothing to do."""
    found = re.findall(r"(\d+) of (\d+) steps", out)
    return int(found[-1][1]) if found else 0


def _planned(out: str) -> int:
    """Jobs a dry run plans (its job-stats total)."""
    found = re.findall(r"^total\s+(\d+)", out, re.M)
    return int(found[-1]) if found else 0


def _many_points(n: int, path: Path) -> None:
    """The default cases table with points added up to ``n`` cases: Mach 0.70-0.95 by
    incidence 0-2 deg, each a CFD point of its own, the reference point's speed scaled with the
    Mach number (same temperature)."""
    cases = pd.read_csv(ROOT / "config/flight_points.tsv", sep="\t", comment="#", dtype=str)
    n_add = max(n - len(cases), 0)
    n_alpha = 5
    n_mach = -(-n_add // n_alpha)
    rows = []
    for i in range(n_mach):
        mach = 0.70 + 0.25 * i / max(n_mach - 1, 1)
        for j in range(n_alpha):
            if len(rows) == n_add:
                break
            rows.append(
                {
                    "case": f"p{len(rows):04d}",
                    "mach": f"{mach:.5f}",
                    "alpha_deg": f"{0.5 * j + 0.25:g}",
                    "speed_m_s": f"{287.03 * mach / 0.855:.4f}",
                    "density_kg_m3": "0.842",
                }
            )
    pd.concat([cases, pd.DataFrame(rows)]).to_csv(path, sep="\t", index=False)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=200, help="flight points of the dry run")
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--skip-cold", action="store_true", help="no cold run of the campaign")
    ap.add_argument("--keep", type=Path, help="move the default campaign's folder here at the end")
    ap.add_argument(
        "--repeats",
        type=int,
        default=5,
        help="times the no-op rerun (each after a start-up baseline) and the density change "
        "are measured (medians shown)",
    )
    args = ap.parse_args(argv)
    rows: list[tuple[str, float, float, int, str]] = []
    repeat_note = ""
    with tempfile.TemporaryDirectory(prefix="campaign_speed_") as tmp:
        tmp = Path(tmp)
        # baselines
        (tmp / "floor").mkdir()
        (tmp / "floor/Snakefile").write_text(FLOOR_SNAKEFILE)
        floor = _snakemake("-n", cwd=tmp / "floor", snakefile=tmp / "floor/Snakefile")
        rows.append(("floor: Snakemake start-up (dry run, one rule)", *floor[:2], 1, ""))
        (tmp / "one").mkdir()
        (tmp / "one/Snakefile").write_text(ONE_JOB_SNAKEFILE)
        (tmp / "one/one_job.py").write_text(ONE_JOB_SCRIPT)
        one = _snakemake("-c1", cwd=tmp / "one", snakefile=tmp / "one/Snakefile")
        rows.append(("one job: a script importing numpy, h5py", *one[:2], 1, ""))
        run = tmp / "run"
        run.mkdir()
        base = ["--directory", str(run)]
        dry = _snakemake("-n", *base, cwd=ROOT)
        rows.append(("default campaign: dry run", *dry[:2], _planned(dry[2]), ""))
        per_rule = []
        if not args.skip_cold:
            hook = tmp / "hook"
            hook.mkdir()
            (hook / "sitecustomize.py").write_text(USAGE_HOOK)
            usage = tmp / "usage.tsv"
            usage.touch()
            path = os.pathsep.join(p for p in (str(hook), os.environ.get("PYTHONPATH")) if p)
            cold = _snakemake(
                f"-c{args.cores}",
                *base,
                cwd=ROOT,
                env={"PYTHONPATH": path, "CAMPAIGN_SPEED_USAGE": str(usage)},
            )
            per_rule = _per_rule(usage)
            what = f"default campaign: cold, {args.cores} cores"
            rows.append((what, *cold[:2], _steps(cold[2]), "< 30 s"))
            # the no-op is at Snakemake's start-up plus a fraction of a second: measured
            # several times, each right after a start-up baseline, so that both see the same
            # load of the machine
            noops, floors = [], [floor]
            for _ in range(max(args.repeats, 1)):
                floors.append(
                    _snakemake("-n", cwd=tmp / "floor", snakefile=tmp / "floor/Snakefile")
                )
                noops.append(_snakemake(f"-c{args.cores}", *base, cwd=ROOT))
                assert _steps(noops[-1][2]) == 0, noops[-1][2][-2000:]
            noop = _median_run(noops)
            what = f"default campaign: rerun, nothing to do (median of {len(noops)})"
            rows.append((what, *noop[:2], 0, "< 2 s"))
            floor = _median_run(floors)
            rows[0] = (f"floor: Snakemake start-up, median of {len(floors)}", *floor[:2], 1, "")
            repeat_note = (
                f"rerun with nothing to do, each run: {', '.join(f'{r[0]:.2f}' for r in noops)} "
                f"s; start-up baseline before each: "
                f"{', '.join(f'{r[0]:.2f}' for r in floors[1:])} s (first: {floors[0][0]:.2f})"
            )
            # one case's density changed, as often (each time to another value than the run
            # before, so that each reruns that case's steps): a single run of a few seconds
            # moves with the machine's load as much as the no-op does
            cases = pd.read_csv(ROOT / "config/flight_points.tsv", sep="\t", comment="#", dtype=str)
            changes = []
            for i in range(max(args.repeats, 1)):
                cases.loc[cases["case"] == "density_+15", "density_kg_m3"] = ("0.95", "0.96")[i % 2]
                cases.to_csv(tmp / "density.tsv", sep="\t", index=False)
                changes.append(
                    _snakemake(
                        f"-c{args.cores}",
                        *base,
                        "--config",
                        f"cases={tmp / 'density.tsv'}",
                        cwd=ROOT,
                    )
                )
                assert _steps(changes[-1][2]) > 0, changes[-1][2][-2000:]
            dens = _median_run(changes)
            what = f"default campaign: one case's density changed (median of {len(changes)})"
            rows.append((what, *dens[:2], _steps(dens[2]), "< 5 s"))
            repeat_note += "\none case's density changed, each run: " + ", ".join(
                f"{r[0]:.2f} s ({_steps(r[2])} steps)" for r in changes
            )
        many = tmp / "many"
        many.mkdir()
        _many_points(args.points, many / "cases.tsv")
        big = _snakemake(
            "-n", "--directory", str(many), "--config", f"cases={many / 'cases.tsv'}", cwd=ROOT
        )
        rows.append(
            (f"{args.points}-point campaign: dry run", *big[:2], _planned(big[2]), "< 30 s")
        )
        if args.keep and not args.skip_cold:
            shutil.move(run, args.keep)
    f_wall, j_wall = rows[0][1], rows[1][1]
    lines = [
        f"{'what':60s} {'wall s':>8s} {'CPU s':>8s} {'jobs':>6s} {'/ floor':>8s} "
        f"{'/ one job':>9s}  target (issue 11)"
    ]
    for what, wall, cpu, jobs, target in rows:
        lines.append(
            f"{what:60s} {wall:8.2f} {cpu:8.2f} {jobs:6d} {wall / f_wall:8.2f} "
            f"{wall / j_wall:9.2f}  {target}"
        )
    if repeat_note:
        lines += ["", repeat_note]
    if per_rule:
        total = sum(c for _, _, c in per_rule)
        cold_wall, cold_cpu = next((w, c) for what, w, c, _, _ in rows if ": cold," in what)
        lines += [
            "",
            f"cold run: its CPU over {args.cores} cores, {cold_cpu / args.cores:.2f} s, against "
            f"{cold_wall:.2f} s of wall ({cold_cpu / args.cores / cold_wall:.0%}: the share of the "
            "wall time both cores were busy, at most; near 100 % the run is bound by its CPU, "
            "which only less work shortens)",
        ]
        lines += ["", f"cold run, CPU time of the job scripts ({total:.1f} s in all):"]
        lines += [
            f"  {n:34s} {k:4d} jobs {c:8.1f} s {100 * c / total:5.1f} %" for n, k, c in per_rule
        ]
        in_process = sorted(
            {
                m.rsplit(".", 1)[-1] + ".py"
                for smk in (ROOT / "workflow/rules").glob("*.smk")
                for m in steps_in_rules(smk.read_text())
            }
        )
        lines += [
            f"  the other {cold_cpu - total:.1f} s: Snakemake's own process, its start-up and "
            "scheduling and the steps it runs in its threads (scripts/common/in_process.py: "
            + ", ".join(in_process)
            + ")"
        ]
    text = "\n".join(lines)
    print(text)
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(
        "# .venv/bin/python benchmarks/campaign_speed.py "
        + " ".join(argv if argv is not None else sys.argv[1:])
        + f"\n# {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f} at the end\n"
        + text
        + "\n"
    )


if __name__ == "__main__":
    main()
