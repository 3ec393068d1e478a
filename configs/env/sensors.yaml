# Named sensor presets. An env config says `sensors: <preset>` or `sensors: {preset: <name>, <overrides>}`.
# Units are in the key names; `sigma` is deg for the compass and m for the depth sensor. `ship_mru` is the ship's
# motion-reference data sent to the vehicle (acoustic everywhere, optical near the station); `enabled: false`
# switches it off in any preset.
presets:
  ideal:            # no noise, no dropouts; the acoustic latency (range / sound speed) stays: it is physics
    usbl: {period_s: 1.0, processing_latency_s: 0.0, range_sigma_m: 0.0, range_sigma_rel: 0.0,
           bearing_sigma_deg: 0.0, dropout_prob: 0.0, dropout_prob_per_m: 0.0, attitude_sigma_deg: 0.0,
           motion_compensation: 1.0}
    depth: {period_s: 0.1, sigma: 0.0}
    compass: {period_s: 0.1, sigma: 0.0}
    dvl: {period_s: 0.1, sigma_m_s: 0.0, sigma_rel: 0.0, dropout_prob: 0.0}
    imu: {period_s: 0.1, attitude_sigma_deg: 0.0, rate_sigma_deg_s: 0.0}
    ship_mru: {enabled: true, acoustic_dropout_prob: 0.0, optical_dropout_prob: 0.0, attitude_sigma_deg: 0.0,
               rate_sigma_deg_s: 0.0, heave_sigma_m: 0.0,
               velocity_sigma_m_s: 0.0, acceleration_sigma_m_s2: 0.0}
  typical:          # a compact USBL (≈0.3 % of slant range), a strain-gauge depth sensor, a fluxgate compass
    usbl: {period_s: 1.0, processing_latency_s: 0.1, range_sigma_m: 0.02, range_sigma_rel: 0.003,
           bearing_sigma_deg: 0.3, dropout_prob: 0.05, dropout_prob_per_m: 0.002, attitude_sigma_deg: 0.1,
           motion_compensation: 0.9}
    depth: {period_s: 0.1, sigma: 0.01}
    compass: {period_s: 0.1, sigma: 0.5}
    dvl: {period_s: 0.2, sigma_m_s: 0.005, sigma_rel: 0.01, dropout_prob: 0.01}
    imu: {period_s: 0.1, attitude_sigma_deg: 0.05, rate_sigma_deg_s: 0.1}
    ship_mru: {enabled: true, acoustic_period_s: 3.0, acoustic_latency_s: 0.3, acoustic_dropout_prob: 0.1,
               optical_range_m: 5.0, optical_period_s: 0.1, optical_latency_s: 0.02, optical_dropout_prob: 0.02,
               attitude_sigma_deg: 0.05, rate_sigma_deg_s: 0.1, heave_sigma_m: 0.02, velocity_sigma_m_s: 0.01,
               acceleration_sigma_m_s2: 0.02}
  flume:            # the reference study's WT901BLE attitude sensor (0.05°, 10 Hz); the rest typical
    usbl: {period_s: 1.0, processing_latency_s: 0.1, range_sigma_m: 0.02, range_sigma_rel: 0.003,
           bearing_sigma_deg: 0.3, dropout_prob: 0.05, dropout_prob_per_m: 0.002, attitude_sigma_deg: 0.1,
           motion_compensation: 0.9}
    depth: {period_s: 0.1, sigma: 0.01}
    compass: {period_s: 0.1, sigma: 0.5}
    dvl: {period_s: 0.2, sigma_m_s: 0.005, sigma_rel: 0.01, dropout_prob: 0.01}
    imu: {period_s: 0.1, attitude_sigma_deg: 0.05, rate_sigma_deg_s: 0.05}
    ship_mru: {enabled: true, acoustic_period_s: 3.0, acoustic_latency_s: 0.3, acoustic_dropout_prob: 0.1,
               optical_range_m: 5.0, optical_period_s: 0.1, optical_latency_s: 0.02, optical_dropout_prob: 0.02,
               attitude_sigma_deg: 0.05, rate_sigma_deg_s: 0.1, heave_sigma_m: 0.02, velocity_sigma_m_s: 0.01,
               acceleration_sigma_m_s2: 0.02}
  degraded:         # a noisy, slow USBL that often loses pings, poor motion compensation
    usbl: {period_s: 2.0, processing_latency_s: 0.3, range_sigma_m: 0.1, range_sigma_rel: 0.01,
           bearing_sigma_deg: 1.0, dropout_prob: 0.2, dropout_prob_per_m: 0.01, attitude_sigma_deg: 0.5,
           motion_compensation: 0.5}
    depth: {period_s: 0.2, sigma: 0.05}
    compass: {period_s: 0.2, sigma: 2.0}
    dvl: {period_s: 0.5, sigma_m_s: 0.02, sigma_rel: 0.03, dropout_prob: 0.1}
    imu: {period_s: 0.1, attitude_sigma_deg: 0.2, rate_sigma_deg_s: 0.5}
    ship_mru: {enabled: true, acoustic_period_s: 6.0, acoustic_latency_s: 0.6, acoustic_dropout_prob: 0.3,
               optical_range_m: 2.5, optical_period_s: 0.2, optical_latency_s: 0.05, optical_dropout_prob: 0.1,
               attitude_sigma_deg: 0.2, rate_sigma_deg_s: 0.5, heave_sigma_m: 0.05, velocity_sigma_m_s: 0.03,
               acceleration_sigma_m_s2: 0.1}
