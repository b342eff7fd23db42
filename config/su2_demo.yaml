# Coarse 3-D SU2 demonstration (overlay):
#   snakemake --cores 2 --configfile config/su2_demo.yaml -- results/stability/reference/poles.csv
# Needs SU2 >= 8 with pysu2 importable and gmsh (pip install -e '.[su2]'); see docs/su2.md.
# Mesh: 0.3 m axial spacing, 24 points around -> 57,412 tetrahedra (gmsh 4.15), far field at
# 10 body lengths; 601 steps of 2.5e-4 s per mode, 2 modes. Measured on a shared two-core machine
# (docs/su2.md): steady 78 s, 1.5 s per step, 22-30 min per mode, 54 min in all with --cores 1.
# Its damping is NOT converged with the mesh: it reports the first bending pair unstable
# (docs/su2.md, "Is the damping converged?").
# The flat base is one fan of triangles (no mesh.base_spacing_m): with it in rings at 0.3 m the
# steady solve took 2.4 times as long and the first pair's poles stayed unstable (docs/su2.md,
# "Volume mesh").
mesh:
  axial_spacing_m: 0.3
  n_circumferential: 24
  nose_cells: 8
selection:
  n_modes: 2
motion:
  record_s: 0.15
cfd:
  adapter: su2
  options:
    su2:
      work_dir: results/su2
      volume_mesh:
        farfield_body_lengths: 10
        growth: 0.25
      steady:
        max_iter: 1000
        residual_minval: -10
      unsteady:
        inner_iter: 40
        residual_minval: -7
        residual_tolerance: 1.0
      mpi_tasks: 1
      expected_cells: 57000
      expected_steps: 600
# no Mach sweep in the demonstration (each sweep value is one more CFD point)
sweeps: []
