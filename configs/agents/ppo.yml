# PPO hyperparameters, RL-Zoo style: keyed by env id (also readable by `python -m rl_zoo3.train -conf`).
# Keys besides policy, n_envs, n_timesteps, normalize, policy_kwargs and env_kwargs go to the SB3 constructor.
auh_gym/AUHRecovery-v6:
  policy: MlpPolicy
  n_envs: 16
  n_timesteps: !!float 2e6
  normalize: true            # VecNormalize: observations and rewards
  n_steps: 256
  batch_size: 512
  n_epochs: 10
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  policy_kwargs:
    net_arch: {pi: [128, 128], vf: [128, 128]}
    log_std_init: -1.0
  env_kwargs: {}
auh_gym/AUHRecoveryCalm-v6:
  policy: MlpPolicy
  n_envs: 16
  n_timesteps: !!float 1e6
  normalize: true
  n_steps: 256
  batch_size: 512
  n_epochs: 10
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  policy_kwargs:
    net_arch: {pi: [128, 128], vf: [128, 128]}
    log_std_init: -1.0
auh_gym/AUHStationKeep-v6:
  policy: MlpPolicy
  n_envs: 16
  n_timesteps: !!float 1e6
  normalize: true
  n_steps: 256
  batch_size: 512
  gamma: 0.995
  policy_kwargs:
    net_arch: {pi: [128, 128], vf: [128, 128]}
    log_std_init: -1.0
