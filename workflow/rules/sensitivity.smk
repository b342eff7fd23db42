# Sensitivity study: pole shifts of every case against the reference (the figure of each case
# against the reference, Figs. 15-18, is drawn by its stability job), analytic pole derivatives
# checked by finite differences, uncertainty propagation.


rule sensitivity_summary:
    input:
        poles=expand("results/stability/{case}/poles.h5", case=CASE_ROWS),
    output:
        summary="results/sensitivity/summary.csv",
        ranking="results/sensitivity/ranking.csv",
    log:
        "results/logs/sensitivity/summary.log",
    # in the main Snakemake process on a cluster too (scripts/common/in_process.py)
    localrule: True
    params:
        cases=list(CASE_ROWS),
        reference=REFERENCE_CASE,
        code=CODE["sensitivity"],
    run:
        run_step("scripts.sensitivity.sensitivity_summary", input, output, params, log)


rule pole_sensitivity:
    input:
        gaf=lambda wildcards: gaf_of_case(SimpleNamespace(case=REFERENCE_CASE)),
        modes="results/structure/modes.h5",
    output:
        derivatives="results/sensitivity/derivatives.csv",
        uncertainty="results/sensitivity/uncertainty.csv",
        png=report(
            "results/sensitivity/uncertainty.png",
            caption="../report/uncertainty.rst",
            category="Sensitivity",
        ),
    log:
        "results/logs/sensitivity/pole_sensitivity.log",
    conda:
        "../envs/lvae.yaml"
    params:
        case=REFERENCE_CASE,
        variant=lambda wildcards: case_variant(SimpleNamespace(case=REFERENCE_CASE)),
        uncertainty=config["sensitivity"]["uncertainty"],
        flutter=config["flutter"],
        code=CODE["sensitivity"],
    script:
        "../../scripts/sensitivity/pole_sensitivity.py"


rule sweep:
    input:
        gafs=lambda wildcards: [
            f"results/aero/{p}/gaf.h5" for p in SWEEPS[wildcards.sweep]["points"]
        ],
        modes="results/structure/modes.h5",
    output:
        poles="results/sensitivity/sweep_{sweep}.csv",
        loo="results/sensitivity/sweep_{sweep}_leave_one_out.csv",
        png=report(
            "results/sensitivity/sweep_{sweep}.png",
            caption="../report/sweep.rst",
            category="Sensitivity",
        ),
        uncertainty="results/sensitivity/sweep_{sweep}_uncertainty.csv",
        margin="results/sensitivity/sweep_{sweep}_margin.csv",
    log:
        "results/logs/sensitivity/sweep_{sweep}.log",
    # scheduling only: the longest analysis jobs first, beside the stability jobs
    priority: 1
    conda:
        "../envs/lvae.yaml"
    params:
        sweep=lambda wildcards: SWEEPS[wildcards.sweep]["sweep"],
        grid=lambda wildcards: SWEEPS[wildcards.sweep]["sweep"]["values"],
        reference_value=lambda wildcards: float(
            CASE_ROWS[REFERENCE_CASE][SWEEPS[wildcards.sweep]["sweep"]["parameter"]]
        ),
        variant=lambda wildcards: case_variant(SimpleNamespace(case=REFERENCE_CASE)),
        margin=config["flutter"]["margin"],
        # the g-method's convergence tolerance, as in the stability rule
        tolerance=config["flutter"]["tolerance"],
        code=CODE["sensitivity"],
    script:
        "../../scripts/sensitivity/sweep.py"


rule all_sensitivity:
    input:
        rules.sensitivity_summary.output,
        expand(
            "results/sensitivity/{case}_vs_reference.png",
            case=[c for c in CASE_ROWS if c != REFERENCE_CASE],
        ),
        rules.pole_sensitivity.output,
        expand("results/sensitivity/sweep_{sweep}.csv", sweep=SWEEPS),
