# Flutter eigenanalysis per case (g-method on the GAF of the case's CFD point), every pole
# judged against the GAF's uncertainty (and the linearity check's, with stability.use_linearity).


rule stability:
    input:
        gaf=gaf_of_case,
        modes="results/structure/modes.h5",
        linearity=linearity_of_case,
    output:
        poles="results/stability/{case}/poles.csv",
        eigenvectors="results/stability/{case}/eigenvectors.csv",
        png=report(
            "results/stability/{case}/poles.png",
            caption="../report/poles.rst",
            category="Stability",
            subcategory="{case}",
            labels={"figure": "poles"},
        ),
        h5="results/stability/{case}/poles.h5",
        eigenvectors_png=report(
            "results/stability/{case}/eigenvectors.png",
            caption="../report/eigenvectors.rst",
            category="Stability",
            subcategory="{case}",
            labels={"figure": "eigenvectors"},
        ),
    log:
        "results/logs/stability/{case}.log",
    conda:
        "../envs/lvae.yaml"
    params:
        case=lambda wildcards: wildcards.case,
        variant=case_variant,
        flutter={
            k: config["flutter"][k] for k in ("method", "tolerance", "sweep_points")
        },
        judgement=config["stability"],
        code=CODE["stability"],
    script:
        "../../scripts/stability/stability.py"


rule all_flutter:
    input:
        expand("results/stability/{case}/poles.csv", case=CASE_ROWS),
        expand("results/stability/{case}/poles.png", case=CASE_ROWS),
