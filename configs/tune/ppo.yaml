# Search space of `ride-env tune --algo ppo` (agents/tune.py). Each trial trains PPO with the
# task's configs/train/<Task>.yaml as the base, these parameters sampled by Optuna, for
# --timesteps steps, validating `validations` times on the validation roads (the pruner
# stops a trial whose intermediate validation is worse than the median of the others).
#
# A parameter: {type: float, low, high, log} | {type: int, low, high, log} |
# {type: categorical, choices: [...]}. Names: hyperparams of the PPO section, plus
# net_arch_width (policy_kwargs.net_arch = [width, width]).
params:
  learning_rate: {type: float, low: 1.0e-5, high: 1.0e-3, log: true}
  n_steps: {type: categorical, choices: [64, 128, 256, 512, 1024]}
  gamma: {type: float, low: 0.8, high: 0.999}
  ent_coef: {type: float, low: 1.0e-8, high: 1.0e-2, log: true}
  net_arch_width: {type: categorical, choices: [32, 64, 128, 256]}
# batch_size = n_steps × n_envs / minibatches (so that it divides the rollout)
minibatches: 8
# validations per trial (the intermediate values the pruner sees; the last is at the end)
validations: 3
# Optuna pruner: {type: median | percentile | threshold | nop, <the class's arguments>}
# (no type: median)
pruner: {type: median, n_startup_trials: 3, n_warmup_steps: 0}
# default --timesteps of a trial (short: tuning compares, the best config is re-trained)
timesteps: 200000
