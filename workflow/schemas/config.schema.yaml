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
  cfd:
    type: object
    additionalProperties: false
    default: {}
    properties:
      adapter: {type: string, default: surrogate, description: "registered adapter name or module:Class"}
      density_kg_m3: {type: number, exclusiveMinimum: 0, default: 0.842, description: free-stream density of the CFD runs}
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
      parameters: {type: object, default: {}, description: keyword arguments of a user law}
  gaf:
    type: object
    additionalProperties: false
    default: {}
    properties:
      k_max: {type: number, exclusiveMinimum: 0, default: 1.1, description: upper reduced frequency of the band}
      frequency_resolution_rad_s: {type: number, exclusiveMinimum: 0, default: 1.0, description: omega step after zero padding}
      min_pulse_floor: {type: number, exclusiveMinimum: 0, default: 1.0e-3, description: smallest admissible |Q|/max|Q| in the band}
      max_decay: {type: number, exclusiveMinimum: 0, default: 1.0e-2, description: largest admissible |e(t_end)|/max|e|}
  flutter:
    type: object
    additionalProperties: false
    default: {}
    properties:
      method: {type: string, enum: [g], default: g, description: flutter solver}
      tolerance: {type: number, exclusiveMinimum: 0, default: 1.0e-10, description: relative convergence of Im(sigma)}
