# Dynamic aeroelastic stability of a launch vehicle: structure -> CFD per mode -> GAF -> poles.
# Stages live in workflow/rules/*.smk; scripts/ holds the step code; cfd_adapters/ the CFD.
from pathlib import Path

from snakemake.utils import min_version

min_version("9.0")


# defaults beside this file; a --configfile given on the command line is merged over them
configfile: Path(workflow.basedir) / "config/config.yaml"


include: "workflow/rules/common.smk"
include: "workflow/rules/structure.smk"
include: "workflow/rules/mesh.smk"
include: "workflow/rules/su2.smk"
include: "workflow/rules/cfd.smk"
include: "workflow/rules/aero.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/mesh_study.smk"
include: "workflow/rules/stability.smk"
include: "workflow/rules/flutter.smk"
include: "workflow/rules/sensitivity.smk"


rule all:
    default_target: True
    input:
        rules.all_flutter.input,
        rules.all_sensitivity.input,
        # the aero stage's figures of every CFD point (the paper's Figs. 2, 9, 10, 11-13)
        rules.all_aero_figures.input,
        # the selected modes on the aerodynamic surface (the paper's Fig. 5)
        "results/mesh/modes_on_surface.png",
        # the g-method cross-checked by the rational-fit state space, and the flutter margin
        f"results/stability/{REFERENCE_CASE}/rfa_poles.csv",
        f"results/stability/{REFERENCE_CASE}/margin.csv",
        # the mesh study's figures when config.mesh_study is set (the paper's Fig. 8)
        rules.all_mesh_study.input,


# once every job is done, end without Snakemake's idle one-second timers (scripts/common/run_end.py)
onsuccess:
    cancel_scheduler_timers()


onerror:
    cancel_scheduler_timers()
