# Flutter eigenanalysis per case (g-method on the GAF of the case's CFD point), every pole
# judged against the GAF's uncertainty (and the linearity check's, with stability.use_linearity).
# One job per case draws the case's figures too, its poles against the reference's among them
# (the form of the paper's Figs. 15-18): a change of one case reruns that one job. The reference
# case's job is stability_reference; every other case's, stability, also reads the reference's
# poles. The reference case's job goes first (priority 2, as the CFD chain's): seven jobs wait for
# it, and the figures and sweeps, which wait for nothing, then fill the cores around them.

# (a campaign of the reference case alone: a pattern that matches nothing, "(?!)"; an empty one
# would be no constraint)
NON_REFERENCE_CASES = (
    "|".join(re.escape(c) for c in CASE_ROWS if c != REFERENCE_CASE) or "(?!)"
)
STABILITY_INPUT = dict(
    gaf=gaf_of_case,
    modes="results/structure/modes.h5",
    linearity=linearity_of_case,
)
STABILITY_OUTPUT = dict(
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
)
STABILITY_PARAMS = dict(
    case=lambda wildcards: wildcards.case,
    variant=case_variant,
    flutter={k: config["flutter"][k] for k in ("method", "tolerance", "sweep_points")},
    judgement=config["stability"],
    code=CODE["stability"],
)


rule stability_reference:
    input:
        **STABILITY_INPUT,
    output:
        **STABILITY_OUTPUT,
    log:
        "results/logs/stability/{case}.log",
    wildcard_constraints:
        case=re.escape(REFERENCE_CASE),
    priority: 2
    conda:
        "../envs/lvae.yaml"
    params:
        **STABILITY_PARAMS,
    script:
        "../../scripts/stability/stability.py"


rule stability:
    input:
        **STABILITY_INPUT,
        reference=f"results/stability/{REFERENCE_CASE}/poles.h5",
    output:
        **STABILITY_OUTPUT,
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
        **STABILITY_PARAMS,
        comparison_title=lambda wildcards: (
            f"{wildcards.case} vs {REFERENCE_CASE}: {CASE_DESCRIPTIONS[wildcards.case]}"
        ),
    script:
        "../../scripts/stability/stability.py"


rule all_flutter:
    input:
        expand("results/stability/{case}/poles.csv", case=CASE_ROWS),
        expand("results/stability/{case}/poles.png", case=CASE_ROWS),
