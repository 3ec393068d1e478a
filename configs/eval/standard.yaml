# The standard scenario set of `auh evaluate` (issue 5): the same seeded episodes for every policy.
# Each scenario fixes parts of the recovery env's scenario through reset options (the rest is drawn from the
# episode's seed: start pose, wave phases, model spread, sensor quality) and may override the env config.
# Units are in the key names. Headings: 0 following, 90 beam (from the weather side y < 0), 180 head; 45 and 135
# oblique from the weather side (issue 18).
env_id: auh_gym/AUHRecovery-v6
episodes: 16           # per scenario (issue 18: ≥ 16, for intervals that can tell policies apart); `--episodes N` overrides
seed: 0                # episode k of every scenario uses seed + k
scenarios:
  - name: calm
    options: {hs_m: 0.0, tp_s: 6.0, current_speed_m_s: 0.0}
  - name: following_hs0.5
    options: {hs_m: 0.5, tp_s: 5.0, heading_deg: 0.0, current_speed_m_s: 0.05}
  - name: beam_hs0.5
    options: {hs_m: 0.5, tp_s: 5.0, heading_deg: 90.0, current_speed_m_s: 0.05}
  - name: head_hs0.5
    options: {hs_m: 0.5, tp_s: 5.0, heading_deg: 180.0, current_speed_m_s: 0.05}
  - name: beam_hs1.0
    options: {hs_m: 1.0, tp_s: 6.0, heading_deg: 90.0, current_speed_m_s: 0.05}
  - name: oblique45_hs1.0
    options: {hs_m: 1.0, tp_s: 6.0, heading_deg: 45.0, current_speed_m_s: 0.05}
  - name: oblique135_hs1.0
    options: {hs_m: 1.0, tp_s: 6.0, heading_deg: 135.0, current_speed_m_s: 0.05}
  - name: following_hs1.5
    options: {hs_m: 1.5, tp_s: 7.0, heading_deg: 0.0, current_speed_m_s: 0.05}
  - name: beam_hs1.5
    options: {hs_m: 1.5, tp_s: 7.0, heading_deg: 90.0, current_speed_m_s: 0.05}
  - name: current_0.3
    options: {hs_m: 0.5, tp_s: 5.0, heading_deg: 0.0, current_speed_m_s: 0.3, current_direction_deg: 90.0}
  - name: degraded_sensors
    options: {hs_m: 1.0, tp_s: 6.0, heading_deg: 180.0, current_speed_m_s: 0.05}
    overrides: {sensors: degraded}
  - name: flume_sensors
    options: {hs_m: 1.0, tp_s: 6.0, heading_deg: 0.0, current_speed_m_s: 0.05}
    overrides: {sensors: flume}
