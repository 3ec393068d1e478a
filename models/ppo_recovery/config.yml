algo: ppo
env_id: auh_gym/AUHRecovery-v6
seed: 1
config_file: configs/agents/ppo_residual.yml
hyperparams:
  policy: MlpPolicy
  n_envs: 16
  n_timesteps: 1500000
  normalize: true
  residual:
    base: lqr
    scale: 0.3
  n_steps: 256
  batch_size: 512
  n_epochs: 10
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: 0.0001
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  policy_kwargs:
    net_arch:
      pi:
      - 128
      - 128
      vf:
      - 128
      - 128
    log_std_init: -3.0
  env_kwargs: {}
