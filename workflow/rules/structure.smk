# Structural stage: free-free stick model or imported FE modes -> all FE modes -> selected modes.
from scripts.structure.fe_import import check_against_geometry, source_files

# an imported model is checked against the vehicle geometry (units, length) at parse time
_checked(check_against_geometry, VEHICLE["structure"], VEHICLE["geometry"])


rule fe_modes:
    input:
        # the imported FE files (punch, grids, f06 or neutral); none for the stick model
        lambda wildcards: source_files(VEHICLE["structure"]),
    output:
        "results/structure/fe_modes.h5",
    log:
        "results/logs/structure/fe_modes.log",
    conda:
        "../envs/lvae.yaml"
    params:
        structure=VEHICLE["structure"],
        geometry=VEHICLE["geometry"],
        code=CODE["structure"],
    script:
        "../../scripts/structure/fe_modes.py"


rule select_modes:
    input:
        "results/structure/fe_modes.h5",
    output:
        "results/structure/modes.h5",
    log:
        "results/logs/structure/select_modes.log",
    # in the main Snakemake process on a cluster too (scripts/common/in_process.py)
    localrule: True
    params:
        selection=config["selection"],
        expected=MODE_IDS,
        code=CODE["structure"],
    run:
        run_step("scripts.structure.select_modes", input, output, params, log)
