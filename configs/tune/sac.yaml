# Search space of `ride-env tune --algo sac` (agents/tune.py). Each trial trains SAC with the
# task's configs/train/<Task>.yaml (algos.sac) as the base, these parameters sampled by
# Optuna, for --timesteps steps, validating `validations` times on the validation roads (the
# pruner stops a trial whose intermediate validation is worse than the median of the others).
#
# A parameter: {type: float, low, high, log} | {type: int, low, high, log} |
# {type: categorical, choices: [...]}. Names: hyperparams of the SAC section
# (ride_env_agents.train.HYPERPARAMS["sac"]), plus net_arch_width (policy_kwargs.net_arch = [w, w]).
# Ranges: around the shipped configs (learning rate 1e-3, batch 256, tau 0.01, gamma 0.99,
# 2 gradient steps per env step), in the span rl-zoo3's SAC sampler uses.
params:
  learning_rate: {type: float, low: 1.0e-5, high: 3.0e-3, log: true}
  batch_size: {type: categorical, choices: [64, 128, 256, 512]}
  tau: {type: categorical, choices: [0.001, 0.005, 0.01, 0.02, 0.05]}
  gamma: {type: categorical, choices: [0.9, 0.95, 0.98, 0.99, 0.995]}
  gradient_steps: {type: categorical, choices: [1, 2, 4]}
  learning_starts: {type: categorical, choices: [1000, 5000, 10000]}
  net_arch_width: {type: categorical, choices: [64, 128, 256]}
# validations per trial (the intermediate values the pruner sees; the last is at the end)
validations: 3
# Optuna pruner: {type: median | percentile | threshold | nop, <the class's arguments>}
pruner: {type: median, n_startup_trials: 3, n_warmup_steps: 0}
# default --timesteps of a trial (short: tuning compares, the best config is re-trained)
timesteps: 100000
