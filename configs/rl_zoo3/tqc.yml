# rl-zoo3 hyperparameters (tqc) of the ride_env tasks. GENERATED from configs/train/*.yaml by
# scripts/export_rl_zoo3.py: edit those files, then re-run the script (a test checks
# that this file is in sync). Usage:
#   python -m rl_zoo3.train --algo tqc --env ride_env/SeatDamper-v0 --gym-packages ride_env \
#       --conf-file configs/rl_zoo3/tqc.yml
# tqc is sb3-contrib's (in the train extra: pip install 'ride_env[train]'); rl-zoo3
# calls it 'tqc'. Only the tasks with an algos.tqc section in configs/train are here.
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
  learning_rate: 0.001
  buffer_size: 300000
  batch_size: 256
  train_freq: 1
  gradient_steps: 2
  learning_starts: 5000
  tau: 0.01
  gamma: 0.99
  top_quantiles_to_drop_per_net: 2
  policy_kwargs: "dict(net_arch=[128, 128], activation_fn=nn.ReLU, n_quantiles=25, n_critics=2)"
ride_env/AllDampers-v0:
  n_envs: 8
  n_timesteps: 500000
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': False, 'clip_obs': 10.0, 'gamma': 0.99}"
  env_kwargs:
    full_state: true
    stroke_penalty_weight: 500.0
    stroke_penalty_start: 0.8
  learning_rate: 0.001
  buffer_size: 300000
  batch_size: 256
  train_freq: 1
  gradient_steps: 2
  learning_starts: 5000
  tau: 0.01
  gamma: 0.99
  top_quantiles_to_drop_per_net: 2
  policy_kwargs: "dict(net_arch=[128, 128], activation_fn=nn.ReLU, n_quantiles=25, n_critics=2)"
