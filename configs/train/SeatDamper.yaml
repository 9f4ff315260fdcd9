# Training configuration of the SeatDamper task: the semi-active seat damper (target: driver vertical a_wz).
#
#   ride-env train --env SeatDamper             # PPO, the default algo below
#   ride-env train --env SeatDamper --algo sac  # the algos.sac section
#
# Top-level keys apply to every algorithm; algos.<algo> holds what is specific to one (a
# mapping there, e.g. hyperparams or normalize, is merged key by key into the top-level
# one). Loading is strict: an unknown key or a bad value is an error naming its key path
# (agents/train/config.py, TrainConfig). configs/rl_zoo3/*.yml are generated from these files;
# after a change run: python scripts/export_rl_zoo3.py
env: SeatDamper
algo: ppo
seed: 0
env_kwargs:
  full_state: true        # observe the model state, the information the classical controllers get
  reward_weights: [1.0, 0.0]   # reward the seat's own axis (a_wz); a_wx is road noise to it
  stroke_penalty_weight: 500.0 # keep within the usable stroke: the benchmark allows 0.5 % of the time beyond
  stroke_penalty_start: 0.8    # ... so penalise from 80 % of the stroke (a margin to the stops)
# The shipped policy is a residual on top of the tuned clipped LQR (configs/baselines/
# tuned.yaml, SeatDamper.clipped_lqr): a = clip(a_LQR + scale * pi(obs, a_LQR), -1, 1).
# Remove this block to learn from scratch (docs/BENCHMARKS.md: what that reaches).
residual:
  family: clipped_lqr
  params: {rho: 3.1622776601683795, q_stroke: 0.1, w_x: 1.0}
  scale: 0.5
normalize: {norm_obs: true, norm_reward: true, clip_obs: 10.0}  # gamma: hyperparams.gamma
eval: {freq_steps: 200000, episodes: 30}  # validation roads; 30 cover road x load x speed once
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
  # sb3-contrib (the train extra): TQC (distributional critics, SAC's settings) and
  # RecurrentPPO (an LSTM policy, for the sensor observations: it sees no model state).
  # Starting points for the leaderboard (configs/leaderboard/), not tuned yet.
  tqc:
    n_envs: 8
    timesteps: 500000
    normalize: {norm_reward: false}
    policy_kwargs: {net_arch: [128, 128], activation_fn: relu, n_quantiles: 25, n_critics: 2}
    hyperparams:
      learning_rate: 1.0e-3
      buffer_size: 300000
      batch_size: 256
      train_freq: 1
      gradient_steps: 2
      learning_starts: 5000
      tau: 0.01
      gamma: 0.99
      top_quantiles_to_drop_per_net: 2
  recurrent_ppo:
    n_envs: 16
    timesteps: 2000000
    policy: MlpLstmPolicy
    residual: null        # learns from scratch: a residual cannot carry the LSTM state
    env_kwargs: {full_state: false}  # the sensors: the memory is what the LSTM adds
    policy_kwargs: {net_arch: [64, 64], activation_fn: tanh, log_std_init: -0.5,
                    lstm_hidden_size: 64, enable_critic_lstm: true}
    hyperparams:
      learning_rate: 3.0e-4
      n_steps: 256        # rollout 16 x 256 = 4096 steps, 4 minibatches of 1024
      batch_size: 1024
      n_epochs: 10
      gamma: 0.9
      gae_lambda: 0.8
      clip_range: 0.2
      ent_coef: 0.0
