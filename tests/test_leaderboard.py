"""The RL leaderboard (issue 23): the wall-clock budget of ``ride-env train`` (stop, resume
counting the time spent), TQC and RecurrentPPO, the leaderboard runner (rows as
subprocesses, skipped when finished) and its report, and the strict leaderboard config."""

from __future__ import annotations

import importlib.util
import json
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

pytest.importorskip("stable_baselines3")

from ride_env.config import ConfigError
from ride_env_agents.train import TrainConfig, evaluate_on_validation, load_run, train
from ride_env_agents.train.leaderboard import (
    leaderboard_config_from_dict,
    load_leaderboard_config,
    report_leaderboard,
    row_status,
    run_leaderboard,
)

ROOT = Path(__file__).parents[1]
TINY_ENV = {"full_state": True, "episode_s": 1.0, "warmup_s": 0.5}  # 100 control steps
HP = {"ppo": {"n_steps": 64, "batch_size": 128, "n_epochs": 2},
      "sac": {"learning_starts": 200, "buffer_size": 5000, "batch_size": 64},
      "tqc": {"learning_starts": 200, "buffer_size": 5000, "batch_size": 64},
      "recurrent_ppo": {"n_steps": 64, "batch_size": 128, "n_epochs": 2}}


def tiny(algo: str = "ppo", **changes) -> TrainConfig:
    kw = dict(algo=algo, env="SeatDamper", n_envs=2, timesteps=10**8, seed=0,
              env_kwargs=TINY_ENV, eval={"freq_steps": 512, "episodes": 3},
              checkpoint_freq_steps=512, policy_kwargs={"net_arch": [32, 32]},
              hyperparams=HP[algo],
              policy="MlpLstmPolicy" if algo == "recurrent_ppo" else "MlpPolicy")
    kw.update(changes)
    return TrainConfig(**kw)


def _json(p: Path):
    return json.loads(p.read_text())


# --------------------------------------------------------------------------- the budget


def test_budget_stops_the_run_and_a_resumed_run_counts_the_time_spent(tmp_path):
    out = tmp_path / "run"
    b1, b2 = 5.0, 10.0
    t0 = time.perf_counter()
    train(tiny(), out, progress=False, budget_s=b1)
    elapsed1 = time.perf_counter() - t0
    m1 = _json(out / "meta.json")
    ev1 = _json(out / "evaluations.json")
    assert m1["stopped_by"] == "budget" and m1["budget_s"] == b1
    assert 0 < m1["timesteps"] < 10**8
    # stopped at the first vectorised step past the budget (a tiny PPO update is ms)
    assert b1 <= m1["stopped_at_wall_clock_s"] <= b1 + 2.0
    # the run's clock is never ahead of the real time around the call
    assert m1["wall_clock_s"] <= elapsed1
    # evaluations.json: env steps and wall clock of every validation, increasing
    assert len(ev1["steps"]) == len(ev1["wall_clock_s"]) >= 2 and ev1["budget_s"] == b1
    assert np.all(np.diff(ev1["steps"]) > 0) and np.all(np.diff(ev1["wall_clock_s"]) > 0)
    assert ev1["steps"][-1] == m1["timesteps"]

    t0 = time.perf_counter()
    train(tiny(), out, progress=False, budget_s=b2, resume=True)
    elapsed2 = time.perf_counter() - t0
    m2 = _json(out / "meta.json")
    assert m2["resumed_from_steps"] == m1["timesteps"] < m2["timesteps"]
    assert m2["stopped_by"] == "budget" and m2["stopped_at_wall_clock_s"] >= b2
    # the resumed session only had what the first had not spent: far less than b2
    assert elapsed2 < b2 - 0.3 * b1
    assert m2["wall_clock_s"] > m1["wall_clock_s"]
    # spent: resuming again under the same budget trains nothing
    train(tiny(), out, progress=False, budget_s=b2, resume=True)
    assert _json(out / "meta.json")["timesteps"] == m2["timesteps"]
    with pytest.raises(ValueError, match="budget_s=-1"):
        train(tiny(), tmp_path / "bad", progress=False, budget_s=-1)


# --------------------------------------------------------------------------- sb3-contrib


def test_tqc_and_recurrent_ppo_train_validate_and_reload(tmp_path):
    pytest.importorskip("sb3_contrib")
    from sb3_contrib import TQC, RecurrentPPO

    for algo, cls in (("tqc", TQC), ("recurrent_ppo", RecurrentPPO)):
        cfg = tiny(algo, env_kwargs={**TINY_ENV, "full_state": algo == "tqc"})
        out = train(cfg, tmp_path / algo, progress=False, budget_s=4.0)
        meta = _json(out / "meta.json")
        assert meta["algo"] == algo and meta["stopped_by"] == "budget"
        assert (out / "model.zip").is_file() and (out / "best" / "model.zip").is_file()
        model, vn, rcfg = load_run(out)
        assert isinstance(model, cls) and rcfg == cfg
        # the validation of the shipped (best) model is reproduced from the reloaded one
        again = evaluate_on_validation(model, vn, rcfg.make_task(), rcfg.eval.episodes)
        best = meta["validation"]["best"]
        assert again["target"] == pytest.approx(best["target"], rel=1e-9)
        # ... and from the pickle-free files, as the benchmark evaluates them
        from ride_env.envs import validation_scenarios
        from ride_env_agents.evaluation import rollout
        from ride_env_agents.policies import POLICY_FILES, policy_spec

        assert all((out / f).is_file() for f in POLICY_FILES)
        task = rcfg.make_task()
        r = rollout(task, policy_spec(out), validation_scenarios(rcfg.eval.episodes, task))
        assert float(np.mean(r.metrics[task.target_metric])) == pytest.approx(best["target"],
                                                                             rel=1e-9)


def test_recurrent_validation_carries_the_lstm_state_like_sb3s_own_loop(tmp_path):
    pytest.importorskip("sb3_contrib")
    from ride_env_agents.train.sb3 import RecurrentModelPolicy

    cfg = tiny("recurrent_ppo", env_kwargs={**TINY_ENV, "full_state": False})
    out = train(cfg, tmp_path / "r", progress=False, budget_s=3.0)
    model, vn, _ = load_run(out)
    rng = np.random.default_rng(0)
    obs = rng.normal(size=(5, 3, model.observation_space.shape[0])).astype(np.float32)
    pol = RecurrentModelPolicy(model, vn)
    pol.reset()
    ours = [pol(o) for o in obs]
    # SB3's documented loop: state and episode_start carried by hand
    state, start, ref = None, np.ones(3, dtype=bool), []
    for o in obs:
        a, state = model.predict(vn.normalize_obs(o), state=state, episode_start=start,
                                 deterministic=True)
        start = np.zeros(3, dtype=bool)
        ref.append(np.clip(a, -1, 1))
    np.testing.assert_allclose(np.array(ours), np.array(ref), rtol=0, atol=1e-6)
    # the memory matters: the same observation twice gives different actions ...
    pol.reset()
    a1, a2 = pol(obs[0]), pol(obs[0])
    assert not np.allclose(a1, a2, atol=1e-7)
    pol.reset()  # ... and a reset starts over
    np.testing.assert_array_equal(pol(obs[0]), a1)


# --------------------------------------------------------------------------- the runner


def _board(tmp_path: Path, **changes) -> dict:
    raw = {
        "out": str(tmp_path / "board"), "budget_s": 3, "seeds": [0],
        "tasks": ["SeatDamper"], "observations": ["full_state"],
        "train": {"residual": None, "n_envs": 2, "env_kwargs": {"episode_s": 1.0,
                                                                  "warmup_s": 0.5},
                  "eval": {"freq_steps": 512, "episodes": 3}, "checkpoint_freq_steps": 512,
                  "policy_kwargs": {"net_arch": [32, 32]}},
        "algos": {"ppo": {"train": {"hyperparams": HP["ppo"]}},
                  "sac": {"train": {"hyperparams": HP["sac"]}}},
    }
    raw.update(changes)
    return raw


@pytest.fixture(scope="module")
def board(tmp_path_factory):
    """A leaderboard of 2 rows (PPO and SAC, seed 0), trained once by run_leaderboard."""
    tmp = tmp_path_factory.mktemp("lb")
    path = tmp / "tiny.yaml"
    path.write_text(yaml.safe_dump(_board(tmp), sort_keys=False))
    cfg = load_leaderboard_config(path)
    first = run_leaderboard(cfg)
    return cfg, first


def test_run_trains_every_row_and_a_second_run_skips_them(board):
    cfg, first = board
    names = ["SeatDamper_full_state_ppo_seed0", "SeatDamper_full_state_sac_seed0"]
    assert first == {n: "trained" for n in names}
    for n in names:
        meta = _json(cfg.out / n / "meta.json")
        assert meta["budget_s"] == 3 and meta["stopped_by"] == "budget"
        assert meta["env_id"] == "ride_env/SeatDamper-v1"  # observation version 1
        assert (cfg.out / "configs" / f"{n}.yaml").is_file()
    assert run_leaderboard(cfg) == {n: "skipped (done)" for n in names}
    # a finished row under a larger budget is extended (resumed), not skipped
    assert row_status(cfg.out / names[0], 6.0) == "extend"
    assert run_leaderboard(cfg, only=["*_ppo_*"]) == {names[0]: "skipped (done)"}
    with pytest.raises(ValueError, match="no row matches"):
        run_leaderboard(cfg, only=["*_td3_*"])


def test_row_status_of_interrupted_and_dead_rows(tmp_path):
    d = tmp_path / "row"
    assert row_status(d, 10) == "new"
    d.mkdir()
    (d / "train_config.yaml").write_text("x")
    assert row_status(d, 10) == "restart"  # died before its first checkpoint
    ck = d / "checkpoints" / "step_000000000512"
    ck.mkdir(parents=True)
    (ck / "state.json").write_text("{}")
    assert row_status(d, 10) == "resume"
    (d / "meta.json").write_text(json.dumps({"stopped_by": "timesteps", "budget_s": 5}))
    assert row_status(d, 10) == "done"  # ran to its timesteps: a budget does not matter


def test_report_writes_json_markdown_and_curves_equal_to_the_rows(board):
    cfg, _ = board
    data = report_leaderboard(cfg)
    on_disk = _json(cfg.out / "leaderboard.json")
    assert on_disk == json.loads(json.dumps(data))
    md = (cfg.out / "leaderboard.md").read_text()
    for g in on_disk["groups"]:
        row = f"SeatDamper_full_state_{g['algo']}_seed0"
        ev = _json(cfg.out / row / "evaluations.json")  # read here, independently
        tm = ev["target_metric"]
        assert tm == "a_wz_m_s2" == g["target_metric"]
        assert g["final"]["target"]["mean"] == ev["metrics"][tm][-1]
        assert g["final"]["exceedance"]["mean"] == ev["metrics"]["exceedance"][-1]
        assert g["best"]["target"]["mean"] == ev["best"]["target"]
        assert g["steps"]["mean"] == ev["steps"][-1]
        assert g["wall_clock_s"]["mean"] == ev["wall_clock_s"][-1]
        assert g["budget_s"] == 3 and g["seeds"] == [0] and g["finished"] == 1
        assert f"{ev['metrics'][tm][-1]:.4f}" in md and f"{ev['best']['target']:.4f}" in md
    png = cfg.out / "curves_SeatDamper_full_state.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20_000


def test_report_mean_and_band_over_seeds(tmp_path):
    """Two fake seeds: the group statistics are those of the two final values."""
    cfg = leaderboard_config_from_dict(_board(tmp_path, seeds=[0, 1], algos=["ppo"]))
    finals = {0: 0.30, 1: 0.34}
    for seed, v in finals.items():
        d = cfg.out / f"SeatDamper_full_state_ppo_seed{seed}"
        d.mkdir(parents=True)
        (d / "evaluations.json").write_text(json.dumps({
            "env_id": "ride_env/SeatDamper-v1", "target_metric": "a_wz_m_s2",
            "steps": [1000, 2000 + seed], "wall_clock_s": [1.0, 2.0], "budget_s": 3,
            "metrics": {"a_wz_m_s2": [0.4, v], "exceedance": [0.0, 0.001 * (seed + 1)],
                        "score": [10.0, 20.0 + 10 * seed]},
            "best": {"target": v, "score": 20.0 + 10 * seed, "exceedance": 0.0,
                     "steps": 2000}}))
    g = report_leaderboard(cfg)["groups"][0]
    assert g["final"]["target"]["mean"] == pytest.approx(0.32)
    assert g["final"]["target"]["std"] == pytest.approx(np.std([0.30, 0.34], ddof=1))
    assert (g["final"]["target"]["min"], g["final"]["target"]["max"]) == (0.30, 0.34)
    assert g["final"]["score"]["mean"] == pytest.approx(25.0)
    assert g["finished"] == 0 and g["steps"]["max"] == 2001
    assert "25.0 [20.0, 30.0]" in (cfg.out / "leaderboard.md").read_text()
    assert (cfg.out / "curves_SeatDamper_full_state.png").stat().st_size > 20_000


# --------------------------------------------------------------------------- config


@pytest.mark.parametrize("change, match", [
    ({"budgt_s": 3}, r"budgt_s: unknown key.*Did you mean 'budget_s'"),
    ({"budget_s": -1}, r"budget_s: -1 is not allowed"),
    ({"seeds": [0, 0]}, r"seeds: .* must not repeat"),
    ({"tasks": ["SeatDampr"]}, r"tasks\[0\]: 'SeatDampr' is not allowed.*SeatDamper"),
    ({"observations": ["lidar"]}, r"observations\[0\]: 'lidar' is not allowed"),
    ({"algos": {"ppo2": None}}, r"algos.ppo2: unknown algorithm"),
    ({"algos": {"ppo": {"train": {"seed": 3}}}}, r"algos.ppo.train.seed: set by the "),
    ({"algos": {"ppo": {"train": {"hyperparms": {}}}}}, r"algos.ppo.train.hyperparms: unknown"),
    ({"algos": {"ppo": {"obs": ["sensors"]}}}, r"algos.ppo.obs: unknown key"),
    ({"algos": {"ppo": {"observations": ["sensors"]}}},
     r"algos.ppo.observations\[0\]: 'sensors' is not allowed"),
    ({"algos": {"ppo": {"train": {"hyperparams": {"n_stepz": 3}}}}},
     r"row SeatDamper_full_state_ppo_seed0 .*hyperparams.n_stepz: unknown key"),
    ({"train": {"eval": {"episodes": 0}}}, r"eval.episodes: 0 is not allowed"),
    ({"observation_version": 7}, r"observation_version: 7 is not allowed"),
])
def test_config_errors_name_the_key_path(tmp_path, change, match):
    raw = _board(tmp_path, **change)
    with pytest.raises(ConfigError, match=match):
        leaderboard_config_from_dict(raw)
    raw = _board(tmp_path)
    del raw["out"]
    with pytest.raises(ConfigError, match="out: missing"):
        leaderboard_config_from_dict(raw)


def test_shipped_leaderboard_configs():
    full = load_leaderboard_config(ROOT / "configs" / "leaderboard" / "full.yaml")
    assert full.budget_s == 1800 and full.seeds == (0, 1, 2)
    names = {r.name for r in full.rows}
    # 4 algorithms × 2 observations × 2 tasks × 3 seeds + RecurrentPPO on the sensors
    assert len(names) == 4 * 2 * 2 * 3 + 2 * 3 == len(full.rows)
    assert "AllDampers_sensors_recurrent_ppo_seed2" in names
    assert "SeatDamper_full_state_recurrent_ppo_seed0" not in names
    for r in full.rows:
        assert r.config.residual is None  # from the reward alone
        assert r.config.make_task().full_state is (r.observation == "full_state")
        assert r.config.env_id.endswith("-v1")
    smoke = load_leaderboard_config(ROOT / "configs" / "leaderboard" / "smoke.yaml")
    assert [r.name for r in smoke.rows] == [
        f"SeatDamper_full_state_{a}_seed{s}" for a in ("ppo", "sac") for s in (0, 1)]
    contrib = load_leaderboard_config(ROOT / "configs" / "leaderboard" / "smoke_contrib.yaml")
    assert [r.name for r in contrib.rows] == [
        f"SeatDamper_{o}_{a}_seed{s}" for o, a in (("full_state", "tqc"),
                                                   ("sensors", "recurrent_ppo")) for s in (0, 1)]


def test_script_lists_rows_and_reports_errors(tmp_path, capsys):
    spec = importlib.util.spec_from_file_location("rl_leaderboard",
                                                  ROOT / "scripts" / "rl_leaderboard.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    smoke = str(ROOT / "configs" / "leaderboard" / "smoke.yaml")
    assert mod.main(["run", "--config", smoke, "--out", str(tmp_path), "--list",
                     "--only", "*_sac_*"]) == 0
    assert capsys.readouterr().out.split("\n")[:2] == [
        "SeatDamper_full_state_sac_seed0: new", "SeatDamper_full_state_sac_seed1: new"]
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(_board(tmp_path, budget_s="soon")))
    assert mod.main(["report", "--config", str(bad)]) == 2
    assert "budget_s: 'soon' is not allowed" in capsys.readouterr().err


# --------------------------------------------------------------------------- benchmark rows


def test_benchmark_rl_rows_are_the_mean_over_a_boards_seeds(tmp_path, monkeypatch, cli, capsys):
    """A 2-row board (PPO, seeds 0 and 1): ``ride-env benchmark --rl-runs`` gives one row
    of kind rl whose per-episode metrics are the mean of the two seeds' own rollouts."""
    import ride_env_agents.benchmark as B
    from ride_env.envs import make_task
    from ride_env_agents import tuning
    from ride_env_agents.evaluation import cell_task, paired_change, rollout
    from ride_env_agents.policies import policy_spec

    cfg = leaderboard_config_from_dict(_board(
        tmp_path, seeds=[0, 1], budget_s=2, algos={"ppo": {"train": {"hyperparams": HP["ppo"]}}}))
    assert [r.name for r in cfg.rows] == ["SeatDamper_full_state_ppo_seed0",
                                          "SeatDamper_full_state_ppo_seed1"]
    for r in cfg.rows:  # what run_leaderboard's subprocesses do, in this process
        train(r.config, cfg.out / r.name, progress=False, budget_s=cfg.budget_s)
    (cfg.out / "SeatDamper_full_state_ppo_seed7").mkdir()  # started, not finished
    # the classical rows cut to two families (the rl rows do not depend on them)
    monkeypatch.setattr(B, "controller_specs", lambda task, tuned: tuning.controller_specs(
        task, tuned, families=("passive_best", "clipped_lqr")))
    out = tmp_path / "bench"
    argv = ["benchmark", "--tasks", "SeatDamper", "--episodes", "3", "--episode-s", "0.5",
            "--out", str(out), "--imitation-policies", "none", "--no-plots", "--no-progress",
            "--jobs", "1"]
    with pytest.warns(UserWarning, match="row SeatDamper_full_state_ppo_seed7 is not finished"):
        assert cli([*argv, "--rl-runs", str(cfg.out)]) == 0
    doc = _json(out / "benchmark.json")
    seat = doc["tasks"][0]
    rl = [r for r in seat["rows"] if r["kind"] == "rl"]
    assert len(rl) == 1
    row = rl[0]
    assert (row["label"], row["algo"], row["observation"], row["seeds"], row["uses_oracle"]) == (
        "rl ppo (full state)", "ppo", "full_state", [0, 1], False)
    # each seed's policy rolled out here, independently of the benchmark
    tgt = seat["target_metric"]
    task = cell_task(make_task("SeatDamper", episode_s=0.5), "full_state", "nominal")
    scen = list(zip(seat["seeds"], seat["scenarios"], strict=True))
    per_seed = [rollout(task, policy_spec(cfg.out / r.name), scen).metrics for r in cfg.rows]
    assert not np.allclose(per_seed[0][tgt], per_seed[1][tgt])  # two different policies
    for k in (tgt, "exceedance", "a_v_m_s2"):
        np.testing.assert_allclose(row["per_episode"][k],
                                   (per_seed[0][k] + per_seed[1][k]) / 2, rtol=1e-12)
    best = next(r for r in seat["rows"] if r["label"] == seat["best_classical"])
    passive = next(r for r in seat["rows"] if r["label"] == "passive")
    assert row["vs_best_classical"] == pytest.approx(
        paired_change(row["per_episode"][tgt], best["per_episode"][tgt]))
    means = [float(np.mean(m[tgt])) for m in per_seed]
    assert [ps["target"] for ps in row["per_seed"]] == pytest.approx(means, rel=1e-12)
    assert row["per_seed"][1]["vs_passive"] == pytest.approx(
        paired_change(per_seed[1][tgt], passive["per_episode"][tgt])["mean"])
    sp = row["seed_spread"]["target"]
    assert (sp["min"], sp["max"], sp["n"]) == (pytest.approx(min(means)),
                                               pytest.approx(max(means)), 2)
    assert sp["std"] == pytest.approx(np.std(means, ddof=1))
    assert seat["verdict"]["change"] != row["vs_best_classical"]  # not the learned verdict
    md = (out / "benchmark.md").read_text()
    assert "| rl ppo (full state) |" in md and "the mean over seeds 0, 1" in md
    assert doc["meta"]["rl_runs"]["SeatDamper"][0]["seeds"] == [0, 1]
    # refused before any work: a folder without rows, a row whose files disagree with its name
    capsys.readouterr()
    assert cli([*argv, "--rl-runs", str(tmp_path / "bench")]) == 2
    assert "holds no finished leaderboard row" in capsys.readouterr().err
    meta = _json(cfg.out / "SeatDamper_full_state_ppo_seed1" / "policy.json")
    meta["env_kwargs"]["full_state"] = False
    (cfg.out / "SeatDamper_full_state_ppo_seed1" / "policy.json").write_text(json.dumps(meta))
    assert cli([*argv, "--rl-runs", str(cfg.out)]) == 2
    err = capsys.readouterr().err
    assert "the row SeatDamper_full_state_ppo_seed1 is refused: its policy.json says algo " \
           "'ppo', full_state False, which its name does not" in err
