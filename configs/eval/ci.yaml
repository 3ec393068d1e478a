# The scenario set of the CI rollouts (tests/agents/test_rollouts.py): a few seeded episodes in seas the
# baselines handle, from the standard set (configs/eval/standard.yaml).
env_id: auh_gym/AUHRecovery-v6
episodes: 2
seed: 100
scenarios:
  - name: calm
    options: {hs_m: 0.0, tp_s: 6.0, current_speed_m_s: 0.0}
  - name: following_hs0.5
    options: {hs_m: 0.5, tp_s: 5.0, heading_deg: 0.0, current_speed_m_s: 0.05}
  - name: head_hs0.5
    options: {hs_m: 0.5, tp_s: 5.0, heading_deg: 180.0, current_speed_m_s: 0.05}
