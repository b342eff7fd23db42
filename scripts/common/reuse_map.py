"""What reruns when: for each configuration value, the steps (rules) whose results depend on it.

This is the workflow's reuse map as a table. It is not a guess kept beside the rules:
tests/workflow/test_reuse_map.py changes each of these values after a complete campaign and
checks that Snakemake's dry run plans exactly these rules (and every job of them), so the table
and the Snakefile cannot drift apart unnoticed. ``lvae-inspect depends`` reads it to say which
configuration a cached file depends on.
"""

from __future__ import annotations

#: "stability_reference" is the reference case's stability job, "stability" every other case's
#: (which draws the case against the reference too)
STABILITY = frozenset({"stability_reference", "stability"})
GAF_ON = frozenset(
    {"identify_gaf", "rfa", "flutter_margin", "pole_sensitivity", "sweep"}
    | STABILITY
    | {"sensitivity_summary"}
    | {"aero_figures"}  # the figures read the forces and the GAF
)
FORCED_RUNS_ON = frozenset({"cfd_unsteady", "project_forces"}) | GAF_ON
MAPPING_ON = frozenset({"modes_on_surface", "modes_on_surface_figure"}) | FORCED_RUNS_ON
MODES_ON = frozenset({"select_modes"}) | MAPPING_ON
#: with motion.excitation: simultaneous, the one run of all modes per point takes the place of
#: the per-mode runs: each of its rules depends on what the per-mode rule it replaces does
SIMULTANEOUS_RULES = {
    "cfd_simultaneous": "cfd_unsteady",
    "project_forces_simultaneous": "project_forces",
}
SIMULTANEOUS_ON = frozenset(SIMULTANEOUS_RULES) | GAF_ON
#: with motion.excitation: mirror_pairs, one run per pitch-yaw pair takes the place of the two
#: modes' runs; each mode's projection (the per-mode rule) reads its pair's run
MIRROR_PAIR_RULES = {
    "cfd_mirror_pair": "cfd_unsteady",
    "cfd_mirror_pair_second_amplitude": "cfd_unsteady_second_amplitude",
}
#: with cfd.batch: point (the surrogate's default), one job per CFD point makes all its forced
#: runs and one all their projections: the same files as the per-run rules they take the place
#: of, with the same dependencies; the map is written with the per-run rules' names
BATCH_RULES = {
    "cfd_forced_runs_of_point": "cfd_unsteady",
    "project_forces_of_point": "project_forces",
    "cfd_forced_runs_of_point_second_amplitude": "cfd_unsteady_second_amplitude",
    "project_forces_of_point_second_amplitude": "project_forces_second_amplitude",
}
MIRROR_PAIRS_ON = frozenset({"cfd_mirror_pair", "project_forces"}) | GAF_ON
EVERYTHING = frozenset({"fe_modes", "surface_mesh", "cfd_steady"}) | MODES_ON
#: the mesh study's rules (workflow/rules/mesh_study.smk): the campaign's, on each study mesh
MESH_STUDY_RULES = frozenset(
    {"mesh_study_surface_mesh", "mesh_study_modes_on_surface", "mesh_study_cfd_steady"}
    | {"mesh_study_cfd_unsteady", "mesh_study_project_forces"}
    | {"mesh_study_identify_gaf", "mesh_study_figure"}
)

#: configuration value -> the rules a change of it reruns (its stage and what depends on it)
REUSE_MAP: dict[str, frozenset[str]] = {
    # (any key of it, e.g. structure.surface_grids: which punched grids are surface grids)
    "vehicle: structure": frozenset({"fe_modes"}) | MODES_ON,
    "vehicle: geometry": EVERYTHING,
    "mesh": EVERYTHING - {"fe_modes", "select_modes"},
    "selection": MODES_ON,
    # the spatial mapping of the modes onto the surface: the mapping, the CFD and everything
    # after; not the surface mesh, the modes or the steady solve
    "mapping": MAPPING_ON,
    # the rbf grid: the beam sections or the FE model's surface grids (a vehicle with
    # structure.surface_grids); the default spelled out changes nothing
    "mapping.points (rbf: beam_sections <-> fe_grids)": MAPPING_ON,
    "mapping.points: beam_sections spelled out": frozenset(),
    "motion": FORCED_RUNS_ON,
    "cfd (flight values, adapter and its options)": frozenset({"cfd_steady"}) | FORCED_RUNS_ON,
    "gaf": GAF_ON,
    # the steady pressure on the deforming panels: the projections again, not the CFD
    "gaf.steady_pressure_term": frozenset({"project_forces"}) | GAF_ON,
    # the reference length scales k only: the GAF is identified again, the CFD stays
    "reference_length_m": GAF_ON,
    "gaf.uncertainty": GAF_ON,
    "flutter.tolerance": frozenset(
        {"rfa", "flutter_margin", "pole_sensitivity", "sweep"} | STABILITY | {"sensitivity_summary"}
    ),
    "flutter.rfa": frozenset({"rfa", "pole_sensitivity"}),
    "flutter.margin": frozenset({"flutter_margin", "sweep", "pole_sensitivity"}),
    "sensitivity.uncertainty": frozenset({"pole_sensitivity"}),
    "stability.use_linearity": frozenset(
        {"cfd_unsteady_second_amplitude", "project_forces_second_amplitude"}
        | {"linearity_check", "rfa"}
        | STABILITY
        | {"sensitivity_summary"}
    ),
    # a mesh study set on a complete campaign: its own runs only, nothing of the campaign
    # (with su2 also mesh_study_su2_volume_mesh); a change of what the campaign's rules depend
    # on (mesh:, motion, cfd, gaf, their code) reruns the study's copies of them too
    "mesh_study": MESH_STUDY_RULES,
    # which CFD points get the aero figures: nothing made reruns (the figures of the points
    # added are drawn, those of the points removed stay)
    "figures.aero_points": frozenset(),
    # the Cp histories become temp files (or stay): nothing reruns (README, Storage)
    "storage.keep_cp_histories": frozenset(),
    # per_mode -> simultaneous: one run of all modes per point, its projection and what follows
    # (and back: the per-mode runs); the steady runs and everything before them stay
    "motion.excitation": SIMULTANEOUS_ON,
    # per_mode -> mirror_pairs: one run per pitch-yaw pair, every mode's projection (from its
    # pair's run) and what follows; the steady runs and everything before them stay
    "motion.excitation: mirror_pairs": MIRROR_PAIRS_ON,
    # the spacing of the simultaneous pulses: nothing for the per-mode runs
    "motion.pulse_spacing_s (per_mode)": frozenset(),
    # point <-> run: the same files made by another rule, which Snakemake reruns once (its
    # code and params triggers); the results are the same to the bit
    "cfd.batch": FORCED_RUNS_ON,
}


def depends_on(step: str) -> list[str]:
    """The configuration values whose change reruns ``step`` (a rule name), in table order; a
    rule of the simultaneous or mirror-pair excitation, or of cfd.batch: point, depends on what
    the per-mode rule it replaces does (and on motion.excitation, which with simultaneous
    includes the pulse spacing)."""
    own = [key for key, rules in REUSE_MAP.items() if step in rules]
    replaced = {**SIMULTANEOUS_RULES, **MIRROR_PAIR_RULES, **BATCH_RULES}.get(step)
    if replaced:
        return [k for k in depends_on(replaced) if k not in own] + own
    return own
