# yaml-language-server: $schema=../schema/env.schema.json
# auh_gym/AUHRecoveryCalm-v6: the recovery task in calm water, no current (a curriculum's first stage).
base: configs/env/recovery.yaml
sea:
  hs_m: [0.0, 0.0]
current:
  speed_m_s: [0.0, 0.0]
