# The leaderboard's smoke test of the sb3-contrib algorithms (issue 23): TQC on the full
# state and RecurrentPPO on the sensors, SeatDamper, 2 seeds, 20 s of wall clock per run,
# then their held-out rows of kind "rl" in the benchmark:
#
#   python scripts/rl_leaderboard.py run --config configs/leaderboard/smoke_contrib.yaml
#   ride-env benchmark --tasks SeatDamper --rl-runs results/leaderboard/smoke_contrib
#
# 20 s train nothing useful; the numbers only show the format (docs/BENCHMARKS.md).
# Format: agents/train/leaderboard.py (module docstring).
out: results/leaderboard/smoke_contrib
budget_s: 20
timesteps: 1000000000     # a cap only: the budget ends every row
seeds: [0, 1]
tasks: [SeatDamper]
observations: [full_state, sensors]
observation_version: 1    # the -v1 ids: Markov observations
train:
  residual: null          # from the reward alone (no classical base law)
  checkpoint_freq_steps: 50000
algos:
  tqc:
    observations: [full_state]
    train: {eval: {freq_steps: 2000}, checkpoint_freq_steps: 5000}
  recurrent_ppo:
    observations: [sensors]
    train: {eval: {freq_steps: 16384}}   # every 4 rollouts (16 envs x 256 steps)
