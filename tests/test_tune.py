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
    procs = [_worker(["--trials", str(n), "--study", study, "--storage", url, "--out",
                      str(tmp / f"out{i}")], tmp) for i, n in enumerate(trials)]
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
                "--out", str(tmp_path / "o"), "--no-progress"])
    assert code == 0
    assert time.perf_counter() - t0 < 60
    doc = json.loads((tmp_path / "o" / "trials.json").read_text())
    (trial,) = doc["trials"]
    assert trial["state"] == "COMPLETE"
    assert len(trial["intermediate_values"]) >= 2  # the validations during training
    cfg = load_train_config(tmp_path / "o" / "best_train.yaml")
    assert cfg.algo == "ppo" and cfg.hyperparams["n_steps"] == 16
    assert cfg.policy_kwargs["net_arch"] == [16, 16]
    assert cfg.timesteps == load_train_config("SeatDamper", algo="ppo").timesteps
