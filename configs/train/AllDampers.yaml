# Training configuration of the AllDampers task: seat, cab and fifth-wheel dampers together (target: driver total a_v).
#
#   ride-env train --env AllDampers             # PPO, the default algo below
#   ride-env train --env AllDampers --algo sac  # the algos.sac section
#
# Top-level keys apply to every algorithm; algos.<algo> holds what is specific to one (a
# mapping there, e.g. hyperparams or normalize, is merged key by key into the top-level
# one). Loading is strict: an unknown key or a bad value is an error naming its key path
# (agents/train/config.py, TrainConfig). configs/rl_zoo3/*.yml are generated from these files;
# after a change run: python scripts/export_rl_zoo3.py
env: AllDampers
algo: ppo
seed: 0
env_kwargs:
  full_state: true        # observe the model state, the information the classical controllers get
  stroke_penalty_weight: 500.0 # keep within the usable strokes: the benchmark allows 0.5 % of the time beyond
  stroke_penalty_start: 0.8    # ... so penalise from 80 % of each stroke (a margin to the stops)
# The shipped policy is a residual on top of the tuned hybrid skyhook-groundhook law, the
# best classical controller of this task on the validation roads (configs/baselines/
# tuned.yaml, AllDampers.hybrid): a = clip(a_base + scale * pi(obs, a_base), -1, 1).
# On the clipped LQR the residual gained 9-12 % but could not be kept inside the stroke
# rule (docs/BENCHMARKS.md).
residual:
  family: hybrid
  params:
    alpha: 0.9
    c_h_N_s_per_m: [1473.6125994561548, 12987.93798338865, 12987.93798338865, 40000.0]
  scale: 0.5
normalize: {norm_obs: true, norm_reward: true, clip_obs: 10.0}  # gamma: hyperparams.gamma
eval: {freq_steps: 200000, episodes: 30}  # validation roads; 30 cover road x load x speed once
checkpoint_freq_steps: 100000
policy: MlpPolicy
algos:
  ppo:
    n_envs: 16
    timesteps: 1600000    # about 5k steps/s on one core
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
