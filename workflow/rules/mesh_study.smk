# Mesh study (config.mesh_study, the paper's Fig. 8): the GAF entries E_nm of one CFD point on
# several surface meshes. Each mesh runs the campaign's own rules (same adapter, same steps)
# under results/mesh_study/<mesh>/, with the campaign's mesh: values and that mesh's overrides,
# and only the forced runs of the entries' driving modes. With mesh_study null nothing here is
# asked for. Its helpers (STUDY, study_*) are in common.smk.
use rule surface_mesh as mesh_study_surface_mesh with:
    output:
        f"{STUDY}/mesh/surface.vtu",
    log:
        "results/logs/mesh_study/{mesh}/surface_mesh.log",
    params:
        geometry=VEHICLE["geometry"],
        mesh=study_mesh_values,
        code=CODE["mesh"],


use rule modes_on_surface as mesh_study_modes_on_surface with:
    input:
        modes="results/structure/modes.h5",
        surface=f"{STUDY}/mesh/surface.vtu",
    output:
        h5=f"{STUDY}/mesh/modes_on_surface.h5",
        vtu=f"{STUDY}/mesh/modes_on_surface.vtu",
    log:
        "results/logs/mesh_study/{mesh}/modes_on_surface.log",


use rule su2_volume_mesh as mesh_study_su2_volume_mesh with:
    input:
        surface=f"{STUDY}/mesh/surface.vtu",
    output:
        f"{STUDY}/mesh/volume.su2",
    log:
        "results/logs/mesh_study/{mesh}/su2_volume_mesh.log",
    params:
        options=study_volume_mesh_params,
        code=CODE["su2_mesh"],


use rule cfd_steady as mesh_study_cfd_steady with:
    input:
        unpack(study_extra_input),
        surface=f"{STUDY}/mesh/surface.vtu",
    output:
        f"{STUDY}/cfd/{{point}}/steady.h5",
    log:
        "results/logs/mesh_study/{mesh}/cfd/{point}/steady.log",
    params:
        flight=flight_of_point,
        adapter=ADAPTER,
        adapter_options=study_adapter_options("steady"),
        code=CODE["cfd"],


use rule cfd_unsteady as mesh_study_cfd_unsteady with:
    input:
        unpack(study_extra_input),
        surface=f"{STUDY}/mesh/surface.vtu",
        modes=f"{STUDY}/mesh/modes_on_surface.h5",
        steady=f"{STUDY}/cfd/{{point}}/steady.h5",
    output:
        cp_history(f"{STUDY}/cfd/{{point}}/mode_{{mode}}/cp.h5"),
    log:
        "results/logs/mesh_study/{mesh}/cfd/{point}/mode_{mode}.log",
    params:
        flight=flight_of_point,
        mode_id=lambda wildcards: wildcards.mode,
        motion={**config["motion"], "store_every": STORE_STRIDE},
        law_code=LAW_CODE,
        adapter=ADAPTER,
        adapter_options=study_adapter_options(),
        code=CODE["cfd"],


use rule project_forces as mesh_study_project_forces with:
    input:
        cp=f"{STUDY}/cfd/{{point}}/mode_{{mode}}/cp.h5",
        steady=f"{STUDY}/cfd/{{point}}/steady.h5",
        surface=f"{STUDY}/mesh/surface.vtu",
        modes=f"{STUDY}/mesh/modes_on_surface.h5",
    output:
        f"{STUDY}/aero/{{point}}/mode_{{mode}}/forces.h5",
    log:
        "results/logs/mesh_study/{mesh}/aero/{point}/mode_{mode}_forces.log",


# the columns of the entries' driving modes only, each the same numbers as the full GAF's
# column from the same forced run (scripts/aero/identify_gaf.py, driving_modes)
use rule identify_gaf as mesh_study_identify_gaf with:
    input:
        forces=expand(
            "results/mesh_study/{{mesh}}/aero/{{point}}/mode_{mode}/forces.h5",
            mode=STUDY_DRIVING,
        ),
    output:
        f"{STUDY}/aero/{{point}}/gaf.h5",
    log:
        "results/logs/mesh_study/{mesh}/aero/{point}/gaf.log",
    params:
        gaf=config["gaf"],
        reference_length_m=config["reference_length_m"],
        speed_m_s=lambda wildcards: POINTS[wildcards.point]["speed_m_s"],
        driving_modes=STUDY_DRIVING,
        code=CODE["gaf"],


rule mesh_study_figure:
    input:
        gafs=expand(
            "results/mesh_study/{mesh}/aero/{{point}}/gaf.h5",
            mesh=MESH_STUDY["meshes"] if MESH_STUDY else [],
        ),
        forces=expand(
            "results/mesh_study/{mesh}/aero/{{point}}/mode_{mode}/forces.h5",
            mesh=MESH_STUDY["meshes"] if MESH_STUDY else [],
            mode=STUDY_DRIVING,
        ),
        surfaces=expand(
            "results/mesh_study/{mesh}/mesh/surface.vtu",
            mesh=MESH_STUDY["meshes"] if MESH_STUDY else [],
        ),
    output:
        [
            report(
                f"results/mesh_study/{{point}}/gaf_{n}_from_{m}.png",
                caption="../report/mesh_study.rst",
                category="Aerodynamics",
                subcategory="mesh study {point}",
                labels={"figure": "Fig. 8 mesh study", "entry": f"E[{n}, {m}]"},
            )
            for n, m in (MESH_STUDY["entries"] if MESH_STUDY else [])
        ],
    log:
        "results/logs/mesh_study/{point}/figure.log",
    conda:
        "../envs/lvae.yaml"
    params:
        meshes=MESH_STUDY["meshes"] if MESH_STUDY else {},
        entries=MESH_STUDY["entries"] if MESH_STUDY else [],
        code=CODE["mesh_study"],
    script:
        "../../scripts/mesh_study/mesh_study_figure.py"


rule all_mesh_study:
    input:
        [
            f"results/mesh_study/{MESH_STUDY['point']}/gaf_{n}_from_{m}.png"
            for n, m in (MESH_STUDY["entries"] if MESH_STUDY else [])
        ],
