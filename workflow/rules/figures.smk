# Figures of the aero stage per CFD point (the paper's Figs. 2, 9, 10 and 11-13), in the report.


rule aero_figures:
    input:
        forces=forces_of_point,
        gaf="results/aero/{point}/gaf.h5",
        modes="results/structure/modes.h5",
    output:
        pulse=aero_figure("pulse", "aero_pulse", "Fig. 2 pulse"),
        forces=[
            aero_figure(f"forces_{m}", "aero_forces", "Fig. 9 forces", mode=m)
            for m in MODE_IDS
        ],
        gaf_rows=[
            aero_figure(f"gaf_row_{m}", "aero_gaf_row", "Fig. 10 GAF row", mode=m)
            for m in MODE_IDS
        ],
        map_in_plane=aero_figure(
            "gaf_band_in_plane", "aero_band_map", "Fig. 11 in-plane"
        ),
        map_out_of_plane=aero_figure(
            "gaf_band_out_of_plane", "aero_band_map", "Fig. 12 out-of-plane"
        ),
        map_cross=aero_figure("gaf_band_cross", "aero_band_map", "Fig. 13 cross"),
    log:
        "results/logs/aero/{point}/figures.log",
    # scheduling only: the longest analysis jobs first, beside the stability jobs
    priority: 1
    conda:
        "../envs/lvae.yaml"
    params:
        point=lambda wildcards: wildcards.point,
        motion=MOTION_LAW,
        gaf={
            k: config["gaf"][k]
            for k in (
                "min_pulse_floor",
                "frequency_resolution_rad_s",
                "simultaneous_tail",
            )
        },
        code=CODE["figures"],
    script:
        "../../scripts/figures/aero_figures.py"


# the CFD points of config.figures.aero_points (default: the reference case's)
rule all_aero_figures:
    input:
        expand("results/aero/{point}/figures/pulse.png", point=FIGURE_POINTS),


rule modes_on_surface_figure:
    input:
        modes_on_surface="results/mesh/modes_on_surface.h5",
        surface="results/mesh/surface.vtu",
        modes="results/structure/modes.h5",
    output:
        report(
            "results/mesh/modes_on_surface.png",
            caption="../report/modes_on_surface.rst",
            category="Structure",
        ),
    log:
        "results/logs/mesh/modes_on_surface_figure.log",
    conda:
        "../envs/lvae.yaml"
    params:
        # the largest displacement drawn, as a share of the vehicle's length
        scale_fraction=0.05,
        code=CODE["mapping_figure"],
    script:
        "../../scripts/figures/modes_on_surface_figure.py"
