# A Vega-like launch vehicle: aerodynamic shape and free-free stick model.
# Sources: public Vega figures (30 m, 3 m diameter, ~137 t at lift-off; fairing 2.6 m x ~7.9 m)
# and the tuned stick model of shared METHOD.md, which gives f = 4.00, 9.69, 15.24, 19.73 Hz
# (ratios 1 : 2.42 : 3.81 : 4.93 against the paper's Table 1: 1.00, 2.42, 3.84, 4.90), the third
# and fourth bending pairs payload-coupled. Built on a 0.25 m grid with nodes at the section ends,
# these numbers give 3.99, 9.82, 15.21, 19.59 Hz: ratios 1 : 2.46 : 3.81 : 4.91, within 1.7 % of
# Table 1 (tests/unit/test_structure.py checks 3 %).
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
  # thrust softening (the paper's footnote): the axial load of the accelerating vehicle as a
  # geometric stiffness. 2.2 MN is a round value of the order of the P80 first stage's published
  # average thrust; with use_softened: false (the paper's choice) the analysis keeps the unloaded
  # modes and fe_modes.h5 stores the softened frequencies beside them (first pair -1.05 %).
  thrust: {thrust_N: 2.2e+6, use_softened: false}
