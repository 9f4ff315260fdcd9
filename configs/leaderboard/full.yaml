# The RL leaderboard of issue 23: PPO, SAC, TD3, TQC (+ RecurrentPPO on the sensors) ×
# full-state / sensor observations × SeatDamper / AllDampers × 3 seeds = 54 runs, each
# `ride-env train` from the reward alone (no residual base law, no oracle data) under the
# same wall-clock budget on one core:
#
#   python scripts/rl_leaderboard.py run --config configs/leaderboard/full.yaml --jobs N
#   python scripts/rl_leaderboard.py report --config configs/leaderboard/full.yaml
#
# one core per job (torch is set to one thread); 54 × 30 min = 27 core-hours. Re-running
# `run` skips finished rows and resumes interrupted ones; `--only 'AllDampers_*_sac_*'`
# runs a subset. Format: agents/train/leaderboard.py (module docstring).
#
# Budget: 1800 s of wall clock per run (setup, training, validations, checkpoints). Why:
# the shipped PPO runs (docs/BENCHMARKS.md, "Shipped policies: training wall clock") took
# 1.3-2.0M steps and 9-10 min on the shared 2-core machine (≈ 6 min alone at ≈ 5.5k
# steps/s), their best validation models came at 0.2-2.0M steps, and PPO from scratch was
# run to 2M steps; 30 min gives PPO ≈ 9M steps alone, several times what those curves
# needed to flatten. SAC and TD3 run at ≈ 400 steps/s on one core (README: 2 gradient
# steps per vectorised step of 8 envs), so 30 min give them ≈ 0.7M steps, more than their
# configs' 0.5M and 2× the 0.3M at which SAC from scratch had not learned (issue 5): the
# budget is set by what the slow algorithms need, not by PPO. Equal wall clock, not equal steps, is the
# comparison a user with one core cares about.
#
# Hyperparameters: each task's configs/train/<Task>.yaml section of the algorithm (PPO,
# SAC, TD3: the issue-5 settings, tuned for residuals; TQC: SAC's; RecurrentPPO: a starting
# point), with the changes below; a documented search (ride-env tune) is still to come.
out: results/leaderboard/full
budget_s: 1800
timesteps: 1000000000     # a cap only: the budget ends every row
seeds: [0, 1, 2]
tasks: [SeatDamper, AllDampers]
observations: [full_state, sensors]
observation_version: 1    # the -v1 ids (Markov observations), as in the issue
train:
  residual: null          # from the reward alone: no classical base law
  eval: {episodes: 30}    # the 30 validation episodes (road × load × speed once each)
algos:
  ppo:   # ≈ 45 validations in 30 min alone (each ≈ 4-13 s: alone / shared machine)
    train: {eval: {freq_steps: 200000}, checkpoint_freq_steps: 1000000}
  sac:
    train: {eval: {freq_steps: 40000}, checkpoint_freq_steps: 200000}
  td3:
    train: {eval: {freq_steps: 40000}, checkpoint_freq_steps: 200000}
  tqc:
    train: {eval: {freq_steps: 40000}, checkpoint_freq_steps: 200000}
  recurrent_ppo:          # memory is what it adds where the state is not observed
    observations: [sensors]
    train: {eval: {freq_steps: 100000}, checkpoint_freq_steps: 500000}
