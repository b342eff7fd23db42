"""Stage sensitivity (workflow/rules/sensitivity.smk): pole sensitivities, sweeps and their
summary."""
