"""Stage figures (workflow/rules/figures.smk): GAF and mode-shape figures."""
