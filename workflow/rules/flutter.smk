# Issue 4: rational approximation and state space, flutter margin, external GAFs.


rule rfa:
    input:
        gaf=gaf_of_case,
        modes="results/structure/modes.h5",
        poles="results/stability/{case}/poles.h5",
    output:
        h5="results/stability/{case}/rfa.h5",
        poles="results/stability/{case}/rfa_poles.csv",
    log:
        "results/logs/stability/{case}_rfa.log",
    conda:
        "../envs/lvae.yaml"
    params:
        case=lambda wildcards: wildcards.case,
        variant=case_variant,
        rfa=config["flutter"]["rfa"],
        code=CODE["flutter"],
    script:
        "../../scripts/flutter/rfa.py"


rule flutter_margin:
    input:
        gaf=gaf_of_case,
        modes="results/structure/modes.h5",
    output:
        margin="results/stability/{case}/margin.csv",
        sweep="results/stability/{case}/margin_sweep.csv",
        vg=report(
            "results/stability/{case}/vg.png",
            caption="../report/margin_vg.rst",
            category="Flutter margin",
            subcategory="{case}",
            labels={"figure": "V-g"},
        ),
        vf=report(
            "results/stability/{case}/vf.png",
            caption="../report/margin_vf.rst",
            category="Flutter margin",
            subcategory="{case}",
            labels={"figure": "V-f"},
        ),
        rootlocus=report(
            "results/stability/{case}/rootlocus.png",
            caption="../report/margin_rootlocus.rst",
            category="Flutter margin",
            subcategory="{case}",
            labels={"figure": "root locus"},
        ),
    log:
        "results/logs/stability/{case}_margin.log",
    conda:
        "../envs/lvae.yaml"
    params:
        case=lambda wildcards: wildcards.case,
        variant=case_variant,
        margin=config["flutter"]["margin"],
        tolerance=config["flutter"]["tolerance"],
        code=CODE["flutter"],
    script:
        "../../scripts/flutter/flutter_margin.py"


rule all_rfa:
    input:
        expand("results/stability/{case}/rfa_poles.csv", case=CASE_ROWS),


rule all_margin:
    input:
        expand("results/stability/{case}/margin.csv", case=CASE_ROWS),


EXTERNAL_GAF = config["flutter"]["external_gaf"]
EXTERNAL_NAME = Path(EXTERNAL_GAF).stem if EXTERNAL_GAF else None
if EXTERNAL_GAF:
    # its layout and content are checked before any job runs (a small file)
    from scripts.flutter.external_gaf import read_external

    _checked(read_external, str(_workflow_file(EXTERNAL_GAF)))


rule external_gaf_stability:
    input:
        gaf=lambda wildcards: str(_workflow_file(EXTERNAL_GAF)),
    output:
        poles="results/external/{name}/poles.csv",
        eigenvectors="results/external/{name}/eigenvectors.csv",
        eigenvectors_png=report(
            "results/external/{name}/eigenvectors.png",
            caption="../report/external.rst",
            category="External GAF",
            labels={"GAF": "{name}", "figure": "eigenvectors"},
        ),
        methods="results/external/{name}/methods.csv",
        rfa="results/external/{name}/rfa.h5",
        rfa_poles="results/external/{name}/rfa_poles.csv",
        margin="results/external/{name}/margin.csv",
        sweep="results/external/{name}/margin_sweep.csv",
        vg=report(
            "results/external/{name}/vg.png",
            caption="../report/external.rst",
            category="External GAF",
            labels={"GAF": "{name}", "figure": "V-g"},
        ),
        vf=report(
            "results/external/{name}/vf.png",
            caption="../report/external.rst",
            category="External GAF",
            labels={"GAF": "{name}", "figure": "V-f"},
        ),
        rootlocus=report(
            "results/external/{name}/rootlocus.png",
            caption="../report/external.rst",
            category="External GAF",
            labels={"GAF": "{name}", "figure": "root locus"},
        ),
    log:
        "results/logs/external/{name}.log",
    conda:
        "../envs/lvae.yaml"
    params:
        flutter=config["flutter"],
        code=CODE["flutter"],
    script:
        "../../scripts/flutter/external_gaf.py"


rule external_stability:
    input:
        (
            expand("results/external/{name}/margin.csv", name=EXTERNAL_NAME)
            if EXTERNAL_GAF
            else []
        ),
