"""Stage mesh (workflow/rules/mesh.smk): the surface mesh and the modes mapped onto it."""
