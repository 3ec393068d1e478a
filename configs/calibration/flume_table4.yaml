# yaml-language-server: $schema=../schema/calibration.schema.json
# The reference study's wave-flume roll test (its section 4, Table 4); see data/measured/README.md.
# Units are in the key names. Run: auh calibrate --case configs/calibration/flume_table4.yaml \
#   --data data/measured/table4_roll.csv --out results/calibration/table4
name: flume_table4
description: >-
  AUH (Table 1) at neutral buoyancy in the 75 m x 1.8 m x 1.2 m deep wave flume of Zhejiang University,
  CG 0.6 m above the bottom, regular waves T = 1 ... 5 s, H = 0.1 and 0.2 m, roll measured with a
  WT901BLE attitude sensor (0.05 deg stability, 10 Hz).
water:
  rho_kg_m3: 1025.0      # the project's sea water (the study does not say; neutral buoyancy was trimmed in the flume)
  g_m_s2: 9.81
  depth_m: 1.2
auh:
  diameter_m: 1.0
  height_m: 0.44
  mass_kg: 122.6
  bg_m: 0.037
  profile: lens
cg_above_bottom_m: 0.6
flume:
  width_m: 1.8
  length_m: 75.0
  wall_mode: 1           # first cross-flume mode: 0.65 Hz (T = 1.54 s) in 1.2 m of water (NOTES.md)
wave_heading_deg: 90     # the waves run along the AUH's y axis, so roll is the excited rotation
periods_s: [1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0]
wave_heights_m: [0.1, 0.2]   # Table 4 does not say which row used which height
dofs: [roll]
measurement:             # used because Table 4 gives no uncertainty
  sigma_deg_m: 1.0       # 0.05 deg sensor stability over a 0.05 m wave amplitude
  sigma_rel: 0.05        # wave-height repeatability of the wave maker
  sigma_m_m: 0.01
bem:
  coefficients: data/measured/flume_table4_bem.nc
  frequencies: {min_rad_s: 0.8, max_rad_s: 7.2, count: 65}
  n_profile: 32
  n_theta: 32
effects: []              # the inviscid potential-flow model ("Study 1" in the study's words)
calibration:
  alpha: 0.01
  max_effects: 3
