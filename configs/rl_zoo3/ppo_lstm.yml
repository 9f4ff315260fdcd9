# rl-zoo3 hyperparameters (recurrent_ppo) of the ride_env tasks. GENERATED from configs/train/*.yaml by
# scripts/export_rl_zoo3.py: edit those files, then re-run the script (a test checks
# that this file is in sync). Usage:
#   python -m rl_zoo3.train --algo ppo_lstm --env ride_env/SeatDamper-v0 --gym-packages ride_env \
#       --conf-file configs/rl_zoo3/ppo_lstm.yml
# recurrent_ppo is sb3-contrib's (in the train extra: pip install 'ride_env[train]'); rl-zoo3
# calls it 'ppo_lstm'. Only the tasks with an algos.recurrent_ppo section in configs/train are here.
# A 'residual' setting of configs/train (a correction on top of a classical
# controller, agents/residual.py) has no rl-zoo3 form: these entries train the
# plain policy with the same hyperparameters. A 'constraint' setting (the
# Lagrangian stroke constraint, agents/constrained.py) has none either: these
# entries train without it.
ride_env/SeatDamper-v0:
  n_envs: 16
  n_timesteps: 2000000
  policy: MlpLstmPolicy
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_obs': 10.0, 'gamma': 0.9}"
  env_kwargs:
    full_state: false
    reward_weights: [1.0, 0.0]
    stroke_penalty_weight: 500.0
    stroke_penalty_start: 0.8
  learning_rate: 0.0003
  n_steps: 256
  batch_size: 1024
  n_epochs: 10
  gamma: 0.9
  gae_lambda: 0.8
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.Tanh, log_std_init=-0.5, lstm_hidden_size=64,\
    \ enable_critic_lstm=True)"
ride_env/AllDampers-v0:
  n_envs: 16
  n_timesteps: 2000000
  policy: MlpLstmPolicy
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_obs': 10.0, 'gamma': 0.9}"
  env_kwargs:
    full_state: false
    stroke_penalty_weight: 500.0
    stroke_penalty_start: 0.8
  learning_rate: 0.0003
  n_steps: 256
  batch_size: 1024
  n_epochs: 10
  gamma: 0.9
  gae_lambda: 0.8
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.Tanh, log_std_init=-0.5, lstm_hidden_size=64,\
    \ enable_critic_lstm=True)"
