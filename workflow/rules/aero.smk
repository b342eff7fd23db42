# Aerodynamic post-processing: steady subtraction, projection on the modes (Eq. 10), GAF (Eq. 12).
# With motion.excitation: simultaneous the GAF comes from the one run of all modes per point;
# with mirror_pairs a paired mode's forces come from its pair's run.


# one job per forced run: the steady part removed from its Cp history and the rest projected
# on every mode (nothing written between the two: the Cp history is read once)
rule project_forces:
    input:
        cp=cp_of_mode,
        steady="results/cfd/{point}/steady.h5",
        surface="results/mesh/surface.vtu",
        modes="results/mesh/modes_on_surface.h5",
    output:
        "results/aero/{point}/mode_{mode}/forces.h5",
    log:
        "results/logs/aero/{point}/mode_{mode}_forces.log",
    # scheduling only (README, Performance): every point's CFD and GAF first
    priority: 2
    # in the main Snakemake process on a cluster too (scripts/common/in_process.py)
    localrule: True
    params:
        mode_id=lambda wildcards: wildcards.mode,
        steady_pressure_term=config["gaf"]["steady_pressure_term"],
        code=CODE["forces"],
    run:
        run_step("scripts.aero.project_forces", input, output, params, log)


# the one forced run of all modes (motion.excitation: simultaneous), subtracted and projected
# on every mode as a per-mode run; identify_gaf separates the inputs
use rule project_forces as project_forces_simultaneous with:
    input:
        cp="results/cfd/{point}/simultaneous/cp.h5",
        steady="results/cfd/{point}/steady.h5",
        surface="results/mesh/surface.vtu",
        modes="results/mesh/modes_on_surface.h5",
    output:
        "results/aero/{point}/simultaneous/forces.h5",
    log:
        "results/logs/aero/{point}/simultaneous_forces.log",
    params:
        mode_id=None,
        steady_pressure_term=config["gaf"]["steady_pressure_term"],
        code=CODE["forces"],


# cfd.batch: point: every projection of a point in one job (each forced run read once)
if BATCH_POINT:

    ruleorder: project_forces_of_point > project_forces

    rule project_forces_of_point:
        input:
            cp=[f"results/cfd/{{point}}/{d}/cp.h5" for d in RUN_DIRS],
            steady="results/cfd/{point}/steady.h5",
            surface="results/mesh/surface.vtu",
            modes="results/mesh/modes_on_surface.h5",
        output:
            [f"results/aero/{{point}}/mode_{m}/forces.h5" for m in MODE_IDS],
        log:
            "results/logs/aero/{point}/forces.log",
        # scheduling only (README, Performance): every point's CFD and GAF first
        priority: 2
        # in the main Snakemake process on a cluster too (scripts/common/in_process.py)
        localrule: True
        params:
            mode_ids=MODE_IDS,
            run_of_output=RUN_OF_MODE,
            steady_pressure_term=config["gaf"]["steady_pressure_term"],
            code=CODE["forces"],
        run:
            run_step("scripts.aero.project_forces", input, output, params, log)

    ruleorder: project_forces_of_point_second_amplitude > project_forces_second_amplitude

    use rule project_forces_of_point as project_forces_of_point_second_amplitude with:
        input:
            cp=[f"results/cfd/{{point}}/{d}/cp_linearity.h5" for d in RUN_DIRS],
            steady="results/cfd/{point}/steady.h5",
            surface="results/mesh/surface.vtu",
            modes="results/mesh/modes_on_surface.h5",
        output:
            [f"results/aero/{{point}}/mode_{m}/forces_linearity.h5" for m in MODE_IDS],
        log:
            "results/logs/aero/{point}/forces_linearity.log",


rule identify_gaf:
    input:
        forces=forces_of_point,
    output:
        "results/aero/{point}/gaf.h5",
    log:
        "results/logs/aero/{point}/gaf.log",
    # scheduling only (README, Performance): every point's CFD and GAF first
    priority: 2
    # in the main Snakemake process on a cluster too (scripts/common/in_process.py)
    localrule: True
    params:
        gaf=config["gaf"],
        reference_length_m=config["reference_length_m"],
        speed_m_s=lambda wildcards: POINTS[wildcards.point]["speed_m_s"],
        code=CODE["gaf"],
    run:
        run_step("scripts.aero.identify_gaf", input, output, params, log)


rule all_gaf:
    input:
        expand("results/aero/{point}/gaf.h5", point=POINTS),


# the forced runs at the second amplitude through the same subtraction and projection, so that
# the check reads forces (the Cp histories may be temp files: storage.keep_cp_histories)
use rule project_forces as project_forces_second_amplitude with:
    input:
        cp=lambda wildcards: cp_of_mode(wildcards, "cp_linearity.h5"),
        steady="results/cfd/{point}/steady.h5",
        surface="results/mesh/surface.vtu",
        modes="results/mesh/modes_on_surface.h5",
    output:
        "results/aero/{point}/mode_{mode}/forces_linearity.h5",
    log:
        "results/logs/aero/{point}/mode_{mode}_forces_linearity.log",


rule linearity_check:
    input:
        forces=expand(
            "results/aero/{{point}}/mode_{mode}/forces_linearity.h5", mode=MODE_IDS
        ),
        gaf="results/aero/{point}/gaf.h5",
    output:
        "results/aero/{point}/linearity.csv",
    log:
        "results/logs/aero/{point}/linearity.log",
    # in the main Snakemake process on a cluster too (scripts/common/in_process.py)
    localrule: True
    params:
        gaf=config["gaf"],
        reference_length_m=config["reference_length_m"],
        speed_m_s=lambda wildcards: POINTS[wildcards.point]["speed_m_s"],
        code=CODE["gaf"],
    run:
        run_step("scripts.aero.linearity", input, output, params, log)


rule all_linearity:
    input:
        expand("results/aero/{point}/linearity.csv", point=POINTS),
