# SU2 adapter: the volume mesh around the workflow's surface (only needed when cfd.adapter is
# su2; a user's mesh, cfd.options.su2.mesh_file, replaces it). The CFD rules take it as the
# extra input "volume" (cfd_adapters.su2.workflow_extra_input) and pass it as mesh_file.
from cfd_adapters.su2 import (
    check_mesh_file,
    volume_mesh_params,
    workflow_adapter_options,
    workflow_extra_input,
)

if ADAPTER == "su2":
    _checked(check_mesh_file, ADAPTER_OPTIONS)


rule su2_volume_mesh:
    input:
        surface="results/mesh/surface.vtu",
    output:
        "results/mesh/volume.su2",
    log:
        "results/logs/mesh/su2_volume_mesh.log",
    conda:
        "../envs/lvae.yaml"
    params:
        options=volume_mesh_params(config["cfd"]["options"].get("su2", {})),
        code=CODE["su2_mesh"],
    script:
        "../../cfd_adapters/su2_mesh.py"
