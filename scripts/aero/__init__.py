"""Stage aero (workflow/rules/aero.smk): steady-state subtraction, projection on the modes
(Eq. 10), GAF identification by FFT ratio, linearity check."""
