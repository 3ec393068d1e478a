# yaml-language-server: $schema=../schema/env.schema.json
# auh_gym/AUHRecovery-v6: from tens of metres out to the recovery station, then hold it.
# Units are in the key names; ranges are [low, high] drawn uniformly at every reset.
sim_config: configs/sim/default.yaml   # database, damping, thrusters, buoyancy engines
sim_dt_s: 0.05
ctrl_dt_s: 0.1
wave_ramp_s: 0.0                       # episodes start on the steady-state wave response (must be 0)
time_limit_s: 300.0
station_m: [3.0, -2.4, -2.0]          # ship frame; the station moves with the ship
action_mode: wrench                   # or: thrusters
privileged: false
area:
  x_m: [-22.5, 27.5]
  y_m: [-30.0, 0.0]
  z_m: [-6.0, 0.0]                    # 0: up to the surface (breaching ends the episode)
  z_nodes_m: [-6.0, -4.0, -3.0, -2.5, -2.0, -1.5, -1.0, -0.6]
start:
  range_m: [12.0, 22.0]               # horizontal distance from the station
  bearing_deg: [210.0, 330.0]         # from the ship's x axis toward y; 270 = straight out to port
  z_m: [-4.0, -1.5]
  yaw_deg: [-180.0, 180.0]
  speed_m_s: [0.0, 0.0]
sea:
  spectrum: pm
  hs_m: [0.25, 1.0]
  tp_s: [4.0, 8.0]
  headings_deg: [0.0, 45.0, 90.0, 135.0, 180.0, 270.0]   # toward; 45 and 135 oblique from the weather side
  n_components: 24
  omega_min_rad_s: 0.4
  omega_max_rad_s: 3.4
  component_seed: 0
current:
  speed_m_s: [0.0, 0.1]
  direction_deg: [0.0, 360.0]
model:                                # ± relative spread per episode
  mass_rel: 0.002
  inertia_rel: 0.1
  damping_rel: 0.2
  calibrated_damping: true           # roll/pitch damping ratio within the sim config's calibrated interval
sensors:
  preset: typical
  quality: [0.5, 1.5]                 # noise multiplier per episode
reward:
  progress: 1.0
  distance: 0.01
  station_motion: 0.5
  energy: 0.01
  safety: 1.0
  success: 100.0
  failure: 100.0
  motion_radius_m: 2.0
  safety_margin_m: 0.5
  rate_weight_s: 1.0
success:
  position_tol_m: 0.5
  speed_tol_m_s: 0.25
  rate_tol_deg_s: 5.0
  hold_s: 10.0
  terminate: true
