# yaml-language-server: $schema=../schema/sim.schema.json
# Default time-domain simulation (auh simulate, and auh hydro rao --config for the same damping).
# Units are in the key names. Body frame: x forward, y to port, z up, origin at the AUH's CG.
database: data/hydro/default.nc
sim_dt_s: 0.05          # physics step
ctrl_dt_s: 0.1          # control / output step (a whole multiple of sim_dt_s)
# how the two layers share the motion (docs/physics.md, "The seakeeping reference", "The hand-over")
reference_rad_s: 0.15          # bandwidth of the seakeeping reference the wave loads follow
reference_max_offset_m: 0.3    # it stays this close to the vehicle's low-frequency position
handover_rad_s: 0.03           # the seakeeping layer's free DOFs hand low-frequency motion to the slow layer
handover_damping_ratio: 1.0
handover_filter_rad_s: 0.15    # corner of the low-pass whose motion is handed over
damping:
  # quadratic drag on the velocity relative to the water (N s^2/m^2; N m s^2/rad^2), assumed C_d (see README);
  # roll and pitch: none, the flume's roll data were explained by the linear ratio below alone
  quadratic: [113.0, 113.0, 483.0, 0.0, 0.0, 1.0]
  linear: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  # roll and pitch linear damping as a fraction of critical (the study's eq. 16), calibrated on the reference
  # study's flume roll data (Table 4): `auh calibrate --case configs/calibration/flume_table4.yaml --data
  # data/measured/table4_roll.csv` names roll_linear_damping 0.1023 with its bootstrap 95 % interval (its
  # look-alike, quadratic roll drag, ties on those data: docs/calibration.md); was 0.1 and 10.3 N m s^2/rad^2
  # of quadratic drag, assumed. The envs draw the ratio within the interval per episode.
  roll_pitch_damping_ratio: 0.1023
  roll_pitch_damping_ratio_interval: [0.084, 0.277]
  wave_amplitude_m: 0.5           # where auh hydro rao --config linearises the quadratic drag
current:
  speed_m_s: 0.0
  direction_deg: 0.0    # toward, from the ship's x axis toward y
thrusters:              # four vectoring thrusters on the rim, pushing tangentially (counter-clockwise)
  - {position_m: [0.3182, 0.3182, 0.0], direction: [-0.7071, 0.7071, 0.0]}
  - {position_m: [-0.3182, 0.3182, 0.0], direction: [-0.7071, -0.7071, 0.0]}
  - {position_m: [-0.3182, -0.3182, 0.0], direction: [0.7071, -0.7071, 0.0]}
  - {position_m: [0.3182, -0.3182, 0.0], direction: [0.7071, 0.7071, 0.0]}
  # each also takes max_thrust_n (122.6 = 12.5 kgf: the study's 50 kgf over four), time_constant_s (0.2),
  # max_vector_deg (90: thrust turned up to vertical), vector_time_constant_s (0.3)
buoyancy_engines:       # 2 x 500 ml oil bladders, fore and aft
  - {position_m: [0.25, 0.0, 0.0], max_volume_ml: 500.0, max_rate_ml_s: 10.0}
  - {position_m: [-0.25, 0.0, 0.0], max_volume_ml: 500.0, max_rate_ml_s: 10.0}
table:                  # coefficients tabulated on a box around the start, interpolated as the AUH moves
  half_width_m: 4.0
  spacing_m: 1.0
  half_height_m: 1.0
  spacing_z_m: 0.5
  refresh_m: 0.1       # loads re-interpolated when the slow position has moved this far, or left its table cell;
                       # between, they follow their gradient (jumps kick the free translation: docs/physics.md)
  follow_m: 0.01       # between, along their gradient to a point following it with this much play
  follow_step_m: 0.002 # in steps of this much
  radiation_refresh_m: 0.5  # A-infinity, the memory and the mean drift re-interpolated this far apart
