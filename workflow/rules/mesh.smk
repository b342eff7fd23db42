# Aerodynamic surface and the modes mapped onto it (config mapping: rigid cross-sections, RBF
# or a user's function), a stage of its own: results/mesh/modes_on_surface.h5/.vtu/.png.


rule surface_mesh:
    output:
        "results/mesh/surface.vtu",
    log:
        "results/logs/mesh/surface_mesh.log",
    # in the main Snakemake process on a cluster too (scripts/common/in_process.py)
    localrule: True
    params:
        geometry=VEHICLE["geometry"],
        mesh=config["mesh"],
        code=CODE["mesh"],
    run:
        run_step("scripts.mesh.surface_mesh", input, output, params, log)


rule modes_on_surface:
    input:
        modes="results/structure/modes.h5",
        surface="results/mesh/surface.vtu",
    output:
        h5="results/mesh/modes_on_surface.h5",
        vtu="results/mesh/modes_on_surface.vtu",
    log:
        "results/logs/mesh/modes_on_surface.log",
    # on a cluster, a short step of the submitting Snakemake (in its own process: the mapping
    # may be a user's code), between the local mode selection and the forced runs
    localrule: True
    conda:
        "../envs/lvae.yaml"
    params:
        mapping=MAPPING.rule_params(),
        mapping_code=MAPPING_CODE,
        code=CODE["mapping"],
    script:
        "../../scripts/mesh/modes_on_surface.py"
