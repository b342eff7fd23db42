"""Stage structure (workflow/rules/structure.smk): free-free modes of the stick model or an FE
import, classification and strain-energy selection."""
