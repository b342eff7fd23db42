# The Vega-like vehicle of vega_like.yaml with its structure imported from Nastran-format
# files instead of the built-in stick model (docs/fe_import.md): SOL 103 eigenvectors punched
# with DISPLACEMENT(PUNCH) = ALL, grid positions from the GRID cards, NORM = MASS.
# The shipped files (tests/data/vega_like_stick.*) hold the same stick model at 1 element per
# metre, written in Nastran's card layouts by tests/data/make_fe_files.py (not a Nastran run).
name: vega_like_nastran
geometry:
  segments:
    - {kind: ogive, x_end_m: 6.0, radius_end_m: 1.3}
    - {kind: cone, x_end_m: 7.0, radius_end_m: 1.5}
    - {kind: cylinder, x_end_m: 30.0}
  base: flat
structure:
  source: nastran_punch
  path: tests/data/vega_like_stick.pch
  grids: tests/data/vega_like_stick.bdf
  units: {length: m, mass: kg}
  generalized_mass: mass
  # the payload grid is the internal structure of the strain-energy criterion: its springs
  # (CELAS2 to the beam grid at x = 7.5 m) give the internal strain energy exactly
  internal_grids: [1001]
  internal_springs:
    - {grid: 1001, to_grid: 9, stiffness_N_m: [1.179e+7, 1.179e+7, 1.179e+7]}
