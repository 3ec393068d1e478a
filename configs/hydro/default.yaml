# yaml-language-server: $schema=../schema/hydro.schema.json
# Default hydrodynamic database: AUH (reference study, Table 1) beside the 20 m host ship.
# Units are in the key names. Build with: auh hydro build --config configs/hydro/default.yaml
name: default
water:
  rho_kg_m3: 1025.0
  g_m_s2: 9.81
  depth_m: .inf            # deep water; a number (m) for finite depth
auh:
  diameter_m: 1.0
  height_m: 0.44
  mass_kg: 122.6
  bg_m: 0.037
  profile: lens            # lens (derived neutrally buoyant) | ellipsoid
  n_profile: 10            # panels along the meridian (see `auh hydro convergence`)
  n_theta: 20              # panels around the axis
ship:
  length_m: 20.0
  beam_m: 4.0
  draft_m: 0.85
  panel_size_m: 0.5
  lid_panel_size_m: 1.0
  roll_damping_ratio: 0.05
  pitch_damping_ratio: 0.05
frequencies:
  min_rad_s: 0.2
  max_rad_s: 3.5
  count: 34
headings_deg: [0, 45, 90, 135, 180]     # 225, 270, 315 are added (all 8 are solved; y > 0 positions mirror y < 0)
near_grid:                              # multibody positions (AUH CG), ship frame; y > 0 by symmetry
  x_m: [-16, -13, -11.5, -10, -8, -6, -4, -2, 0, 2, 3, 5, 7, 8.5, 10, 11.5, 13, 16]
  y_m: [-8, -5, -3.5, -3.25, -3.0, -2.7, -2.4, -2.1, -1.8, -1.5, -1.2, 0]   # 0.25-0.3 m across the bilge, where
                                        # the AUH's interaction with the hull (its roll most) changes fastest
  z_m: [-2.0]
  low_stride: 4                         # the multibody every 4th frequency below 1.6 rad/s, every 2nd above
  low_below_rad_s: 1.6
far_grid:                               # ship-alone field points for the far-field load model
  half_width_m: 50.0
  spacing_m: 1.25                      # a quarter wave at 3.5 rad/s
  z_m: -2.0
blend:                                  # hand-over by horizontal distance from the hull
  inner_m: 3.0
  outer_m: 6.0
alone_z_m: [-12, -8, -5, -3, -2, -1.5, -1.0, -0.6]
alone_high_frequencies: {min_rad_s: 3.75, max_rad_s: 12.0, count: 34}   # AUH alone above the band, + A(inf)
drift:                                  # control surface of the mean drift loads (a spheroid about the AUH's CB)
  radius_m: 0.75
  half_height_m: 0.5                    # cut near the surface to keep clearance_m below it
  n_polar: 12
  n_azimuth: 24
  clearance_m: 0.05
alone_mesh:                             # the AUH's own coefficients (axisymmetric, cheap); see `auh hydro convergence`
  n_profile: 32
  n_theta: 32
# The study's Fig. 7: AUH and ship in a current (both advance at this speed along +x through the water)
inflow_speeds_kn: [0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0]   # 0 kn: the same formulation, for reference
inflow_positions_m: [[3.0, -2.4, -2.0]]
inflow_headings_deg: [0.0]
inflow_frequencies: {min_rad_s: 0.3, max_rad_s: 3.3, count: 11}
