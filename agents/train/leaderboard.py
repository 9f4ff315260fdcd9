"""The RL leaderboard (issue 23): algorithm × observation × task × seed rows, each one
``ride-env train`` run under the same wall-clock budget, and their report.

A leaderboard config (``configs/leaderboard/<name>.yaml``) names the rows; the hyper-
parameters of a row are its task's training config (``configs/train/<Task>.yaml``,
section ``algos.<algo>``) with the leaderboard's changes::

    out: results/leaderboard/full        # rows go to <out>/<task>_<obs>_<algo>_seed<k>/
    budget_s: 1800                       # wall clock per row (ride-env train --budget-s)
    timesteps: 1000000000                # a cap only: the budget ends every row first
    seeds: [0, 1, 2]
    tasks: [SeatDamper, AllDampers]
    observations: [full_state, sensors]  # full_state: the model state; sensors: the sensors
    observation_version: 1               # the -v1 ids (Markov observations)
    train: {residual: null}              # changes to every row's training config
    algos:                               # algo -> null or {observations, train}
      ppo: {train: {eval: {freq_steps: 200000}}}
      recurrent_ppo: {observations: [sensors]}

``train`` (top level and per algorithm, merged in that order, mappings key by key) takes
the keys of a training config's ``algos.<algo>`` section except ``seed`` and
``timesteps``, which the leaderboard sets. Loading is strict: an unknown key or a bad
value raises :class:`~ride_env.config.ConfigError` naming the file and the key path.

:func:`run_leaderboard` trains the rows that are not finished (a row is finished when its
``meta.json`` exists and its budget is at least the config's, or it ran to ``timesteps``),
resumes interrupted ones from their latest checkpoint, restarts rows that died before
their first checkpoint, and skips rows another process is training (their lock,
:func:`ride_env_agents.train.run.run_lock`). :func:`report_leaderboard` reads the rows'
``evaluations.json`` and writes ``leaderboard.json``, ``leaderboard.md`` and the
learning-curve PNGs into ``<out>``.

The final **held-out** rows are the benchmark's: ``ride-env benchmark --rl-runs <out>``
(:func:`ride_env_agents.benchmark.rl_runs`) evaluates every finished row's kept policy
(its pickle-free files: every algorithm has them, TQC and RecurrentPPO included) on the
held-out roads and adds one row of kind ``rl`` per task × observation × algorithm: the
mean over the seeds with their spread, ``uses_oracle: false``.
"""

from __future__ import annotations

import fnmatch
import json
import math
import os
import shutil
import subprocess
import sys
import time
from collections.abc import Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ride_env._io import atomic_write_json, atomic_write_text, short_repr
from ride_env.config import ConfigError, read_yaml_file
from ride_env.envs.tasks import OBSERVATION_VERSIONS, TASKS
from ride_env_agents.train.checks import (
    ALL_ALGOS,
    _bad,
    _check_keys,
    _choice,
    _float,
    _hint,
    _int,
)
from ride_env_agents.train.config import (
    _MAPPING_FIELDS,
    _SECTION_KEYS,
    TrainConfig,
    default_config_path,
    load_train_config,
)

__all__ = ["OBSERVATIONS", "LeaderboardConfig", "Row", "load_leaderboard_config",
           "report_leaderboard", "row_status", "run_leaderboard"]

#: The observations of a row: ``full_state`` (the model state, what the classical laws
#: read) and ``sensors`` (the task's sensor set, ``full_state: false``).
OBSERVATIONS = ("full_state", "sensors")
_TOP = ("out", "budget_s", "timesteps", "seeds", "tasks", "observations",
        "observation_version", "train", "algos")
_REQUIRED = ("out", "budget_s", "seeds", "tasks", "observations", "algos")
_ALGO_KEYS = ("observations", "train")
#: Keys of ``train`` the leaderboard sets itself.
_ROW_SET = ("seed", "timesteps")
_TRAIN_KEYS = tuple(k for k in _SECTION_KEYS if k not in _ROW_SET)
#: Row files that mean "a run was started here".
_RUN_FILES = ("checkpoints", "best", "model.zip", "evaluations.json", "meta.json",
              "train_config.yaml", "tensorboard", "best.new", "best.old")


@dataclass(frozen=True)
class Row:
    """One leaderboard row: a ``ride-env train`` run."""

    task: str
    observation: str
    algo: str
    seed: int
    config: TrainConfig = field(compare=False, repr=False)

    @property
    def name(self) -> str:
        """``<task>_<observation>_<algo>_seed<k>``: the row's folder under ``out``."""
        return f"{self.task}_{self.observation}_{self.algo}_seed{self.seed}"


@dataclass(frozen=True)
class LeaderboardConfig:
    """A validated leaderboard config (see the module docstring)."""

    out: Path
    budget_s: float
    timesteps: int
    seeds: tuple[int, ...]
    tasks: tuple[str, ...]
    observations: tuple[str, ...]
    observation_version: int
    algos: tuple[str, ...]
    rows: tuple[Row, ...]
    source: str = ""

    def select(self, patterns: Sequence[str] | None) -> list[Row]:
        """The rows whose name matches any of the shell ``patterns`` (all if none)."""
        if not patterns:
            return list(self.rows)
        return [r for r in self.rows if any(fnmatch.fnmatchcase(r.name, p) for p in patterns)]


def _list_of(v: Any, path: str, check: Any, *, unique: bool = True) -> tuple[Any, ...]:
    if not isinstance(v, list | tuple) or not v:
        raise _bad(path, v, "must be a non-empty list")
    out = tuple(check(x, f"{path}[{i}]") for i, x in enumerate(v))
    if unique and len(set(out)) != len(out):
        raise _bad(path, v, "must not repeat an entry")
    return out


def _merge_train(base: dict[str, Any], changes: Mapping[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for k, v in changes.items():
        if k in _MAPPING_FIELDS and isinstance(v, Mapping) and isinstance(out.get(k), Mapping):
            out[k] = {**out[k], **v}
        else:
            out[k] = v
    return out


def _check_train(v: Any, path: str) -> dict[str, Any]:
    if v is None:
        return {}
    if not isinstance(v, Mapping):
        raise _bad(path, v, "must be a mapping of training-config keys ("
                   + ", ".join(_TRAIN_KEYS) + ")")
    for key in v:
        if key in _ROW_SET:
            raise ConfigError(f"{path}.{key}: set by the leaderboard (seeds, timesteps), not "
                              "here")
    _check_keys(v, _TRAIN_KEYS, path)
    return dict(v)


def leaderboard_config_from_dict(raw: Any, source: str = "") -> LeaderboardConfig:
    """A :class:`LeaderboardConfig` from a mapping (a parsed YAML file)."""
    if not isinstance(raw, Mapping):
        raise ConfigError(f"<root>: expected a mapping, got {short_repr(raw)}")
    _check_keys(raw, _TOP, "")
    for key in _REQUIRED:
        if key not in raw:
            raise ConfigError(f"{key}: missing")
    if not isinstance(raw["out"], str) or not raw["out"].strip():
        raise _bad("out", raw["out"], "must be a folder path")
    budget = _float(0.0, lo_open=True)(raw["budget_s"], "budget_s")
    timesteps = _int(1)(raw.get("timesteps", 1_000_000_000), "timesteps")
    seeds = _list_of(raw["seeds"], "seeds", _int(0))
    tasks = _list_of(raw["tasks"], "tasks", _choice(*TASKS))
    observations = _list_of(raw["observations"], "observations", _choice(*OBSERVATIONS))
    version = _int(min(OBSERVATION_VERSIONS), max(OBSERVATION_VERSIONS))(
        raw.get("observation_version", 1), "observation_version")
    train_all = _check_train(raw.get("train"), "train")
    algos_raw = raw["algos"]
    if isinstance(algos_raw, list | tuple):
        algos_raw = {a: None for a in algos_raw}
    if not isinstance(algos_raw, Mapping) or not algos_raw:
        raise _bad("algos", raw["algos"], "must be a list of algorithms or a mapping "
                   "algo -> {observations, train}")
    per_algo: dict[str, tuple[tuple[str, ...], dict[str, Any]]] = {}
    for algo, spec in algos_raw.items():
        if algo not in ALL_ALGOS:
            raise ConfigError(f"algos.{algo}: unknown algorithm; allowed: "
                              f"{', '.join(ALL_ALGOS)}." + _hint(str(algo), ALL_ALGOS))
        spec = {} if spec is None else spec
        if not isinstance(spec, Mapping):
            raise _bad(f"algos.{algo}", spec, "must be null or a mapping {observations, train}")
        _check_keys(spec, _ALGO_KEYS, f"algos.{algo}")
        obs = observations
        if "observations" in spec:
            obs = _list_of(spec["observations"], f"algos.{algo}.observations",
                           _choice(*observations))
        per_algo[algo] = (obs, _check_train(spec.get("train"), f"algos.{algo}.train"))

    rows = []
    for task in tasks:
        for algo, (obs_list, train_algo) in per_algo.items():
            try:
                base = load_train_config(default_config_path(task), algo=algo).to_dict()
            except ConfigError as exc:
                raise ConfigError(f"tasks: {task} with algos.{algo}: {exc}") from None
            resolved = _merge_train(_merge_train(base, train_all), train_algo)
            for obs in obs_list:
                env_kwargs = {**resolved.get("env_kwargs", {}),
                              "full_state": obs == "full_state",
                              "observation_version": version}
                for seed in seeds:
                    d = {**resolved, "env_kwargs": env_kwargs, "seed": seed,
                         "timesteps": timesteps}
                    where = f"row {task}_{obs}_{algo}_seed{seed} (train, algos.{algo}.train)"
                    try:
                        cfg = TrainConfig.from_dict(d, source=f"{source} {where}".strip())
                    except ConfigError as exc:
                        raise ConfigError(f"{where}: {exc}") from None
                    rows.append(Row(task, obs, algo, seed, cfg))
    return LeaderboardConfig(
        out=Path(raw["out"]), budget_s=budget, timesteps=timesteps, seeds=seeds,
        tasks=tasks, observations=observations, observation_version=version,
        algos=tuple(per_algo), rows=tuple(rows), source=source)


def load_leaderboard_config(path: str | Path) -> LeaderboardConfig:
    """Load ``path`` strictly (errors name the file and the key path)."""
    p = Path(path)
    raw = read_yaml_file(p, "--config")
    try:
        return leaderboard_config_from_dict(raw, source=str(p))
    except ConfigError as exc:
        raise ConfigError(f"{p}: {exc}") from None


# --------------------------------------------------------------------------- running


def _locked(d: Path) -> bool:
    """Whether another process holds the row's training lock."""
    from ride_env_agents.train.run import LOCK_FILE

    path = d / LOCK_FILE
    if not path.is_file():
        return False
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX
        return False
    fd = os.open(path, os.O_RDWR)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            return True
        fcntl.flock(fd, fcntl.LOCK_UN)
        return False
    finally:
        os.close(fd)


def row_status(d: Path, budget_s: float) -> str:
    """``done``, ``extend`` (finished under a smaller budget), ``running`` (locked by
    another process), ``resume`` (a complete checkpoint, no ``meta.json``), ``restart``
    (files of a run that died before its first checkpoint) or ``new``."""
    from ride_env_agents.train.run import _ckpt_dirs

    if not d.is_dir():
        return "new"
    if _locked(d):
        return "running"
    meta = d / "meta.json"
    if meta.is_file():
        m = json.loads(meta.read_text(encoding="utf-8"))
        if m.get("stopped_by") == "budget" and (m.get("budget_s") or math.inf) < budget_s:
            return "extend"
        return "done"
    if _ckpt_dirs(d):
        return "resume"
    if any((d / n).exists() for n in _RUN_FILES):
        return "restart"
    return "new"


def _clear_run(d: Path) -> None:
    """Remove the files of a run that never reached a checkpoint (nothing to resume)."""
    for n in _RUN_FILES:
        p = d / n
        if p.is_dir():
            shutil.rmtree(p)
        elif p.exists():
            p.unlink()


def train_command(cfg_path: Path, row_dir: Path, budget_s: float, resume: bool) -> list[str]:
    """The ``ride-env train`` command of a row (this interpreter's ``ride_env.cli``)."""
    cmd = [sys.executable, "-m", "ride_env.cli", "train", "--config", str(cfg_path),
           "--out", str(row_dir), "--budget-s", f"{budget_s:g}", "--no-progress"]
    return cmd + (["--resume"] if resume else [])


def run_leaderboard(cfg: LeaderboardConfig, only: Sequence[str] | None = None, jobs: int = 1,
                    out: Path | None = None, log: Any = None) -> dict[str, str]:
    """Train the selected rows (``only``: shell patterns on the row names), ``jobs`` at a
    time, each a ``ride-env train`` subprocess (one torch thread) logging to
    ``<out>/logs/<row>.log``; returns ``{row: outcome}`` (``skipped (done)``, ``skipped
    (running)``, ``trained``, ``resumed``, ``failed (exit N)``). Ctrl-C reaches the rows
    too: each writes a checkpoint (``ride-env train``'s own handling) before this returns,
    and the next run resumes them."""
    if not isinstance(jobs, int) or isinstance(jobs, bool) or jobs < 1:
        raise ValueError(f"jobs={jobs!r} is not allowed; a whole number >= 1")
    root = Path(out) if out is not None else cfg.out
    rows = cfg.select(only)
    if not rows:
        raise ValueError(f"--only {' '.join(only or [])}: no row matches; rows are named "
                         f"<task>_<observation>_<algo>_seed<k>, e.g. {cfg.rows[0].name}")
    say = log or (lambda s: print(s, flush=True))
    results: dict[str, str] = {}
    todo = []
    for r in rows:
        d = root / r.name
        st = row_status(d, cfg.budget_s)
        if st in ("done", "running"):
            results[r.name] = f"skipped ({st})"
            say(f"{r.name}: skipped ({st})")
            continue
        todo.append((r, st))

    env = {**os.environ, "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}

    def one(item: tuple[Row, str]) -> tuple[str, str]:
        r, st = item
        d = root / r.name
        d.mkdir(parents=True, exist_ok=True)
        if st == "restart":
            _clear_run(d)
        cfg_path = root / "configs" / f"{r.name}.yaml"
        atomic_write_text(cfg_path, r.config.to_yaml())
        resume = st in ("resume", "extend")
        cmd = train_command(cfg_path, d, cfg.budget_s, resume)
        logf = root / "logs" / f"{r.name}.log"
        logf.parent.mkdir(parents=True, exist_ok=True)
        say(f"{r.name}: {'resuming' if resume else 'training'} ({st})")
        t0 = time.perf_counter()
        with open(logf, "a", encoding="utf-8") as fh:
            fh.write(f"$ {' '.join(cmd)}\n")
            fh.flush()
            proc = subprocess.Popen(cmd, stdout=fh, stderr=subprocess.STDOUT, env=env)
            try:
                code = proc.wait()
            except KeyboardInterrupt:
                # the child got the Ctrl-C too: let it write its checkpoint and exit
                proc.wait()
                raise
        outcome = ("resumed" if resume else "trained") if code == 0 else f"failed (exit {code})"
        say(f"{r.name}: {outcome} in {time.perf_counter() - t0:.0f} s"
            + ("" if code == 0 else f"; see {logf}"))
        return r.name, outcome

    if jobs == 1:
        done = [one(item) for item in todo]
    else:
        with ThreadPoolExecutor(max_workers=jobs) as pool:
            done = list(pool.map(one, todo))
    results.update(done)
    return {r.name: results[r.name] for r in rows}


# --------------------------------------------------------------------------- report


def _stats(values: Sequence[float | None]) -> dict[str, Any]:
    """mean, std (over seeds, ddof 1; None for one seed), min, max, n of the non-None."""
    x = np.array([v for v in values if v is not None], dtype=float)
    if x.size == 0:
        return {"mean": None, "std": None, "min": None, "max": None, "n": 0}
    return {"mean": float(x.mean()), "std": float(x.std(ddof=1)) if x.size > 1 else None,
            "min": float(x.min()), "max": float(x.max()), "n": int(x.size)}


def read_row(d: Path) -> dict[str, Any] | None:
    """A row's results from its ``evaluations.json`` (and ``meta.json`` if finished), or
    None when it has no evaluation yet."""
    ev_path = d / "evaluations.json"
    if not ev_path.is_file():
        return None
    ev = json.loads(ev_path.read_text(encoding="utf-8"))
    if not ev["steps"]:
        return None
    meta_path = d / "meta.json"
    meta = json.loads(meta_path.read_text(encoding="utf-8")) if meta_path.is_file() else None
    tm = ev["target_metric"]
    m = ev["metrics"]
    best = ev.get("best") or {}
    return {
        "target_metric": tm, "env_id": ev["env_id"], "finished": meta is not None,
        "stopped_by": meta.get("stopped_by") if meta else None,
        "budget_s": ev.get("budget_s"),
        "steps": int(ev["steps"][-1]), "wall_clock_s": float(ev["wall_clock_s"][-1]),
        "final": {"target": m[tm][-1], "score": m["score"][-1],
                  "exceedance": m["exceedance"][-1]},
        "best": {"target": best.get("target"), "score": best.get("score"),
                 "exceedance": best.get("exceedance"), "steps": best.get("steps")},
        "curve": {"steps": ev["steps"], "wall_clock_s": ev["wall_clock_s"],
                  "target": m[tm], "score": m["score"], "exceedance": m["exceedance"]},
    }


def _fmt(s: Mapping[str, Any], digits: int, scale: float = 1.0) -> str:
    if s["mean"] is None:
        return "–"
    f = f"{{:.{digits}f}}"
    txt = f.format(s["mean"] * scale)
    if s["n"] > 1:
        txt += f" [{f.format(s['min'] * scale)}, {f.format(s['max'] * scale)}]"
    return txt


def report_leaderboard(cfg: LeaderboardConfig, out: Path | None = None,
                       plots: bool = True) -> dict[str, Any]:
    """Write ``leaderboard.json``, ``leaderboard.md`` and (``plots``) the learning curves
    ``curves_<task>_<observation>.png`` into ``<out>``; returns the JSON's content.

    Per row: the final validation (the last evaluation of ``evaluations.json``: target
    metric, normalised score, largest stroke exceedance), the best model within the stroke
    rule (``best``), env steps and wall clock done, budget. Per algorithm × observation ×
    task: mean, std, min and max of those over the seeds that have evaluations."""
    root = Path(out) if out is not None else cfg.out
    rows_out = []
    for r in cfg.rows:
        res = read_row(root / r.name)
        rows_out.append({"row": r.name, "task": r.task, "observation": r.observation,
                         "algo": r.algo, "seed": r.seed, "env_id": r.config.env_id,
                         **({"missing": True} if res is None else res)})
    groups = []
    for task in cfg.tasks:
        for obs in cfg.observations:
            for algo in cfg.algos:
                members = [x for x in rows_out if (x["task"], x["observation"], x["algo"])
                           == (task, obs, algo)]
                if not members:
                    continue
                have = [x for x in members if not x.get("missing")]
                g: dict[str, Any] = {
                    "task": task, "observation": obs, "algo": algo,
                    "seeds": [x["seed"] for x in have],
                    "seeds_missing": [x["seed"] for x in members if x.get("missing")],
                    "finished": sum(bool(x.get("finished")) for x in have),
                    "target_metric": TASKS[task].target_metric, "budget_s": cfg.budget_s,
                    "steps": _stats([x["steps"] for x in have]),
                    "wall_clock_s": _stats([x["wall_clock_s"] for x in have]),
                }
                for which in ("final", "best"):
                    g[which] = {k: _stats([x[which][k] for x in have])
                                for k in ("target", "score", "exceedance")}
                groups.append(g)
    data = {"config": cfg.source, "budget_s": cfg.budget_s, "seeds": list(cfg.seeds),
            "observation_version": cfg.observation_version, "groups": groups,
            "rows": [{k: v for k, v in x.items() if k != "curve"} for x in rows_out]}
    atomic_write_json(root / "leaderboard.json", data)
    atomic_write_text(root / "leaderboard.md", leaderboard_markdown(data))
    if plots:
        from ride_env_agents.train.leaderboard_plots import plot_curves

        for task in cfg.tasks:
            for obs in cfg.observations:
                curves = {}
                for algo in cfg.algos:
                    c = [x["curve"] for x in rows_out if (x["task"], x["observation"],
                         x["algo"]) == (task, obs, algo) and not x.get("missing")]
                    if c:
                        curves[algo] = c
                if curves:
                    plot_curves(curves, root / f"curves_{task}_{obs}.png",
                                title=f"{task}, {obs.replace('_', ' ')} observation "
                                      f"(budget {cfg.budget_s:g} s per run)",
                                target_metric=TASKS[task].target_metric)
    return data


def leaderboard_markdown(data: Mapping[str, Any]) -> str:
    """The leaderboard tables (one per task) as Markdown."""
    lines = [f"# RL leaderboard ({data['config'] or 'config'})", "",
             f"Budget {data['budget_s']:g} s of wall clock per run; seeds "
             f"{', '.join(map(str, data['seeds']))}; observation version "
             f"{data['observation_version']}. Mean over seeds [min, max]; `final`: the last "
             "validation (30 validation episodes unless the config says otherwise); score: "
             "0 passive, 100 the clairvoyant ceiling (– without a cached ceiling); beyond: the "
             "largest fraction of time a damper spends beyond its usable stroke (the rule "
             "allows 0.5 %); `best`: the model kept (within the rule first).", ""]
    for task in dict.fromkeys(g["task"] for g in data["groups"]):
        tm = next(g["target_metric"] for g in data["groups"] if g["task"] == task)
        lines += [f"## {task} (target {tm}, m/s²)", "",
                  "| observation | algo | seeds | final score | final target | final beyond % "
                  "| best target | best beyond % | steps | wall clock s |",
                  "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
        for g in data["groups"]:
            if g["task"] != task:
                continue
            n = f"{len(g['seeds'])}" + (f" (+{len(g['seeds_missing'])} missing)"
                                        if g["seeds_missing"] else "")
            f, b = g["final"], g["best"]
            steps = _fmt(g["steps"], 0)
            lines.append(f"| {g['observation']} | {g['algo']} | {n} | {_fmt(f['score'], 1)} | "
                         f"{_fmt(f['target'], 4)} | {_fmt(f['exceedance'], 2, 100)} | "
                         f"{_fmt(b['target'], 4)} | {_fmt(b['exceedance'], 2, 100)} | "
                         f"{steps} | {_fmt(g['wall_clock_s'], 0)} |")
        lines.append("")
    return "\n".join(lines)
