$schema: "https://json-schema.org/draft/2020-12/schema"
description: >-
  Vehicle file (config/vehicles/*.yaml): the aerodynamic shape and the structure, either a
  free-free stick model (source beam, the default) or modes imported from an FE code
  (source nastran_punch or neutral, see docs/fe_import.md). Validated at parse time; no
  defaults are filled in (the code applies them), so the file is what the rules see. Which
  keys a source requires (sections for beam; path, grids and units for nastran_punch) is
  checked by the code, with a one-line error naming the missing key.
type: object
additionalProperties: false
required: [geometry, structure]
$defs:
  number:
    type: number
    description: "a number (write exponents with a sign, 1.6e+8: YAML reads 1.6e8 as text)"
  positive:
    type: number
    exclusiveMinimum: 0
    description: "a number > 0 (write exponents with a sign, 1.6e+8: YAML reads 1.6e8 as text)"
  nonnegative:
    type: number
    minimum: 0
    description: "a number >= 0 (write exponents with a sign, 1.6e+8: YAML reads 1.6e8 as text)"
properties:
  name:
    type: string
    description: name of the vehicle (for logs and reports)
  geometry:
    type: object
    additionalProperties: false
    required: [segments]
    description: body of revolution from the nose (x = 0) to the flat base
    properties:
      segments:
        type: array
        minItems: 1
        description: ogive nose, then cones and cylinders, each ending at x_end_m
        items:
          type: object
          additionalProperties: false
          required: [kind, x_end_m]
          properties:
            kind: {enum: [ogive, cone, cylinder], description: "segment shape (ogive only as the nose)"}
            x_end_m: {$ref: "#/$defs/positive", description: end station of the segment in m}
            radius_end_m: {$ref: "#/$defs/positive", description: radius at the end station in m (not for cylinders)}
      base: {enum: [flat], description: base shape (only flat)}
  structure:
    type: object
    additionalProperties: false
    description: the structural model and how its modes are obtained
    properties:
      source:
        enum: [beam, nastran_punch, neutral]
        description: "beam (default): the stick model below; nastran_punch: SOL 103 punch + GRID cards; neutral: HDF5 modal file"
      rigid_tolerance_hz:
        $ref: "#/$defs/positive"
        description: modes below this frequency are rigid-body modes (default 0.05 Hz)
      # --- stick model (source: beam) ---
      elements_per_metre:
        $ref: "#/$defs/positive"
        description: beam elements per metre between break points
      sections:
        type: array
        minItems: 1
        description: distributed sections, contiguous from x = 0 to the base
        items:
          type: object
          additionalProperties: false
          required: [x_start_m, x_end_m, mass_kg, EI_Nm2, radius_m]
          properties:
            name: {type: string, description: section name}
            x_start_m: {$ref: "#/$defs/nonnegative", description: start station in m}
            x_end_m: {$ref: "#/$defs/positive", description: end station in m}
            mass_kg: {$ref: "#/$defs/positive", description: total mass of the section in kg}
            EI_Nm2: {$ref: "#/$defs/positive", description: bending stiffness in N m^2}
            radius_m: {$ref: "#/$defs/positive", description: section radius in m}
            EA_N: {$ref: "#/$defs/positive", description: "axial stiffness in N (default 2 EI / r^2)"}
            GJ_Nm2: {$ref: "#/$defs/positive", description: "torsional stiffness in N m^2 (default EI / 1.3)"}
      lumped_masses:
        type: array
        description: point masses on the beam translations
        items:
          type: object
          additionalProperties: false
          required: [x_m, mass_kg]
          properties:
            name: {type: string, description: name of the mass}
            x_m: {$ref: "#/$defs/nonnegative", description: station in m}
            mass_kg: {$ref: "#/$defs/positive", description: mass in kg}
      payloads:
        type: array
        description: masses on springs (the internal structure of the strain-energy criterion)
        items:
          type: object
          additionalProperties: false
          required: [x_m, mass_kg, lateral_stiffness_N_m]
          properties:
            name: {type: string, description: name of the payload}
            x_m: {$ref: "#/$defs/nonnegative", description: attachment station in m}
            mass_kg: {$ref: "#/$defs/positive", description: mass in kg}
            lateral_stiffness_N_m: {$ref: "#/$defs/positive", description: lateral spring stiffness in N/m}
            axial_stiffness_N_m: {$ref: "#/$defs/positive", description: "axial spring stiffness in N/m (default the lateral one)"}
      thrust:
        type: object
        additionalProperties: false
        description: >-
          thrust softening: axial load of the accelerating vehicle as a geometric stiffness
          (give thrust_N or axial_acceleration_m_s2)
        properties:
          thrust_N: {$ref: "#/$defs/positive", description: thrust at the base in N}
          axial_acceleration_m_s2: {$ref: "#/$defs/positive", description: axial acceleration in m/s^2}
          use_softened:
            type: boolean
            description: "use the softened frequencies and shapes downstream (default false, as the paper)"
        oneOf:
          - required: [thrust_N]
          - required: [axial_acceleration_m_s2]
      # --- imported modes (source: nastran_punch or neutral) ---
      path: {type: string, description: "the punch (.pch) or neutral (.h5) file, relative to the working or workflow directory"}
      grids: {type: string, description: "nastran_punch: bulk-data file with the GRID cards"}
      eigenvalues_f06: {type: string, description: "nastran_punch: .f06 whose REAL EIGENVALUES table gives the generalized masses"}
      strain_energy_f06: {type: string, description: "nastran_punch: .f06 with the ELEMENT STRAIN ENERGIES tables (ESE = ALL) of the modes: the selection's external strain-energy fraction, with internal_elements"}
      internal_elements:
        type: array
        items: {type: integer}
        description: "nastran_punch with strain_energy_f06: element ids of the internal structure (payload springs, adapters, equipment)"
      generalized_mass:
        description: "nastran_punch: 'mass' (EIGRL NORM = MASS, default) or one value per punched mode"
        anyOf:
          - {const: mass}
          - {type: array, items: {$ref: "#/$defs/positive"}}
      units:
        type: object
        additionalProperties: false
        required: [length, mass]
        description: "nastran_punch: units of the FE model (time in s)"
        properties:
          length: {enum: [m, cm, mm, in, ft], description: length unit of the FE model}
          mass: {enum: [kg, t, Mg, g, slug, slinch], description: mass unit of the FE model}
      x_offset_m: {$ref: "#/$defs/number", description: added to the imported x stations (nose at x = 0)}
      internal_grids:
        type: array
        items: {type: integer}
        description: "grids that are not beam nodes (payload, equipment): internal structure"
      surface_grids:
        description: >-
          nastran_punch: skin grids whose translations the rbf mapping may use (mapping.points:
          fe_grids): a list of grid ids and '<first> THRU <last> [BY <step>]' ranges (as a
          case-control SET), or off_axis (every punched grid off the x axis that is not an
          internal grid); docs/fe_import.md
        anyOf:
          - {const: off_axis}
          - {type: string}
          - type: array
            items:
              anyOf:
                - {type: integer}
                - {type: string}
      internal_springs:
        type: array
        description: translational springs of the internal structure, for its strain energy
        items:
          type: object
          additionalProperties: false
          required: [grid, to_grid, stiffness_N_m]
          properties:
            grid: {type: integer, description: grid id at one end}
            to_grid: {type: integer, description: grid id at the other end}
            stiffness_N_m:
              description: "stiffness in N/m: one value or [kx, ky, kz]"
              anyOf:
                - {$ref: "#/$defs/nonnegative"}
                - {type: array, minItems: 3, maxItems: 3, items: {$ref: "#/$defs/nonnegative"}}
      rigid_modes: {type: integer, minimum: 0, description: "number of rigid-body modes in the file (default 6)"}
      degenerate_rtol: {$ref: "#/$defs/positive", description: "relative frequency agreement of a degenerate pitch/yaw pair (default 1e-4)"}
      classification_radius_m: {$ref: "#/$defs/positive", description: "radius weighing the torsion rotation in the classification (default 1 m)"}
