# Structural stage: free-free stick model -> all FE modes -> selected modes.


rule fe_modes:
    output:
        "results/structure/fe_modes.h5",
    log:
        "results/logs/structure/fe_modes.log",
    conda:
        "../envs/lvae.yaml"
    params:
        structure=VEHICLE["structure"],
        code=CODE_VERSION,
    script:
        "../../scripts/fe_modes.py"


rule select_modes:
    input:
        "results/structure/fe_modes.h5",
    output:
        "results/structure/modes.h5",
    log:
        "results/logs/structure/select_modes.log",
    conda:
        "../envs/lvae.yaml"
    params:
        selection=config["selection"],
        expected=MODE_IDS,
        code=CODE_VERSION,
    script:
        "../../scripts/select_modes.py"
