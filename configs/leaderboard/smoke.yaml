# The leaderboard's smoke test (issue 23): PPO and SAC on SeatDamper, full-state observation,
# 2 seeds, 20 s of wall clock per run; proves the machinery end to end in a few minutes:
#
#   python scripts/rl_leaderboard.py run --config configs/leaderboard/smoke.yaml
#   python scripts/rl_leaderboard.py report --config configs/leaderboard/smoke.yaml
#
# 20 s train nothing useful (PPO: about 3 rollouts); the numbers only show the format.
# Format: agents/train/leaderboard.py (module docstring); the hyperparameters are the
# tasks' configs/train/<Task>.yaml sections with the changes under `train`.
out: results/leaderboard/smoke
budget_s: 20
timesteps: 1000000000     # a cap only: the budget ends every row
seeds: [0, 1]
tasks: [SeatDamper]
observations: [full_state]
observation_version: 1    # the -v1 ids: Markov observations
train:
  residual: null          # from the reward alone (no classical base law)
  checkpoint_freq_steps: 50000
algos:
  ppo:
    train: {eval: {freq_steps: 16384}}   # every rollout (16 envs x 1024 steps)
  sac:
    train: {eval: {freq_steps: 2000}, checkpoint_freq_steps: 5000}
