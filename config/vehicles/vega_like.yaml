# A Vega-like launch vehicle: aerodynamic shape and free-free stick model.
# Sources: public Vega figures (30 m, 3 m diameter, ~137 t at lift-off; fairing 2.6 m x ~7.9 m)
# and the tuned stick model of shared METHOD.md, which gives f = 4.00, 9.69, 15.24, 19.73 Hz
# (ratios 1 : 2.42 : 3.81 : 4.93 against the paper's Table 1: 1.00, 2.42, 3.84, 4.90), the third
# and fourth bending pairs payload-coupled.
name: vega_like
geometry:
  # tangent ogive fairing nose, conical adapter, cylinder, flat base (x from the nose)
  segments:
    - {kind: ogive, x_end_m: 6.0, radius_end_m: 1.3}
    - {kind: cone, x_end_m: 7.0, radius_end_m: 1.5}
    - {kind: cylinder, x_end_m: 30.0}
  base: flat
structure:
  elements_per_metre: 4
  # distributed sections, contiguous from the nose to the base; EA and GJ default to a thin-walled
  # tube of the given radius (EA = 2 EI / r^2, GJ = EI / (1 + nu), nu = 0.3)
  sections:
    - {name: fairing, x_start_m: 0.0, x_end_m: 7.9, mass_kg: 940.0, EI_Nm2: 1.664e+8, radius_m: 1.3}
    - {name: third_stage, x_start_m: 7.9, x_end_m: 11.8, mass_kg: 12000.0, EI_Nm2: 2.152e+9, radius_m: 1.5}
    - {name: second_stage, x_start_m: 11.8, x_end_m: 19.3, mass_kg: 26000.0, EI_Nm2: 2.152e+9, radius_m: 1.5}
    - {name: flare_joint, x_start_m: 19.3, x_end_m: 20.3, mass_kg: 1500.0, EI_Nm2: 4.214e+8, radius_m: 1.5}
    - {name: first_stage, x_start_m: 20.3, x_end_m: 30.0, mass_kg: 78600.0, EI_Nm2: 8.48e+9, radius_m: 1.5}
  lumped_masses:
    - {name: upper_stage, x_m: 7.0, mass_kg: 1044.0}
  payloads:
    # internal structure of the strain-energy criterion: a mass on springs to the beam
    - {name: payload, x_m: 7.5, mass_kg: 1070.0, lateral_stiffness_N_m: 1.179e+7}
