"""Optuna studies for the classical and learned damper controllers (``ride-env tune``).

One study tunes one algorithm on one task. Its trials are shared by every worker started
with the same storage and study name (Optuna's RDB storage: a SQLite file under
``results/tune/`` by default, any SQLAlchemy URL such as ``postgresql://…`` for many
machines); ``trials`` is the number of trials *this* worker runs, and a re-run resumes the
study.

Objective (lower is better): the mean of the task's ``target_metric`` (m/s²: driver a_wz
for the seat, a_v otherwise) on the **validation** roads
(:func:`ride_env.envs.validation_scenarios`, never the held-out benchmark roads;
``episodes`` / ``episode_s`` shrink them for quick looks). The stroke rule is an Optuna
constraint (``TPESampler(constraints_func=...)``): the trial's largest mean exceedance
fraction of a damper minus :data:`ride_env_agents.tuning.TUNING_EXCEEDANCE_LIMIT` (0.004, a margin
below the benchmark's 0.005), feasible when ≤ 0.

* ``classical:FAMILY``: the family's parameters of :data:`ride_env_agents.tuning.SEARCH_SPACES`,
  each (each damper's separately for a per-damper parameter) log-uniform over its grid's
  range, or uniform where the grid starts at 0 (a stroke weight, a blend factor). A trial is
  one batched rollout of the validation episodes.
* ``ppo``, ``sac``, ``td3``: the space of ``configs/tune/<algo>.yaml`` (:func:`load_space`;
  e.g. learning rate, n_steps, gamma, ent_coef and net_arch width for PPO) on top of the
  algorithm's section of the task's ``configs/train/<Task>.yaml``; a trial trains
  :func:`ride_env_agents.train.train` for a short ``timesteps`` per seed and its objective is the
  best validation model's target. Every validation of the run is reported to Optuna
  (:class:`ValidationReporter`) and the space's pruner (:func:`make_pruner`, default a
  ``MedianPruner``) stops poor trials early (state PRUNED).

A killed worker: each running trial records a heartbeat (``heartbeat_s``); a trial without
one for :data:`GRACE_FACTOR` heartbeats is marked FAIL by the next trial any worker starts
and its parameters are enqueued once more (:func:`storage`).

Outputs in ``out_dir``: ``trials.json`` (every trial of the study), ``best.yaml`` (classical:
the family's entry in the format of ``configs/baselines/tuned.yaml``) or ``best_train.yaml``
(learned: a resolved training config for ``ride-env train --config``), ``reeval.json`` (the
best trial re-evaluated: a classical controller on validation roads the study never saw,
a learned one trained again with other seeds; mean and 95 % interval), ``history.json``
(:func:`history`) and beside it ``optimization_history.png`` / ``param_importances.png``
when matplotlib can draw them.
"""

from __future__ import annotations

import contextlib
import dataclasses
import datetime
import json
import math
import random
import sys
import time
import warnings
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from ride_env._io import atomic_write_json, atomic_write_text, to_jsonable
from ride_env.envs.scenarios import validation_scenarios
from ride_env.envs.tasks import TASKS, RideTask, make_task
from ride_env_agents.evaluation import rollout
from ride_env_agents.tuning import (
    FAMILIES,
    PREVIEW_FAMILIES,
    SEARCH_SPACES,
    TUNING_EXCEEDANCE_LIMIT,
    make_spec,
)

__all__ = ["LEARNED_ALGOS", "PRUNERS", "TuneResult", "ValidationReporter",
           "classical_distributions", "classical_params", "default_storage_url", "history",
           "load_ppo_space", "load_space", "make_pruner", "parse_algo", "run_tune", "storage"]

#: Learned algorithms, each with a search space ``configs/tune/<algo>.yaml``.
LEARNED_ALGOS = ("ppo", "sac", "td3")
#: The user attribute holding a trial's constraint value (exceedance − limit).
CONSTRAINT_ATTR = "constraint"
#: Default heartbeat of a worker's running trial (s): see :func:`storage`.
HEARTBEAT_S = 30
#: A RUNNING trial without a heartbeat for this many heartbeat intervals is stale (FAIL).
GRACE_FACTOR = 3
#: A stale (killed) trial is re-enqueued with its parameters at most this many times.
MAX_RETRY = 1


def _set_constraint(trial: Any, exceedance: float, final: bool = True) -> None:
    """Record a trial's stroke exceedance (fraction of the time) and its constraint
    value, exceedance − :data:`TUNING_EXCEEDANCE_LIMIT` (feasible when ≤ 0): as a user
    attribute, and with ``Trial.set_constraint`` where Optuna has it (≥ 5, which
    deprecates the sampler's ``constraints_func``; set once, so only when ``final``)."""
    value = float(exceedance) - TUNING_EXCEEDANCE_LIMIT
    trial.set_user_attr("exceedance", float(exceedance))
    trial.set_user_attr(CONSTRAINT_ATTR, value)
    if final and hasattr(trial, "set_constraint"):
        trial.set_constraint("stroke_exceedance", value)


def _sampler() -> Any:
    """TPE with the stroke constraint (``constraints_func`` on Optuna < 5)."""
    import optuna

    if hasattr(optuna.trial.Trial, "set_constraint"):
        return optuna.samplers.TPESampler()
    return optuna.samplers.TPESampler(constraints_func=_constraints)


def _constraints(trial: Any) -> Sequence[float]:
    """Optuna constraint of a trial: feasible when the value is ≤ 0 (a trial that did not
    record one, e.g. pruned before its first validation, counts as infeasible)."""
    return [float(trial.user_attrs.get(CONSTRAINT_ATTR, 1.0))]


def parse_algo(algo: str) -> tuple[str, str | None]:
    """``("classical", family)`` or ``("ppo", None)``; a ``ValueError`` naming ``--algo``
    and what is allowed otherwise."""
    allowed = (f"{', '.join(LEARNED_ALGOS)} or classical:FAMILY with FAMILY one of "
               f"{', '.join(FAMILIES)}")
    if algo.startswith("classical:"):
        family = algo.split(":", 1)[1]
        if family not in SEARCH_SPACES:
            raise ValueError(f"--algo {algo!r}: unknown classical family {family!r}; "
                             f"allowed: {allowed}")
        return "classical", family
    if algo in LEARNED_ALGOS:
        return algo, None
    raise ValueError(f"--algo {algo!r} is not supported; allowed: {allowed}")


# --------------------------------------------------------------------------- storage


def default_storage_url(study: str, root: str | Path = "results/tune") -> str:
    """``sqlite:///<root>/<study>.db`` (the folder is created)."""
    p = Path(root)
    p.mkdir(parents=True, exist_ok=True)
    return f"sqlite:///{(p / f'{study}.db').as_posix()}"


def storage(url: str, *, heartbeat_interval_s: int = HEARTBEAT_S, retries: int = 20,
            max_retry: int | None = MAX_RETRY) -> Any:
    """An Optuna ``RDBStorage`` on a SQLAlchemy URL, shared safely by concurrent workers.

    SQLite waits up to 60 s for a lock (two workers writing at once); creating the tables
    is retried when another worker creates them at the same moment (on PostgreSQL also
    its enum types: ``DuplicateObject``, seen in CI with two workers started together).

    A killed worker: every worker's running trial records a heartbeat every
    ``heartbeat_interval_s``; a RUNNING trial whose heartbeat is older than
    ``GRACE_FACTOR × heartbeat_interval_s`` is marked FAIL by the next trial any worker
    starts (Optuna's ``fail_stale_trials``), and re-enqueued with the same parameters
    (``RetryFailedTrialCallback``, at most ``max_retry`` times: a trial whose parameters
    kill the worker, e.g. by memory, is not tried for ever; 0 = no retry).
    """
    import optuna
    import sqlalchemy.exc
    from sqlalchemy.engine import make_url

    try:
        parsed = make_url(url)
    except (sqlalchemy.exc.ArgumentError, ValueError) as exc:
        raise ValueError(f"--storage {url!r} is not a SQLAlchemy URL ({exc}); e.g. "
                         "sqlite:///results/tune/study.db or "
                         "postgresql://user@host:5432/db") from None
    if parsed.drivername == "postgresql":
        # SQLAlchemy >= 2.1 takes psycopg (3) for a bare postgresql://; the train extra
        # ships psycopg2-binary
        import importlib.util

        if importlib.util.find_spec("psycopg") is None and importlib.util.find_spec(
                "psycopg2") is not None:
            parsed = parsed.set(drivername="postgresql+psycopg2")
            url = parsed.render_as_string(hide_password=False)
    kwargs: dict[str, Any] = {}
    if parsed.get_backend_name() == "sqlite":
        kwargs = {"connect_args": {"timeout": 60}}
        if parsed.database and parsed.database != ":memory:":
            _sqlite_wal(Path(parsed.database))
    last: Exception | None = None
    for _ in range(retries):
        try:
            with warnings.catch_warnings():  # heartbeat: "experimental" in Optuna
                warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
                return optuna.storages.RDBStorage(
                    url, engine_kwargs=kwargs, heartbeat_interval=int(heartbeat_interval_s),
                    grace_period=GRACE_FACTOR * int(heartbeat_interval_s),
                    **_retry_kwargs(max_retry))
        except ImportError as exc:  # the dialect's DB driver
            raise ValueError(f"--storage {_redact(url)!r}: the database driver is not "
                             f"installed ({exc}); PostgreSQL: pip install psycopg2-binary"
                             ) from None
        except sqlalchemy.exc.NoSuchModuleError as exc:
            raise ValueError(f"--storage {url!r}: no SQLAlchemy dialect for "
                             f"{parsed.drivername!r} ({exc})") from None
        except (sqlalchemy.exc.OperationalError, sqlalchemy.exc.IntegrityError,
                sqlalchemy.exc.ProgrammingError) as exc:
            # a concurrent worker creating the schema (on PostgreSQL both may issue CREATE
            # TYPE for Optuna's enums: the second gets DuplicateObject, "already exists"),
            # or a server starting; any other ProgrammingError is a real one
            if (isinstance(exc, sqlalchemy.exc.ProgrammingError)
                    and "already exists" not in str(exc)):
                raise
            last = exc
            time.sleep(0.2 + random.random())
    raise ValueError(f"--storage {url!r}: cannot open the study storage: {last}")


def _sqlite_wal(path: Path) -> None:
    """Put a SQLite study file in write-ahead-log mode (a property of the file, kept): the
    workers' reads then never wait for another worker's write, only writes queue (SQLite's
    default rollback journal locks readers out during each write). Local files only: WAL
    needs shared memory, which network file systems do not give (use PostgreSQL there)."""
    import sqlite3

    path.parent.mkdir(parents=True, exist_ok=True)
    for _ in range(50):
        try:
            con = sqlite3.connect(path, timeout=60)
            try:
                con.execute("PRAGMA journal_mode=WAL")
            finally:
                con.close()
            return
        except sqlite3.OperationalError:  # another worker holds the lock just now
            time.sleep(0.1 + 0.1 * random.random())


def _retry_kwargs(max_retry: int | None) -> dict[str, Any]:
    """RDBStorage's re-enqueue of a stale trial: ``heartbeat_stale_trial_callback=
    RetryHeartbeatStaleTrialCallback`` (Optuna ≥ 4.9), ``failed_trial_callback=
    RetryFailedTrialCallback`` before."""
    import optuna

    if max_retry is not None and max_retry <= 0:
        return {}
    cls = getattr(optuna.storages, "RetryHeartbeatStaleTrialCallback", None)
    if cls is not None:
        return {"heartbeat_stale_trial_callback": cls(max_retry=max_retry)}
    return {"failed_trial_callback": optuna.storages.RetryFailedTrialCallback(
        max_retry=max_retry)}


# --------------------------------------------------------------------------- classical


def classical_distributions(task: RideTask, family: str) -> dict[str, Any]:
    """Optuna distributions of a family: ``name`` for a scalar, ``name.j`` for damper j
    of a per-damper parameter; log-uniform over the grid's range (uniform when it starts
    at 0)."""
    from optuna.distributions import FloatDistribution

    out: dict[str, Any] = {}
    for name, (kind, grid) in SEARCH_SPACES[family].items():
        grids = ([(f"{name}.{j}", grid(task, j)) for j in range(len(task.dampers))]
                 if kind == "per_damper" else [(name, list(grid))])
        for key, values in grids:
            lo, hi = float(min(values)), float(max(values))
            out[key] = FloatDistribution(lo, hi, log=lo > 0)
    return out


def classical_params(family: str, task: RideTask, flat: Mapping[str, float]
                     ) -> dict[str, Any]:
    """The controller parameters of a trial's flat Optuna parameters (per-damper lists)."""
    out: dict[str, Any] = {}
    for name, (kind, _) in SEARCH_SPACES[family].items():
        if kind == "per_damper":
            out[name] = [float(flat[f"{name}.{j}"]) for j in range(len(task.dampers))]
        else:
            out[name] = float(flat[name])
    return out


def _exceedance(r: Any) -> float:
    return max(float(np.mean(r.metrics[f"{e}_exceedance"])) for e in r.elements)


# --------------------------------------------------------------------------- ppo


def load_space(algo: str, path: str | Path | None = None) -> dict[str, Any]:
    """The search space of a learned algorithm (default ``configs/tune/<algo>.yaml``),
    checked: its keys, every parameter's type and name (a ``hyperparams`` key of the
    algorithm in :data:`ride_env_agents.train.HYPERPARAMS`, or ``net_arch_width``) and the
    pruner."""
    from ride_env.config import config_dir
    from ride_env_agents.train import HYPERPARAMS

    if algo not in LEARNED_ALGOS:
        raise ValueError(f"no search space for {algo!r}; learned algorithms: "
                         f"{', '.join(LEARNED_ALGOS)}")
    p = Path(path) if path is not None else Path(config_dir()) / "tune" / f"{algo}.yaml"
    if not p.is_file():
        raise ValueError(f"{algo} search space {str(p)!r} not found")
    doc = yaml.safe_load(p.read_text(encoding="utf-8")) or {}
    if not isinstance(doc, Mapping):
        raise ValueError(f"{p}: a search space is a mapping with params, validations, ...")
    allowed = {"params", "validations", "pruner", "timesteps"} | (
        {"minibatches"} if algo == "ppo" else set())
    bad = sorted(set(doc) - allowed)
    if bad:
        raise ValueError(f"{p}: unknown key {bad[0]!r} for {algo}; allowed: "
                         f"{', '.join(sorted(allowed))}")
    names = [*sorted(HYPERPARAMS[algo]), "net_arch_width"]
    for name, spec in (doc.get("params") or {}).items():
        if name not in names:
            raise ValueError(f"{p}: params.{name}: not a {algo} hyperparameter; allowed: "
                             f"{', '.join(names)}")
        kind = spec.get("type") if isinstance(spec, Mapping) else None
        if kind not in ("float", "int", "categorical"):
            raise ValueError(f"{p}: params.{name}.type must be float, int or categorical, "
                             f"got {kind!r}")
        need = ("choices",) if kind == "categorical" else ("low", "high")
        missing = [k for k in need if k not in spec]
        if missing:
            raise ValueError(f"{p}: params.{name}: {kind} needs {', '.join(need)}")
    if int(doc.get("validations", 3)) < 1:
        raise ValueError(f"{p}: validations must be >= 1")
    make_pruner(doc.get("pruner"), where=f"{p}: pruner")  # checked here, built per study
    return dict(doc)


def load_ppo_space(path: str | Path | None = None) -> dict[str, Any]:
    """The PPO search space (``load_space("ppo", path)``)."""
    return load_space("ppo", path)


#: Pruners of a search space's ``pruner: {type: ..., ...}`` (default ``median``) and
#: their Optuna classes; the other keys are the class's arguments.
PRUNERS = ("median", "percentile", "threshold", "nop")


def make_pruner(spec: Mapping[str, Any] | None, where: str = "pruner") -> Any:
    """An Optuna pruner from ``{type: median|percentile|threshold|nop, <arguments>}``
    (no ``type``: ``median``, e.g. ``{n_startup_trials: 3}``); a ``ValueError`` naming
    ``where`` and the allowed values for a bad one."""
    import optuna

    spec = dict(spec or {})
    kind = spec.pop("type", "median")
    classes = {"median": optuna.pruners.MedianPruner,
               "percentile": optuna.pruners.PercentilePruner,
               "threshold": optuna.pruners.ThresholdPruner,
               "nop": optuna.pruners.NopPruner}
    if kind not in classes:
        raise ValueError(f"{where}.type {kind!r} is not a pruner; allowed: {', '.join(PRUNERS)}")
    try:
        return classes[kind](**spec)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{where}: bad arguments for the {kind} pruner: {exc}") from None


def _suggest(trial: Any, name: str, spec: Mapping[str, Any]) -> Any:
    if spec["type"] == "categorical":
        return trial.suggest_categorical(name, list(spec["choices"]))
    fn = trial.suggest_float if spec["type"] == "float" else trial.suggest_int
    return fn(name, spec["low"], spec["high"], log=bool(spec.get("log", False)))


def _learned_config(base: Any, sampled: Mapping[str, Any], space: Mapping[str, Any], *,
                    timesteps: int | None, episodes: int | None, episode_s: float | None
                    ) -> Any:
    """The trial's TrainConfig (``timesteps`` None: the base's, for the exported config).
    PPO: ``batch_size`` = rollout / ``minibatches`` (so that it divides the rollout)."""
    hp = dict(base.hyperparams)
    pk = dict(base.policy_kwargs)
    for k, v in sampled.items():
        if k == "net_arch_width":
            pk["net_arch"] = [int(v), int(v)]
        else:
            hp[k] = v
    if base.algo == "ppo":
        rollout_steps = int(hp.get("n_steps", 2048)) * base.n_envs
        mb = max(1, int(space.get("minibatches", 8)))
        while rollout_steps % mb:
            mb -= 1
        hp["batch_size"] = rollout_steps // mb
    changes: dict[str, Any] = {"hyperparams": hp, "policy_kwargs": pk}
    if "gamma" in sampled:  # the reward normaliser discounts like the algorithm
        changes["normalize"] = dataclasses.replace(base.normalize, gamma=float(hp["gamma"]))
    if timesteps is not None:
        n_val = int(space.get("validations", 3))
        changes.update(timesteps=timesteps, checkpoint_freq_steps=0,
                       eval=dataclasses.replace(
                           base.eval, freq_steps=max(1, timesteps // n_val),
                           episodes=episodes or base.eval.episodes,
                           exceedance_limit=TUNING_EXCEEDANCE_LIMIT))
        if episode_s is not None:
            changes["env_kwargs"] = {**base.env_kwargs, "episode_s": float(episode_s)}
    return dataclasses.replace(base, **changes)


@contextlib.contextmanager
def _on_validation(fn: Callable[[dict[str, Any], int], None]) -> Iterator[None]:
    """Call ``fn(record, target_timesteps)`` after every validation of
    :func:`ride_env_agents.train.train` (its ``_Run.evaluate``, the one place validations happen);
    an exception from ``fn`` (``optuna.TrialPruned``) ends the training run. Trials run one
    after another in a worker, so the hook is never shared by two runs."""
    import ride_env_agents.train as tr

    orig = tr._Run.evaluate

    def evaluate(self: Any, model: Any, steps: int) -> dict[str, Any]:
        rec = orig(self, model, steps)
        fn(rec, self.cfg.timesteps)
        return rec

    tr._Run.evaluate = evaluate  # type: ignore[method-assign]
    try:
        yield
    finally:
        tr._Run.evaluate = orig  # type: ignore[method-assign]


class ValidationReporter:
    """Reports a training run's validations to an Optuna trial and prunes it.

    Called as ``reporter(record, target_steps)`` after every validation (``record``: the
    validation's ``steps``, ``target`` and ``exceedance``, as :func:`ride_env_agents.train.train`
    records it). Each is reported as the trial's intermediate value at the next step index
    (the seeds of a trial one after another), the constraint is updated, and
    ``optuna.TrialPruned`` is raised when the study's pruner says so, except at a run's
    final validation (``steps >= target_steps``: nothing left to save)."""

    def __init__(self, trial: Any) -> None:
        self.trial = trial
        self.index = 0

    def __call__(self, rec: Mapping[str, Any], target_steps: int) -> None:
        import optuna

        target, exc = float(rec["target"]), float(rec["exceedance"])
        self.trial.report(target, self.index)
        self.index += 1
        _set_constraint(self.trial, exc, final=False)
        if int(rec["steps"]) < target_steps and self.trial.should_prune():
            _set_constraint(self.trial, exc)
            self.trial.set_user_attr("pruned_at_steps", int(rec["steps"]))
            raise optuna.TrialPruned(f"validation {self.index} at step {rec['steps']}: "
                                     f"target {target:.4f}")


# --------------------------------------------------------------------------- study


@dataclasses.dataclass
class TuneResult:
    """What a worker did and wrote."""

    study_name: str
    storage_url: str
    trials_this_worker: int
    trials_total: int
    best: dict[str, Any] | None
    files: list[str]
    reevaluation: dict[str, Any] | None = None


def _trial_record(t: Any) -> dict[str, Any]:
    return {"number": t.number, "state": t.state.name, "value": t.value,
            "params": t.params, "user_attrs": t.user_attrs,
            "intermediate_values": {str(k): v for k, v in t.intermediate_values.items()},
            "retry_of": t.system_attrs.get("failed_trial"),
            "datetime_start": t.datetime_start.isoformat() if t.datetime_start else None,
            "datetime_complete": (t.datetime_complete.isoformat()
                                  if t.datetime_complete else None)}


def _best_feasible(study: Any) -> Any | None:
    from optuna.trial import TrialState

    done = [t for t in study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))
            if t.value is not None and _constraints(t)[0] <= 0.0]
    return min(done, key=lambda t: t.value) if done else None


def history(study: Any) -> dict[str, Any]:
    """The numbers behind the history plots: per trial its state, value and feasibility,
    the best feasible value so far (in trial-number order, over complete trials), and the
    parameter importances (Optuna's fANOVA; ``None`` before two complete trials)."""
    import optuna

    rows, best = [], math.inf
    for t in sorted(study.get_trials(deepcopy=False), key=lambda t: t.number):
        ok = t.state == optuna.trial.TrialState.COMPLETE and t.value is not None
        feasible = ok and _constraints(t)[0] <= 0.0
        if feasible:
            best = min(best, float(t.value))
        rows.append({"number": t.number, "state": t.state.name,
                     "value": float(t.value) if ok else None, "feasible": feasible,
                     "best_feasible_so_far": best if math.isfinite(best) else None})
    importances = None
    n_done = sum(r["value"] is not None for r in rows)
    if n_done >= 2:
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                importances = {k: float(v) for k, v in optuna.importance.get_param_importances(
                    study, evaluator=_importance_evaluator()).items()}
        except (ValueError, RuntimeError, ZeroDivisionError):
            importances = None
    return {"trials": rows, "param_importances": importances}


def _importance_evaluator() -> Any:
    """PED-ANOVA, Optuna 5's default parameter importance; it needs no scikit-learn (Optuna
    4's default, fANOVA, does, and fails without it)."""
    from optuna.importance import PedAnovaImportanceEvaluator

    return PedAnovaImportanceEvaluator()


def _plots(study: Any, out: Path) -> list[str]:
    """``history.json`` (:func:`history`) and the optimisation history and parameter
    importance PNGs beside it (no PNG without matplotlib, or before a plot is possible)."""
    atomic_write_json(out / "history.json", to_jsonable(history(study)))
    files = ["history.json"]
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from optuna.visualization import matplotlib as ovm
    except ImportError:
        return files
    import functools

    importances = functools.partial(ovm.plot_param_importances,
                                    evaluator=_importance_evaluator())
    for name, fn in (("optimization_history.png", ovm.plot_optimization_history),
                     ("param_importances.png", importances)):
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                ax = fn(study)
                fig = ax.figure if hasattr(ax, "figure") else ax[0].figure
                tmp = out / f".{name}.tmp.png"
                fig.savefig(tmp, dpi=100, bbox_inches="tight")
                plt.close(fig)
                tmp.replace(out / name)
            files.append(name)
        except (ValueError, RuntimeError, ZeroDivisionError):
            continue  # e.g. importance needs at least two completed trials
    return files


#: Re-evaluation of a classical best trial: validation roads from this seed offset
#: (seeds 600,000+: validation roads the study never saw, not the held-out ones).
REEVAL_SEED_OFFSET = 100_000
#: Re-evaluation of a learned best trial: training seeds REEVAL_TRAIN_SEED + k·n_envs.
REEVAL_TRAIN_SEED = 1000
#: Default re-evaluation size: validation episodes (classical), training seeds (learned).
REEVAL_DEFAULT = {"classical": 30, "learned": 3}


def run_tune(task_name: str, algo: str, *, trials: int, study_name: str,
             storage_url: str | None = None, timesteps: int | None = None,
             seeds: Sequence[int] | None = None, episodes: int | None = None,
             episode_s: float | None = None, out_dir: str | Path | None = None,
             search_space: str | Path | None = None, progress: bool = True,
             command: str = "", heartbeat_s: int = HEARTBEAT_S,
             reeval: int | None = None) -> TuneResult:
    """Run ``trials`` trials of a study (module docstring) and write its outputs.

    Args:
        task_name: a task of :data:`ride_env.envs.tasks.TASKS`.
        algo: ``ppo``, ``sac``, ``td3`` or ``classical:FAMILY``.
        trials: trials this worker runs (≥ 1).
        study_name: the study (shared by every worker with the same storage).
        storage_url: SQLAlchemy URL (default ``sqlite:///results/tune/<study>.db``).
        timesteps: learned: training steps per trial and seed (default the space's).
        seeds: learned: training seeds of a trial (objective: their mean; default the
            config's seed); not for classical controllers (deterministic).
        episodes: validation episodes (default: 30 classical, the config's for learned).
        episode_s: episode length in s (default the task's).
        out_dir: outputs (default ``results/tune/<study>``).
        search_space: learned: the space YAML (default ``configs/tune/<algo>.yaml``).
        heartbeat_s: heartbeat of this worker's running trial (s); a trial of a killed
            worker is marked failed after ``GRACE_FACTOR ×`` this (:func:`storage`).
        reeval: re-evaluation of the best feasible trial (``reeval.json``): classical,
            the number of validation episodes on roads the study never saw (default 30);
            learned, the number of fresh training seeds (default 3); 0: none. Skipped
            when ``reeval.json`` already holds the same best trial and settings.
    """
    import optuna

    if task_name not in TASKS:
        raise ValueError(f"--task {task_name!r} is not a task; allowed: {', '.join(TASKS)}")
    kind, family = parse_algo(algo)
    if trials < 1:
        raise ValueError(f"--trials must be >= 1 (trials this worker runs), got {trials}")
    if episodes is not None and episodes < 1:
        raise ValueError(f"--episodes must be >= 1, got {episodes}")
    if episode_s is not None and not (episode_s > 0 and math.isfinite(episode_s)):
        raise ValueError(f"--episode-s must be a positive length in s, got {episode_s}")
    if timesteps is not None and timesteps < 1:
        raise ValueError(f"--timesteps must be >= 1, got {timesteps}")
    if heartbeat_s < 1:
        raise ValueError(f"--heartbeat-s must be >= 1 (s), got {heartbeat_s}")
    if reeval is not None and reeval < 0:
        raise ValueError(f"--reeval must be >= 0 (0: no re-evaluation), got {reeval}")
    if not study_name or "/" in study_name:
        raise ValueError(f"--study must be a non-empty name without '/', got {study_name!r}")
    if kind == "classical":
        if seeds:
            raise ValueError("--seeds applies to learned algorithms (ppo, sac, td3) only: the "
                             "classical controllers are deterministic on the fixed validation "
                             "roads")
        if timesteps is not None:
            raise ValueError("--timesteps applies to learned algorithms (ppo, sac, td3) only")
        if search_space is not None:
            raise ValueError("--search-space applies to learned algorithms (ppo, sac, td3) "
                             "only; a classical family's space is "
                             "ride_env_agents.tuning.SEARCH_SPACES")
        if family in PREVIEW_FAMILIES and not TASKS[task_name].preview_s:
            raise ValueError(f"--algo {algo}: {family} needs the road preview sensor; tasks "
                             "with it: " + ", ".join(t for t, v in TASKS.items() if v.preview_s))
    n_reeval = REEVAL_DEFAULT["classical" if kind == "classical" else "learned"] \
        if reeval is None else int(reeval)
    url = storage_url or default_storage_url(study_name)
    store = storage(url, heartbeat_interval_s=heartbeat_s)
    out = Path(out_dir) if out_dir is not None else Path("results") / "tune" / study_name
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {str(out)!r} is a file, not a directory")
    out.mkdir(parents=True, exist_ok=True)

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    space: dict[str, Any] = {}
    pruner: Any = optuna.pruners.NopPruner()
    if kind != "classical":
        space = load_space(kind, search_space)
        pruner = make_pruner(space.get("pruner"))
    sampler = _sampler()
    study = optuna.create_study(storage=store, study_name=study_name, sampler=sampler,
                                pruner=pruner, direction="minimize", load_if_exists=True)
    meta = {"task": task_name, "algo": algo}
    for k, v in meta.items():
        old = study.user_attrs.get(k)
        if old is not None and old != v:
            raise ValueError(f"--study {study_name!r} in {url} tunes {k} {old!r}, not {v!r}; "
                             "choose another --study")
        if old is None:
            study.set_user_attr(k, v)

    if kind == "classical":
        assert family is not None
        objective, export, reevaluate = _classical(task_name, family, episodes, episode_s)
    else:
        objective, export, reevaluate = _learned(kind, task_name, space, timesteps, seeds,
                                                 episodes, episode_s, out)

    from tqdm import tqdm

    bar = tqdm(total=trials, desc=f"tune {study_name}", unit="trial", disable=not progress,
               file=sys.stderr, dynamic_ncols=True)

    def tick(study: Any, trial: Any) -> None:
        bar.update(1)
        best = _best_feasible(study)
        if best is not None:
            bar.set_postfix_str(f"best #{best.number} {best.value:.4f}", refresh=False)

    try:
        study.optimize(objective, n_trials=trials, catch=(ValueError,), callbacks=[tick])
    finally:
        bar.close()

    all_trials = study.get_trials(deepcopy=False)
    best = _best_feasible(study)
    files = ["trials.json"]
    atomic_write_json(out / "trials.json", to_jsonable({
        "study": study_name, "storage": _redact(url), "task": task_name, "algo": algo,
        "direction": "minimize", "objective": f"mean {TASKS[task_name].target_metric} on "
        "the validation roads", "constraint": f"exceedance - {TUNING_EXCEEDANCE_LIMIT} <= 0",
        "best_trial": best.number if best is not None else None,
        "trials": [_trial_record(t) for t in all_trials]}))
    best_doc = None
    re_doc = None
    if best is not None:
        name, text = export(best, study, command)
        atomic_write_text(out / name, text)
        files.append(name)
        best_doc = {"number": best.number, "value": best.value, "params": best.params,
                    "user_attrs": best.user_attrs}
        if n_reeval > 0:
            re_doc = _cached_reeval(out / "reeval.json", best, n_reeval, reevaluate)
            files.append("reeval.json")
    files += _plots(study, out)
    return TuneResult(study_name, _redact(url), trials, len(all_trials), best_doc,
                      [str(out / f) for f in files], re_doc)


def _cached_reeval(path: Path, best: Any, n: int,
                   reevaluate: Callable[[Any, int], dict[str, Any]]) -> dict[str, Any]:
    """``reevaluate(best, n)`` written to ``path``, or the file's content when it already
    holds the same trial re-evaluated with the same ``n`` and parameters."""
    key = {"trial": best.number, "n": n, "params": best.params}
    if path.is_file():
        try:
            old = json.loads(path.read_text(encoding="utf-8"))
            if {k: old.get(k) for k in key} == json.loads(json.dumps(to_jsonable(key))):
                return old
        except (OSError, ValueError):
            pass
    doc = {**key, "trial_value": best.value, **reevaluate(best, n)}
    doc = to_jsonable(doc)
    atomic_write_json(path, doc)
    return doc


def _summary(values: Sequence[float]) -> dict[str, float | None]:
    """Mean, std, 95 % Student-t half-width (None for one value) and n."""
    from ride_env_agents.evaluation import summarize

    out = summarize({"x": np.asarray(values, dtype=float)})["x"]
    return {k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in out.items()}


def _redact(url: str) -> str:
    """The URL without its password."""
    from sqlalchemy.engine import make_url

    return make_url(url).render_as_string(hide_password=True)


def _classical(task_name: str, family: str, episodes: int | None, episode_s: float | None
               ) -> tuple[Callable[[Any], float], Callable[..., tuple[str, str]],
                          Callable[[Any, int], dict[str, Any]]]:
    n_ep = episodes or 30
    task = make_task(task_name, **({"episode_s": episode_s} if episode_s else {}))
    scen = validation_scenarios(n_ep, task)
    seeds = [s for s, _ in scen]
    dists = classical_distributions(task, family)
    ref: dict[str, np.ndarray] = {}

    def reference() -> np.ndarray:  # the passive vehicle on the same episodes
        if "m" not in ref:
            ref["m"] = rollout(task, make_spec("passive"), scen).metrics[task.target_metric]
        return ref["m"]

    def objective(trial: Any) -> float:
        flat = {k: trial.suggest_float(k, d.low, d.high, log=d.log) for k, d in dists.items()}
        params = classical_params(family, task, flat)
        trial.set_user_attr("validation_seeds", seeds)
        r = rollout(task, make_spec(family, params), scen)
        m = r.metrics[task.target_metric]
        _set_constraint(trial, _exceedance(r))
        trial.set_user_attr("ratio_to_passive", float(np.mean(m / reference())))
        trial.set_user_attr("controller_params", params)
        return float(np.mean(m))

    def export(best: Any, study: Any, command: str) -> tuple[str, str]:
        from optuna.trial import TrialState

        n_done = len(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)))
        entry = {"params": best.user_attrs["controller_params"],
                 "objective": best.user_attrs["ratio_to_passive"],
                 "ratio_to_passive": best.user_attrs["ratio_to_passive"],
                 "target_mean": best.value, "exceedance": best.user_attrs["exceedance"],
                 "exceedance_limit": TUNING_EXCEEDANCE_LIMIT, "evaluations": n_done,
                 "optuna_trial": best.number}
        doc = {"generated_by": command or f"ride-env tune --task {task_name} --algo "
               f"classical:{family} --study {study.study_name}",
               "date": datetime.date.today().isoformat(),
               "method": "Optuna TPE on validation roads (agents/tune.py); objective = mean "
                         "target metric, recorded as the mean ratio to passive",
               "tasks": {task_name: {
                   "target_metric": task.target_metric, "episodes": n_ep,
                   "episode_s": float(task.episode_s), "seeds": seeds,
                   "passive_target_mean": float(np.mean(reference())),
                   "controllers": {family: entry}}}}
        return "best.yaml", yaml.safe_dump(to_jsonable(doc), sort_keys=False, width=100)

    def reevaluate(best: Any, n: int) -> dict[str, Any]:
        """The best parameters and the passive vehicle on ``n`` validation episodes the
        study never saw (seeds from VALIDATION_SEED_BASE + REEVAL_SEED_OFFSET)."""
        from ride_env_agents.evaluation import paired_change

        fresh = validation_scenarios(n, task, offset=REEVAL_SEED_OFFSET)
        r = rollout(task, make_spec(family, best.user_attrs["controller_params"]), fresh)
        p = rollout(task, make_spec("passive"), fresh)
        m, pm = r.metrics[task.target_metric], p.metrics[task.target_metric]
        return {"kind": "classical: validation roads the study never saw",
                "target_metric": task.target_metric, "episode_s": float(task.episode_s),
                "seeds": [s for s, _ in fresh], "target": [float(x) for x in m],
                "target_summary": _summary(m), "passive_target": [float(x) for x in pm],
                "change_vs_passive": paired_change(m, pm), "exceedance": _exceedance(r),
                "within_tuning_limit": _exceedance(r) <= TUNING_EXCEEDANCE_LIMIT}

    return objective, export, reevaluate


def _learned(algo: str, task_name: str, space: Mapping[str, Any], timesteps: int | None,
             seeds: Sequence[int] | None, episodes: int | None, episode_s: float | None,
             out: Path) -> tuple[Callable[[Any], float], Callable[..., tuple[str, str]],
                                 Callable[[Any, int], dict[str, Any]]]:
    from ride_env_agents.train import default_config_path, load_train_config, train

    base = load_train_config(default_config_path(task_name), algo=algo)
    steps = int(timesteps or space.get("timesteps", 200_000))
    run_seeds = list(seeds) if seeds else [base.seed]
    params = dict(space.get("params") or {})

    def config(sampled: Mapping[str, Any], full: bool = False) -> Any:
        if full:
            return _learned_config(base, sampled, space, timesteps=None, episodes=None,
                                   episode_s=None)
        return _learned_config(base, sampled, space, timesteps=steps, episodes=episodes,
                               episode_s=episode_s)

    def run(cfg: Any, run_dir: Path, seed: int, reporter: Any = None) -> dict[str, Any]:
        if run_dir.exists():  # a retried (killed) trial's or an earlier re-evaluation's run
            import shutil

            shutil.rmtree(run_dir)
        if reporter is None:
            train(cfg, run_dir, seed=seed, progress=False)
        else:
            with _on_validation(reporter):
                train(cfg, run_dir, seed=seed, progress=False)
        return json.loads((run_dir / "meta.json").read_text())["validation"]["best"]

    def objective(trial: Any) -> float:
        sampled = {k: _suggest(trial, k, spec) for k, spec in params.items()}
        cfg = config(sampled)
        scen = validation_scenarios(cfg.eval.episodes, cfg.make_task())
        trial.set_user_attr("validation_seeds", [s for s, _ in scen])
        reporter = ValidationReporter(trial)
        targets, excs = [], []
        for seed in run_seeds:
            best = run(cfg, out / "trials" / f"trial_{trial.number:05d}" / f"seed{seed}",
                       seed, reporter)
            targets.append(float(best["target"]))
            excs.append(float(best["exceedance"]))
        _set_constraint(trial, max(excs))
        trial.set_user_attr("seeds", run_seeds)
        trial.set_user_attr("targets", targets)
        return float(np.mean(targets))

    def export(best: Any, study: Any, command: str) -> tuple[str, str]:
        sampled = {k: best.params[k] for k in params if k in best.params}
        cfg = config(sampled, full=True)
        head = (f"# Best trial #{best.number} of Optuna study {study.study_name!r} "
                f"({task_name}, {algo}): validation target {best.value:.6g} after "
                f"{steps} steps per seed.\n# Base: {base.source}; the full timesteps of "
                f"the base. Train with: ride-env train --config THIS_FILE\n")
        return "best_train.yaml", head + cfg.to_yaml()

    def reevaluate(best: Any, n: int) -> dict[str, Any]:
        """The best trial's config trained again, as in the study, with ``n`` training
        seeds it did not use; each seed's best validation model's target."""
        sampled = {k: best.params[k] for k in params if k in best.params}
        cfg = config(sampled)
        fresh: list[int] = []
        k = 0
        while len(fresh) < n:
            s = REEVAL_TRAIN_SEED + k * cfg.n_envs
            k += 1
            if all(abs(s - t) >= cfg.n_envs for t in run_seeds):  # disjoint env seeds
                fresh.append(s)
        import tempfile

        # a folder of this worker's own: two workers sharing --out may re-evaluate at once
        (out / "reeval").mkdir(parents=True, exist_ok=True)
        where = Path(tempfile.mkdtemp(prefix=f"trial_{best.number:05d}_", dir=out / "reeval"))
        targets, excs = [], []
        for seed in fresh:
            b = run(cfg, where / f"seed{seed}", seed)
            targets.append(float(b["target"]))
            excs.append(float(b["exceedance"]))
        return {"kind": f"{algo}: the best trial's config retrained with other seeds",
                "target_metric": cfg.make_task().target_metric, "timesteps": steps,
                "run_dirs": [str(where / f"seed{s}") for s in fresh],
                "seeds": fresh, "target": targets, "target_summary": _summary(targets),
                "exceedance": excs,
                "within_tuning_limit": [e <= TUNING_EXCEEDANCE_LIMIT for e in excs]}

    return objective, export, reevaluate
