$schema: "https://json-schema.org/draft/2020-12/schema"
description: Configuration of the launch-vehicle aeroelastic stability workflow.
type: object
additionalProperties: false
properties:
  vehicle:
    type: string
    description: vehicle file (geometry and stick model), relative to the workflow directory
    default: config/vehicles/vega_like.yaml
  cases:
    type: string
    description: table of cases (case, mach, alpha_deg, speed_m_s, density_kg_m3), TSV
    default: config/flight_points.tsv
  reference_length_m:
    type: number
    exclusiveMinimum: 0
    description: reference length L of the reduced frequency k = omega L / V
    default: 2.526
  mesh:
    type: object
    additionalProperties: false
    default: {}
    properties:
      axial_spacing_m: {type: number, exclusiveMinimum: 0, default: 0.15, description: axial panel size}
      n_circumferential: {type: integer, minimum: 8, default: 32, description: panels around a ring}
      nose_cells: {type: integer, minimum: 1, default: 12, description: minimum intervals on the nose (graded)}
      base_spacing_m: {type: number, exclusiveMinimum: 0, description: "the flat base in concentric rings at about this radial spacing, m (docs/su2.md); absent: one fan of triangles"}
  selection:
    type: object
    additionalProperties: false
    default: {}
    properties:
      n_modes: {type: integer, minimum: 1, default: 8, description: number of bending modes kept}
      strain_energy_threshold:
        type: number
        minimum: 0
        maximum: 1
        default: 0.2
        description: keep modes whose strain energy in the external structure exceeds this fraction
      max_frequency_hz: {type: ["number", "null"], default: null, description: upper frequency limit}
      include:
        type: array
        items: {type: string}
        default: []
        description: explicit list of mode ids (overrides the criterion)
  mapping:
    type: object
    additionalProperties: false
    default: {}
    description: "spatial mapping of every selected mode onto the surface nodes and panel centroids (results/mesh/modes_on_surface.h5; docs/mode_mapping.md)"
    properties:
      method: {type: string, default: rigid_sections, description: "rigid_sections (rigid beam cross-sections, the default), rbf (radial basis functions from FE grid points: mapping.points) or module:function (a user's mapping)"}
      kernel: {type: string, enum: [thin_plate_spline, wendland_c2], default: thin_plate_spline, description: "rbf kernel: thin_plate_spline (global, scipy RBFInterpolator) or wendland_c2 (compact support)"}
      support_radius_m: {type: ["number", "null"], exclusiveMinimum: 0, default: null, description: "wendland_c2 support radius in m; null: a quarter of the grid's extent, at least 3 times the largest gap from a surface point or grid point to its nearest grid point"}
      section_points: {type: integer, minimum: 3, default: 8, description: "rbf from a stick model: points added on a circle in each beam node's cross-section, moved rigidly with the node"}
      section_radius_m: {type: ["number", "null"], exclusiveMinimum: 0, default: null, description: "radius of those points in m; null: the largest radius of the surface"}
      smoothing: {type: number, minimum: 0, default: 0.0, description: "rbf smoothing (0: interpolation of the grid displacements)"}
      points: {type: string, enum: [beam_sections, fe_grids], default: beam_sections, description: "rbf grid: beam_sections (the beam nodes, each with section_points points in its cross-section moved rigidly) or fe_grids (the FE model's surface grids, structure.surface_grids; docs/mode_mapping.md)"}
      parameters: {type: object, default: {}, description: keyword arguments of a user mapping}
  cfd:
    type: object
    additionalProperties: false
    default: {}
    properties:
      adapter: {type: string, default: surrogate, description: "registered adapter name or module:Class"}
      density_kg_m3: {type: number, exclusiveMinimum: 0, default: 0.842, description: free-stream density of the CFD runs}
      batch: {type: string, enum: [auto, point, run], default: auto, description: "jobs of the forced runs: point (all forced runs of a CFD point in one job, their projections in another), run (one job each), auto (point where the adapter's runs cost seconds: CFDAdapter.runs_in_seconds)"}
      options:
        type: object
        default: {}
        description: per-adapter options, keyed by adapter name
        additionalProperties: {type: object}
  motion:
    type: object
    additionalProperties: false
    default: {}
    properties:
      law: {type: string, default: gaussian, description: "gaussian (Eq. 13) or module:function"}
      amplitude: {type: number, exclusiveMinimum: 0, default: 0.325, description: modal amplitude C}
      window_s: {type: number, exclusiveMinimum: 0, default: 0.05, description: pulse window T}
      kappa: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.1, description: pulse width kappa}
      time_step_s: {type: number, exclusiveMinimum: 0, default: 2.5e-4, description: CFD time step}
      record_s: {type: number, exclusiveMinimum: 0, default: 0.2, description: length of the record}
      store_every: {type: [string, integer], pattern: "^auto$", minimum: 1, default: auto, description: "time steps between two stored samples of a forced run's record: auto, or a whole number >= 1 (scripts/cfd/motion.py)"}
      parameters: {type: object, default: {}, description: keyword arguments of a user law}
      excitation:
        type: string
        enum: [per_mode, simultaneous, mirror_pairs]
        default: per_mode
        description: "per_mode: one forced run per mode (the paper's); simultaneous: all modes in one run, mode m's pulse shifted by m pulse_spacing_s (README, Excitation); mirror_pairs: one run per pitch-yaw pair, the responses told apart by the mirror image of the pressure (docs/excitation.md)"
      pulse_spacing_s:
        type: [number, "null"]
        exclusiveMinimum: 0
        default: null
        description: "simultaneous: time between two modes' pulses, each mode's record (null: record_s)"
  gaf:
    type: object
    additionalProperties: false
    default: {}
    properties:
      k_max: {type: number, exclusiveMinimum: 0, default: 1.1, description: upper reduced frequency of the band}
      frequency_resolution_rad_s: {type: number, exclusiveMinimum: 0, default: 1.0, description: omega step after zero padding}
      min_pulse_floor: {type: number, exclusiveMinimum: 0, default: 1.0e-3, description: smallest admissible |Q|/max|Q| in the band}
      max_decay: {type: number, exclusiveMinimum: 0, default: 1.0e-2, description: largest admissible |e(t_end)|/max|e|}
      steady_pressure_term:
        type: boolean
        default: false
        description: "add the steady pressure acting on the deforming panels to the projection, -sum_k Cp_steady,k (a_k(q) - a_k(0)) . Psi_n (the linearised generalised force's first-order geometric term, the F . Psi definition of the Euler reference GAFs, docs/surrogate.md); false: the paper's Eq. 10, the perturbation pressure only"
      simultaneous_tail:
        type: string
        enum: [none, free_decay]
        default: none
        description: "motion.excitation simultaneous: free_decay continues each mode's response after its pulse as damped exponentials and removes it from the later windows (docs/excitation.md); none cuts the windows as they are"
      linearity:
        type: object
        additionalProperties: false
        default: {}
        description: linearity check (target all_linearity)
        properties:
          amplitude_factor: {type: number, exclusiveMinimum: 0, default: 2.0, description: second amplitude over the first}
          max_relative_difference: {type: number, exclusiveMinimum: 0, default: 1.0e-2, description: warn above this GAF change}
      uncertainty:
        type: object
        additionalProperties: false
        default: {}
        description: "measured uncertainty of E per entry and frequency, stored in gaf.h5 (E_uncertainty/noise, E_uncertainty/truncation) from what is left in the last part of each forced record (scripts/aero/identify_gaf.py)"
        properties:
          tail_fraction: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.1, description: "share of the record, at its end, taken as unexplained (noise, undecayed response, drift); the pulse and its response must be over before it"}
          noise_coverage: {type: number, exclusiveMinimum: 0, default: 3.0, description: "coverage factor of the noise term c sigma sqrt(N) / |Q(omega)| (3: exceeded with probability 1.2e-4 per entry and frequency)"}
  flutter:
    type: object
    additionalProperties: false
    default: {}
    properties:
      method: {type: string, enum: [g, g-sweep, pk], default: g, description: "flutter solver of the stability rule: g (iterative g-method, the paper's), g-sweep (Chen's damping-perturbation sweep over k), pk (Nastran PK)"}
      tolerance: {type: number, exclusiveMinimum: 0, default: 1.0e-10, description: relative convergence of Im(sigma)}
      sweep_points:
        type: integer
        minimum: 50
        default: 800
        description: "samples of the g-sweep over 0 < omega <= omega_max (k resolution k_max / sweep_points; a branch crossing twice within one step is missed)"
      rfa:
        type: object
        additionalProperties: false
        default: {}
        description: rational function approximation of the GAF and its state-space model (results/stability/<case>/rfa.h5)
        properties:
          family: {type: string, enum: [roger, aaa], default: roger, description: "roger (least squares, user or automatic lags) or aaa (lags from scipy's AAA poles)"}
          lags: {type: array, items: {type: number, exclusiveMinimum: 0}, default: [], description: "Roger lags b_j in reduced frequency (p = s L / V); empty: automatic inside the k range"}
          n_lags: {type: integer, minimum: 0, maximum: 12, default: 2, description: number of automatic Roger lags (aaa keeps at most twice as many)}
          fix_A0: {type: boolean, default: true, description: constrain A0 to E(0) when the grid starts at k = 0}
          aaa_rtol: {type: number, exclusiveMinimum: 0, default: 1.0e-8, description: relative tolerance of the AAA fit}
      margin:
        type: object
        additionalProperties: false
        default: {}
        description: flutter-margin sweep of the dynamic pressure (results/stability/<case>/margin.csv)
        properties:
          through: {type: string, enum: [density, speed], default: density, description: "vary q_D through the density at the flight speed, or through the speed at the flight density (GAF read in reduced frequency)"}
          q_ratio_max: {type: number, exclusiveMinimum: 0, default: 3.0, description: top of the sweep in q_D / q_flight}
          n_points: {type: integer, minimum: 3, default: 31, description: points of the sweep (crossings refined by Brent's method)}
      external_gaf:
        type: [string, "null"]
        default: null
        description: "HDF5 file of an external GAF (layout in docs/external_gaf.md); target external_stability analyses it alone into results/external/<file stem>/"
  stability:
    type: object
    additionalProperties: false
    default: {}
    description: "judgement of the poles of the stability rule (poles.csv: unstable, damping_uncertainty_rad_s, damping_sign_known) against the GAF's uncertainty"
    properties:
      use_linearity:
        type: boolean
        default: false
        description: "add the GAF change per entry between the two amplitudes of the linearity check to the GAF uncertainty: results/aero/<point>/linearity.csv becomes an input of the stability rule (so the second-amplitude CFD runs are made); false: pulse floor (noise) and decay (truncation) only"
  storage:
    type: object
    additionalProperties: false
    default: {}
    description: "what of the results tree is kept (README, Storage)"
    properties:
      keep_cp_histories:
        type: boolean
        default: true
        description: "keep the Cp histories of the forced runs (cp.h5 and, for the linearity check, cp_linearity.h5); false: temp files, removed once projected on the modes and made again when needed (README, Storage)"
  figures:
    type: object
    additionalProperties: false
    default: {}
    description: "which figures the campaign draws"
    properties:
      aero_points:
        default: reference
        description: "the CFD points whose aero-stage figures (the paper's Figs. 2, 9, 10 and 11-13, results/aero/<point>/figures/) are drawn: reference (the point of sensitivity.reference_case, as in the paper), all (every CFD point, the sweeps' grid points too), or a list of case names (their points)"
        oneOf:
          - type: string
            enum: [reference, all]
          - type: array
            items: {type: string}
  mesh_study:
    type: [object, "null"]
    default: null
    additionalProperties: false
    required: [entries, meshes]
    description: "mesh study (the paper's Fig. 8, target all_mesh_study, made by default when set): the GAF entries E_nm on several surface meshes, each mesh the campaign's mesh: values with its own overrides, run through the campaign's rules under results/mesh_study/<mesh>/ (only the forced runs of the entries' driving modes); null: none"
    properties:
      case:
        type: [string, "null"]
        default: null
        description: "case whose CFD point is studied; null: sensitivity.reference_case"
      entries:
        type: array
        minItems: 1
        description: "GAF entries [n, m] to draw: projection mode n (the force), driving mode m (the motion), by mode id (m07_pitch ...)"
        items:
          type: array
          minItems: 2
          maxItems: 2
          items: {type: string}
      meshes:
        type: array
        minItems: 2
        description: "the meshes compared, at least two, in the order of the legend (the band difference is against the last)"
        items:
          type: object
          additionalProperties: false
          required: [name]
          properties:
            name: {type: string, pattern: "^[A-Za-z0-9_.+-]+$", description: "mesh name (folder results/mesh_study/<name>/, legend)"}
            mesh:
              type: object
              additionalProperties: false
              default: {}
              description: "values of mesh: that this mesh changes (the others are the campaign's)"
              properties:
                axial_spacing_m: {type: number, exclusiveMinimum: 0, description: axial panel size}
                n_circumferential: {type: integer, minimum: 8, description: panels around a ring}
                nose_cells: {type: integer, minimum: 1, description: minimum intervals on the nose (graded)}
                base_spacing_m: {type: number, exclusiveMinimum: 0, description: the flat base in rings at this radial spacing}
            volume_mesh:
              type: object
              default: {}
              description: "su2 adapter only: values of cfd.options.su2.volume_mesh that this mesh changes"
  sensitivity:
    type: object
    additionalProperties: false
    default: {}
    properties:
      reference_case: {type: string, default: reference, description: case the others are compared with}
      uncertainty:
        type: object
        additionalProperties: false
        default: {}
        properties:
          samples: {type: integer, minimum: 10, default: 500, description: Monte Carlo samples}
          seed: {type: integer, default: 2026, description: random seed (reproducible campaigns)}
          density_rel_std: {type: number, minimum: 0, default: 0.05, description: relative standard deviation of the density}
          frequency_rel_std: {type: number, minimum: 0, default: 0.025, description: relative standard deviation of every natural frequency}
  sweeps:
    type: array
    default: []
    description: Mach or incidence sweeps around the reference case
    items:
      type: object
      additionalProperties: false
      required: [name, parameter, values]
      properties:
        name: {type: string, pattern: "^[A-Za-z0-9_.+-]+$", description: sweep name (file names)}
        parameter: {type: string, enum: [mach, alpha_deg], description: the flow parameter swept}
        values: {type: array, items: {type: number}, minItems: 3, description: CFD grid values (increasing)}
        n_fine: {type: integer, minimum: 2, default: 41, description: values on the interpolated curve}
        interpolation: {type: string, enum: [cubic, linear], default: cubic, description: across the grid, per GAF entry}
        uncertainty:
          type: object
          additionalProperties: false
          description: Monte Carlo with the swept parameter normal about the reference value
          properties:
            std: {type: number, minimum: 0, description: standard deviation of the swept parameter}
            samples: {type: integer, minimum: 10, default: 500}
            seed: {type: integer, default: 2026}
            density_rel_std: {type: number, minimum: 0, default: 0.0}
            frequency_rel_std: {type: number, minimum: 0, default: 0.0}
