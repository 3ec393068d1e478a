# TD3 hyperparameters, RL-Zoo style (keyed by env id).
auh_gym/AUHRecovery-v6:
  policy: MlpPolicy
  noise_type: normal
  noise_std: 0.1
  n_envs: 4
  n_timesteps: !!float 5e5
  normalize: true
  learning_rate: !!float 1e-3
  buffer_size: 300000
  batch_size: 256
  learning_starts: 5000
  gamma: 0.995
  train_freq: 4
  gradient_steps: 2
  policy_kwargs:
    net_arch: [256, 256]
auh_gym/AUHRecoveryCalm-v6:
  policy: MlpPolicy
  noise_type: normal
  noise_std: 0.1
  n_envs: 4
  n_timesteps: !!float 3e5
  normalize: true
  learning_starts: 5000
  gamma: 0.995
  train_freq: 4
  gradient_steps: 2
  policy_kwargs:
    net_arch: [256, 256]
auh_gym/AUHStationKeep-v6:
  policy: MlpPolicy
  noise_type: normal
  noise_std: 0.1
  n_envs: 4
  n_timesteps: !!float 3e5
  normalize: true
  learning_starts: 5000
  gamma: 0.995
  train_freq: 4
  gradient_steps: 2
  policy_kwargs:
    net_arch: [256, 256]
