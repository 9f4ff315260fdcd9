# rl-zoo3 hyperparameters (ppo) of the ride_env tasks. GENERATED from configs/train/*.yaml by
# scripts/export_rl_zoo3.py: edit those files, then re-run the script (a test checks
# that this file is in sync). Usage:
#   python -m rl_zoo3.train --algo ppo --env ride_env/SeatDamper-v0 --gym-packages ride_env \
#       --conf-file configs/rl_zoo3/ppo.yml
# A 'residual' setting of configs/train (a correction on top of a classical
# controller, agents/residual.py) has no rl-zoo3 form: these entries train the
# plain policy with the same hyperparameters. A 'constraint' setting (the
# Lagrangian stroke constraint, agents/constrained.py) has none either: these
# entries train without it.
ride_env/SeatDamper-v0:
  n_envs: 16
  n_timesteps: 2000000
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_obs': 10.0, 'gamma': 0.9}"
  env_kwargs:
    full_state: true
    reward_weights: [1.0, 0.0]
    stroke_penalty_weight: 500.0
    stroke_penalty_start: 0.8
  learning_rate: 0.0001
  n_steps: 1024
  batch_size: 2048
  n_epochs: 10
  gamma: 0.9
  gae_lambda: 0.8
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: "dict(net_arch=[128, 128], activation_fn=nn.Tanh, log_std_init=-2.0)"
ride_env/CabDampers-v0:
  n_envs: 16
  n_timesteps: 2000000
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_obs': 10.0, 'gamma': 0.9}"
  env_kwargs:
    full_state: true
    stroke_penalty_weight: 2000.0
  learning_rate: 0.0001
  n_steps: 1024
  batch_size: 2048
  n_epochs: 10
  gamma: 0.9
  gae_lambda: 0.8
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: "dict(net_arch=[128, 128], activation_fn=nn.Tanh, log_std_init=-2.0)"
ride_env/FifthWheelDamper-v0:
  n_envs: 16
  n_timesteps: 3000000
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_obs': 10.0, 'gamma': 0.9}"
  env_kwargs:
    full_state: true
    stroke_penalty_weight: 100.0
  learning_rate: 0.0003
  n_steps: 1024
  batch_size: 2048
  n_epochs: 10
  gamma: 0.9
  gae_lambda: 0.8
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: "dict(net_arch=[128, 128], activation_fn=nn.Tanh, log_std_init=-1.0)"
ride_env/AllDampers-v0:
  n_envs: 16
  n_timesteps: 1600000
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_obs': 10.0, 'gamma': 0.9}"
  env_kwargs:
    full_state: true
    stroke_penalty_weight: 500.0
    stroke_penalty_start: 0.8
  learning_rate: 0.0001
  n_steps: 1024
  batch_size: 2048
  n_epochs: 10
  gamma: 0.9
  gae_lambda: 0.8
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: "dict(net_arch=[128, 128], activation_fn=nn.Tanh, log_std_init=-2.0)"
ride_env/SeatDamperPreview-v0:
  n_envs: 16
  n_timesteps: 2000000
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_obs': 10.0, 'gamma': 0.9}"
  env_kwargs:
    observation_version: 1
    full_state: true
    reward_weights: [1.0, 0.0]
    stroke_penalty_weight: 500.0
    stroke_penalty_start: 0.8
  learning_rate: 0.0001
  n_steps: 1024
  batch_size: 2048
  n_epochs: 10
  gamma: 0.9
  gae_lambda: 0.8
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: "dict(net_arch=[128, 128], activation_fn=nn.Tanh, log_std_init=-2.0)"
ride_env/AllDampersPreview-v0:
  n_envs: 16
  n_timesteps: 1600000
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_obs': 10.0, 'gamma': 0.9}"
  env_kwargs:
    observation_version: 1
    full_state: true
    stroke_penalty_weight: 500.0
    stroke_penalty_start: 0.8
  learning_rate: 0.0001
  n_steps: 1024
  batch_size: 2048
  n_epochs: 10
  gamma: 0.9
  gae_lambda: 0.8
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: "dict(net_arch=[128, 128], activation_fn=nn.Tanh, log_std_init=-2.0)"
