# PPO learning corrections to the LQR baseline (residual policy learning): the shipped policy's config.
# `residual` is this project's key (RL Zoo does not know it): train with `auh train --config` this file.
auh_gym/AUHRecovery-v6:
  policy: MlpPolicy
  n_envs: 16
  n_timesteps: !!float 1.5e6
  normalize: true            # VecNormalize: observations and rewards
  residual: {base: lqr, scale: 0.3}   # env action = clip(LQR(obs) + 0.3 · PPO action)
  n_steps: 256
  batch_size: 512
  n_epochs: 10
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: !!float 1e-4
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  policy_kwargs:
    net_arch: {pi: [128, 128], vf: [128, 128]}
    log_std_init: -3.0         # little exploration noise: the hold (rates < 5°/s) does not survive more
  env_kwargs: {}
