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
