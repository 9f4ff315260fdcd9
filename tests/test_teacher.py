"""The teacher-data engine (agents/teacher.py, ``ride-env oracle-data``) on a real local Dask
cluster of two worker processes, no mocks: a re-run skips finished chunks, a worker killed
with SIGKILL loses no chunk, a driver killed with SIGKILL resumes to the same files, and
the in-process loop writes the same files as the cluster.

Tiny episodes (0.3 s, 5 L-BFGS-B iterations, the passive start) keep it fast; the oracle
itself is tested in tests/test_oracle.py.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from ride_env.envs.tasks import make_task
from ride_env_agents.imitation import load_oracle_chunks
from ride_env_agents.teacher import OracleSettings, chunk_key, plan_chunks, run_teacher

distributed = pytest.importorskip("distributed")

TASK = "SeatDamper"
EPISODE_S = 0.3
N_EP = 3
SETTINGS = OracleSettings(init=("passive",), maxiter=5)
CLI = ["oracle-data", "--task", TASK, "--episodes", str(N_EP), "--chunk", "1",
       "--episode-s", str(EPISODE_S), "--maxiter", "5", "--init", "passive", "--no-progress"]


def _task():
    return make_task(TASK, episode_s=EPISODE_S)


def _run(out: Path, **kw):
    return run_teacher(_task(), N_EP, out, chunk=1, settings=SETTINGS, progress=False,
                       log=lambda s: None, **kw)


def _actions(files):
    return {Path(f).name: np.load(f, allow_pickle=False)["actions"] for f in files}


@pytest.fixture(scope="module")
def client():
    from ride_env_agents.teacher import local_cluster

    cluster = local_cluster(2)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


@pytest.fixture(scope="module")
def reference(client, tmp_path_factory):
    """An uninterrupted run on the cluster: its files and their actions."""
    out = tmp_path_factory.mktemp("ref")
    rep = _run(out, client=client)
    assert len(rep.computed) == N_EP and rep.episodes_computed == N_EP
    return out, rep


def test_rerun_skips_finished_chunks(client, reference, tmp_path):
    ref, rep = reference
    assert [p.name for p in rep.files] == sorted(p.name for p in ref.glob("*.npz"))
    mtimes = {p: p.stat().st_mtime_ns for p in rep.files}
    again = _run(ref, client=client)
    assert again.computed == [] and again.episodes_computed == 0
    assert again.skipped == rep.files
    assert {p: p.stat().st_mtime_ns for p in rep.files} == mtimes  # nothing rewritten
    # a lost file is the only work of the next run, and comes back bit for bit
    work = tmp_path / "partial"
    work.mkdir()
    for p in rep.files[:2]:
        (work / p.name).write_bytes(p.read_bytes())
    third = _run(work, client=client)
    assert [p.name for p in third.computed] == [rep.files[2].name]
    assert third.episodes_computed == 1
    np.testing.assert_array_equal(np.load(work / rep.files[2].name)["actions"],
                                  np.load(rep.files[2])["actions"])
    # the files are what load_oracle_chunks (scripts/train_imitation.py) reads
    actions, scen = load_oracle_chunks(rep.files)
    assert actions.shape == (N_EP, _task().episode_steps, 1) and actions.dtype == np.float32
    assert [s for s, _ in scen] == [20_000 + i for i in range(N_EP)]
    with np.load(rep.files[0], allow_pickle=False) as z:
        assert str(z["key"]) == chunk_key(_task(), scen[:1], SETTINGS)
        assert json.loads(str(z["settings"]))["init"] == ["passive"]
        assert float(z["oracle"][0]) < float(z["passive"][0])  # the optimiser did something


def test_worker_killed_loses_no_chunk(client, reference, tmp_path):
    _, rep = reference
    pids = client.run(os.getpid)
    result: dict = {}
    th = threading.Thread(target=lambda: result.update(rep=_run(tmp_path, client=client)))
    th.start()
    victim = None
    deadline = time.monotonic() + 60
    while victim is None and time.monotonic() < deadline and th.is_alive():
        busy = [w for w, keys in client.processing().items() if keys]
        if busy and not list(tmp_path.glob("*.npz")):
            victim = pids[busy[0]]
        else:
            time.sleep(0.05)
    assert victim is not None, "no worker was seen computing a chunk"
    os.kill(victim, signal.SIGKILL)
    th.join(timeout=120)
    assert not th.is_alive()
    got = result["rep"]
    assert [p.name for p in got.files] == [p.name for p in rep.files]
    assert len(got.computed) == N_EP  # every chunk computed, none lost
    ref_a, got_a = _actions(rep.files), _actions(got.files)
    for name in ref_a:
        np.testing.assert_array_equal(got_a[name], ref_a[name])
    # the nanny restarted the killed worker: two workers again, one with a new pid
    deadline = time.monotonic() + 30
    while len(client.scheduler_info()["workers"]) < 2 and time.monotonic() < deadline:
        time.sleep(0.2)
    now = client.run(os.getpid)
    assert len(now) == 2 and victim not in now.values()


def test_killed_driver_resumes_to_the_same_files(client, reference, tmp_path):
    ref, rep = reference
    out = tmp_path / "run"
    cmd = [sys.executable, "-m", "ride_env.cli", *CLI, "--workers", "2", "--out", str(out)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and proc.poll() is None:
            if list(out.glob("*.npz")):
                break
            time.sleep(0.05)
        assert proc.poll() is None, "the run ended before it could be killed"
        os.kill(proc.pid, signal.SIGKILL)  # the driver, midway
        proc.wait(timeout=30)
        # its orphaned workers exit when their nanny's process is gone
        gone, deadline = False, time.monotonic() + 30
        while not gone and time.monotonic() < deadline:
            try:
                os.killpg(proc.pid, 0)
                time.sleep(0.2)
            except ProcessLookupError:
                gone = True
        assert gone, "the killed driver's workers outlived it by 30 s"
        done = sorted(p.name for p in out.glob("*.npz"))
        assert 1 <= len(done) < N_EP
        for p in out.glob("*.npz"):  # atomic writes: no partial chunk is visible
            with np.load(p, allow_pickle=False) as z:
                assert len(z["seeds"]) >= 1
        # (a worker killed inside a write may leave its hidden .<chunk>.npz.*.tmp file)
    finally:
        try:
            os.killpg(proc.pid, signal.SIGKILL)  # only the group this test started
        except ProcessLookupError:
            pass
    missing = sorted({p.name for p in rep.files} - set(done))[0]
    (out / f".{missing}.killed.tmp").write_bytes(b"partial")  # as a write killed midway
    again = _run(out, client=client)
    assert not list(out.glob(".*.tmp"))  # the resume removed the interrupted writes' files
    assert sorted(p.name for p in again.skipped) == done
    assert len(again.computed) == N_EP - len(done)
    got_a, ref_a = _actions(again.files), _actions(rep.files)
    assert sorted(got_a) == sorted(ref_a)
    for name in ref_a:
        np.testing.assert_array_equal(got_a[name], ref_a[name])
        with np.load(out / name) as z, np.load(ref / name) as r:
            for f in ("seeds", "options", "key", "oracle", "passive", "exceedance"):
                np.testing.assert_array_equal(z[f], r[f])


def test_in_process_loop_writes_the_same_file(reference, tmp_path):
    _, rep = reference
    got = run_teacher(_task(), 1, tmp_path, chunk=1, settings=SETTINGS, workers=0,
                      progress=False, log=lambda s: None)
    assert got.engine == "in-process" and [p.name for p in got.files] == [rep.files[0].name]
    np.testing.assert_array_equal(np.load(got.files[0])["actions"],
                                  np.load(rep.files[0])["actions"])


def test_keys_and_folder_conflicts(reference, tmp_path):
    ref, rep = reference
    task = _task()
    pending, done, _ = plan_chunks(task, N_EP, ref, chunk=1, settings=SETTINGS)
    assert pending == [] and done == rep.files
    # another setting is another key, and the folder must not hold an episode twice
    other = OracleSettings(init=("passive",), maxiter=6)
    scen1 = [(20_000, json.loads(str(np.load(rep.files[0])["options"]))[0])]
    assert chunk_key(task, scen1, other) != chunk_key(task, scen1, SETTINGS)
    assert chunk_key(task, scen1, SETTINGS, "sensors") != chunk_key(task, scen1, SETTINGS)
    with pytest.raises(ValueError, match="holds episodes"):
        plan_chunks(task, N_EP, ref, chunk=1, settings=other)
    with pytest.raises(ValueError, match="holds episodes"):
        plan_chunks(task, N_EP, ref, chunk=2, settings=SETTINGS)
    # an older file of scripts/oracle_training_data.py (no key) with the same episodes and
    # maxiter, unpreconditioned, is adopted; with another maxiter it is a conflict
    legacy = tmp_path / f"{TASK}_20000.npz"
    with np.load(rep.files[0]) as z:
        np.savez_compressed(legacy, **{k: z[k] for k in ("actions", "seeds", "options",
                                                          "passive", "init", "oracle",
                                                          "exceedance", "wall_s", "maxiter")})
    old = OracleSettings(init=("passive",), maxiter=5, precondition=False)
    pending, done, adopted = plan_chunks(task, 2, tmp_path, chunk=1, settings=old)
    assert adopted == done == [legacy] and len(pending) == 1
    with pytest.raises(ValueError, match="holds episodes"):
        plan_chunks(task, 2, tmp_path, chunk=1, settings=SETTINGS)  # preconditioned
    with pytest.raises(ValueError, match="holds episodes"):
        plan_chunks(task, 2, tmp_path, chunk=1, settings=other)




def test_fleet_episodes_run_on_their_vehicles(tmp_path):
    """``vehicles="fleet_train"``: episode i on vehicle i mod n, the fleet in every key, the
    oracle's physics the true vehicle's: its stored passive metric is the rollout of each
    vehicle with its own dampers, its replay the problem's own prediction, and both differ
    from the nominal vehicle's."""
    from ride_env.envs.tasks import resolve_vehicles
    from ride_env_agents.evaluation import rollout, vehicle_passive_spec
    from ride_env_agents.oracle import OracleProblem, replay_spec

    task = _task()
    pending, done, _ = plan_chunks(task, 2, tmp_path, chunk=1, settings=SETTINGS,
                                   vehicles="fleet_train")
    assert done == [] and [c.scenarios[0][1]["vehicle"] for c in pending] == [0, 1]
    plain, _, _ = plan_chunks(task, 2, tmp_path, chunk=1, settings=SETTINGS)
    assert {c.key for c in plain}.isdisjoint(c.key for c in pending)
    got = run_teacher(task, 2, tmp_path, chunk=1, settings=SETTINGS, workers=0,
                      progress=False, log=lambda s: None, vehicles="fleet_train")
    assert len(got.files) == 2
    fleet_task = make_task(task, vehicles="fleet_train")
    assert len(resolve_vehicles(fleet_task)) == 64
    scen = [c.scenarios[0] for c in pending]
    passive = rollout(fleet_task, vehicle_passive_spec(), scen).metrics[task.target_metric]
    stored = [float(np.load(f)["passive"][0]) for f in got.files]
    np.testing.assert_allclose(stored, passive, rtol=1e-9)
    plain_scen = [(s, {k: v for k, v in o.items() if k != "vehicle"}) for s, o in scen]
    nominal = rollout(task, vehicle_passive_spec(), plain_scen).metrics[task.target_metric]
    assert not np.allclose(stored, nominal, rtol=1e-3)
    # the problem's own prediction of a command sequence is the simulator's replay
    pb = OracleProblem(fleet_task, scen)
    a = np.random.default_rng(0).uniform(-1, 1, pb.shape).astype(np.float32)
    pred = pb.simulate(a.astype(np.float64))["driver_vertical_acc_wk"]
    replay = rollout(fleet_task, replay_spec(a), scen).metrics["a_wz_m_s2"]
    np.testing.assert_allclose(np.sqrt(np.mean(pred**2, axis=1)), replay, rtol=1e-9)

def test_command_errors_in_one_line(tmp_path):
    from ride_env.cli import main

    assert main([*CLI, "--workers", "-1", "--out", str(tmp_path)]) == 2
    assert main([*CLI[:4], "0", *CLI[5:], "--out", str(tmp_path)]) == 2


def test_preconditioning_keeps_the_problem():
    """The per-damper scaling changes the optimiser's path, not the problem: with one damper
    it is the identity (the same actions to the bit), with four the actions stay within the
    bounds and the objective falls at least as far as 3 unscaled iterations take it."""
    from ride_env_agents.oracle import OracleProblem, optimize_episodes

    seat = make_task("SeatDamper", episode_s=EPISODE_S)
    scen = [(20_000, {"road": "iso_c", "trailer_load": "loaded", "speed_m_s": 20.0})]
    a, _ = optimize_episodes(seat, scen, maxiter=3)
    b, _ = optimize_episodes(seat, scen, maxiter=3, precondition=True)
    np.testing.assert_array_equal(a, b)
    task = make_task("AllDampers", episode_s=EPISODE_S)
    prob = OracleProblem(task, scen)
    plain, rep_plain = optimize_episodes(task, scen, maxiter=3, problem=prob)
    scaled, rep_scaled = optimize_episodes(task, scen, maxiter=3, problem=prob,
                                           precondition=True)
    assert np.abs(scaled).max() <= 1.0 and not np.array_equal(plain, scaled)
    assert rep_scaled.objective_after[0] < rep_scaled.objective_before[0]
    assert rep_scaled.objective_after[0] <= rep_plain.objective_after[0] * (1 + 1e-9)


def test_sensors_information_stores_the_observations(reference, tmp_path):
    """--information sensors: the same oracle (the actions of the full_state run to the bit:
    the physics does not depend on the observation) under another key, and the sensor
    observation before each command, of the sensor observation's size."""
    from ride_env.envs.core import RideBatch

    _, rep = reference
    got = run_teacher(_task(), 1, tmp_path, chunk=1, settings=SETTINGS, workers=0,
                      information="sensors", progress=False, log=lambda s: None)
    assert got.files[0].name != rep.files[0].name
    with np.load(got.files[0]) as z, np.load(rep.files[0]) as r:
        np.testing.assert_array_equal(z["actions"], r["actions"])
        assert "observations" not in r and str(z["information"]) == "sensors"
        obs = z["observations"]
    dim = RideBatch(make_task(_task(), full_state=False, observation_version=1), 1).obs_dim
    assert obs.shape == (1, _task().episode_steps, dim) and obs.dtype == np.float32
    assert np.all(np.isfinite(obs)) and np.ptp(obs[0], axis=0).max() > 0.0


def test_benchmark_on_the_cluster_gives_the_local_numbers(client, tmp_path):
    """``benchmark(address=...)`` evaluates the tasks on the real two-worker cluster: the
    same rows and numbers as the local process pool (both run one BLAS thread per process;
    this process may run several, and semi-active switching laws amplify BLAS round-off)."""
    from ride_env_agents.benchmark import benchmark

    kw = dict(episodes=2, policies={}, imitation={}, plots=False, progress=False,
              task_changes={"episode_s": 0.5, "warmup_s": 0.5})
    tasks = ["SeatDamper", "CabDampers"]
    local = benchmark(tasks, out_dir=tmp_path / "local", jobs=2, **kw)
    remote = benchmark(tasks, out_dir=tmp_path / "dask", address=client.scheduler.address,
                       **kw)
    assert remote["meta"]["engine"].startswith("dask ")
    assert local["meta"]["engine"] == "processes"
    for a, b in zip(local["tasks"], remote["tasks"], strict=True):
        assert a["task"] == b["task"]
        assert [r["label"] for r in a["rows"]] == [r["label"] for r in b["rows"]]
        for ra, rb in zip(a["rows"], b["rows"], strict=True):
            for k, v in ra["per_episode"].items():
                np.testing.assert_array_equal(v, rb["per_episode"][k], err_msg=k)


@pytest.mark.parametrize("bad", ["localhost:8786", "tcp://host", "tcp://host:0",
                                 "http://host:8786", "tcp://:8786"])
def test_bad_addresses_are_refused_before_anything_runs(bad):
    from ride_env_agents.teacher import check_address

    with pytest.raises(ValueError, match="not a Dask scheduler address"):
        check_address(bad)
    assert check_address("tcp://10.0.0.5:8786") == "tcp://10.0.0.5:8786"
