"""The stroke rule as a cost signal: ``info["cost"]`` / ``info["cost_per_damper"]``.

Checked against the benchmark's own exceedance (``rollout``'s ``<damper>_exceedance``,
counted from the recorded physics samples) and against the stroke signal itself, recorded
at the physics rate and compared with the usable stroke by hand.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import ride_env  # noqa: F401  (registers the ids)
from ride_env.envs import STROKE_COST_LIMIT, RideEnv, RideVectorEnv, make_task
from ride_env_agents.evaluation import STROKE_EXCEEDANCE_LIMIT, rollout
from ride_env_agents.oracle import replay_spec

# a harsh episode: the softest seat damping on a poor road at high speed hits the stops
_OPTS = {"road": "iso_c", "speed_m_s": 30.0, "trailer_load": "unloaded"}
_SEED = 7


def _episode(task_name: str, action: float, episode_s: float = 4.0):
    env = RideEnv(task_name, episode_s=episode_s)
    env.reset(seed=_SEED, options=_OPTS)
    n_act = env.action_space.shape[0]
    per, worst, over = [], [], []
    done = False
    while not done:
        _, _, _, done, info = env.step(np.full(n_act, action))
        per.append(np.asarray(info["cost_per_damper"], dtype=float))
        worst.append(info["cost"])
        over.append(info["stroke_over_limit"])
    return env, np.array(per), np.array(worst), np.array(over)


def test_cost_matches_the_benchmark_exceedance():
    env, per, worst, _ = _episode("SeatDamper", -1.0)
    assert per.shape == (env.task.episode_steps, 1)
    assert per.mean() > 0.0, "the episode is meant to reach the end stops"
    np.testing.assert_allclose(worst, per.max(axis=1))
    task = make_task("SeatDamper", episode_s=4.0)
    actions = np.full((1, task.episode_steps, 1), -1.0)
    r = rollout(task, replay_spec(actions), [(_SEED, _OPTS)],
                record=("seat_stroke",))
    assert r.metrics["seat_exceedance"][0] == pytest.approx(per[:, 0].mean(), rel=1e-12)
    # and by hand from the stroke at the physics rate against the usable stroke
    stroke = r.recordings["seat_stroke"][0]
    limit = task.dampers[0].stroke_limit_m
    assert per[:, 0].mean() == pytest.approx(np.mean(np.abs(stroke) > limit), rel=1e-12)


def test_cost_reads_the_usable_stroke_not_the_penalty_start():
    _, per, _, over = _episode("SeatDamper", -1.0)
    env = RideEnv("SeatDamper", episode_s=4.0, stroke_penalty_start=0.5)
    env.reset(seed=_SEED, options=_OPTS)
    per_half, over_half = [], []
    for _ in range(env.task.episode_steps):
        _, _, _, _, info = env.step(np.full(1, -1.0))
        per_half.append(info["cost_per_damper"])
        over_half.append(info["stroke_over_limit"])
    np.testing.assert_array_equal(np.array(per_half), per)  # the same physics, the same cost
    assert np.mean(over_half) > np.mean(over)  # the penalty starts earlier


def test_cost_is_zero_inside_the_stroke_and_per_damper():
    # every damper firm on a smooth road: nothing reaches the stops
    env = RideEnv("AllDampers", episode_s=2.0)
    env.reset(seed=3, options={"road": "smooth_highway", "speed_m_s": 20.0})
    for _ in range(env.task.episode_steps):
        _, _, _, _, info = env.step(np.ones(env.action_space.shape[0]))
        assert info["cost"] == 0.0
        assert np.asarray(info["cost_per_damper"]).shape == (4,)


def test_cost_in_the_vector_env_and_the_budget():
    assert STROKE_COST_LIMIT == STROKE_EXCEEDANCE_LIMIT == 0.005
    envs = RideVectorEnv(2, "SeatDamper", episode_s=1.0)
    envs.reset(seed=[_SEED, 1], options=None)
    _, _, _, _, infos = envs.step(np.full((2, 1), -1.0))
    assert infos["cost"].shape == (2,) and infos["cost_per_damper"].shape == (2, 1)
    assert np.all((infos["cost"] >= 0.0) & (infos["cost"] <= 1.0))
    np.testing.assert_array_equal(envs.core.last_cost, infos["cost_per_damper"])
    env = gym.make("ride_env/SeatDamper-v1")
    env.reset(seed=0)
    _, _, _, _, info = env.step(env.action_space.sample())
    assert isinstance(info["cost"], float)


def test_cost_is_the_same_on_both_backends():
    pytest.importorskip("numba")
    out = []
    for backend in ("numpy", "numba"):
        env = RideEnv("AllDampers", episode_s=1.0, backend=backend)
        env.reset(seed=_SEED, options=_OPTS)
        out.append(np.array([env.step(-np.ones(4))[4]["cost_per_damper"]
                             for _ in range(env.task.episode_steps)]))
    assert out[0].max() > 0.0
    np.testing.assert_array_equal(out[0], out[1])
