"""``ride-env tune``: Optuna studies shared by concurrent workers (SQLite and a real
PostgreSQL 15 server), validation roads only, resume, the best trial's export."""

from __future__ import annotations

import json
import os
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

optuna = pytest.importorskip("optuna")
pytest.importorskip("sqlalchemy")

ROOT = Path(__file__).parents[1]
PG_BIN = Path("/usr/lib/postgresql/15/bin")
#: a worker as its own process: ride_env.cli.main with the commands declared in
#: pyproject.toml (as the ``cli`` fixture; an older editable install lacks ``tune``)
WORKER = ("import sys; sys.path.insert(0, {tests!r}); from conftest import declared_commands; "
          "from ride_env.cli import main; sys.exit(main(sys.argv[1:], "
          "plugins=declared_commands()))").format(tests=str(ROOT / "tests"))
QUICK = ["--task", "SeatDamper", "--algo", "classical:skyhook_continuous", "--episodes", "2",
         "--episode-s", "0.5", "--no-progress"]


def _worker(args: list[str], cwd: Path) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])])}
    return subprocess.Popen([sys.executable, "-c", WORKER, "tune", *QUICK, *args], cwd=cwd,
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)


def _two_workers(url: str, study: str, tmp: Path, trials: tuple[int, int] = (3, 2)) -> None:
    procs = [_worker(["--trials", str(n), "--study", study, "--storage", url, "--reeval",
                      "0", "--out", str(tmp / f"out{i}")], tmp) for i, n in enumerate(trials)]
    for p in procs:
        _, err = p.communicate(timeout=240)
        assert p.returncode == 0, err[-3000:]
    from ride_env_agents.tune import storage

    st = optuna.load_study(study_name=study, storage=storage(url))
    done = st.get_trials()
    assert len(done) == sum(trials)
    assert all(t.state == optuna.trial.TrialState.COMPLETE for t in done)
    assert sorted(t.number for t in done) == list(range(sum(trials)))


def test_two_workers_share_a_sqlite_study(tmp_path):
    url = f"sqlite:///{tmp_path / 'study.db'}"
    _two_workers(url, "shared", tmp_path)


def test_objective_sees_validation_roads_only_and_resume(tmp_path, monkeypatch, cli):
    import ride_env_agents.tune as tune
    from ride_env.envs.scenarios import EVAL_SEED_BASE, VALIDATION_SEED_BASE
    from ride_env_agents.tuning import load_tuned

    seen: list[int] = []
    real = tune.rollout

    def spy(task, spec, scenarios, *a, **k):
        seen.extend(int(s) for s, _ in scenarios)
        return real(task, spec, scenarios, *a, **k)

    monkeypatch.setattr(tune, "rollout", spy)
    url = f"sqlite:///{tmp_path / 'r.db'}"
    args = ["tune", *QUICK, "--study", "r", "--storage", url, "--out", str(tmp_path / "o")]
    assert cli([*args, "--trials", "2"]) == 0
    assert seen and all(VALIDATION_SEED_BASE <= s < EVAL_SEED_BASE for s in seen)
    assert cli([*args, "--trials", "1"]) == 0  # a re-run resumes the study
    doc = json.loads((tmp_path / "o" / "trials.json").read_text())
    assert [t["number"] for t in doc["trials"]] == [0, 1, 2]
    for t in doc["trials"]:
        assert t["state"] == "COMPLETE"
        assert all(VALIDATION_SEED_BASE <= s < EVAL_SEED_BASE
                   for s in t["user_attrs"]["validation_seeds"])
        assert t["user_attrs"]["constraint"] == pytest.approx(
            t["user_attrs"]["exceedance"] - 0.004)
    tuned = load_tuned(tmp_path / "o" / "best.yaml")  # the tuned.yaml format
    entry = tuned["SeatDamper"]["controllers"]["skyhook_continuous"]
    assert len(entry["params"]["c_sky_N_s_per_m"]) == 1
    best = min(doc["trials"], key=lambda t: t["value"])
    assert doc["best_trial"] == best["number"]
    assert (tmp_path / "o" / "optimization_history.png").stat().st_size > 0
    from ride_env_agents.tuning import make_spec

    make_spec("skyhook_continuous", entry["params"])  # a usable controller

    # re-evaluated on 30 validation roads the study never saw (not the held-out ones)
    re = json.loads((tmp_path / "o" / "reeval.json").read_text())
    tuned_seeds = set(best["user_attrs"]["validation_seeds"])
    assert re["trial"] == best["number"] and len(re["seeds"]) == 30
    assert all(VALIDATION_SEED_BASE <= s < EVAL_SEED_BASE and s not in tuned_seeds
               for s in re["seeds"])
    from scipy import stats

    from ride_env.envs import make_task
    from ride_env_agents.evaluation import rollout

    task = make_task("SeatDamper", episode_s=0.5)
    scen = [(s, o) for s, o in zip(re["seeds"], _options(task, 30), strict=True)]
    again = real(task, make_spec("skyhook_continuous", entry["params"]), scen)
    assert np.allclose(again.metrics["a_wz_m_s2"], re["target"], rtol=1e-12)
    x = np.asarray(re["target"])
    assert re["target_summary"]["mean"] == pytest.approx(x.mean())
    assert re["target_summary"]["ci"] == pytest.approx(
        stats.t.ppf(0.975, 29) * x.std(ddof=1) / np.sqrt(30))
    passive = rollout(task, make_spec("passive"), scen).metrics["a_wz_m_s2"]
    assert re["change_vs_passive"]["mean"] == pytest.approx(np.mean(x / passive - 1))

    # history.json: the numbers of the plots
    hist = json.loads((tmp_path / "o" / "history.json").read_text())
    feasible = [t["value"] for t in doc["trials"] if t["user_attrs"]["constraint"] <= 0]
    running = [min(feasible[: i + 1]) for i in range(len(feasible))]
    assert [h["best_feasible_so_far"] for h in hist["trials"] if h["feasible"]] == running
    assert set(hist["param_importances"]) == set(best["params"])
    assert (tmp_path / "o" / "param_importances.png").stat().st_size > 0


def _options(task, n):
    """The road × load × speed cycle of the scenario lists, written out independently."""
    speeds = np.linspace(*task.speed_range_m_s, 5)
    nr, nl = len(task.roads), len(task.loads)
    return [{"road": task.roads[i % nr], "trailer_load": task.loads[(i // nr) % nl],
             "speed_m_s": float(speeds[(i // (nr * nl)) % 5])} for i in range(n)]


def test_bad_input_is_named(tmp_path, cli, capsys):
    base = ["tune", "--task", "SeatDamper", "--study", "x", "--out", str(tmp_path / "o"),
            "--storage", f"sqlite:///{tmp_path / 'x.db'}"]
    assert cli([*base, "--algo", "classical:nope", "--trials", "1"]) == 2
    assert "classical:FAMILY" in capsys.readouterr().err
    assert cli([*base, "--algo", "classical:hybrid", "--trials", "0"]) == 2
    assert "--trials must be >= 1" in capsys.readouterr().err
    bad = ["tune", "--task", "SeatDamper", "--study", "x", "--algo", "classical:hybrid",
           "--trials", "1", "--storage", "not a url"]
    assert cli(bad) == 2
    assert "--storage" in capsys.readouterr().err
    assert cli([*base, "--algo", "classical:hybrid", "--trials", "1", "--heartbeat-s", "0"]
               ) == 2
    assert "--heartbeat-s must be >= 1" in capsys.readouterr().err
    assert cli([*base, "--algo", "classical:hybrid", "--trials", "1", "--reeval", "-1"]) == 2
    assert "--reeval must be >= 0" in capsys.readouterr().err


def test_search_space_files_are_checked(tmp_path):
    from ride_env_agents.train import HYPERPARAMS
    from ride_env_agents.tune import load_space

    for algo in ("ppo", "sac", "td3"):  # the shipped spaces load, names of the algorithm
        space = load_space(algo)
        assert set(space["params"]) <= {*HYPERPARAMS[algo], "net_arch_width"}
    bad = tmp_path / "s.yaml"
    bad.write_text("params:\n  n_steps: {type: categorical, choices: [16]}\n")
    with pytest.raises(ValueError, match=r"params.n_steps: not a sac hyperparameter; "
                                         r"allowed: .*learning_starts"):
        load_space("sac", bad)
    bad.write_text("params: {}\nminibatches: 4\n")
    with pytest.raises(ValueError, match="unknown key 'minibatches' for td3"):
        load_space("td3", bad)
    bad.write_text("params:\n  gamma: {type: float, low: 0.9}\n")
    with pytest.raises(ValueError, match=r"params\.gamma: float needs low, high"):
        load_space("ppo", bad)
    bad.write_text("pruner: {type: hyperband}\n")
    with pytest.raises(ValueError, match=r"pruner\.type 'hyperband'"):
        load_space("ppo", bad)


# --------------------------------------------------------------------------- PostgreSQL


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def postgres():
    """A throwaway PostgreSQL 15 cluster (initdb in a temporary directory, a free port,
    its unix socket there), run as the ``postgres`` system user when the tests run as
    root (the server refuses root); stopped at the end. Yields a SQLAlchemy URL."""
    if not (PG_BIN / "initdb").exists():
        pytest.skip(f"PostgreSQL 15 binaries not found in {PG_BIN}")
    as_user: list[str] = []
    if os.geteuid() == 0:
        import pwd

        try:
            pwd.getpwnam("postgres")
        except KeyError:
            pytest.skip("running as root and there is no 'postgres' user to run the server")
        if shutil.which("runuser") is None:
            pytest.skip("running as root and runuser is missing")
        as_user = ["runuser", "-u", "postgres", "--"]
    import tempfile

    # directly under the system temp dir: pytest's root-owned 0700 tmp_path would not let
    # the postgres user in
    base = Path(tempfile.mkdtemp(prefix="ride_env_pg_"))
    data, sock = base / "data", base / "sock"
    sock.mkdir()
    if as_user:
        shutil.chown(base, "postgres")
        shutil.chown(sock, "postgres")
    port = _free_port()
    r = subprocess.run([*as_user, str(PG_BIN / "initdb"), "-D", str(data), "-U", "tuner",
                        "--auth=trust", "-E", "UTF8"], capture_output=True, text=True)
    if r.returncode:
        shutil.rmtree(base, ignore_errors=True)
        pytest.fail(f"initdb failed: {r.stderr[-2000:]}")
    log = base / "server.log"
    subprocess.run([*as_user, str(PG_BIN / "pg_ctl"), "-D", str(data), "-l", str(log), "-w",
                    "-t", "60", "-o", f"-p {port} -k {sock} -c listen_addresses=127.0.0.1",
                    "start"], check=True, capture_output=True)
    try:
        subprocess.run([*as_user, str(PG_BIN / "createdb"), "-h", str(sock), "-p", str(port),
                        "-U", "tuner", "optuna"], check=True, capture_output=True)
        yield f"postgresql://tuner@127.0.0.1:{port}/optuna"
    finally:
        subprocess.run([*as_user, str(PG_BIN / "pg_ctl"), "-D", str(data), "-m", "fast",
                        "-w", "stop"], capture_output=True)
        shutil.rmtree(base, ignore_errors=True)


def test_two_workers_share_a_postgresql_study(postgres, tmp_path):
    _two_workers(postgres, "shared_pg", tmp_path)


# --------------------------------------------------------------------------- PPO


def test_ppo_trial_reports_validations(tmp_path, cli):
    pytest.importorskip("stable_baselines3")
    pytest.importorskip("torch")
    from ride_env_agents.train import load_train_config

    space = tmp_path / "space.yaml"
    space.write_text(
        "params:\n  learning_rate: {type: float, low: 1.0e-4, high: 1.0e-3, log: true}\n"
        "  n_steps: {type: categorical, choices: [16]}\n"
        "  gamma: {type: float, low: 0.8, high: 0.99}\n"
        "  ent_coef: {type: float, low: 1.0e-8, high: 1.0e-3, log: true}\n"
        "  net_arch_width: {type: categorical, choices: [16]}\n"
        "minibatches: 4\nvalidations: 2\npruner: {n_startup_trials: 1}\n")
    t0 = time.perf_counter()
    code = cli(["tune", "--task", "SeatDamper", "--algo", "ppo", "--trials", "1", "--study",
                "p", "--storage", f"sqlite:///{tmp_path / 'p.db'}", "--timesteps", "512",
                "--episodes", "2", "--episode-s", "0.5", "--search-space", str(space),
                "--out", str(tmp_path / "o"), "--no-progress", "--reeval", "1"])
    assert code == 0
    assert time.perf_counter() - t0 < 90
    doc = json.loads((tmp_path / "o" / "trials.json").read_text())
    (trial,) = doc["trials"]
    assert trial["state"] == "COMPLETE"
    assert len(trial["intermediate_values"]) >= 2  # the validations during training
    cfg = load_train_config(tmp_path / "o" / "best_train.yaml")
    assert cfg.algo == "ppo" and cfg.hyperparams["n_steps"] == 16
    assert cfg.policy_kwargs["net_arch"] == [16, 16]
    assert cfg.timesteps == load_train_config("SeatDamper", algo="ppo").timesteps
    # the best trial trained again with another seed: its best validation model's target
    re = json.loads((tmp_path / "o" / "reeval.json").read_text())
    assert re["trial"] == 0 and re["seeds"] != [0] and len(re["seeds"]) == 1
    (run,) = re["run_dirs"]
    assert Path(run).parent.parent == tmp_path / "o" / "reeval"
    meta = json.loads((Path(run) / "meta.json").read_text())
    assert re["target"] == [meta["validation"]["best"]["target"]]
    assert re["target_summary"]["mean"] == re["target"][0]


def _tiny_space(tmp_path, algo: str, pruner: str = "{n_startup_trials: 1}") -> Path:
    params = {"ppo": "  n_steps: {type: categorical, choices: [16]}\n",
              "sac": "  learning_starts: {type: categorical, choices: [64]}\n"
                     "  buffer_size: {type: categorical, choices: [4096]}\n"
                     "  batch_size: {type: categorical, choices: [32]}\n",
              "td3": "  learning_starts: {type: categorical, choices: [64]}\n"
                     "  buffer_size: {type: categorical, choices: [4096]}\n"
                     "  batch_size: {type: categorical, choices: [32]}\n"
                     "  action_noise_std: {type: float, low: 0.05, high: 0.2}\n"}[algo]
    space = tmp_path / f"{algo}.yaml"
    space.write_text("params:\n  learning_rate: {type: float, low: 1.0e-4, high: 1.0e-3, "
                     "log: true}\n" + params + "  net_arch_width: {type: categorical, "
                     "choices: [16]}\n" + ("minibatches: 4\n" if algo == "ppo" else "")
                     + f"validations: 2\npruner: {pruner}\n")
    return space


def _tiny_learned(cli, tmp_path, algo: str, space: Path, timesteps: int = 512) -> dict:
    code = cli(["tune", "--task", "SeatDamper", "--algo", algo, "--trials", "1", "--study",
                algo, "--storage", f"sqlite:///{tmp_path / 'l.db'}", "--timesteps",
                str(timesteps), "--episodes", "2", "--episode-s", "0.5", "--search-space",
                str(space), "--out", str(tmp_path / "o"), "--no-progress", "--reeval", "0"])
    assert code == 0
    return json.loads((tmp_path / "o" / "trials.json").read_text())


@pytest.mark.parametrize("algo", ["sac", "td3"])
def test_off_policy_trial_runs(tmp_path, cli, algo):
    """``--algo sac/td3``: a tiny trial completes with both validations reported, and the
    exported config is a valid training config of that algorithm with the sampled values."""
    pytest.importorskip("stable_baselines3")
    pytest.importorskip("torch")
    from ride_env_agents.train import load_train_config

    doc = _tiny_learned(cli, tmp_path, algo, _tiny_space(tmp_path, algo), timesteps=256)
    (trial,) = doc["trials"]
    assert trial["state"] == "COMPLETE", trial
    assert len(trial["intermediate_values"]) == 2
    cfg = load_train_config(tmp_path / "o" / "best_train.yaml")
    assert cfg.algo == algo
    assert cfg.hyperparams["learning_rate"] == pytest.approx(trial["params"]["learning_rate"])
    assert cfg.hyperparams["batch_size"] == 32 and cfg.policy_kwargs["net_arch"] == [16, 16]
    if algo == "td3":
        assert cfg.hyperparams["action_noise_std"] == pytest.approx(
            trial["params"]["action_noise_std"])


def test_ppo_trial_pruned_on_a_bad_validation(tmp_path, cli):
    """A PPO trial whose first validation is above the pruner's threshold (any target, with
    upper 0) is PRUNED there: one intermediate value, training stopped (no finished run)."""
    pytest.importorskip("stable_baselines3")
    pytest.importorskip("torch")
    space = _tiny_space(tmp_path, "ppo", pruner="{type: threshold, upper: 0.0}")
    doc = _tiny_learned(cli, tmp_path, "ppo", space)
    (trial,) = doc["trials"]
    assert trial["state"] == "PRUNED"
    assert len(trial["intermediate_values"]) == 1
    assert trial["user_attrs"]["pruned_at_steps"] < 512
    run = tmp_path / "o" / "trials" / "trial_00000" / "seed0"
    assert run.is_dir() and not (run / "meta.json").exists()
    assert doc["best_trial"] is None and not (tmp_path / "o" / "best_train.yaml").exists()


# --------------------------------------------------------------------------- killed worker

#: a worker whose third trial never ends (its controller rollout sleeps): killed there
HANGING = ("import sys, time; sys.path.insert(0, {tests!r}); from conftest import "
           "declared_commands; import ride_env_agents.tune as t; real = t.rollout; n = [0]\n"
           "def rollout(task, spec, *a, **k):\n"
           "    if spec.kind != 'passive':\n"
           "        n[0] += 1\n"
           "        if n[0] == 3:\n"
           "            open({flag!r}, 'w').close(); time.sleep(600)\n"
           "    return real(task, spec, *a, **k)\n"
           "t.rollout = rollout\n"
           "from ride_env.cli import main; sys.exit(main(sys.argv[1:], "
           "plugins=declared_commands()))")


def test_killed_worker_leaves_a_failed_trial_and_the_study_goes_on(tmp_path):
    """SIGKILL a worker inside its third trial: that trial stays RUNNING without a
    heartbeat; the next worker's first trial marks it FAIL (after 3 heartbeats), re-runs its
    parameters (one retry) and the study reaches 2 + 1 + 3 trials, the FAIL included."""
    import signal

    from ride_env_agents.tune import GRACE_FACTOR, storage

    url = f"sqlite:///{tmp_path / 'k.db'}"
    flag = tmp_path / "in_trial_2"
    beat = 1  # s
    common = ["--study", "k", "--storage", url, "--heartbeat-s", str(beat), "--reeval", "0"]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])])}
    code = HANGING.format(tests=str(ROOT / "tests"), flag=str(flag))
    p = subprocess.Popen([sys.executable, "-c", code, "tune", *QUICK, *common, "--trials",
                          "5", "--out", str(tmp_path / "o1")], cwd=tmp_path, env=env,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    t0 = time.monotonic()
    while not flag.exists():
        assert p.poll() is None, p.communicate()[1][-3000:]
        assert time.monotonic() - t0 < 120, "the worker never reached its third trial"
        time.sleep(0.05)
    p.send_signal(signal.SIGKILL)
    p.communicate(timeout=30)
    assert p.returncode == -signal.SIGKILL
    st = optuna.load_study(study_name="k", storage=storage(url))
    states = [t.state.name for t in st.get_trials()]
    assert states == ["COMPLETE", "COMPLETE", "RUNNING"]  # killed mid-trial
    killed = st.trials[2]
    time.sleep(GRACE_FACTOR * beat + 0.5)  # its heartbeat is stale from now on

    w = _worker([*common, "--trials", "3", "--out", str(tmp_path / "o2")], tmp_path)
    _, err = w.communicate(timeout=240)
    assert w.returncode == 0, err[-3000:]
    st = optuna.load_study(study_name="k", storage=storage(url))
    trials = st.get_trials()
    assert [t.state.name for t in trials] == ["COMPLETE", "COMPLETE", "FAIL", "COMPLETE",
                                              "COMPLETE", "COMPLETE"]
    retry = trials[3]  # the killed trial's parameters, enqueued when it was failed
    assert retry.system_attrs["failed_trial"] == 2
    assert retry.params == killed.params
    doc = json.loads((tmp_path / "o2" / "trials.json").read_text())
    assert [t["state"] for t in doc["trials"]][2] == "FAIL"
    assert doc["trials"][3]["retry_of"] == 2


# --------------------------------------------------------------------------- pruning


def test_validation_reporter_prunes_a_bad_trial():
    """The reporter on a real Optuna study with a MedianPruner: a trial whose first
    validation is worse than the median of the completed trials' ends PRUNED; a good one
    and a bad one at its final validation (nothing left to save) complete."""
    from ride_env_agents.tune import ValidationReporter, make_pruner

    study = optuna.create_study(direction="minimize",
                                pruner=make_pruner({"n_startup_trials": 2}))

    def objective(values, final_steps=1000):
        def run(trial):
            rep = ValidationReporter(trial)
            for i, v in enumerate(values):
                rep({"steps": (i + 1) * final_steps // len(values), "target": v,
                     "exceedance": 0.001}, final_steps)
            return values[-1]
        return run

    study.optimize(objective([1.0, 0.9]), n_trials=1)
    study.optimize(objective([1.2, 1.1]), n_trials=1)
    study.optimize(objective([5.0, 0.1]), n_trials=1)  # bad at the first validation
    study.optimize(objective([0.5, 0.4]), n_trials=1)  # good: goes on
    study.optimize(objective([9.0]), n_trials=1)       # bad, but its last validation
    states = [t.state.name for t in study.trials]
    assert states == ["COMPLETE", "COMPLETE", "PRUNED", "COMPLETE", "COMPLETE"]
    pruned = study.trials[2]
    assert pruned.intermediate_values == {0: 5.0}  # stopped before the second validation
    assert pruned.user_attrs["pruned_at_steps"] == 500
    assert pruned.user_attrs["constraint"] == pytest.approx(0.001 - 0.004)


def test_make_pruner_names_bad_input():
    from ride_env_agents.tune import make_pruner

    assert isinstance(make_pruner(None), optuna.pruners.MedianPruner)
    assert isinstance(make_pruner({"type": "threshold", "upper": 1.0}),
                      optuna.pruners.ThresholdPruner)
    with pytest.raises(ValueError, match="allowed: median, percentile, threshold, nop"):
        make_pruner({"type": "hyperband"})
    with pytest.raises(ValueError, match="median pruner"):
        make_pruner({"n_startup": 3})


def test_documented_example_matches_its_outputs():
    """docs/BENCHMARKS.md's example quotes docs/tune/ (the study's own files): the best
    entry is a usable tuned.yaml entry, and the quoted figures are the files' numbers."""
    from ride_env_agents.tuning import load_tuned, make_spec

    docs = ROOT / "docs" / "tune"
    entry = load_tuned(docs / "best.yaml")["SeatDamper"]["controllers"]["clipped_iso_lqr"]
    make_spec("clipped_iso_lqr", entry["params"])
    re = json.loads((docs / "reeval.json").read_text())
    x = np.asarray(re["target"])
    p = np.asarray(re["passive_target"])
    assert re["target_summary"]["mean"] == pytest.approx(x.mean())
    assert re["change_vs_passive"]["mean"] == pytest.approx(np.mean(x / p - 1))
    trials = json.loads((docs / "trials.json").read_text())["trials"]
    assert len(trials) == 60 and re["trial"] == entry["optuna_trial"]
    assert sum(t["user_attrs"]["constraint"] <= 0 for t in trials) == 39
    text = (ROOT / "docs" / "BENCHMARKS.md").read_text(encoding="utf-8")
    row = (f"| Optuna TPE, 60 trials (best #{re['trial']}; 39 of 60 feasible) | "
           f"{entry['ratio_to_passive']:.4f} | {100 * entry['exceedance']:.3f} % | "
           f"{x.mean():.4f} ± {re['target_summary']['ci']:.3f} | "
           f"−{-100 * re['change_vs_passive']['mean']:.1f} ± "
           f"{100 * re['change_vs_passive']['ci']:.1f} % | {100 * re['exceedance']:.3f} % |")
    assert row in text


def test_a_sqlite_study_file_is_in_write_ahead_log_mode(tmp_path):
    """Readers of a WAL file never wait for a writer: two workers on one SQLite study keep
    their cores busy (docs/BENCHMARKS.md, 1.9x against 1.7x with the rollback journal)."""
    import sqlite3

    from ride_env_agents.tune import storage

    db = tmp_path / "sub" / "s.db"
    storage(f"sqlite:///{db.as_posix()}")
    con = sqlite3.connect(db)
    try:
        assert con.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    finally:
        con.close()


def _open_storage(url: str, barrier, out) -> None:
    from ride_env_agents.tune import storage

    barrier.wait()
    try:
        storage(url)
        out.put("ok")
    except Exception as exc:  # reported by the test
        out.put(repr(exc))


def test_workers_creating_the_postgresql_schema_at_once(postgres):
    """Eight worker processes open the storage of a fresh PostgreSQL database at the same
    instant (the race CI met: two workers both issue CREATE TYPE for Optuna's enums and
    the second gets DuplicateObject); every one gets a working storage. The race is not
    certain on every run; the retry itself is tested deterministically below."""
    import multiprocessing as mp

    import sqlalchemy

    from ride_env_agents.tune import storage

    admin = sqlalchemy.create_engine(postgres.replace("postgresql://",
                                                      "postgresql+psycopg2://"),
                                     isolation_level="AUTOCOMMIT")
    with admin.connect() as c:
        c.execute(sqlalchemy.text("CREATE DATABASE fresh_schema"))
    admin.dispose()
    url = postgres.rsplit("/", 1)[0] + "/fresh_schema"
    ctx = mp.get_context("fork")
    barrier, out = ctx.Barrier(8), ctx.Queue()
    procs = [ctx.Process(target=_open_storage, args=(url, barrier, out)) for _ in range(8)]
    for p in procs:
        p.start()
    res = [out.get(timeout=120) for _ in procs]
    for p in procs:
        p.join(timeout=60)
    assert res == ["ok"] * 8, res
    st = storage(url)
    study = optuna.create_study(storage=st, study_name="s")
    assert optuna.load_study(study_name="s", storage=st).study_name == study.study_name


def test_schema_race_is_retried_and_other_programming_errors_are_not(monkeypatch):
    """The retry of :func:`storage` on PostgreSQL's DuplicateObject ("already exists"),
    and no retry for any other ProgrammingError."""
    import sqlalchemy.exc

    import ride_env_agents.tune as tune

    calls = []

    def flaky(*a, **k):
        calls.append(1)
        if len(calls) == 1:
            raise sqlalchemy.exc.ProgrammingError(
                "CREATE TYPE studydirection", {},
                Exception('type "studydirection" already exists'))
        return "storage"

    monkeypatch.setattr(optuna.storages, "RDBStorage", flaky)
    monkeypatch.setattr(tune.time, "sleep", lambda s: None)
    assert tune.storage("sqlite:///:memory:") == "storage" and len(calls) == 2

    def broken(*a, **k):
        calls.append(1)
        raise sqlalchemy.exc.ProgrammingError("SELECT", {}, Exception("syntax error"))

    calls.clear()
    monkeypatch.setattr(optuna.storages, "RDBStorage", broken)
    with pytest.raises(sqlalchemy.exc.ProgrammingError, match="syntax"):
        tune.storage("sqlite:///:memory:")
    assert len(calls) == 1
