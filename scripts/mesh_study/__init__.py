"""Stage mesh_study (workflow/rules/mesh_study.smk): the mesh-convergence figure."""
