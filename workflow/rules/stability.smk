# Flutter eigenanalysis per case (g-method on the GAF of the case's CFD point), every pole
# judged against the GAF's uncertainty (and the linearity check's, with stability.use_linearity).
# One job per case draws the case's figures too, its poles against the reference's among them
# (the form of the paper's Figs. 15-18): a change of one case reruns that one job.

STABILITY_FLUTTER = {
    k: config["flutter"][k] for k in ("method", "tolerance", "sweep_points")
}
# (a campaign of the reference case alone: a pattern that matches nothing, "(?!)"; an empty one
# would be no constraint)
NON_REFERENCE_CASES = (
    "|".join(re.escape(c) for c in CASE_ROWS if c != REFERENCE_CASE) or "(?!)"
)


rule stability_reference:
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
    wildcard_constraints:
        case=re.escape(REFERENCE_CASE),
    conda:
        "../envs/lvae.yaml"
    params:
        case=lambda wildcards: wildcards.case,
        variant=case_variant,
        flutter=STABILITY_FLUTTER,
        judgement=config["stability"],
        code=CODE["stability"],
    script:
        "../../scripts/stability/stability.py"


# every other case: the same step, with the reference's poles for the comparison figure
rule stability:
    input:
        gaf=gaf_of_case,
        modes="results/structure/modes.h5",
        linearity=linearity_of_case,
        reference=f"results/stability/{REFERENCE_CASE}/poles.h5",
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
        comparison=report(
            "results/sensitivity/{case}_vs_reference.png",
            caption="../report/sensitivity_case.rst",
            category="Sensitivity",
            subcategory="cases against the reference",
            labels={"case": "{case}"},
        ),
    log:
        "results/logs/stability/{case}.log",
    wildcard_constraints:
        case=NON_REFERENCE_CASES,
    conda:
        "../envs/lvae.yaml"
    params:
        case=lambda wildcards: wildcards.case,
        variant=case_variant,
        flutter=STABILITY_FLUTTER,
        judgement=config["stability"],
        comparison_title=lambda wildcards: (
            f"{wildcards.case} vs {REFERENCE_CASE}: {CASE_DESCRIPTIONS[wildcards.case]}"
        ),
        code=CODE["stability"],
    script:
        "../../scripts/stability/stability.py"


rule all_flutter:
    input:
        expand("results/stability/{case}/poles.csv", case=CASE_ROWS),
        expand("results/stability/{case}/poles.png", case=CASE_ROWS),
