# rl-zoo3 hyperparameters (td3) of the ride_env tasks. GENERATED from configs/train/*.yaml by
# scripts/export_rl_zoo3.py: edit those files, then re-run the script (a test checks
# that this file is in sync). Usage:
#   python -m rl_zoo3.train --algo td3 --env ride_env/SeatDamper-v0 --gym-packages ride_env \
#       --conf-file configs/rl_zoo3/td3.yml
# A 'residual' setting of configs/train (a correction on top of a classical
# controller, agents/residual.py) has no rl-zoo3 form: these entries train the
# plain policy with the same hyperparameters. A 'constraint' setting (the
# Lagrangian stroke constraint, agents/constrained.py) has none either: these
# entries train without it.
ride_env/SeatDamper-v0:
  n_envs: 8
  n_timesteps: 500000
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': False, 'clip_obs': 10.0, 'gamma': 0.99}"
  env_kwargs:
    full_state: true
    reward_weights: [1.0, 0.0]
    stroke_penalty_weight: 500.0
    stroke_penalty_start: 0.8
  noise_type: normal
  noise_std: 0.1
  learning_rate: 0.001
  buffer_size: 300000
  batch_size: 256
  train_freq: 1
  gradient_steps: 2
  learning_starts: 5000
  tau: 0.005
  gamma: 0.99
  policy_delay: 2
  target_policy_noise: 0.2
  target_noise_clip: 0.5
  policy_kwargs: "dict(net_arch=[128, 128], activation_fn=nn.ReLU)"
ride_env/CabDampers-v0:
  n_envs: 8
  n_timesteps: 500000
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': False, 'clip_obs': 10.0, 'gamma': 0.99}"
  env_kwargs:
    full_state: true
    stroke_penalty_weight: 2000.0
  noise_type: normal
  noise_std: 0.1
  learning_rate: 0.001
  buffer_size: 300000
  batch_size: 256
  train_freq: 1
  gradient_steps: 2
  learning_starts: 5000
  tau: 0.005
  gamma: 0.99
  policy_delay: 2
  target_policy_noise: 0.2
  target_noise_clip: 0.5
  policy_kwargs: "dict(net_arch=[128, 128], activation_fn=nn.ReLU)"
ride_env/FifthWheelDamper-v0:
  n_envs: 8
  n_timesteps: 500000
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': False, 'clip_obs': 10.0, 'gamma': 0.99}"
  env_kwargs:
    full_state: true
    stroke_penalty_weight: 100.0
  noise_type: normal
  noise_std: 0.1
  learning_rate: 0.001
  buffer_size: 300000
  batch_size: 256
  train_freq: 1
  gradient_steps: 2
  learning_starts: 5000
  tau: 0.005
  gamma: 0.99
  policy_delay: 2
  target_policy_noise: 0.2
  target_noise_clip: 0.5
  policy_kwargs: "dict(net_arch=[128, 128], activation_fn=nn.ReLU)"
ride_env/AllDampers-v0:
  n_envs: 8
  n_timesteps: 500000
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': False, 'clip_obs': 10.0, 'gamma': 0.99}"
  env_kwargs:
    full_state: true
    stroke_penalty_weight: 500.0
    stroke_penalty_start: 0.8
  noise_type: normal
  noise_std: 0.1
  learning_rate: 0.001
  buffer_size: 300000
  batch_size: 256
  train_freq: 1
  gradient_steps: 2
  learning_starts: 5000
  tau: 0.005
  gamma: 0.99
  policy_delay: 2
  target_policy_noise: 0.2
  target_noise_clip: 0.5
  policy_kwargs: "dict(net_arch=[128, 128], activation_fn=nn.ReLU)"
ride_env/SeatDamperPreview-v0:
  n_envs: 8
  n_timesteps: 500000
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': False, 'clip_obs': 10.0, 'gamma': 0.99}"
  env_kwargs:
    observation_version: 1
    full_state: true
    reward_weights: [1.0, 0.0]
    stroke_penalty_weight: 500.0
    stroke_penalty_start: 0.8
  noise_type: normal
  noise_std: 0.1
  learning_rate: 0.001
  buffer_size: 300000
  batch_size: 256
  train_freq: 1
  gradient_steps: 2
  learning_starts: 5000
  tau: 0.005
  gamma: 0.99
  policy_delay: 2
  target_policy_noise: 0.2
  target_noise_clip: 0.5
  policy_kwargs: "dict(net_arch=[128, 128], activation_fn=nn.ReLU)"
ride_env/AllDampersPreview-v0:
  n_envs: 8
  n_timesteps: 500000
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': False, 'clip_obs': 10.0, 'gamma': 0.99}"
  env_kwargs:
    observation_version: 1
    full_state: true
    stroke_penalty_weight: 500.0
    stroke_penalty_start: 0.8
  noise_type: normal
  noise_std: 0.1
  learning_rate: 0.001
  buffer_size: 300000
  batch_size: 256
  train_freq: 1
  gradient_steps: 2
  learning_starts: 5000
  tau: 0.005
  gamma: 0.99
  policy_delay: 2
  target_policy_noise: 0.2
  target_noise_clip: 0.5
  policy_kwargs: "dict(net_arch=[128, 128], activation_fn=nn.ReLU)"
