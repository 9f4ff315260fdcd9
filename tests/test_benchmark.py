"""The benchmark (agents/benchmark.py, ``ride-env benchmark``) on a tiny configuration, and
saved policies (agents/policies.py): reload, determinism, residual arithmetic."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

pytest.importorskip("stable_baselines3")

from ride_env.envs import evaluation_scenarios, make_task, validation_scenarios
from ride_env_agents.benchmark import run_task
from ride_env_agents.evaluation import paired_change, rollout
from ride_env_agents.policies import LearnedPolicy, load_policy, policy_spec, save_policy_files
from ride_env_agents.tuning import make_spec

TINY = {"episode_s": 0.5, "warmup_s": 0.5}


def save_untrained_policy(path, task="SeatDamper", residual=None, seed=0):
    """An untrained PPO policy saved like ``ride-env train`` ships one."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    from ride_env.envs.sb3 import RideSB3VecEnv
    from ride_env_agents.residual import ResidualVecEnv

    torch.set_num_threads(1)
    venv = RideSB3VecEnv(2, task, seed=seed, full_state=True, **TINY)
    if residual:
        venv = ResidualVecEnv(venv, residual)
    env = VecNormalize(venv)
    env.reset()
    for _ in range(5):  # some statistics
        env.step(np.zeros((2, venv.action_space.shape[0]), dtype=np.float32))
    model = PPO("MlpPolicy", env, n_steps=16, batch_size=16, seed=seed, device="cpu")
    path.mkdir(parents=True, exist_ok=True)
    cfg = {"algo": "ppo", "env": task, "env_kwargs": {"full_state": True}}
    if residual:
        cfg["residual"] = residual
    save_policy_files(path, model.policy, env, algo="ppo", env_kwargs=cfg["env_kwargs"],
                      residual=residual)
    (path / "train_config.yaml").write_text(yaml.safe_dump(cfg))
    return model, env


def test_saved_policy_reloads_and_is_deterministic(tmp_path):
    model, env = save_untrained_policy(tmp_path / "p")
    task = make_task("SeatDamper", **TINY)
    scen = validation_scenarios(2, task)
    spec = policy_spec(tmp_path / "p")
    a = rollout(task, spec, scen).metrics
    b = rollout(task, policy_spec(tmp_path / "p"), scen).metrics
    for k in a:
        np.testing.assert_array_equal(a[k], b[k])
    # the loaded policy's action is SB3's deterministic predict on the normalised obs
    files = load_policy(tmp_path / "p")
    from ride_env.envs import RideBatch

    core = RideBatch(make_task(task, full_state=True), 1)
    obs = core.reset([0], [np.random.default_rng(0)], [None])
    pol = LearnedPolicy(files, core)
    env.training = False
    ref, _ = model.predict(env.normalize_obs(obs), deterministic=True)
    np.testing.assert_allclose(pol(obs), np.clip(ref, -1, 1), rtol=1e-6, atol=1e-7)
    # a policy for another observation fails with a clear message
    core2 = RideBatch(make_task(task), 1)
    with pytest.raises(ValueError, match="observation entries"):
        LearnedPolicy(files, core2)
    with pytest.raises(ValueError, match="lacks"):
        load_policy(tmp_path)


def test_residual_policy_is_base_plus_scaled_output(tmp_path):
    res = {"family": "clipped_lqr", "params": {"rho": 10.0}, "scale": 0.5}
    model, env = save_untrained_policy(tmp_path / "r", residual=res)
    files = load_policy(tmp_path / "r")
    from ride_env.envs import RideBatch

    core = RideBatch(make_task("SeatDamper", full_state=True, **TINY), 2)
    obs = core.reset([0, 1], [np.random.default_rng(s) for s in (5, 6)], [None, None])
    pol = LearnedPolicy(files, core)
    base = make_spec("clipped_lqr", {"rho": 10.0}).build(core)(obs, core.config_index)
    env.training = False
    aug = np.concatenate([obs, base], axis=1)
    out, _ = model.predict(env.normalize_obs(aug), deterministic=True)
    np.testing.assert_allclose(pol(obs, core.config_index), np.clip(base + 0.5 * out, -1, 1),
                               rtol=1e-6, atol=1e-6)


def test_benchmark_tiny(tmp_path, cli):
    pol_root = tmp_path / "policies"
    save_untrained_policy(pol_root / "SeatDamper")
    out = tmp_path / "bench"
    argv = ["benchmark", "--tasks", "SeatDamper", "FifthWheelDamper", "--episodes", "2",
            "--episode-s", "0.5", "--out", str(out), "--policies", str(pol_root),
            "--no-progress", "--jobs", "2"]
    assert cli(argv) == 0
    for f in ("benchmark.md", "benchmark.json", "bars_SeatDamper.png",
              "spectra_SeatDamper.png", "bump_FifthWheelDamper.png"):
        assert (out / f).stat().st_size > 0
    doc = json.loads((out / "benchmark.json").read_text())
    seat, fw = doc["tasks"]
    assert doc["meta"]["jobs"] == 2
    # the two tasks ran in parallel processes: the same numbers as in this process
    alone = run_task("FifthWheelDamper", episodes=2, policies={}, imitation={},
                     task_changes={"episode_s": 0.5})
    by_label = {r["label"]: r for r in fw["rows"]}
    for r in alone["rows"]:
        for k, v in r["per_episode"].items():
            np.testing.assert_allclose(by_label[r["label"]]["per_episode"][k], v,
                                       rtol=1e-12, atol=0.0)
    labels = [r["label"] for r in seat["rows"]]
    assert labels[0] == "passive" and "clipped_lqr" in labels and "learned" in labels
    # the shipped oracle-imitation policy is a row too, and the verdict is about it
    from ride_env_agents.policies import IMITATION_LABEL

    assert IMITATION_LABEL in labels
    imit = next(r for r in seat["rows"] if r["label"] == IMITATION_LABEL)
    assert imit["kind"] == "learned" and imit["observation_version"] == 1
    assert seat["verdict"]["change"] == imit["vs_best_classical"]
    assert "thesis nominal passive" not in labels
    assert [r["label"] for r in fw["rows"]][-1] == "thesis nominal passive"
    rows = {r["label"]: r for r in seat["rows"]}
    tgt = seat["target_metric"]
    assert tgt == "a_wz_m_s2"
    assert rows["passive"]["vs_passive"]["mean"] == 0.0
    # best classical: the lowest target mean among the classical rows within the limits
    cands = [r for r in seat["rows"] if r["kind"] in ("classical", "passive")
             and r["label"] != "passive" and r["within_stroke_limits"]]
    best = min(cands, key=lambda r: r["summary"][tgt]["mean"])
    assert seat["best_classical"] == best["label"]
    ch = paired_change(rows[IMITATION_LABEL]["per_episode"][tgt], best["per_episode"][tgt])
    assert seat["verdict"]["change"]["mean"] == pytest.approx(ch["mean"])
    # the table's numbers are the JSON's
    md = (out / "benchmark.md").read_text()
    assert f"{rows['passive']['summary'][tgt]['mean']:.3f}" in md
    # the committed report: a summary without the per-episode values, the md and the plots
    import importlib.util
    from pathlib import Path

    spec = importlib.util.spec_from_file_location(
        "publish_benchmark", Path(__file__).parents[1] / "scripts" / "publish_benchmark.py")
    pub = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(pub)
    dest = tmp_path / "report"
    assert pub.main([str(out), str(dest)]) == 0
    summ = json.loads((dest / "summary.json").read_text())
    assert "per_episode" not in summ["tasks"][0]["rows"][0]
    assert summ["tasks"][0]["rows"][0]["summary"] == doc["tasks"][0]["rows"][0]["summary"]
    assert (dest / "benchmark.md").read_text() == md
    assert (dest / "bars_SeatDamper.png").read_bytes() == (out / "bars_SeatDamper.png").read_bytes()
    # the cache: a second run reads the rollouts back and gives the same numbers
    assert cli([*argv, "--no-plots"]) == 0
    doc2 = json.loads((out / "benchmark.json").read_text())
    assert doc2["tasks"][0]["rows"] == doc["tasks"][0]["rows"]


def test_benchmark_bad_input(tmp_path, capsys, cli):
    assert cli(["benchmark", "--tasks", "Seat", "--out", str(tmp_path)]) == 2
    assert "unknown task 'Seat'" in capsys.readouterr().err
    assert cli(["benchmark", "--tasks", "SeatDamper", "--episodes", "1",
                 "--out", str(tmp_path)]) == 2
    assert "episodes must be >= 2" in capsys.readouterr().err
    assert cli(["benchmark", "--held-out-set", "0", "--out", str(tmp_path)]) == 2
    assert "--held-out-set must be >= 1" in capsys.readouterr().err
    assert cli(["benchmark", "--episode-s", "0", "--out", str(tmp_path)]) == 2
    assert "--episode-s must be > 0" in capsys.readouterr().err


def test_further_held_out_sets_have_other_seeds_and_speeds():
    from ride_env.envs import EVAL_SEED_BASE, evaluation_scenarios

    task = make_task("AllDampers")
    one, two = evaluation_scenarios(30, task), evaluation_scenarios(30, task, held_out_set=2)
    assert not {s for s, _ in one} & {s for s, _ in two}
    assert min(s for s, _ in two) >= EVAL_SEED_BASE
    sp1 = {o["speed_m_s"] for _, o in one}
    sp2 = {o["speed_m_s"] for _, o in two}
    assert not sp1 & sp2 and len(sp2) == 5
    lo, hi = task.speed_range_m_s
    assert all(lo < v < hi for v in sp2)
    # every road x load x speed once, as in set 1
    assert len({(o["road"], o["trailer_load"], o["speed_m_s"]) for _, o in two}) == 30
    with pytest.raises(ValueError, match="held_out_set"):
        evaluation_scenarios(3, task, held_out_set=0)


def test_run_task_without_policy_has_no_verdict():
    res = run_task("SeatDamper", episodes=2, policies={}, imitation={}, task_changes=TINY)
    assert res["verdict"] is None


def test_shipped_policies_load_evaluate_deterministically_and_match_their_configs():
    from ride_env.envs import TASKS
    from ride_env_agents.policies import shipped_policies
    from ride_env_agents.train import load_train_config
    from ride_env_agents.tuning import load_tuned

    shipped = shipped_policies()
    assert set(shipped) == {t for t, v in TASKS.items() if not v.preview_s}, \
        "every task but the preview tasks ships a policy"
    tuned = load_tuned()
    for task, path in shipped.items():
        cfg = load_train_config(path / "train_config.yaml")
        assert cfg.env == task
        shipped_cfg = load_train_config(task)  # configs/train/<task>.yaml reproduces it
        assert cfg.residual == shipped_cfg.residual and cfg.env_kwargs == shipped_cfg.env_kwargs
        if cfg.residual:
            fam = cfg.residual["family"]
            assert cfg.residual["params"] == tuned[task]["controllers"][fam]["params"]
        t = make_task(task, episode_s=0.3, warmup_s=0.3)
        scen = validation_scenarios(2, t)
        a = rollout(t, policy_spec(path), scen).metrics
        b = rollout(t, policy_spec(path), scen).metrics
        for k in a:
            np.testing.assert_array_equal(a[k], b[k])
        assert (path / "README.md").read_text().count("ride-env train") == 1


def test_oracle_row_and_headroom_share(tmp_path):
    """A cached oracle for exactly these episodes is a row of kind oracle, and every row's
    headroom share is (passive − x)/(passive − oracle) of the target means."""
    from ride_env_agents.oracle import record_actions, replay_spec, save_oracle

    task = make_task("SeatDamper", **TINY)
    from ride_env.envs import evaluation_scenarios

    scen = evaluation_scenarios(2, task)
    # any fixed command sequence serves as the cached ceiling here: the LQR's own actions
    acts, r = record_actions(task, make_spec("clipped_lqr", {"rho": 3.16, "q_stroke": 0.1}),
                             scen)
    # stored with its replay's metric, as compute_oracle stores it (a hit is checked by it);
    # first with a replay that does not match: the row is left out, with a warning
    replayed = rollout(task, replay_spec(acts), scen).metrics[task.target_metric]
    save_oracle(task, scen, acts, {"replay": {"oracle": (replayed * 1.01).tolist()}},
                cache_dir=tmp_path)
    with pytest.warns(UserWarning, match="ceiling's cache is left out: episode 0"):
        bad = run_task("SeatDamper", episodes=2, policies={}, imitation={},
                       task_changes=TINY, oracle_dir=tmp_path)
    assert bad["oracle"] is None and all(r["kind"] != "oracle" for r in bad["rows"])
    save_oracle(task, scen, acts, {"replay": {"oracle": replayed.tolist()}},
                cache_dir=tmp_path)
    res = run_task("SeatDamper", episodes=2, policies={}, imitation={}, task_changes=TINY,
                   oracle_dir=tmp_path)
    rows = {r["label"]: r for r in res["rows"]}
    assert res["oracle"] == "oracle (clairvoyant)"
    o = rows["oracle (clairvoyant)"]
    assert o["kind"] == "oracle" and o["bump"] is None
    tgt = res["target_metric"]
    p = rows["passive"]["summary"][tgt]["mean"]
    gap = p - o["summary"][tgt]["mean"]
    assert gap > 0
    assert rows["passive"]["headroom_share"] == 0.0
    assert o["headroom_share"] == pytest.approx(1.0)
    for r in res["rows"]:
        assert r["headroom_share"] == pytest.approx((p - r["summary"][tgt]["mean"]) / gap)
        # the normalised score: per episode from the rows' own per-episode metrics
        pe_p = np.asarray(rows["passive"]["per_episode"][tgt])
        pe_o = np.asarray(o["per_episode"][tgt])
        want = 100 * (pe_p - np.asarray(r["per_episode"][tgt])) / (pe_p - pe_o)
        np.testing.assert_allclose(r["score"]["per_episode"], want, rtol=1e-12)
        assert r["score"]["of_means"] == pytest.approx(100 * r["headroom_share"])
    assert rows["passive"]["score"]["mean"] == 0.0
    assert o["score"]["mean"] == pytest.approx(100.0)
    # the oracle is never the best classical controller
    assert res["best_classical"] != o["label"]
    # another episode set: no cached ceiling, no row
    res2 = run_task("SeatDamper", episodes=2, policies={}, imitation={}, task_changes=TINY,
                    oracle_dir=tmp_path, held_out_set=2)
    assert res2["oracle"] is None and res2["seeds"] != res["seeds"]


def test_without_the_train_extra_the_learned_rows_are_left_out_with_a_warning(monkeypatch):
    import ride_env_agents.benchmark as bm

    def missing(*args, **kwargs):
        raise ModuleNotFoundError("No module named 'torch'", name="torch")

    monkeypatch.setattr(bm, "policy_spec", missing)
    with pytest.warns(UserWarning, match="needs the 'train' extra"):
        specs = bm._specs("SeatDamper", bm.load_tuned(), {"SeatDamper": Path("p")},
                          {"SeatDamper": Path("q")})
    assert specs and all(s.kind != "learned" for s in specs)

    def broken(*args, **kwargs):
        raise ModuleNotFoundError("No module named 'ride_env_agents.nothing'",
                                  name="ride_env_agents.nothing")

    monkeypatch.setattr(bm, "policy_spec", broken)
    with pytest.raises(ModuleNotFoundError):  # anything else is not hidden
        bm._specs("SeatDamper", bm.load_tuned(), {"SeatDamper": Path("p")}, {})


def test_a_damaged_cache_file_is_named_and_recomputed(tmp_path):
    from ride_env_agents.benchmark import _evaluate, _spec_key

    task = make_task("SeatDamper", **TINY)
    scen = evaluation_scenarios(2, task)
    spec = make_spec("passive")
    first = _evaluate(task, spec, scen, tmp_path, False)
    path = tmp_path / f"{task.name}_{_spec_key(task, spec, 2)}.json"
    path.write_text("{ not json")
    with pytest.warns(UserWarning, match="unreadable"):
        again = _evaluate(task, spec, scen, tmp_path, False)
    assert again["per_episode"] == first["per_episode"]
    assert json.loads(path.read_text())["per_episode"] == first["per_episode"]  # rewritten


def test_benchmark_out_onto_a_file_is_one_line(tmp_path, cli, capsys):
    f = tmp_path / "afile"
    f.write_text("x")
    assert cli(["benchmark", "--tasks", "SeatDamper", "--episodes", "2", "--out", str(f),
                "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "is a file, not a directory" in err and "Traceback" not in err


def test_fleet_families_run_only_where_they_were_tuned():
    """Issue 21, part 3: the families tuned on the training fleet (the sensor laws, the
    fleet-tuned ISO LQR) appear only in tasks with their tuned entry, never with defaults
    tuned for no vehicle (the sensor skyhook with defaults was 44.5 % worse than passive on
    CabDampers); a task never tuned still gets the other families with their defaults."""
    from ride_env_agents.benchmark import cell_specs
    from ride_env_agents.tuning import (
        FAMILIES,
        FLEET_FAMILIES,
        SENSOR_FAMILIES,
        controller_specs,
        load_tuned,
    )

    tuned = load_tuned()
    for task in ("CabDampers", "FifthWheelDamper", "SeatDamper", "AllDampers"):
        entry = tuned[task]["controllers"]
        labels = {s.label for s in controller_specs(task, tuned)}
        for fam in FLEET_FAMILIES:
            assert (fam in labels) == (fam in entry), (task, fam)
        sensors, _ = cell_specs(controller_specs(task, tuned), "sensors", "fleet")
        assert {s.label for s in sensors} - {"passive", "passive_best"} == (
            set(SENSOR_FAMILIES) & set(entry))
    assert not set(SENSOR_FAMILIES) & set(tuned["CabDampers"]["controllers"])
    # an untuned task (no entry at all): the other families with their defaults, as before
    labels = [s.label for s in controller_specs("CabDampers", {})]
    assert set(labels) == ({"passive", *FAMILIES} - {"passive_best", "preview_iso_lqr"}
                           - set(FLEET_FAMILIES))
