"""Stage cfd (workflow/rules/cfd.smk): the steady solve and the forced runs through the CFD
adapter, and the prescribed motion laws."""
