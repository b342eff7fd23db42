# Coarse 3-D SU2 demonstration (overlay): snakemake --configfile config/su2_demo.yaml
# Needs SU2 >= 8 with pysu2 importable and gmsh (pip install -e '.[su2]'); see docs/su2.md.
# Mesh: 0.3 m axial spacing, 24 points around -> about 57,000 tetrahedra (gmsh 4.15), far field
# at 10 body lengths. Cost measured elsewhere on a 52k-cell mesh of the same body (METHOD.md,
# one core, SU2 8.1): steady about 30 s, about 0.75 s per physical step; this record is 600
# steps, so about 8 min per mode serial, 2 modes, about 20 min in all on one core.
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
