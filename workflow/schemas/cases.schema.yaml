$schema: "https://json-schema.org/draft/2020-12/schema"
description: One row of the campaign table (flight points).
type: object
additionalProperties: false
required: [case, mach, alpha_deg, speed_m_s, density_kg_m3]
properties:
  case: {type: string, pattern: "^[A-Za-z0-9_.+-]+$", description: case name (a results folder)}
  mach: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, description: free-stream Mach number (subsonic)}
  alpha_deg: {type: number, minimum: -30, maximum: 30, description: angle of attack in the x-z plane}
  speed_m_s: {type: number, exclusiveMinimum: 0, description: free-stream speed}
  density_kg_m3: {type: number, exclusiveMinimum: 0, description: free-stream density}
  frequency_scale: {type: number, exclusiveMinimum: 0, default: 1.0, description: factor on every natural frequency (stability only)}
  modes: {type: string, default: all, description: "all, pitch, yaw or space-separated mode ids (stability only)"}
  structural_damping_ratio: {type: number, minimum: 0, exclusiveMaximum: 1, default: 0.0, description: viscous modal damping ratio (stability only)}
  gaf_speed_m_s:
    type: number
    exclusiveMinimum: 0
    description: >-
      speed of the CFD whose GAF this case reads in reduced frequency k = omega L / V (inviscid
      flow at the same Mach and incidence); empty = the case's own speed
