# Sensitivity study: pole shifts of every case against the reference (Figs. 15-18), analytic
# pole derivatives checked by finite differences, uncertainty propagation.


rule sensitivity_summary:
    input:
        poles=expand("results/stability/{case}/poles.h5", case=CASE_ROWS),
    output:
        summary="results/sensitivity/summary.csv",
        ranking="results/sensitivity/ranking.csv",
        figures=expand(
            "results/sensitivity/{case}_vs_reference.png",
            case=[c for c in CASE_ROWS if c != REFERENCE_CASE],
        ),
    log:
        "results/logs/sensitivity/summary.log",
    params:
        cases=list(CASE_ROWS),
        reference=REFERENCE_CASE,
        descriptions=CASE_DESCRIPTIONS,
        code=CODE["sensitivity"],
    conda:
        "../envs/lvae.yaml"
    script:
        "../../scripts/sensitivity_summary.py"


rule pole_sensitivity:
    input:
        gaf=lambda wildcards: gaf_of_case(SimpleNamespace(case=REFERENCE_CASE)),
        modes="results/structure/modes.h5",
    output:
        derivatives="results/sensitivity/derivatives.csv",
        uncertainty="results/sensitivity/uncertainty.csv",
        png="results/sensitivity/uncertainty.png",
    log:
        "results/logs/sensitivity/pole_sensitivity.log",
    params:
        case=REFERENCE_CASE,
        variant=lambda wildcards: case_variant(SimpleNamespace(case=REFERENCE_CASE)),
        uncertainty=config["sensitivity"]["uncertainty"],
        flutter=config["flutter"],
        code=CODE["sensitivity"],
    conda:
        "../envs/lvae.yaml"
    script:
        "../../scripts/pole_sensitivity.py"


rule all_sensitivity:
    input:
        rules.sensitivity_summary.output,
        rules.pole_sensitivity.output,
