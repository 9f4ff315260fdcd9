"""The clairvoyant oracle (agents/oracle.py): its differentiable simulation against the real
simulator, its gradient against finite differences, the optimisation against passive and a
tuned classical controller, the cache and the input checks. Short episodes: seconds."""

from __future__ import annotations

import json

import numpy as np
import pytest

from ride_env.envs import RideBatch, make_task
from ride_env_agents.evaluation import STROKE_EXCEEDANCE_LIMIT, rollout
from ride_env_agents.oracle import (
    ORACLE_KIND,
    ORACLE_LABEL,
    OracleProblem,
    ReplayController,
    cache_key,
    load_oracle,
    optimize_episodes,
    oracle_spec,
    record_actions,
    replay_spec,
    save_oracle,
)
from ride_env_agents.tuning import load_tuned, make_spec

SCEN = [(11, {"road": "iso_c", "trailer_load": "loaded", "speed_m_s": 27.0}),
        (12, {"road": "iso_b", "trailer_load": "unloaded", "speed_m_s": 18.0})]


def _task(name: str = "SeatDamper", **kw):
    return make_task(name, episode_s=0.3, warmup_s=0.2, **kw)


@pytest.fixture(scope="module")
def seat() -> OracleProblem:
    return OracleProblem(_task(), SCEN)


@pytest.fixture(scope="module")
def alld() -> OracleProblem:
    return OracleProblem(_task("AllDampers"), SCEN)


@pytest.mark.parametrize("which", ["seat", "alld"])
def test_forward_matches_simulator(which, request):
    pb: OracleProblem = request.getfixturevalue(which)
    a = np.random.default_rng(1).uniform(-1.0, 1.0, pb.shape)
    mine = pb.simulate(a)
    names = ["driver_vertical_acc_wk", "driver_longitudinal_acc_wd",
             *[f"{d.element}_stroke" for d in pb.task.dampers]]
    ref = rollout(pb.task, replay_spec(a), SCEN, record=names).recordings
    for n in names:
        assert ref[n].shape == mine[n].shape == (2, pb.n_samples)
        err = np.abs(mine[n] - ref[n]).max() / np.abs(ref[n]).max()
        assert err < 1e-8, (n, err)


@pytest.mark.parametrize("which,margin", [("seat", 0.9), ("seat", 0.05), ("alld", 0.1)])
def test_gradient_matches_finite_differences(which, margin, request):
    base: OracleProblem = request.getfixturevalue(which)
    pb = base.subset([0, 1])
    pb.margin = margin  # margin 0.05 / 0.1: the stroke penalty is active
    pb._last_key = None
    a = np.random.default_rng(2).uniform(-0.9, 0.9, pb.shape)
    if margin < 0.5:
        assert pb.run(a)[:, 2:].sum() > 0.0
    _, g = pb.objective_and_gradient(a)
    h = 1e-3
    for b, k, j in [(0, 0, 0), (0, 7, -1), (1, 15, 0), (1, 29, -1), (0, 29, 0)]:
        ap, am = a.copy(), a.copy()
        ap[b, k, j] += h
        am[b, k, j] -= h
        fd = (pb.episode_objectives(ap).sum() - pb.episode_objectives(am).sum()) / (2 * h)
        assert fd == pytest.approx(g[b, k, j], rel=1e-5, abs=1e-9 * np.abs(g).max())


def test_optimised_actions_beat_passive_and_tuned_lqr():
    task = _task()
    params = load_tuned().get("SeatDamper", {}).get("controllers", {}).get(
        "clipped_lqr", {}).get("params")
    spec = make_spec("clipped_lqr", params)
    a0, r0 = record_actions(task, spec, SCEN)
    assert a0.shape == (2, task.episode_steps, 1)
    # the recording replays the controller's run exactly
    again = rollout(task, replay_spec(a0), SCEN).metrics["a_wz_m_s2"]
    np.testing.assert_allclose(again, r0.metrics["a_wz_m_s2"], rtol=1e-12)
    passive = rollout(task, make_spec("passive"), SCEN).metrics["a_wz_m_s2"]
    acts, rep = optimize_episodes(task, SCEN, a0, maxiter=40)
    assert acts.dtype == np.float32 and acts.shape == a0.shape
    assert np.all(rep.objective_after < rep.objective_before)
    assert rep.iterations > 0
    r = rollout(task, replay_spec(acts), SCEN)
    m = r.metrics["a_wz_m_s2"]
    assert m.mean() < 0.95 * r0.metrics["a_wz_m_s2"].mean()
    assert m.mean() < passive.mean()
    assert np.all(r.metrics["exceedance"] <= STROKE_EXCEEDANCE_LIMIT)
    # the replayed metric is the problem's own comfort ratio (float32 actions as stored)
    pb = OracleProblem(task, SCEN)
    np.testing.assert_allclose(pb.comfort_ratio(acts.astype(np.float64)),
                               (m / passive) ** 2, rtol=1e-6)


def test_cache_round_trip_and_misses(tmp_path):
    task = _task()
    acts = np.random.default_rng(3).uniform(-1, 1, (2, task.episode_steps, 1)).astype(
        np.float32)
    assert oracle_spec(task, SCEN, tmp_path) is None  # nothing cached
    npz, meta = save_oracle(task, SCEN, acts, {"objective": 1.0}, tmp_path)
    assert npz.name == "SeatDamper.npz" and meta.name == "SeatDamper.json"
    info = json.loads(meta.read_text())
    assert info["key"] == cache_key(task, SCEN) and info["seeds"] == [11, 12]
    np.testing.assert_array_equal(load_oracle(task, SCEN, tmp_path), acts)
    spec = oracle_spec(task, SCEN, tmp_path)
    assert spec is not None
    assert (spec.kind, spec.label, spec.full_state) == (ORACLE_KIND, ORACLE_LABEL, True)
    a = rollout(task, spec, SCEN).metrics["a_wz_m_s2"]
    b = rollout(task, replay_spec(acts), SCEN).metrics["a_wz_m_s2"]
    np.testing.assert_array_equal(a, b)
    # observation-only fields do not change the key
    assert oracle_spec(make_task(task, sensor_noise=0.1, full_state=True,
                                 reward_weights=(1.0, 0.0)), SCEN, tmp_path) is not None
    # another scenario, another order, other physics: misses
    assert oracle_spec(task, [SCEN[0], (13, SCEN[1][1])], tmp_path) is None
    assert oracle_spec(task, SCEN[::-1], tmp_path) is None
    assert oracle_spec(make_task(task, warmup_s=0.25), SCEN, tmp_path) is None
    stiff = make_task(task, overrides=(("options.cab_suspension", "full"),))
    assert cache_key(stiff, SCEN) != cache_key(task, SCEN)
    assert oracle_spec(stiff, SCEN, tmp_path) is None


def test_bad_input_raises(seat):
    with pytest.raises(ValueError, match="shape"):
        seat.check_actions(np.zeros((2, 5, 1)))
    bad = seat.passive_actions.copy()
    bad[1, 4, 0] = np.nan
    with pytest.raises(ValueError, match="not a finite number"):
        seat.run(bad)
    with pytest.raises(ValueError, match="not a finite number"):
        optimize_episodes(_task(), SCEN, bad, maxiter=1, problem=seat)
    bad[1, 4, 0] = 1.5
    with pytest.raises(ValueError, match=r"outside \[-1, 1\]"):
        seat.objective_and_gradient(bad)
    with pytest.raises(ValueError, match="shape"):
        optimize_episodes(_task(), SCEN, np.zeros((3, 30, 1)), maxiter=1, problem=seat)
    with pytest.raises(ValueError, match="margin"):
        OracleProblem(_task(), SCEN, margin=0.0)
    with pytest.raises(ValueError, match="shape"):
        ReplayController(np.zeros((2, 3)))
    with pytest.raises(ValueError, match="finite"):
        replay_spec(np.full((2, 3, 1), np.nan))
    with pytest.raises(ValueError, match="shape"):
        save_oracle(_task(), SCEN, np.zeros((2, 3, 1)), cache_dir="/nonexistent-not-written")
    # replay beyond its length, and on a batch of the wrong size
    ctrl = ReplayController(np.zeros((2, 2, 1)))
    obs = np.zeros((2, 4))
    ctrl(obs)
    ctrl(obs)
    with pytest.raises(ValueError, match="longer"):
        ctrl(obs)
    ctrl.reset(np.array([True, False]))
    assert ctrl.steps.tolist() == [0, 2]
    with pytest.raises(ValueError, match="episodes"):
        replay_spec(np.zeros((3, 30, 1))).build(RideBatch(_task(), 2))


def test_compute_oracle_end_to_end():
    from ride_env_agents.oracle import compute_oracle

    task = _task("AllDampers")
    res = compute_oracle(task, SCEN, init=("passive", "hybrid"), maxiter=15)
    assert res["actions"].shape == (2, task.episode_steps, 4)
    assert set(res["init_family"]) <= {"passive", "hybrid"}
    assert np.all(res["objective_final"] < res["objective_init"])
    assert res["oracle"].mean() < min(res["passive"].mean(), res["init"].mean())
    assert np.all(res["exceedance"] <= STROKE_EXCEEDANCE_LIMIT)
    replay = rollout(task, replay_spec(res["actions"]), SCEN).metrics["a_v_m_s2"]
    np.testing.assert_array_equal(replay, res["oracle"])


# ---------------------------------------------------------------- the cache key (issue 22)
_SHIPPED = ("SeatDamper", "AllDampers", "CabDampers", "FifthWheelDamper")

_KEYS_SCRIPT = """
import json, sys
import numpy as np
from ride_env.envs import evaluation_scenarios, make_task
from ride_env_agents.oracle import cache_key, default_cache_dir
out = {}
for name in sys.argv[1:]:
    task = make_task(name)
    with np.load(default_cache_dir() / f"{name}.npz", allow_pickle=False) as d:
        stored = str(d["key"])
    out[name] = [stored, cache_key(task, evaluation_scenarios(30, task))]
print(json.dumps(out))
"""


@pytest.mark.parametrize("env", [
    {"OPENBLAS_NUM_THREADS": "1", "OPENBLAS_CORETYPE": "Prescott", "OMP_NUM_THREADS": "1"},
    {"OPENBLAS_NUM_THREADS": "2", "OPENBLAS_CORETYPE": "Haswell", "NUMBA_DISABLE_JIT": "1"},
], ids=["generic-kernels", "haswell-jit-off"])
def test_shipped_caches_hit_with_other_blas_settings(env):
    """A fresh install with other BLAS kernels computes the keys the shipped caches hold:
    the key is made of config values, not of computed matrices (issue 22)."""
    import os
    import subprocess
    import sys

    full = {k: v for k, v in os.environ.items() if not k.startswith(("OPENBLAS", "NUMBA"))}
    full.update(env)
    res = subprocess.run([sys.executable, "-c", _KEYS_SCRIPT, *_SHIPPED], env=full,
                         capture_output=True, text=True, timeout=300, check=False)
    assert res.returncode == 0, res.stderr[-2000:]
    for name, (stored, computed) in json.loads(res.stdout.strip().splitlines()[-1]).items():
        assert stored == computed, f"{name}: shipped {stored[:12]}, computed {computed[:12]}"


def test_key_is_canonical_in_floats_and_tracks_the_vehicle():
    from ride_env_agents.oracle import _canonical

    task = _task()
    key = cache_key(task, SCEN)
    # round-off far below any physics does not change the key; a real change does
    v = 1.6e12
    assert _canonical(v * (1 + 1e-15)) == _canonical(v) and _canonical(-0.0) == _canonical(0.0)
    from ride_env.config import load_config

    cab = load_config(task.config).get("mass.cab_kg")
    heavier = make_task(task, overrides=(("mass.cab_kg", cab * 1.01),))
    same = make_task(task, overrides=(("mass.cab_kg", cab * (1 + 1e-15)),))
    assert cache_key(heavier, SCEN) != key and cache_key(same, SCEN) == key
    with pytest.raises(ValueError, match="non-finite"):
        _canonical(float("nan"))
    # a fleet task: its vehicles enter the key (two fleets, two keys; no fleet, the old key)
    scen_v = [(s, {**o, "vehicle": 0}) for s, o in SCEN]
    one = make_task(task, vehicles=({"mass.cab_kg": cab * 1.01},))
    two = make_task(task, vehicles=({"mass.cab_kg": cab * 1.02},))
    assert cache_key(one, scen_v) != cache_key(two, scen_v)
    assert cache_key(make_task(task, vehicles=()), SCEN) == key


@pytest.fixture(scope="module")
def seat_replay():
    """The shipped SeatDamper ceiling replayed on its 30 held-out episodes."""
    from ride_env.envs import evaluation_scenarios
    from ride_env_agents.oracle import find_oracle

    task = make_task("SeatDamper")
    scen = evaluation_scenarios(30, task)
    found = find_oracle(task, scen)
    assert found is not None, "the shipped SeatDamper ceiling misses its own key"
    actions, path = found
    metric = rollout(task, replay_spec(actions), scen).metrics[task.target_metric]
    return path, metric


def test_shipped_ceiling_replays_to_its_stored_metrics(seat_replay):
    from ride_env_agents.oracle import stored_replay, verify_replay

    path, metric = seat_replay
    assert verify_replay(path, metric) is None
    # the stored numbers are the ones compute_oracle measured (not rewritten by the check)
    stored = stored_replay(path)
    assert stored is not None and stored.shape == (30,)
    np.testing.assert_allclose(metric, stored, rtol=1e-6)


def test_verify_replay_refuses_changed_physics(seat_replay, tmp_path):
    import shutil

    from ride_env_agents.oracle import REPLAY_RTOL, verify_replay

    path, metric = seat_replay
    for suffix in (".npz", ".json"):
        shutil.copy(path.with_suffix(suffix), tmp_path / f"SeatDamper{suffix}")
    copy = tmp_path / "SeatDamper.npz"
    off = np.array(metric, dtype=float)
    off[7] *= 1 + 30 * REPLAY_RTOL
    why = verify_replay(copy, off)
    assert why is not None and "episode 7" in why and "model changed" in why
    assert "episodes" in (verify_replay(copy, off[:5]) or "")
    meta = json.loads((tmp_path / "SeatDamper.json").read_text())
    del meta["replay"]
    (tmp_path / "SeatDamper.json").write_text(json.dumps(meta))
    assert "stores no replay" in (verify_replay(copy, metric) or "")


def test_compute_oracle_script_validation_split(tmp_path):
    """``compute_oracle.py --split validation`` caches the ceiling of the validation
    episodes, found for them and not for the held-out ones."""
    import importlib.util
    from pathlib import Path

    from ride_env.envs import evaluation_scenarios, validation_scenarios
    from ride_env_agents.oracle import find_oracle

    path = Path(__file__).resolve().parents[1] / "scripts" / "compute_oracle.py"
    spec = importlib.util.spec_from_file_location("compute_oracle_script", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    assert mod.main(["--tasks", "SeatDamper", "--split", "validation", "--episodes", "2",
                     "--episode-s", "0.3", "--maxiter", "2", "--init", "passive",
                     "--out", str(tmp_path)]) == 0
    task = make_task("SeatDamper", episode_s=0.3)
    assert find_oracle(task, validation_scenarios(2, task), tmp_path) is not None
    assert find_oracle(task, evaluation_scenarios(2, task), tmp_path) is None
    meta = json.loads((tmp_path / "SeatDamper.json").read_text())
    assert meta["split"] == "validation"
