algo: ppo
env: AllDampers
n_envs: 16
timesteps: 1600000
seed: 0
env_kwargs:
  full_state: true
  stroke_penalty_weight: 500.0
  stroke_penalty_start: 0.8
normalize:
  norm_obs: true
  norm_reward: true
  clip_obs: 10.0
  gamma: 0.9
eval:
  freq_steps: 200000
  episodes: 30
checkpoint_freq_steps: 100000
policy: MlpPolicy
policy_kwargs:
  net_arch: [128, 128]
  activation_fn: tanh
  log_std_init: -2.0
hyperparams:
  learning_rate: 0.0001
  n_steps: 1024
  batch_size: 2048
  n_epochs: 10
  gamma: 0.9
  gae_lambda: 0.8
  clip_range: 0.2
  ent_coef: 0.0
residual:
  family: hybrid
  params:
    alpha: 0.9
    c_h_N_s_per_m: [1473.6125994561548, 12987.93798338865, 12987.93798338865, 40000.0]
  scale: 0.5
