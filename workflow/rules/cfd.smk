# CFD through the configured adapter: one steady solve per point, one forced run per mode
# (motion.excitation: per_mode), one forced run of all modes (simultaneous) or one per pair of
# a pitch and a yaw mode (mirror_pairs).


rule cfd_steady:
    input:
        unpack(lambda wildcards: workflow_extra_input(ADAPTER, ADAPTER_OPTIONS)),
        surface="results/mesh/surface.vtu",
    output:
        "results/cfd/{point}/steady.h5",
    log:
        "results/logs/cfd/{point}/steady.log",
    # scheduling only (README, Performance): every point's CFD and GAF first
    priority: 2
    conda:
        "../envs/lvae.yaml"
    threads: cfd_resources("steady")["threads"]
    resources:
        mem_mb=cfd_resources("steady")["mem_mb"],
        runtime=cfd_resources("steady")["runtime_min"],
        tasks=cfd_resources("steady")["mpi_tasks"],
    params:
        flight=flight_of_point,
        adapter=ADAPTER,
        adapter_options=workflow_adapter_options(ADAPTER, ADAPTER_OPTIONS, "steady"),
        code=CODE["cfd"],
    script:
        "../../scripts/cfd/cfd_steady.py"


rule cfd_unsteady:
    input:
        unpack(lambda wildcards: workflow_extra_input(ADAPTER, ADAPTER_OPTIONS)),
        surface="results/mesh/surface.vtu",
        modes="results/mesh/modes_on_surface.h5",
        steady="results/cfd/{point}/steady.h5",
    output:
        cp_history("results/cfd/{point}/mode_{mode}/cp.h5"),
    log:
        "results/logs/cfd/{point}/mode_{mode}.log",
    # scheduling only (README, Performance): every point's CFD and GAF first
    priority: 2
    conda:
        "../envs/lvae.yaml"
    threads: cfd_resources("unsteady")["threads"]
    resources:
        mem_mb=cfd_resources("unsteady")["mem_mb"],
        runtime=cfd_resources("unsteady")["runtime_min"],
        tasks=cfd_resources("unsteady")["mpi_tasks"],
    params:
        flight=flight_of_point,
        mode_id=lambda wildcards: wildcards.mode,
        motion=MOTION_LAW,
        law_code=LAW_CODE,
        adapter=ADAPTER,
        adapter_options=workflow_adapter_options(ADAPTER, ADAPTER_OPTIONS),
        code=CODE["cfd"],
    script:
        "../../scripts/cfd/cfd_unsteady.py"


use rule cfd_unsteady as cfd_unsteady_second_amplitude with:
    output:
        cp_history("results/cfd/{point}/mode_{mode}/cp_linearity.h5"),
    log:
        "results/logs/cfd/{point}/mode_{mode}_linearity.log",
    params:
        flight=flight_of_point,
        mode_id=lambda wildcards: wildcards.mode,
        motion=MOTION_LAW_SECOND,
        law_code=LAW_CODE,
        adapter=ADAPTER,
        adapter_options=workflow_adapter_options(ADAPTER, ADAPTER_OPTIONS),
        code=CODE["cfd"],


# all modes in one run: mode m's pulse shifted by m pulse spacings
# (scripts/cfd/motion.py Excitation)
use rule cfd_unsteady as cfd_simultaneous with:
    output:
        cp_history("results/cfd/{point}/simultaneous/cp.h5"),
    log:
        "results/logs/cfd/{point}/simultaneous.log",
    resources:
        mem_mb=cfd_resources("unsteady")["mem_mb"],
        runtime=simultaneous_runtime_min(),
        tasks=cfd_resources("unsteady")["mpi_tasks"],
    params:
        flight=flight_of_point,
        mode_id=",".join(MODE_IDS),
        mode_ids=MODE_IDS,
        motion=MOTION_LAW,
        excitation=EXCITATION_PARAMS,
        law_code=LAW_CODE,
        adapter=ADAPTER,
        adapter_options=workflow_adapter_options(ADAPTER, ADAPTER_OPTIONS),
        code=CODE["cfd"],


# a pitch mode and a yaw mode in one run, x = x0 + (Psi_p + Psi_y) q(t) (scripts/mesh/mirror.py)
use rule cfd_unsteady as cfd_mirror_pair with:
    output:
        cp_history("results/cfd/{point}/pair_{pair}/cp.h5"),
    log:
        "results/logs/cfd/{point}/pair_{pair}.log",
    params:
        flight=flight_of_point,
        mode_id=lambda wildcards: wildcards.pair,
        mode_ids=lambda wildcards: wildcards.pair.split("+"),
        motion=MOTION_LAW,
        excitation=EXCITATION_PARAMS,
        law_code=LAW_CODE,
        adapter=ADAPTER,
        adapter_options=workflow_adapter_options(ADAPTER, ADAPTER_OPTIONS),
        code=CODE["cfd"],


use rule cfd_mirror_pair as cfd_mirror_pair_second_amplitude with:
    output:
        cp_history("results/cfd/{point}/pair_{pair}/cp_linearity.h5"),
    log:
        "results/logs/cfd/{point}/pair_{pair}_linearity.log",
    params:
        flight=flight_of_point,
        mode_id=lambda wildcards: wildcards.pair,
        mode_ids=lambda wildcards: wildcards.pair.split("+"),
        motion=MOTION_LAW_SECOND,
        excitation=EXCITATION_PARAMS,
        law_code=LAW_CODE,
        adapter=ADAPTER,
        adapter_options=workflow_adapter_options(ADAPTER, ADAPTER_OPTIONS),
        code=CODE["cfd"],


# cfd.batch: point (the surrogate by default): every forced run of a point in one job, the same
# files as the per-run rules above, which it takes the place of
if BATCH_POINT:

    ruleorder: cfd_forced_runs_of_point > cfd_unsteady
    ruleorder: cfd_forced_runs_of_point > cfd_mirror_pair

    rule cfd_forced_runs_of_point:
        input:
            unpack(lambda wildcards: workflow_extra_input(ADAPTER, ADAPTER_OPTIONS)),
            surface="results/mesh/surface.vtu",
            modes="results/mesh/modes_on_surface.h5",
            steady="results/cfd/{point}/steady.h5",
        output:
            [cp_history(f"results/cfd/{{point}}/{d}/cp.h5") for d in RUN_DIRS],
        log:
            "results/logs/cfd/{point}/forced_runs.log",
        # scheduling only (README, Performance): every point's CFD and GAF first
        priority: 2
        conda:
            "../envs/lvae.yaml"
        threads: cfd_resources("unsteady")["threads"]
        resources:
            mem_mb=cfd_resources("unsteady")["mem_mb"],
            runtime=cfd_resources("unsteady")["runtime_min"] * len(RUNS),
            tasks=cfd_resources("unsteady")["mpi_tasks"],
        params:
            flight=flight_of_point,
            runs=RUNS,
            motion=MOTION_LAW,
            # what the pairs' runs depend on; None where there are none (per_mode)
            excitation=EXCITATION_PARAMS if PAIRS else None,
            law_code=LAW_CODE,
            adapter=ADAPTER,
            adapter_options=workflow_adapter_options(ADAPTER, ADAPTER_OPTIONS),
            code=CODE["cfd"],
        script:
            "../../scripts/cfd/cfd_unsteady.py"

    ruleorder: cfd_forced_runs_of_point_second_amplitude > cfd_unsteady_second_amplitude
    ruleorder: cfd_forced_runs_of_point_second_amplitude > cfd_mirror_pair_second_amplitude

    # the linearity check's runs at the second amplitude, also one job per point
    use rule cfd_forced_runs_of_point as cfd_forced_runs_of_point_second_amplitude with:
        output:
            [cp_history(f"results/cfd/{{point}}/{d}/cp_linearity.h5") for d in RUN_DIRS],
        log:
            "results/logs/cfd/{point}/forced_runs_linearity.log",
        params:
            flight=flight_of_point,
            runs=RUNS,
            motion=MOTION_LAW_SECOND,
            excitation=EXCITATION_PARAMS if PAIRS else None,
            law_code=LAW_CODE,
            adapter=ADAPTER,
            adapter_options=workflow_adapter_options(ADAPTER, ADAPTER_OPTIONS),
            code=CODE["cfd"],


rule all_cfd:
    input:
        cfd_runs_of_points(),
