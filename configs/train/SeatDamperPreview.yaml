# Training configuration of the SeatDamperPreview task (the SeatDamper hardware with a road preview sensor, 0.5 s ahead): the semi-active seat damper (target: driver vertical a_wz).
#
#   ride-env train --env SeatDamperPreview             # PPO, the default algo below
#   ride-env train --env SeatDamperPreview --algo sac  # the algos.sac section
#
# Top-level keys apply to every algorithm; algos.<algo> holds what is specific to one (a
# mapping there, e.g. hyperparams or normalize, is merged key by key into the top-level
# one). Loading is strict: an unknown key or a bad value is an error naming its key path
# (agents/train/config.py, TrainConfig). configs/rl_zoo3/*.yml are generated from these files;
# after a change run: python scripts/export_rl_zoo3.py
env: SeatDamperPreview
algo: ppo
seed: 0
env_kwargs:
  observation_version: 1  # the preview tasks' observations build on the Markov (-v1) ones
  full_state: true        # observe the model state, the information the classical controllers get
  reward_weights: [1.0, 0.0]   # reward the seat's own axis (a_wz); a_wx is road noise to it
  stroke_penalty_weight: 500.0 # keep within the usable stroke: the benchmark allows 0.5 % of the time beyond
  stroke_penalty_start: 0.8    # ... so penalise from 80 % of the stroke (a margin to the stops)
# No residual block: PPO from scratch on the preview observation (the preview LQR,
# preview_iso_lqr, is the classical baseline; a residual on it is one block away).
normalize: {norm_obs: true, norm_reward: true, clip_obs: 10.0}  # gamma: hyperparams.gamma
eval: {freq_steps: 200000, episodes: 30, exceedance_limit: 0.004}  # validation roads; keep the tuning's stroke margin
checkpoint_freq_steps: 100000
policy: MlpPolicy
algos:
  ppo:
    n_envs: 16
    timesteps: 2000000    # about 5k steps/s on one core
    policy_kwargs: {net_arch: [128, 128], activation_fn: tanh, log_std_init: -2.0}
    hyperparams:
      learning_rate: 1.0e-4
      n_steps: 1024       # rollout 16 x 1024 = 16384 steps, 8 minibatches of 2048
      batch_size: 2048
      n_epochs: 10
      gamma: 0.9          # the comfort reward answers an action within ~0.1 s
      gae_lambda: 0.8
      clip_range: 0.2
      ent_coef: 0.0
  sac:
    n_envs: 8
    timesteps: 500000
    normalize: {norm_reward: false}
    policy_kwargs: {net_arch: [128, 128], activation_fn: relu}
    hyperparams:
      learning_rate: 1.0e-3
      buffer_size: 300000
      batch_size: 256
      train_freq: 1       # per env step, i.e. every 8 transitions with 8 envs
      gradient_steps: 2
      learning_starts: 5000
      tau: 0.01
      gamma: 0.99
  td3:
    n_envs: 8
    timesteps: 500000
    normalize: {norm_reward: false}
    policy_kwargs: {net_arch: [128, 128], activation_fn: relu}
    hyperparams:
      learning_rate: 1.0e-3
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
      action_noise_std: 0.1  # Gaussian exploration noise on the [-1, 1] actions
