# yaml-language-server: $schema=../schema/env.schema.json
# auh_gym/AUHStationKeep-v6: start near the station and hold it for the whole episode.
base: configs/env/recovery.yaml
time_limit_s: 120.0
start:
  range_m: [0.0, 2.0]
  bearing_deg: [0.0, 360.0]
  z_m: [-2.5, -1.5]
success:
  terminate: false
