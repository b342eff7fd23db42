# Default campaign: the paper's reference case (M 0.855, V 287.03 m/s, rho 0.842 kg/m3,
# alpha 1 deg) on a Vega-like vehicle with 8 modes (4 bending pairs, pitch and yaw planes).
# Every key is described in workflow/schemas/config.schema.yaml.
vehicle: config/vehicles/vega_like.yaml
cases: config/flight_points.tsv
# reference length of the reduced frequency k = omega L / V: 0 < k < 1.1 <-> 0 < omega < 125 rad/s
reference_length_m: 2.526
mesh:
  axial_spacing_m: 0.15
  n_circumferential: 32
  nose_cells: 12
selection:
  n_modes: 8
  strain_energy_threshold: 0.2
  max_frequency_hz: null
  include: []
cfd:
  adapter: surrogate
  # free-stream density of the CFD runs; inviscid Cp does not depend on it, the case densities
  # enter at the stability stage (so density variants reuse the CFD)
  density_kg_m3: 0.842
  # jobs of the forced runs: point (all forced runs of a CFD point in one job, all their
  # projections in another), run (one job per forced run and one per projection: a real CFD
  # code, each run its own SLURM job), auto (point where the adapter's runs cost seconds, the
  # surrogate; run otherwise, SU2). The files are the same either way (README, Performance)
  batch: auto
  options:
    surrogate:
      # theory of the lateral loads (docs/surrogate.md): slender_body (the default) or
      # compressible_potential (acoustic doublet line, Mach-dependent; not yet within the
      # issue-15 targets against Euler, so not the default)
      crossflow_eta: 0.65
      crossflow_cdc: 0.35
motion:
  law: gaussian
  # modal amplitude C of Eq. 13 (modes have unit modal mass: about 2 mm peak surface motion)
  amplitude: 0.325
  window_s: 0.05
  # |Q(125 rad/s)| / |Q(0)| = 0.907 and q(0) / C = 1.4e-11 (see scripts/cfd/motion.py)
  kappa: 0.1
  time_step_s: 2.5e-4
  record_s: 0.2
  # time steps between two stored samples of each record (cp.h5): auto keeps one step in 4 on
  # the surrogate (Nyquist 3,142 rad/s against the band's 125; the GAF moves by 8e-12) and every
  # step on SU2, whose inner residual would fold into the band (scripts/cfd/motion.py)
  store_every: auto
  parameters: {}
  # per_mode: one forced run per mode (the paper's method); simultaneous: all modes in one run
  # per CFD point, mode m's pulse at m * pulse_spacing_s (null: record_s), the record cut into
  # the modes' windows (README, Excitation)
  excitation: per_mode
  pulse_spacing_s: null
gaf:
  k_max: 1.1
  frequency_resolution_rad_s: 1.0
  min_pulse_floor: 1.0e-3
  max_decay: 1.0e-2
  # true: the projection adds the steady pressure on the deforming panels (F . Psi, as the
  # Euler reference GAFs of docs/surrogate.md); false: the paper's Eq. 10, perturbation only
  steady_pressure_term: false
  # motion.excitation simultaneous only: none cuts the record into the modes' windows as it is;
  # free_decay first removes each mode's response tail from the later windows (docs/excitation.md)
  simultaneous_tail: none
  # target all_linearity: every forced run again at amplitude x factor, GAFs compared
  linearity:
    amplitude_factor: 2.0
    max_relative_difference: 1.0e-2
  # uncertainty of E from the last part of every forced record: noise amplified by the pulse
  # floor, and truncation (undecayed response, drift); stored in gaf.h5
  uncertainty:
    tail_fraction: 0.1
    noise_coverage: 3.0
flutter:
  method: g
  tolerance: 1.0e-10
  sweep_points: 800
  rfa:
    family: roger
    lags: []
    n_lags: 2
    fix_A0: true
    aaa_rtol: 1.0e-8
  margin:
    through: density
    q_ratio_max: 3.0
    n_points: 31
  # an external GAF to analyse alone (docs/external_gaf.md): snakemake external_stability
  external_gaf: null
# every pole is judged against the GAF's uncertainty (poles.csv, the log, poles.png);
# use_linearity adds the linearity check's GAF change (runs every forced run again)
stability:
  use_linearity: false
# keep_cp_histories false: the Cp histories (cp.h5, the bulk of results/) are removed
# once projected on the modes, remade when needed (README, Storage); for large campaigns
storage:
  keep_cp_histories: true
# the aero stage's figures (the paper's Figs. 2, 9, 10, 11-13, results/aero/<point>/figures/):
# reference (the CFD point of sensitivity.reference_case, as the paper drew them), all (every
# CFD point, the sweeps' grid points too), or a list of case names, e.g. [reference, mach_0.875]
figures:
  aero_points: reference
# mesh study (the paper's Fig. 8): GAF entries [n, m] on several surface meshes, each the mesh:
# values above with its own overrides, through the same rules (results/mesh_study/<mesh>/);
# null: none. For example:
#   mesh_study:
#     case: reference            # its CFD point; default sensitivity.reference_case
#     entries: [[m07_pitch, m07_pitch]]
#     meshes:
#       - {name: A, mesh: {axial_spacing_m: 0.3, n_circumferential: 16}}
#       - {name: B}              # the campaign's mesh
#       - {name: C, mesh: {axial_spacing_m: 0.075, n_circumferential: 64}}
mesh_study: null
sensitivity:
  reference_case: reference
  # uncertainty of the stability scenario: normal density and natural frequencies (independent)
  uncertainty:
    samples: 500
    seed: 2026
    density_rel_std: 0.05
    frequency_rel_std: 0.025
# Mach or incidence sweeps around the reference case: one CFD point per value, GAFs interpolated
# in between (poles as continuous curves), error estimated by leaving grid points out
sweeps:
  - name: mach
    parameter: mach
    values: [0.80, 0.855, 0.875, 0.90]
    n_fine: 41
    interpolation: cubic
    # Mach number uncertain about the reference (sd 0.01), with density and frequencies too
    uncertainty: {std: 0.01, samples: 300, seed: 2026, density_rel_std: 0.05, frequency_rel_std: 0.025}
