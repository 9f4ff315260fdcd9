"""Students of the oracle on the truck's sensors (issue 21): the recorded observation is the
one the env gives a controller on the episode's own training vehicle with the datasheet
noise of its seed, the base action is the nominal-design base law's on that noisy
observation, the shipped students load and run in a sensors cell, and the train script
runs on a tiny case (alpha 0 is the base law exactly)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from ride_env.envs.core import RideBatch
from ride_env.envs.tasks import make_task
from ride_env_agents.evaluation import SENSORS, cell_task, rollout
from ride_env_agents.imitation import rate_map, record_observations
from ride_env_agents.lqg import AdaptiveLQGISO, FleetLQGISO
from ride_env_agents.tuning import load_tuned, make_spec

ROOT = Path(__file__).resolve().parents[1]
TINY = {"episode_s": 1.0, "warmup_s": 0.5}
#: the datasheet sigma of a body accelerometer (ride_env/envs/sensors.py), m/s^2
SIGMA_BODY_ACC = 0.0196


def _lqg_params(task: str = "SeatDamper", family: str = "adaptive_lqg_iso") -> dict:
    return dict(load_tuned()[task]["controllers"][family]["params"])


@pytest.mark.parametrize("family", ["adaptive_lqg_iso", "fleet_lqg_iso"])
def test_sensor_recording_is_the_env_observation_on_the_training_vehicle(family: str) -> None:
    task = make_task("SeatDamper", vehicles="fleet_train", full_state=False,
                     observation_version=1, **SENSORS, **TINY)
    scen = [(20_001, {"road": "iso_c", "trailer_load": "loaded", "speed_m_s": 22.0,
                      "vehicle": 7}),
            (20_002, {"road": "iso_b", "trailer_load": "unloaded", "speed_m_s": 27.0,
                      "vehicle": 40})]
    acts = np.random.default_rng(0).uniform(-1, 1, (2, task.episode_steps, 1))
    params = _lqg_params(family=family)
    data = record_observations(task, acts, scen, full_state=False, residual={
        "family": family, "params": params, "scale": 2.0, "estimate": True})
    # by hand: the env on the episodes' own vehicles, stepped with the same actions and
    # generators; the base law designed on the nominal vehicle, fed the noisy observation
    core = RideBatch(task, 2)
    rngs = [np.random.default_rng(s) for s, _ in scen]
    obs = core.reset([0, 1], rngs, [o for _, o in scen])
    assert core.vehicle_index.tolist() == [7, 40]
    clean = make_task(task, sensor_noise=0.0)
    core0 = RideBatch(clean, 2)
    rngs0 = [np.random.default_rng(s) for s, _ in scen]
    obs0 = core0.reset([0, 1], rngs0, [o for _, o in scen])
    law_class = {"adaptive_lqg_iso": AdaptiveLQGISO, "fleet_lqg_iso": FleetLQGISO}[family]
    law = law_class(RideBatch(make_task(task, vehicles=()), 2), **params)
    d = core.obs_dim
    noise = []
    for k in range(task.episode_steps):
        np.testing.assert_array_equal(data.obs[:, k, :d], obs.astype(np.float32))
        b = law(obs, core.load_index)
        np.testing.assert_array_equal(data.base[:, k], np.asarray(b, np.float32))
        np.testing.assert_array_equal(data.obs[:, k, -1:], np.asarray(b, np.float32))
        est = (law._xhat / law.models[0].scale).astype(np.float32)
        np.testing.assert_array_equal(data.obs[:, k, d:-1], est)
        noise.append(obs[:, 0] - obs0[:, 0])  # driver_vertical_acc (scale 1 m/s^2)
        obs = core.step(acts[:, k].astype(np.float32), rngs)[0]
        obs0 = core0.step(acts[:, k].astype(np.float32), rngs0)[0]
    # the datasheet noise was drawn (the physics is the same: the clean run's metrics)
    sd = float(np.std(noise))
    assert 0.7 * SIGMA_BODY_ACC < sd < 1.3 * SIGMA_BODY_ACC
    # the force policy's stroke rate is the measured entry
    G = rate_map(task)
    i = [r.name for r in core.obs_table].index("seat_stroke_rate")
    assert G.shape == (1, d) and G[0, i] == core.obs_table[i].scale
    assert np.count_nonzero(G) == 1


def _students() -> dict[str, Path]:
    from ride_env_agents.policies import sensor_policies

    return sensor_policies()


@pytest.mark.parametrize("task_name", ["SeatDamper", "AllDampers"])
def test_shipped_students_load_and_run_in_a_sensors_cell(task_name: str, tmp_path) -> None:
    pytest.importorskip("stable_baselines3")
    from ride_env_agents.benchmark import cell_specs, student_specs
    from ride_env_agents.imitation import set_policy_alpha
    from ride_env_agents.policies import SENSOR_LABEL, load_policy, policy_spec

    students = _students()
    assert task_name in students
    files = load_policy(students[task_name])  # pickle-free files, checked in full
    assert files.env_kwargs["full_state"] is False
    spec = policy_spec(students[task_name])
    assert not spec.full_state and spec.observation_version == 1
    # the benchmark runs it in the sensors cells (only)
    (got,) = student_specs(task_name, "sensors", students)
    assert got.label == SENSOR_LABEL
    kept, _ = cell_specs([got], "sensors", "fleet")
    assert kept == [got]
    assert student_specs(task_name, "full_state", students) == []
    # a short sensors x fleet episode; with alpha 0 it is its base law exactly
    task = make_task(cell_task(task_name, "sensors", "fleet"), **TINY)
    scen = [(1_000_003, {"vehicle": 3}), (1_000_004, {"vehicle": 4})]
    r = rollout(task, spec, scen)
    assert np.all(np.isfinite(r.metrics[task.target_metric]))
    zero = tmp_path / "zero"
    shutil.copytree(students[task_name], zero)
    set_policy_alpha(zero, 0.0)
    r0 = rollout(task, policy_spec(zero), scen)
    res = files.residual
    rb = rollout(task, make_spec(res["family"], res["params"]), scen)
    np.testing.assert_allclose(r0.metrics[task.target_metric], rb.metrics[task.target_metric],
                               rtol=1e-6)


@pytest.mark.parametrize("family", ["adaptive_lqg_iso", "fleet_lqg_iso"])
def test_train_script_on_sensors_tiny(tmp_path, family: str) -> None:
    pytest.importorskip("stable_baselines3")
    import importlib.util

    src = sorted((ROOT / "data" / "oracle_fleet_train").glob("SeatDamper_*.npz"))[0]
    with np.load(src, allow_pickle=False) as z:
        opts = json.loads(str(z["options"]))[:2]
        np.savez(tmp_path / "SeatDamper_tiny.npz", actions=z["actions"][:2],
                 seeds=z["seeds"][:2], options=np.array(json.dumps(opts)),
                 oracle=z["oracle"][:2])
    spec = importlib.util.spec_from_file_location("train_imitation",
                                                  ROOT / "scripts" / "train_imitation.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    data = str(tmp_path / "SeatDamper_*.npz")
    base = ["--task", "SeatDamper", "--information", "sensors", "--data", data]
    with pytest.raises(SystemExit):  # the episodes name vehicles: --vehicles is needed
        mod.main([*base, "--out", str(tmp_path / "x")])
    out = tmp_path / "student"
    assert mod.main([*base, "--vehicles", "fleet_train", "--residual", family,
                     "--estimate", "--force", "--epochs", "1", "--holdout-episodes", "1",
                     "--net-arch", "16", "--alphas", "0,0.5", "--eval-episodes", "2",
                     "--compare", family, "--out", str(out)]) == 0
    meta = json.loads((out / "meta.json").read_text())
    assert meta["information"] == "sensors" and meta["train_vehicles"] == "fleet_train"
    assert meta["replay_departure"] < 1e-6
    v = meta["validation"]
    assert v["vehicles"] == "fleet_validation" and v["roads"] == "validation"
    zero = next(a for a in v["alphas"] if a["alpha"] == 0.0)
    assert zero["target_mean"] == pytest.approx(v[family]["target_mean"], rel=1e-6)
    assert "passive" in v
