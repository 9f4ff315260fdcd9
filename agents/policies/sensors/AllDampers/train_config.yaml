algo: ppo
env: AllDampers
n_envs: 16
timesteps: 1600000
seed: 0
env_kwargs:
  full_state: false
  stroke_penalty_weight: 500.0
  stroke_penalty_start: 0.8
  observation_version: 1
normalize:
  norm_obs: true
  norm_reward: true
  clip_obs: 10.0
  gamma: 0.9
eval:
  freq_steps: 200000
  episodes: 30
  exceedance_limit: 0.005
checkpoint_freq_steps: 100000
policy: MlpPolicy
policy_kwargs:
  net_arch: [256, 256]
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
  family: fleet_lqg_iso
  params:
    rho: 0.0017782794100389228
    q_stroke: [0.1, 0.05, 0.1, 0.0]
    w_x: 2.0
    road_pole_hz: 0.1
    q_stroke_gain: 0.1
    model_noise_m_s: 0.003
    usage_gain: 1500.0
    usage_power: 3.0
    rate_source: measured
    noise_floor: 0.02
    rate_pole_hz: 10.0
  scale: 2.0
  estimate: true
