# Aerodynamic surface and the modes expanded onto it (rigid cross-sections).


rule surface_mesh:
    output:
        "results/mesh/surface.vtu",
    log:
        "results/logs/mesh/surface_mesh.log",
    conda:
        "../envs/lvae.yaml"
    params:
        geometry=VEHICLE["geometry"],
        mesh=config["mesh"],
        code=CODE["mesh"],
    script:
        "../../scripts/surface_mesh.py"


rule modes_on_surface:
    input:
        modes="results/structure/modes.h5",
        surface="results/mesh/surface.vtu",
    output:
        h5="results/mesh/modes_on_surface.h5",
        vtu="results/mesh/modes_on_surface.vtu",
    log:
        "results/logs/mesh/modes_on_surface.log",
    conda:
        "../envs/lvae.yaml"
    params:
        code=CODE["mesh"],
    script:
        "../../scripts/modes_on_surface.py"
