"""Stage stability (workflow/rules/stability.smk): the aeroelastic system of a case, the
g-method and p-k eigenanalysis, poles and eigenvectors."""
