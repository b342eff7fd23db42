"""Stage flutter (workflow/rules/flutter.smk): rational-fit state space, flutter margins,
GAFs from outside the workflow."""
