"""Training of learned damper policies: PPO, SAC and TD3 (Stable-Baselines3) on the ride tasks.

Configuration
-------------
A :class:`TrainConfig` is one resolved run (one algorithm, one task). The shipped files
``configs/train/<Task>.yaml`` hold every algorithm of a task: top-level keys apply to all,
``algos.<algo>`` holds what is specific to one, and ``algo`` is the default::

    env: SeatDamper                  # task name or id (ride_env/SeatDamper-v0)
    algo: ppo                        # the default of --algo
    seed: 0
    env_kwargs: {full_state: true}   # RideTask field changes (make_task)
    normalize: {norm_obs: true, norm_reward: true, clip_obs: 10.0}   # VecNormalize
    eval: {freq_steps: 100000, episodes: 30}
    checkpoint_freq_steps: 100000
    policy: MlpPolicy
    algos:
      ppo:
        n_envs: 16
        timesteps: 2000000
        policy_kwargs: {net_arch: [128, 128], activation_fn: tanh, log_std_init: -0.5}
        hyperparams: {learning_rate: 3.0e-4, n_steps: 512, batch_size: 1024, ...}
      sac: {...}

A mapping in a section (``hyperparams``, ``normalize``, ...) is merged key by key into the
top-level one. Loading is strict: an unknown key, a wrong type or an out-of-range value
raises :class:`~ride_env.config.ConfigError` (a ``ValueError``) naming the file, the key
path, the value and what is allowed. ``hyperparams`` go to the SB3 constructor
(``learning_rate`` and, for PPO, ``clip_range`` may be ``lin_<v>``: a linear decay from v
to 0); TD3's ``action_noise_std`` becomes a ``NormalActionNoise``. ``normalize.gamma``
defaults to ``hyperparams.gamma``. A resolved config (``train_config.yaml`` of a run) is
the same format without ``algos``.

An optional ``constraint`` block (:class:`ride_env_agents.constrained.ConstraintConfig`) poses the
benchmark's stroke rule as a constraint::

    constraint: {exceedance_limit: 0.004, lambda_init: 0.0, lambda_lr: 0.05,
                 lambda_max: 10.0, cost_scale: 100.0, update_freq_steps: null}

The reward becomes r − λ·cost_scale·c (c: the step's largest fraction over the dampers of
physics samples beyond the usable stroke; the wrapper sits inside ``VecNormalize``), and
λ follows dual ascent on the mean cost after every PPO rollout (SAC/TD3: every
``update_freq_steps``, null resolving to 16384). λ is logged (``constraint/lambda``,
``constraint/cost``), recorded with every validation and in ``evaluations.json`` and
``meta.json`` (``constraint.updates``), and kept in every checkpoint's ``state.json``.

Training
--------
:func:`train` trains on the batched :class:`~ride_env.envs.sb3.RideSB3VecEnv` (training
seeds ``seed .. seed + n_envs - 1``) inside ``VecNormalize``, evaluates every
``eval.freq_steps`` on the **validation** roads (:func:`~ride_env.envs.validation_scenarios`,
never the held-out evaluation roads) and keeps the model with the lowest mean target
metric of the task (``task.target_metric``: ``a_wz_m_s2`` for SeatDamper, ``a_v_m_s2``
otherwise) among those within the benchmark's stroke rule (no damper beyond its usable
stroke more than 0.5 % of the time; any model within it ranks before every model beyond
it). Output directory::

    out_dir/
      policy.json, policy.safetensors,       the shipped artefact: the BEST validation model
        vecnormalize.json                    (ride_env_agents.policies' format, nothing pickled)
      model.zip, vecnormalize.pkl            the same model as SB3 zip + pickle (trusted
                                             files only: load_run, fine-tuning)
      last_model.zip, last_vecnormalize.pkl  the model at the end of training
      best/                                  the same files as above, metrics.json
      checkpoints/step_<N>/                  model.zip, vecnormalize.pkl, replay_buffer.pkl
                                             (SAC/TD3, latest checkpoint only), state.json
      evaluations.json                       validation history: steps, metrics, best
      train_config.yaml                      the resolved config (effective algo, seed, steps)
      meta.json                              wall clock, steps/s, versions, command, metrics
      tensorboard/<ALGO>_1/                  SB3 scalars and eval/* (validation means)

Every file is written atomically; a checkpoint is complete once its ``state.json``
(written last) exists, and ``meta.json`` (written last) marks a finished run. Validation
and checkpoints happen at the first vectorised step at or past each multiple of their
frequency. PPO collects whole rollouts (``n_envs × n_steps``), so it may end up to one
rollout past ``timesteps`` (SB3's behaviour); the steps reached are in ``meta.json``.

Resuming
--------
An interrupted run (Ctrl-C writes a checkpoint first; a killed one has its latest
complete checkpoint) continues with ``resume=True`` (``ride-env train ... --resume``): the
model, the VecNormalize statistics, the replay buffer (SAC/TD3), the validation history
and the best model (and the constraint's λ) are restored, and training continues to the
target ``timesteps`` (which may be raised to extend a finished run; the final state is
always checkpointed).
The config must be the one of the checkpoint except ``timesteps``,
``checkpoint_freq_steps`` and ``eval.freq_steps``. Without a checkpoint a resumed run
starts afresh.

A resumed run is **not bit-identical** to an uninterrupted one: the training envs start
new episodes (the interrupted ones and a PPO rollout in progress are lost) from seeds
derived from (seed, checkpoint step), torch's generator is re-seeded from the same
derived seed, and SB3's episode statistics restart. It is reproducible: resuming from the
same checkpoint gives the same run.
"""

from __future__ import annotations

import dataclasses
import difflib
import io
import json
import math
import pickle
import platform
import shlex
import shutil
import subprocess
import sys
import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import yaml

from ride_env._io import atomic_write_bytes, atomic_write_json, atomic_write_text
from ride_env.config import ConfigError, config_dir
from ride_env.envs.core import RideBatch
from ride_env.envs.scenarios import VALIDATION_SEED_BASE, validation_scenarios
from ride_env.envs.tasks import OBSERVATION_VERSIONS, TASKS, RideTask, make_task
from ride_env.metrics import A_V, A_WX, A_WZ, REWARD, TRAILER_A_WZ

if TYPE_CHECKING:
    from stable_baselines3.common.base_class import BaseAlgorithm
    from stable_baselines3.common.vec_env import VecNormalize

    from ride_env_agents.constrained import ConstraintConfig, StrokeConstraint

__all__ = [
    "ACTIVATIONS",
    "ALGOS",
    "METRICS",
    "EvalConfig",
    "LinearDecay",
    "NormalizeConfig",
    "TrainConfig",
    "default_config_path",
    "evaluate_on_validation",
    "load_run",
    "load_train_config",
    "rl_zoo3_hyperparams",
    "rl_zoo3_yaml",
    "task_name",
    "train",
]

#: The algorithms (Stable-Baselines3 classes PPO, SAC, TD3).
ALGOS = ("ppo", "sac", "td3")
#: Activation names of ``policy_kwargs.activation_fn`` -> ``torch.nn`` class names.
ACTIVATIONS = {"tanh": "Tanh", "relu": "ReLU", "elu": "ELU", "leaky_relu": "LeakyReLU",
               "gelu": "GELU", "silu": "SiLU"}
#: The ISO 2631-1 weighted RMS metrics evaluated on the validation roads (m/s²).
METRICS = (A_WZ.key, A_V.key, TRAILER_A_WZ.key, A_WX.key)
POLICIES = ("MlpPolicy",)
OFF_POLICY = ("sac", "td3")

# --------------------------------------------------------------------------- checkers
# A checker takes (value, key path) and returns the normalised value or raises ConfigError.
Checker = Callable[[Any, str], Any]


def _hint(key: str, allowed: Iterable[str]) -> str:
    close = difflib.get_close_matches(str(key), list(allowed), n=1, cutoff=0.6)
    return f" Did you mean {close[0]!r}?" if close else ""


def _bad(path: str, value: Any, allowed: str) -> ConfigError:
    return ConfigError(f"{path}: {value!r} is not allowed; {allowed}")


def _check_keys(raw: Mapping[str, Any], allowed: Iterable[str], path: str) -> None:
    allowed = list(allowed)
    for key in raw:
        if key not in allowed:
            where = f"{path}.{key}" if path else str(key)
            raise ConfigError(f"{where}: unknown key; allowed: {', '.join(allowed)}."
                              + _hint(key, allowed))


def _as_number(v: Any) -> float | None:
    if isinstance(v, bool):
        return None
    if isinstance(v, int | float):
        return float(v)
    if isinstance(v, str):
        try:
            return float(v)
        except ValueError:
            return None
    return None


def _float(lo: float | None = None, hi: float | None = None, lo_open: bool = False,
           hi_open: bool = False) -> Checker:
    lo_s = "" if lo is None else f"{'>' if lo_open else '>='} {lo:g}"
    hi_s = "" if hi is None else f"{'<' if hi_open else '<='} {hi:g}"
    rule = "must be a number" + (" " if lo_s or hi_s else "") + " and ".join(
        s for s in (lo_s, hi_s) if s)

    def check(v: Any, path: str) -> float:
        x = _as_number(v)
        if x is None or not math.isfinite(x):
            raise _bad(path, v, rule)
        if lo is not None and (x <= lo if lo_open else x < lo):
            raise _bad(path, v, rule)
        if hi is not None and (x >= hi if hi_open else x > hi):
            raise _bad(path, v, rule)
        return x
    return check


def _int(lo: int | None = None, hi: int | None = None, exclude: tuple[int, ...] = ()) -> Checker:
    rule = "must be a whole number" + (f" >= {lo}" if lo is not None else "") + (
        f" and <= {hi}" if hi is not None else "") + (
        f" other than {', '.join(map(str, exclude))}" if exclude else "")

    def check(v: Any, path: str) -> int:
        x = _as_number(v)
        if x is None or not math.isfinite(x) or not x.is_integer():
            raise _bad(path, v, rule)
        n = int(x)
        if (lo is not None and n < lo) or (hi is not None and n > hi) or n in exclude:
            raise _bad(path, v, rule)
        return n
    return check


def _bool(v: Any, path: str) -> bool:
    if not isinstance(v, bool):
        raise _bad(path, v, "must be true or false")
    return v


def _choice(*allowed: str) -> Checker:
    def check(v: Any, path: str) -> str:
        if v not in allowed:
            raise _bad(path, v, f"allowed: {', '.join(allowed)}." + _hint(str(v), allowed))
        return str(v)
    return check


def _optional(inner: Checker) -> Checker:
    def check(v: Any, path: str) -> Any:
        return None if v is None else inner(v, path)
    return check


def _schedule(v: Any, path: str) -> float | str:
    """A positive number, or ``lin_<v>``: linear decay from v to 0 over the training."""
    rule = "must be a number > 0 or 'lin_<initial value>' (linear decay to 0)"
    if isinstance(v, str) and v.startswith("lin_"):
        x = _as_number(v[4:])
        if x is None or not (math.isfinite(x) and x > 0):
            raise _bad(path, v, rule)
        return f"lin_{x:g}"
    x = _as_number(v)
    if x is None or not (math.isfinite(x) and x > 0):
        raise _bad(path, v, rule)
    return x


def _auto_or(inner: Checker, prefix_ok: bool = False) -> Checker:
    def check(v: Any, path: str) -> Any:
        if v == "auto" or (prefix_ok and isinstance(v, str) and v.startswith("auto_")
                           and (_as_number(v[5:]) or 0) > 0):
            return v
        try:
            return inner(v, path)
        except ConfigError:
            extra = " or 'auto_<initial value>'" if prefix_ok else ""
            raise _bad(path, v, f"must be 'auto'{extra} or a number > 0") from None
    return check


def _net_arch(heads: tuple[str, str]) -> Checker:
    rule = (f"must be a list of layer widths, e.g. [128, 128], or a mapping "
            f"{{{heads[0]}: [...], {heads[1]}: [...]}}")

    def widths(v: Any, path: str) -> list[int]:
        if not isinstance(v, list | tuple) or not v:
            raise _bad(path, v, rule)
        return [_int(1)(w, f"{path}[{i}]") for i, w in enumerate(v)]

    def check(v: Any, path: str) -> Any:
        if isinstance(v, Mapping):
            _check_keys(v, heads, path)
            return {k: widths(w, f"{path}.{k}") for k, w in v.items()}
        return widths(v, path)
    return check


_LR = _schedule
_GAMMA = _float(0.0, 1.0, lo_open=True)
_DEVICE = _choice("cpu", "cuda", "auto")
_OFF_COMMON: dict[str, Checker] = {
    "learning_rate": _LR, "buffer_size": _int(1), "learning_starts": _int(0),
    "batch_size": _int(1), "tau": _float(0.0, 1.0, lo_open=True), "gamma": _GAMMA,
    "train_freq": _int(1), "gradient_steps": _int(-1, exclude=(0,)), "device": _DEVICE,
}
#: Allowed ``hyperparams`` per algorithm (SB3 constructor arguments) and their checks.
HYPERPARAMS: dict[str, dict[str, Checker]] = {
    "ppo": {
        "learning_rate": _LR, "n_steps": _int(1), "batch_size": _int(1), "n_epochs": _int(1),
        "gamma": _GAMMA, "gae_lambda": _float(0.0, 1.0), "clip_range": _schedule,
        "clip_range_vf": _optional(_float(0.0, lo_open=True)),
        "normalize_advantage": _bool, "ent_coef": _float(0.0), "vf_coef": _float(0.0),
        "max_grad_norm": _float(0.0, lo_open=True), "use_sde": _bool,
        "sde_sample_freq": _int(-1), "target_kl": _optional(_float(0.0, lo_open=True)),
        "device": _DEVICE,
    },
    "sac": {
        **_OFF_COMMON, "ent_coef": _auto_or(_float(0.0, lo_open=True), prefix_ok=True),
        "target_update_interval": _int(1), "target_entropy": _auto_or(_float()),
        "use_sde": _bool, "sde_sample_freq": _int(-1),
    },
    "td3": {
        **_OFF_COMMON, "policy_delay": _int(1), "target_policy_noise": _float(0.0),
        "target_noise_clip": _float(0.0), "action_noise_std": _float(0.0),
    },
}
_ACT = _choice(*ACTIVATIONS)
#: Allowed ``policy_kwargs`` per algorithm.
POLICY_KWARGS: dict[str, dict[str, Checker]] = {
    "ppo": {"net_arch": _net_arch(("pi", "vf")), "activation_fn": _ACT,
            "log_std_init": _float(), "ortho_init": _bool},
    "sac": {"net_arch": _net_arch(("pi", "qf")), "activation_fn": _ACT,
            "log_std_init": _float(), "n_critics": _int(1)},
    "td3": {"net_arch": _net_arch(("pi", "qf")), "activation_fn": _ACT, "n_critics": _int(1)},
}
# env_kwargs that a training config may not set (identity of the task, or not YAML-able)
_FIXED_TASK_FIELDS = ("name", "dampers", "events", "description")


# --------------------------------------------------------------------------- config


@dataclass(frozen=True)
class NormalizeConfig:
    """``VecNormalize`` settings (observations and rewards; gamma of the return estimate)."""

    norm_obs: bool = True
    norm_reward: bool = True
    clip_obs: float = 10.0
    #: None: the algorithm's ``hyperparams.gamma`` (resolved on loading)
    gamma: float | None = None


@dataclass(frozen=True)
class EvalConfig:
    """Validation during training: every ``freq_steps`` timesteps (0: only at the end),
    ``episodes`` validation episodes (30 cover every road × load × speed once); the kept
    model is the best one whose largest damper is beyond its usable stroke at most
    ``exceedance_limit`` of the time (default the benchmark's 0.005; 0.004 keeps the
    tuning's margin)."""

    freq_steps: int = 100_000
    episodes: int = 30
    exceedance_limit: float = 0.005


_NORMALIZE_CHECKS: dict[str, Checker] = {"norm_obs": _bool, "norm_reward": _bool,
                                         "clip_obs": _float(0.0, lo_open=True),
                                         "gamma": _GAMMA}
_EVAL_CHECKS: dict[str, Checker] = {"freq_steps": _int(0), "episodes": _int(1),
                                    "exceedance_limit": _float(0.0, 1.0, lo_open=True)}
#: Allowed keys of the ``constraint`` block (:class:`ride_env_agents.constrained.ConstraintConfig`).
CONSTRAINT_CHECKS: dict[str, Checker] = {
    "exceedance_limit": _float(0.0, 1.0, lo_open=True), "lambda_init": _float(0.0),
    "lambda_lr": _float(0.0, lo_open=True), "lambda_max": _float(0.0),
    "cost_scale": _float(0.0, lo_open=True), "update_freq_steps": _optional(_int(1)),
}


def task_name(env: str) -> str:
    """The task name of a task name or env id (``ride_env/SeatDamper-v0`` -> ``SeatDamper``)."""
    name = env
    if isinstance(env, str) and env.startswith("ride_env/") and env[-3:] in ("-v0", "-v1"):
        name = env[len("ride_env/"):-3]
    if name not in TASKS:
        from ride_env.envs import ENV_IDS

        allowed = [*TASKS, *ENV_IDS]
        raise ConfigError(f"env: {env!r} is not allowed; allowed: {', '.join(allowed)}."
                          + _hint(str(env), allowed))
    return name


def _task_changes(env_kwargs: Mapping[str, Any]) -> dict[str, Any]:
    """env_kwargs as make_task keywords (an ``overrides`` mapping -> (key, value) pairs)."""
    out = dict(env_kwargs)
    if isinstance(out.get("overrides"), Mapping):
        out["overrides"] = tuple(out["overrides"].items())
    return out


def _check_env_kwargs(env: str, kw: Any, path: str) -> dict[str, Any]:
    if not isinstance(kw, Mapping):
        raise _bad(path, kw, "must be a mapping of RideTask fields, e.g. {full_state: true}")
    base = TASKS[env]
    allowed = [f.name for f in dataclasses.fields(RideTask) if f.name not in _FIXED_TASK_FIELDS]
    _check_keys(kw, allowed, path)
    out: dict[str, Any] = {}
    for key, value in kw.items():
        p = f"{path}.{key}"
        default = getattr(base, key)
        if key == "observation_version":
            out[key] = _int(0, max(OBSERVATION_VERSIONS))(value, p)
        elif isinstance(default, bool) or key == "exact_road":
            out[key] = value if (value is None and key == "exact_road") else _bool(value, p)
        elif isinstance(default, int | float):
            out[key] = _float()(value, p)
        elif isinstance(default, str):
            if not isinstance(value, str):
                raise _bad(p, value, "must be text")
            out[key] = value
        elif key == "overrides":
            if not isinstance(value, Mapping):
                raise _bad(p, value, "must be a mapping of dotted config keys to values")
            out[key] = dict(value)
        else:  # tuples: roads, loads, speed_range_m_s
            if not isinstance(value, list | tuple):
                raise _bad(p, value, f"must be a list like {list(default)!r}")
            out[key] = [_float()(v, f"{p}[{i}]") if key in ("speed_range_m_s",
                                                              "reward_weights") else v
                        for i, v in enumerate(value)]
    try:
        make_task(env, **_task_changes(out))
    except (ValueError, TypeError) as exc:
        raise ConfigError(f"{path}: {exc}") from None
    return out


def _check_fields(v: dict[str, Any], paths: Mapping[str, str]) -> dict[str, Any]:
    """Validate and normalise TrainConfig field values; ``paths`` map field (or
    ``field.key``) to the key path to report (the default is the field name itself)."""
    def at(key: str) -> str:
        return paths.get(key, key)

    out: dict[str, Any] = {}
    out["algo"] = _choice(*ALGOS)(v["algo"], at("algo"))
    algo = out["algo"]
    try:
        out["env"] = task_name(v["env"])
    except ConfigError:
        raise _bad(at("env"), v["env"], "allowed: " + ", ".join(TASKS) + " (or their ids "
                   "ride_env/<task>-v0, -v1)." + _hint(str(v["env"]), TASKS)) from None
    out["n_envs"] = _int(1)(v["n_envs"], at("n_envs"))
    out["timesteps"] = _int(1)(v["timesteps"], at("timesteps"))
    out["seed"] = _int(0)(v["seed"], at("seed"))
    out["checkpoint_freq_steps"] = _int(0)(v["checkpoint_freq_steps"],
                                           at("checkpoint_freq_steps"))
    out["policy"] = _choice(*POLICIES)(v["policy"], at("policy"))
    kw = v["env_kwargs"]
    if (isinstance(v["env"], str) and v["env"].endswith("-v1") and isinstance(kw, Mapping)
            and "observation_version" not in kw):  # the -v1 id: Markov observations
        kw = {**kw, "observation_version": 1}
    out["env_kwargs"] = _check_env_kwargs(out["env"], kw, at("env_kwargs"))
    out["residual"] = None
    if v.get("residual") is not None:
        from ride_env_agents.residual import check_residual

        try:
            out["residual"] = check_residual(v["residual"])
        except ValueError as exc:
            raise ConfigError(f"{at('residual')}: {exc}") from None

    def sub(name: str, checks: Mapping[str, Checker], what: str) -> dict[str, Any]:
        raw = v[name]
        if dataclasses.is_dataclass(raw):
            raw = dataclasses.asdict(raw)  # type: ignore[arg-type]
        if not isinstance(raw, Mapping):
            raise _bad(at(name), raw, f"must be a mapping of {what}")
        _check_keys(raw, checks, at(name))
        return {k: checks[k](x, paths.get(f"{name}.{k}", f"{at(name)}.{k}"))
                for k, x in raw.items() if not (name in ("normalize", "constraint")
                                                and x is None)}

    hp = sub("hyperparams", HYPERPARAMS[algo], f"{algo.upper()} arguments")
    out["hyperparams"] = hp
    out["policy_kwargs"] = sub("policy_kwargs", POLICY_KWARGS[algo], "policy arguments")
    norm = sub("normalize", _NORMALIZE_CHECKS, "VecNormalize settings")
    gamma = hp.get("gamma", 0.99)
    if "gamma" in norm and norm["gamma"] != gamma:
        raise _bad(paths.get("normalize.gamma", f"{at('normalize')}.gamma"), norm["gamma"],
                   f"the reward normaliser must discount like the algorithm (hyperparams.gamma "
                   f"= {gamma!r}); omit it to use that")
    norm.setdefault("gamma", gamma)
    out["normalize"] = NormalizeConfig(**norm)
    out["eval"] = EvalConfig(**sub("eval", _EVAL_CHECKS, "validation settings"))
    out["constraint"] = None
    if v.get("constraint") is not None:
        from ride_env_agents.constrained import OFF_POLICY_UPDATE_STEPS, ConstraintConfig

        con = sub("constraint", CONSTRAINT_CHECKS, "constraint settings (exceedance_limit, "
                  "lambda_init, lambda_lr, lambda_max, cost_scale, update_freq_steps)")
        c = ConstraintConfig(**con)
        if c.lambda_init > c.lambda_max:
            raise _bad(paths.get("constraint.lambda_init", f"{at('constraint')}.lambda_init"),
                       c.lambda_init, f"must not exceed lambda_max ({c.lambda_max!r})")
        if algo in OFF_POLICY and c.update_freq_steps is None:  # no rollouts to follow
            c = dataclasses.replace(c, update_freq_steps=OFF_POLICY_UPDATE_STEPS)
        out["constraint"] = c

    # cross-field rules
    if out["seed"] + out["n_envs"] > VALIDATION_SEED_BASE:
        raise _bad(at("seed"), out["seed"], f"the training seeds seed .. seed + n_envs - 1 must "
                   f"lie below the validation seeds ({VALIDATION_SEED_BASE})")
    if algo == "ppo":
        n_steps, bs = hp.get("n_steps", 2048), hp.get("batch_size", 64)
        rollout = n_steps * out["n_envs"]
        if rollout < 2:
            raise _bad(paths.get("hyperparams.n_steps", at("hyperparams") + ".n_steps"),
                       n_steps, "the rollout n_steps × n_envs must hold at least 2 steps")
        if rollout % bs:
            raise _bad(paths.get("hyperparams.batch_size", at("hyperparams") + ".batch_size"),
                       bs, f"must divide the rollout n_steps × n_envs = {n_steps} × "
                           f"{out['n_envs']} = {rollout}")
    else:
        if hp.get("batch_size", 256) > hp.get("buffer_size", 1_000_000):
            raise _bad(paths.get("hyperparams.batch_size", at("hyperparams") + ".batch_size"),
                       hp["batch_size"], f"must not exceed buffer_size ({hp['buffer_size']})")
    return out


@dataclass(frozen=True)
class TrainConfig:
    """One training run, validated on construction (also by ``dataclasses.replace``).

    Attributes:
        algo: ``ppo``, ``sac`` or ``td3``.
        env: task name (an id ``ride_env/<task>-v0`` is accepted and stored as the name).
        n_envs: parallel environments of the batched SB3 env.
        timesteps: total environment steps to train (summed over the envs).
        seed: seed of the training envs (member i: seed + i), of torch and of SB3.
        env_kwargs: RideTask field changes (``full_state``, ``episode_s``, ...).
        normalize: VecNormalize settings.
        eval: validation settings.
        checkpoint_freq_steps: steps between checkpoints (0: only the final one).
        policy: SB3 policy name (``MlpPolicy``).
        policy_kwargs: ``net_arch``, ``activation_fn`` (a name of :data:`ACTIVATIONS`),
            ``log_std_init``, ...
        hyperparams: SB3 constructor arguments (see :data:`HYPERPARAMS`).
        residual: None, or a residual policy on top of a classical controller
            (:mod:`ride_env_agents.residual`): ``{family, params, scale}``; the agent's action is
            then the correction, and its observation gets the base action appended.
        constraint: None, or the stroke rule as a constraint
            (:class:`ride_env_agents.constrained.ConstraintConfig`; a mapping is accepted): the
            reward is shaped by a Lagrange multiplier on the exceedance fraction.
        source: the file it was loaded from (informative; not compared).
    """

    algo: str
    env: str
    n_envs: int
    timesteps: int
    seed: int = 0
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    normalize: NormalizeConfig = field(default_factory=NormalizeConfig)
    eval: EvalConfig = field(default_factory=EvalConfig)
    checkpoint_freq_steps: int = 100_000
    policy: str = "MlpPolicy"
    policy_kwargs: dict[str, Any] = field(default_factory=dict)
    hyperparams: dict[str, Any] = field(default_factory=dict)
    residual: dict[str, Any] | None = None
    constraint: ConstraintConfig | None = None
    source: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        values = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
                  if f.name != "source"}
        for key, val in _check_fields(values, {}).items():
            object.__setattr__(self, key, val)

    @property
    def env_id(self) -> str:
        """The Gymnasium id of the task (``-v1`` with ``observation_version: 1`` on a task
        whose preset has version 0; the preview tasks have version 1 at ``-v0``)."""
        preset = TASKS[self.env].observation_version
        v1 = int(self.env_kwargs.get("observation_version", preset)) == 1 and preset == 0
        return f"ride_env/{self.env}-v{int(v1)}"

    def make_task(self) -> RideTask:
        """The task with ``env_kwargs`` applied."""
        return make_task(self.env, **_task_changes(self.env_kwargs))

    def to_dict(self) -> dict[str, Any]:
        """The resolved config as plain YAML/JSON types (the format :meth:`from_dict` reads)."""
        return {
            "algo": self.algo, "env": self.env, "n_envs": self.n_envs,
            "timesteps": self.timesteps, "seed": self.seed,
            "env_kwargs": _plain(self.env_kwargs),
            "normalize": dataclasses.asdict(self.normalize),
            "eval": dataclasses.asdict(self.eval),
            "checkpoint_freq_steps": self.checkpoint_freq_steps, "policy": self.policy,
            "policy_kwargs": _plain(self.policy_kwargs),
            "hyperparams": _plain(self.hyperparams),
            **({"residual": _plain(self.residual)} if self.residual else {}),
            **({"constraint": self.constraint.to_dict()} if self.constraint else {}),
        }

    def to_yaml(self) -> str:
        """The resolved config as YAML."""
        return _dump_yaml(self.to_dict())

    @classmethod
    def from_dict(cls, raw: Mapping[str, Any], algo: str | None = None,
                  source: str = "") -> TrainConfig:
        """A config from a (multi-algorithm or resolved) mapping; ``algo`` picks the section
        (default: the mapping's ``algo``)."""
        values, paths = _merge(raw, algo)
        checked = _check_fields(values, paths)
        return cls(**checked, source=source)


_TOP_KEYS = ("algo", "env", "n_envs", "timesteps", "seed", "env_kwargs", "normalize", "eval",
             "checkpoint_freq_steps", "policy", "policy_kwargs", "hyperparams", "residual",
             "constraint", "algos")
_SECTION_KEYS = tuple(k for k in _TOP_KEYS if k not in ("algo", "env", "algos"))
_MAPPING_FIELDS = ("env_kwargs", "normalize", "eval", "policy_kwargs", "hyperparams",
                   "constraint")
_DEFAULTS: dict[str, Any] = {"seed": 0, "env_kwargs": {}, "normalize": {}, "eval": {},
                             "checkpoint_freq_steps": 100_000, "policy": "MlpPolicy",
                             "policy_kwargs": {}, "hyperparams": {}, "residual": None,
                             "constraint": None}


def _merge(raw: Mapping[str, Any], algo: str | None) -> tuple[dict[str, Any], dict[str, str]]:
    if not isinstance(raw, Mapping):
        raise ConfigError(f"<root>: expected a mapping, got {raw!r}")
    _check_keys(raw, _TOP_KEYS, "")
    if algo is not None:
        _choice(*ALGOS)(algo, "--algo")
    chosen = algo if algo is not None else raw.get("algo")
    if chosen is None:
        raise ConfigError("algo: missing (ppo, sac or td3)")
    _choice(*ALGOS)(chosen, "algo")
    values: dict[str, Any] = {"algo": chosen}
    paths: dict[str, str] = {"algo": "--algo" if algo is not None else "algo"}

    def put(key: str, val: Any, path: str) -> None:
        if key in _MAPPING_FIELDS and isinstance(val, Mapping) and isinstance(
                values.get(key), Mapping):
            merged = dict(values[key])
            for k, x in val.items():
                merged[k] = x
                paths[f"{key}.{k}"] = f"{path}.{k}"
            values[key] = merged
        else:
            values[key] = dict(val) if isinstance(val, Mapping) else val
            if isinstance(val, Mapping):
                for k in val:
                    paths[f"{key}.{k}"] = f"{path}.{k}"
        paths[key] = path

    for key, val in raw.items():
        if key not in ("algo", "algos"):
            put(key, val, key)
    sections = raw.get("algos")
    if sections is not None:
        if not isinstance(sections, Mapping):
            raise _bad("algos", sections, "must be a mapping algo -> settings")
        for name in sections:
            if name not in ALGOS:
                raise ConfigError(f"algos.{name}: unknown algorithm; allowed: "
                                  f"{', '.join(ALGOS)}." + _hint(str(name), ALGOS))
        if chosen not in sections:
            raise ConfigError(f"algos: no section for {chosen!r}; this file has "
                              f"{', '.join(sections) or 'none'}")
        sec = sections[chosen]
        if not isinstance(sec, Mapping):
            raise _bad(f"algos.{chosen}", sec, "must be a mapping of settings")
        _check_keys(sec, _SECTION_KEYS, f"algos.{chosen}")
        for key, val in sec.items():
            put(key, val, f"algos.{chosen}.{key}")
    elif raw.get("algo") is not None and raw["algo"] != chosen:
        raise ConfigError(f"--algo: {chosen!r} is not allowed; this file is a resolved "
                          f"{raw['algo']!r} config without 'algos' sections")
    for key in ("env", "n_envs", "timesteps"):
        if key not in values:
            raise ConfigError(f"{key}: missing" + (f" (neither at the top level nor in "
                                                   f"algos.{chosen})" if sections else ""))
    for key, default in _DEFAULTS.items():
        values.setdefault(key, default)
    return values, paths


def _plain(obj: Any) -> Any:
    if isinstance(obj, Mapping):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_plain(v) for v in obj]
    return obj


class _Dumper(yaml.SafeDumper):
    """Block mappings, flow lists, Python expressions (rl-zoo3 evaluates them) in double
    quotes."""


def _str_representer(dumper: yaml.SafeDumper, s: str) -> yaml.ScalarNode:
    style = '"' if s.startswith(("dict(", "{")) else None
    return dumper.represent_scalar("tag:yaml.org,2002:str", s, style=style)


def _list_representer(dumper: yaml.SafeDumper, v: list[Any]) -> yaml.SequenceNode:
    return dumper.represent_sequence("tag:yaml.org,2002:seq", v, flow_style=True)


_Dumper.add_representer(str, _str_representer)
_Dumper.add_representer(list, _list_representer)


def _dump_yaml(data: Any) -> str:
    return yaml.dump(data, Dumper=_Dumper, sort_keys=False, width=100, allow_unicode=True)


def default_config_path(env: str) -> Path:
    """The shipped training config of a task: ``configs/train/<Task>.yaml`` (in the
    repository, or the wheel's ``ride_env/_configs``)."""
    return config_dir() / "train" / f"{task_name(env)}.yaml"


def load_train_config(path: str | Path, algo: str | None = None) -> TrainConfig:
    """Load a training config from YAML (a task name loads the shipped file), strictly.

    ``algo`` selects the ``algos`` section (default: the file's ``algo``). Errors are
    :class:`~ride_env.config.ConfigError` naming the file and the key path.
    """
    p = Path(path)
    if p.suffix not in (".yaml", ".yml") and not p.exists():
        p = default_config_path(str(path))
    if not p.is_file():
        raise ConfigError(f"training config {str(path)!r} not found")
    try:
        raw = yaml.safe_load(p.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        raise ConfigError(f"{p}: not valid YAML: {exc}") from None
    try:
        return TrainConfig.from_dict(raw, algo=algo, source=str(p))
    except ConfigError as exc:
        raise ConfigError(f"{p}: {exc}") from None


# --------------------------------------------------------------------------- SB3 glue


class LinearDecay:
    """A learning-rate (or clip-range) schedule: ``value`` × progress remaining (1 -> 0)."""

    def __init__(self, value: float) -> None:
        self.value = float(value)

    def __call__(self, progress_remaining: float) -> float:
        return self.value * float(progress_remaining)

    def __repr__(self) -> str:
        return f"LinearDecay({self.value!r})"


def _algo_class(algo: str) -> type[BaseAlgorithm]:
    from stable_baselines3 import PPO, SAC, TD3

    return {"ppo": PPO, "sac": SAC, "td3": TD3}[algo]


def _sb3_kwargs(cfg: TrainConfig, n_act: int) -> tuple[dict[str, Any], dict[str, Any], str]:
    """(algorithm kwargs, policy kwargs, device) of a config."""
    import torch.nn as nn

    hp = dict(cfg.hyperparams)
    device = hp.pop("device", "cpu")
    for key in ("learning_rate", "clip_range"):
        if isinstance(hp.get(key), str):
            hp[key] = LinearDecay(float(hp[key][4:]))
    std = hp.pop("action_noise_std", None)
    if std is not None:
        from stable_baselines3.common.noise import NormalActionNoise

        hp["action_noise"] = NormalActionNoise(mean=np.zeros(n_act), sigma=std * np.ones(n_act))
    pk = {k: (dict(v) if isinstance(v, Mapping) else v) for k, v in cfg.policy_kwargs.items()}
    if "activation_fn" in pk:
        pk["activation_fn"] = getattr(nn, ACTIVATIONS[pk["activation_fn"]])
    return hp, pk, device


def evaluate_on_validation(model: Any, vecnorm: VecNormalize | None, task: RideTask,
                           episodes: int, residual: Mapping[str, Any] | None = None
                           ) -> dict[str, float]:
    """Mean ISO 2631-1 metrics (m/s²) and return of ``episodes`` validation episodes.

    The episodes are :func:`~ride_env.envs.validation_scenarios` (seeds from
    ``VALIDATION_SEED_BASE``), run in one batch by :func:`ride_env_agents.evaluation.rollout` with
    the deterministic policy (:class:`ride_env_agents.policies.ModelPolicy`: observations
    normalised by ``vecnorm``'s statistics, not updated; with ``residual``, a correction
    of that base law; sensor noise off), so training validates as the benchmark evaluates.
    Returns
    ``{metric: mean}`` for :data:`METRICS` and ``return`` (mean undiscounted episode return,
    unnormalised), ``target`` (the mean of ``task.target_metric``) and ``exceedance`` (the
    largest mean fraction of physics samples a damper spends beyond its usable stroke).
    """
    from ride_env_agents.evaluation import ControllerSpec, rollout
    from ride_env_agents.policies import ModelPolicy

    def build(core: RideBatch) -> ModelPolicy:
        res = None
        if residual:
            from ride_env_agents.residual import ResidualAction

            res = ResidualAction(core, residual)
        return ModelPolicy(model, vecnorm, res)

    spec = ControllerSpec("validation", build, full_state=task.full_state, kind="learned",
                          observation_version=task.observation_version)
    r = rollout(task, spec, validation_scenarios(episodes, task))
    out = {k: float(np.mean(r.metrics[k])) for k in METRICS}
    out["exceedance"] = max(float(np.mean(r.metrics[f"{e}_exceedance"])) for e in r.elements)
    out["return"] = float(np.mean(r.metrics[REWARD.key]) * task.episode_steps)
    out["target"] = out[task.target_metric]
    return out


def _model_bytes(model: Any) -> bytes:
    buf = io.BytesIO()
    model.save(buf)
    return buf.getvalue()


def _load_vecnormalize(path: Path, venv: Any) -> VecNormalize:
    vn = pickle.loads(path.read_bytes())
    vn.set_venv(venv)
    return vn


def _wrap(venv: Any, cfg: TrainConfig, constraint: StrokeConstraint | None = None) -> Any:
    """The training env of a config: the batched env, inside the residual wrapper if any,
    inside the stroke-cost wrapper if ``constraint`` (training only; VecNormalize goes
    around the result, so its reward normaliser sees the shaped reward while the cost is
    computed from the raw physics)."""
    if cfg.residual:
        from ride_env_agents.residual import ResidualVecEnv

        venv = ResidualVecEnv(venv, cfg.residual)
    if constraint is not None:
        from ride_env_agents.constrained import StrokeCostVecEnv

        venv = StrokeCostVecEnv(venv, constraint)
    return venv


def load_run(run_dir: str | Path, which: str = "model", n_envs: int = 1
             ) -> tuple[BaseAlgorithm, VecNormalize, TrainConfig]:
    """Reload a trained run: ``(model, vecnormalize, config)``.

    ``which``: ``model`` (the shipped best validation model), ``last_model`` (the end of
    training) or ``best/model``. The VecNormalize wraps a fresh ``RideSB3VecEnv`` of
    ``n_envs`` and is set for evaluation (``training=False``, ``norm_reward=False``).
    It unpickles the run's SB3 zip and VecNormalize pickle: trusted files only (a policy
    from elsewhere: :func:`ride_env_agents.policies.load_policy`, which unpickles nothing).
    """
    from ride_env.envs.sb3 import RideSB3VecEnv

    run = Path(run_dir)
    cfg = load_train_config(run / "train_config.yaml")
    stem = {"model": "vecnormalize", "last_model": "last_vecnormalize",
            "best/model": "best/vecnormalize"}
    if which not in stem:
        raise ValueError(f"which={which!r} is not allowed; allowed: {', '.join(stem)}")
    venv = _wrap(RideSB3VecEnv(n_envs, cfg.make_task()), cfg)
    vn = _load_vecnormalize(run / f"{stem[which]}.pkl", venv)
    vn.training = False
    vn.norm_reward = False
    model = _algo_class(cfg.algo).load(run / f"{which}.zip", env=vn, device="cpu")
    return model, vn, cfg


# --------------------------------------------------------------------------- the run


def _resume_seed(seed: int, n_envs: int, steps: int) -> int:
    """Seed of the training envs and torch after resuming at ``steps`` (below the
    validation seeds, deterministic in (seed, steps))."""
    state = np.random.SeedSequence([seed, steps]).generate_state(1, np.uint64)[0]
    return int(state % np.uint64(VALIDATION_SEED_BASE - n_envs))


def _ckpt_dirs(out: Path) -> list[Path]:
    """Complete checkpoints (with state.json), oldest first."""
    root = out / "checkpoints"
    if not root.is_dir():
        return []
    dirs = [d for d in root.glob("step_*") if (d / "state.json").is_file()]
    return sorted(dirs, key=lambda d: int(d.name.split("_")[1]))


def _config_diff(a: Mapping[str, Any], b: Mapping[str, Any], prefix: str = "") -> list[str]:
    out = []
    for key in sorted(set(a) | set(b)):
        p = f"{prefix}{key}"
        if p in ("timesteps", "checkpoint_freq_steps", "eval.freq_steps"):
            continue
        va, vb = a.get(key), b.get(key)
        if isinstance(va, Mapping) and isinstance(vb, Mapping):
            out += _config_diff(va, vb, p + ".")
        elif va != vb:
            out.append(f"{p}: checkpoint {va!r}, now {vb!r}")
    return out


def _versions() -> dict[str, str]:
    import gymnasium
    import stable_baselines3
    import torch

    import ride_env

    return {"ride_env": ride_env.__version__, "stable_baselines3": stable_baselines3.__version__,
            "torch": torch.__version__, "gymnasium": gymnasium.__version__,
            "numpy": np.__version__, "python": platform.python_version()}


def _git_commit() -> str | None:
    try:
        r = subprocess.run(["git", "rev-parse", "HEAD"], cwd=Path(__file__).resolve().parent,
                           capture_output=True, text=True, timeout=5)
    except (OSError, subprocess.SubprocessError):
        return None
    return (r.stdout.strip() or None) if r.returncode == 0 else None


def _rank(m: Mapping[str, Any], limit: float | None = None) -> tuple[bool, float]:
    """Model selection: within the stroke rule first (``limit``, default the benchmark's
    :data:`ride_env_agents.evaluation.STROKE_EXCEEDANCE_LIMIT`), then the target."""
    from ride_env_agents.evaluation import STROKE_EXCEEDANCE_LIMIT

    lim = STROKE_EXCEEDANCE_LIMIT if limit is None else limit
    return (m.get("exceedance", 0.0) > lim, m["target"])


class _Run:
    """State of one training session (validation history, best model, checkpoints)."""

    def __init__(self, cfg: TrainConfig, out: Path, progress: bool) -> None:
        self.cfg, self.out, self.show_progress = cfg, out, progress
        self.task = cfg.make_task()
        self.evaluations: list[dict[str, Any]] = []
        self.best: dict[str, Any] | None = None
        self.wall_before_s = 0.0
        self.t0 = time.perf_counter()
        self.start_steps = 0
        self.resumed_from: int | None = None
        self.last_eval = -1
        self.last_ckpt = -1
        self.bar: Any = None
        self.constraint: StrokeConstraint | None = None
        if cfg.constraint is not None:
            from ride_env_agents.constrained import StrokeConstraint

            self.constraint = StrokeConstraint(cfg.constraint)

    # ---------------------------------------------------------------- validation
    def evaluate(self, model: Any, steps: int) -> dict[str, Any]:
        vecnorm = model.get_vec_normalize_env()
        m = evaluate_on_validation(model, vecnorm, self.task, self.cfg.eval.episodes,
                                   residual=self.cfg.residual)
        rec = {"steps": int(steps), "wall_clock_s": self.wall_clock_s(), **m}
        if self.constraint is not None:
            rec["constraint_lambda"] = self.constraint.value
        self.evaluations.append(rec)
        self.last_eval = steps
        lim = self.cfg.eval.exceedance_limit
        if self.best is None or _rank(m, lim) < _rank(self.best, lim):
            self.best = dict(rec)
            self._save_best(model, vecnorm, rec)
        logger = getattr(model, "_logger", None)  # set by learn()
        if logger is not None:
            for k in (*METRICS, "return", "target", "exceedance"):
                logger.record(f"eval/{k}", m[k])
            logger.record("eval/best_target", self.best["target"])
            logger.dump(steps)
        self.write_evaluations()
        if self.bar is not None:
            self.bar.set_postfix_str(f"{self.task.target_metric} {m['target']:.4f} "
                                     f"(best {self.best['target']:.4f})", refresh=False)
        return rec

    def _save_best(self, model: Any, vecnorm: Any, rec: Mapping[str, Any]) -> None:
        """Replace best/ by a complete new one (write best.new/, then swap directories)."""
        new, best, old = self.out / "best.new", self.out / "best", self.out / "best.old"
        shutil.rmtree(new, ignore_errors=True)
        atomic_write_bytes(new / "model.zip", _model_bytes(model))
        atomic_write_bytes(new / "vecnormalize.pkl", pickle.dumps(vecnorm))
        from ride_env_agents.policies import save_policy_files  # the pickle-free shipped format

        save_policy_files(new, model.policy, vecnorm, algo=self.cfg.algo,
                          env_kwargs=self.cfg.env_kwargs, residual=self.cfg.residual)
        atomic_write_json(new / "metrics.json", rec)
        if best.exists():
            shutil.rmtree(old, ignore_errors=True)
            best.rename(old)
        new.rename(best)
        shutil.rmtree(old, ignore_errors=True)

    def write_evaluations(self) -> None:
        ev = self.evaluations
        scen = validation_scenarios(self.cfg.eval.episodes, self.task)
        atomic_write_json(self.out / "evaluations.json", {
            "env_id": self.cfg.env_id, "algo": self.cfg.algo,
            "target_metric": self.task.target_metric,
            "episodes": self.cfg.eval.episodes, "seeds": [scen[0][0], scen[-1][0]],
            "steps": [e["steps"] for e in ev],
            "wall_clock_s": [e["wall_clock_s"] for e in ev],
            "metrics": {k: [e.get(k) for e in ev] for k in (*METRICS, "return",
                                                             "exceedance")},
            "best": self.best,
            **({"constraint": self.constraint_record()} if self.constraint else {}),
        })

    def constraint_record(self) -> dict[str, Any]:
        """The constraint's settings, λ now and its update history (steps, mean training
        cost since the previous update, λ after the update)."""
        assert self.constraint is not None
        st = self.constraint.state()
        return {**self.constraint.config.to_dict(), "lambda": st["lambda"],
                "updates": st["history"]}

    # ---------------------------------------------------------------- checkpoints
    def wall_clock_s(self) -> float:
        return self.wall_before_s + time.perf_counter() - self.t0

    def checkpoint(self, model: Any, steps: int, reason: str = "periodic") -> Path:
        d = self.out / "checkpoints" / f"step_{steps:012d}"
        atomic_write_bytes(d / "model.zip", _model_bytes(model))
        atomic_write_bytes(d / "vecnormalize.pkl", pickle.dumps(model.get_vec_normalize_env()))
        if self.cfg.algo in OFF_POLICY:
            buf = io.BytesIO()
            model.save_replay_buffer(buf)
            atomic_write_bytes(d / "replay_buffer.pkl", buf.getvalue())
        self.write_state(d, steps, reason)
        self.last_ckpt = steps
        for old in _ckpt_dirs(self.out)[:-1]:  # only the latest keeps its (large) buffer
            (old / "replay_buffer.pkl").unlink(missing_ok=True)
        return d

    def write_state(self, d: Path, steps: int, reason: str) -> None:
        """The checkpoint's state.json (written last: it marks the checkpoint complete)."""
        atomic_write_json(d / "state.json", {
            "num_timesteps": int(steps), "reason": reason, "config": self.cfg.to_dict(),
            "evaluations": self.evaluations, "best": self.best,
            "wall_clock_s": self.wall_clock_s(), "replay_buffer": self.cfg.algo in OFF_POLICY,
            "ride_env_version": _versions()["ride_env"],
            **({"constraint": self.constraint.state()} if self.constraint else {}),
        })

    def restore(self, ckpt: Path) -> dict[str, Any]:
        state = json.loads((ckpt / "state.json").read_text())
        now = json.loads(json.dumps(self.cfg.to_dict()))
        diff = _config_diff(state["config"], now)
        if diff:
            raise ConfigError(f"resume: the config differs from the checkpoint's in {ckpt}: "
                              + "; ".join(diff) + f". Resume with the run's own config "
                              f"({self.out / 'train_config.yaml'}) or start a new --out")
        self.evaluations = list(state["evaluations"])
        self.best = state["best"]
        best_file = self.out / "best" / "metrics.json"
        if best_file.is_file():  # best/ may hold a model validated after the checkpoint
            self.best = json.loads(best_file.read_text())
        self.wall_before_s = float(state["wall_clock_s"])
        self.resumed_from = self.start_steps = int(state["num_timesteps"])
        self.last_eval = self.evaluations[-1]["steps"] if self.evaluations else -1
        self.last_ckpt = self.start_steps
        if self.constraint is not None:  # the config check above guarantees its presence
            self.constraint.load_state(state["constraint"])
        return state


def _recover_best(out: Path) -> None:
    """Complete an interrupted swap of best/ (see :meth:`_Run._save_best`)."""
    best, new, old = out / "best", out / "best.new", out / "best.old"
    if not (best / "metrics.json").is_file():
        shutil.rmtree(best, ignore_errors=True)
        for cand in (new, old):
            if (cand / "metrics.json").is_file():
                cand.rename(best)
                break
    shutil.rmtree(new, ignore_errors=True)
    shutil.rmtree(old, ignore_errors=True)


def _callback(run: _Run) -> Any:
    from stable_baselines3.common.callbacks import BaseCallback

    cfg = run.cfg

    class _Hooks(BaseCallback):
        """Progress bar, validation and checkpoints, on every vectorised step."""

        def _on_step(self) -> bool:
            n = self.num_timesteps
            if run.bar is not None:
                run.bar.update(n - run.bar.n)
            f = cfg.eval.freq_steps
            if f and n // f > max(run.last_eval, 0) // f:
                run.evaluate(self.model, n)
            f = cfg.checkpoint_freq_steps
            if f and n // f > max(run.last_ckpt, 0) // f:
                run.checkpoint(self.model, n)
            return True

    return _Hooks()


def _command(cfg: TrainConfig, out: Path) -> str:
    args = ["ride-env", "train", "--algo", cfg.algo, "--env", cfg.env_id, "--config",
            str(out / "train_config.yaml"), "--timesteps", str(cfg.timesteps), "--seed",
            str(cfg.seed), "--out", str(out)]
    return shlex.join(args)



def planned_steps(cfg: TrainConfig, start_steps: int = 0) -> int:
    """The environment steps a run will really make (the progress bar's total): SB3
    collects whole rollouts, so PPO ends at the first multiple of ``n_envs × n_steps`` at or
    above ``timesteps`` (counted from ``start_steps`` when resumed), SAC and TD3 at the
    first multiple of ``n_envs × train_freq``."""
    remaining = cfg.timesteps - int(start_steps)
    if remaining <= 0:
        return int(start_steps)
    if cfg.algo == "ppo":
        chunk = int(cfg.hyperparams.get("n_steps", 2048)) * cfg.n_envs
    else:  # train_freq env steps per collection (an episode count: unknown, per step)
        tf = cfg.hyperparams.get("train_freq", 1)
        per = tf if isinstance(tf, int) else (int(tf[0]) if str(tf[1]) == "step" else 1)
        chunk = max(per, 1) * cfg.n_envs
    return int(start_steps) + -(-remaining // chunk) * chunk

def train(config: TrainConfig, out_dir: str | Path, *, timesteps: int | None = None,
          seed: int | None = None, resume: bool = False, progress: bool = True) -> Path:
    """Train ``config`` (with ``timesteps`` / ``seed`` overriding its own) into ``out_dir``.

    Returns ``out_dir``. The shipped artefact ``out_dir/model.zip`` + ``vecnormalize.pkl`` is
    the model with the best mean validation target metric; the model at the end of
    training is ``last_model.zip`` + ``last_vecnormalize.pkl`` (layout, validation and
    resume semantics: see the module docstring). ``resume=True`` continues from the latest
    complete checkpoint in ``out_dir`` (or starts afresh if there is none); without it an
    ``out_dir`` that already holds a run is an error. Ctrl-C writes a checkpoint and
    re-raises ``KeyboardInterrupt``.
    """
    import torch
    from stable_baselines3.common.vec_env import VecNormalize
    from tqdm import tqdm

    from ride_env.envs.sb3 import RideSB3VecEnv

    torch.set_num_threads(1)
    changes = {k: v for k, v in (("timesteps", timesteps), ("seed", seed)) if v is not None}
    cfg = dataclasses.replace(config, **changes) if changes else config
    out = Path(out_dir)
    ckpts = _ckpt_dirs(out) if resume else []
    if not resume and any((out / n).exists() for n in ("checkpoints", "best", "model.zip",
                                                       "evaluations.json", "meta.json")):
        raise ValueError(f"{out} already holds a training run; resume it with --resume "
                         "(resume=True) or choose another output directory")
    out.mkdir(parents=True, exist_ok=True)
    _recover_best(out)
    run = _Run(cfg, out, progress)
    if ckpts:
        run.restore(ckpts[-1])  # first: a mismatching config must not touch the run
    atomic_write_text(out / "train_config.yaml", cfg.to_yaml())

    cls = _algo_class(cfg.algo)
    tb = str(out / "tensorboard")
    if ckpts:
        ckpt = ckpts[-1]
        env_seed = _resume_seed(cfg.seed, cfg.n_envs, run.start_steps)
        venv = _wrap(RideSB3VecEnv(cfg.n_envs, run.task, seed=env_seed), cfg, run.constraint)
        vecnorm = _load_vecnormalize(ckpt / "vecnormalize.pkl", venv)
        _, _, device = _sb3_kwargs(cfg, venv.action_space.shape[0])
        model = cls.load(ckpt / "model.zip", env=vecnorm, device=device, tensorboard_log=tb,
                         print_system_info=False)
        model.set_random_seed(env_seed)
        if cfg.algo in OFF_POLICY:
            buf = ckpt / "replay_buffer.pkl"
            if buf.is_file():
                model.load_replay_buffer(buf)
            else:  # pragma: no cover - only after manual deletion
                print(f"warning: {buf} is missing; continuing with an empty replay buffer",
                      file=sys.stderr)
    else:
        venv = _wrap(RideSB3VecEnv(cfg.n_envs, run.task, seed=cfg.seed), cfg, run.constraint)
        n = cfg.normalize
        vecnorm = VecNormalize(venv, training=True, norm_obs=n.norm_obs,
                               norm_reward=n.norm_reward, clip_obs=n.clip_obs, gamma=n.gamma)
        hp, pk, device = _sb3_kwargs(cfg, venv.action_space.shape[0])
        model = cls(cfg.policy, vecnorm, policy_kwargs=pk or None, tensorboard_log=tb,
                    seed=cfg.seed, verbose=0, device=device, **hp)

    remaining = cfg.timesteps - run.start_steps
    run.bar = tqdm(total=planned_steps(cfg, run.start_steps), initial=run.start_steps,
                   unit="step",
                   desc=f"{cfg.algo} {cfg.env}", disable=not progress, dynamic_ncols=True,
                   smoothing=0.05)
    t_learn = time.perf_counter()
    try:
        if remaining > 0:
            # a fresh run logs to tensorboard/<ALGO>_1; a resumed one continues its latest
            callbacks = [_callback(run)]
            if run.constraint is not None:
                from ride_env_agents.constrained import lagrange_callback

                callbacks.append(lagrange_callback(run.constraint))
            model.learn(remaining, callback=callbacks, reset_num_timesteps=not ckpts,
                        tb_log_name=cfg.algo.upper())
    except KeyboardInterrupt:
        run.bar.close()
        d = run.checkpoint(model, model.num_timesteps, reason="interrupted")
        print(f"\ninterrupted at step {model.num_timesteps}; checkpoint {d}; continue with "
              f"--resume", file=sys.stderr)
        raise
    finally:
        run.bar.close()
    learn_s = time.perf_counter() - t_learn
    steps = int(model.num_timesteps)
    evaluated = run.last_eval != steps
    if evaluated:
        run.evaluate(model, steps)
    if run.last_ckpt != steps:
        run.checkpoint(model, steps, reason="final")
    elif evaluated or run.constraint is not None:
        # the checkpoint at this step predates the final validation or multiplier update
        run.write_state(out / "checkpoints" / f"step_{steps:012d}", steps, "final")
    if run.constraint is not None and not evaluated:
        run.write_evaluations()  # with the multiplier updates after the last validation
    final = next(e for e in reversed(run.evaluations) if e["steps"] == steps)

    atomic_write_bytes(out / "last_model.zip", _model_bytes(model))
    atomic_write_bytes(out / "last_vecnormalize.pkl", pickle.dumps(model.get_vec_normalize_env()))
    atomic_write_bytes(out / "model.zip", (out / "best" / "model.zip").read_bytes())
    atomic_write_bytes(out / "vecnormalize.pkl", (out / "best" / "vecnormalize.pkl").read_bytes())
    from ride_env_agents.policies import POLICY_FILES, save_policy_files

    if all((out / "best" / f).is_file() for f in POLICY_FILES):
        for f in POLICY_FILES:
            atomic_write_bytes(out / f, (out / "best" / f).read_bytes())
    else:  # best/ of a run resumed from before the pickle-free format: write them now
        best_model = cls.load(out / "best" / "model.zip", device="cpu")  # the run's own
        save_policy_files(out, best_model.policy,
                          pickle.loads((out / "best" / "vecnormalize.pkl").read_bytes()),
                          algo=cfg.algo, env_kwargs=cfg.env_kwargs, residual=cfg.residual)
    atomic_write_text(out / "train_config.yaml", cfg.to_yaml())
    trained = steps - run.start_steps
    atomic_write_json(out / "meta.json", {
        "algo": cfg.algo, "env_id": cfg.env_id, "seed": cfg.seed,
        "timesteps": steps, "target_timesteps": cfg.timesteps,
        "timesteps_this_run": trained, "resumed_from_steps": run.resumed_from,
        "wall_clock_s": run.wall_clock_s(),
        "wall_clock_s_this_run": time.perf_counter() - run.t0,
        "steps_per_s": trained / learn_s if trained > 0 and learn_s > 0 else None,
        "versions": _versions(), "git_commit": _git_commit(),
        "command": _command(cfg, out), "argv": list(sys.argv),
        "target_metric": run.task.target_metric,
        "shipped_model": "best validation model (policy.json, policy.safetensors, "
                         "vecnormalize.json; for --resume also model.zip, vecnormalize.pkl: "
                         "trusted files only); the last is last_model.zip, "
                         "last_vecnormalize.pkl",
        "validation": {"episodes": cfg.eval.episodes,
                       "final": final, "best": run.best},
        **({"constraint": run.constraint_record()} if run.constraint else {}),
    })
    return out


# --------------------------------------------------------------------------- rl-zoo3


def _py(v: Any) -> str:
    if isinstance(v, Mapping):
        return "dict(" + ", ".join(f"{k}={_py(x)}" for k, x in v.items()) + ")"
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_py(x) for x in v) + "]"
    return repr(v)


def _zoo_entry(cfg: TrainConfig) -> dict[str, Any]:
    # ``residual`` and ``constraint`` have no rl-zoo3 form (they wrap the training env):
    # skipped, the entry trains the plain, unconstrained policy
    hp = dict(cfg.hyperparams)
    hp.pop("device", None)
    n = cfg.normalize
    d: dict[str, Any] = {
        "n_envs": cfg.n_envs, "n_timesteps": cfg.timesteps, "policy": cfg.policy,
        "normalize": repr({"norm_obs": n.norm_obs, "norm_reward": n.norm_reward,
                           "clip_obs": n.clip_obs, "gamma": n.gamma}),
        "env_kwargs": _plain(cfg.env_kwargs),
    }
    std = hp.pop("action_noise_std", None)
    if std is not None:
        d["noise_type"] = "normal"
        d["noise_std"] = std
    d.update(hp)
    if cfg.policy_kwargs:
        parts = []
        for k, v in cfg.policy_kwargs.items():
            parts.append(f"{k}=nn.{ACTIVATIONS[v]}" if k == "activation_fn" else f"{k}={_py(v)}")
        d["policy_kwargs"] = "dict(" + ", ".join(parts) + ")"
    return d


def rl_zoo3_hyperparams(algo: str, configs: Iterable[str | Path] | None = None
                        ) -> dict[str, dict[str, Any]]:
    """rl-zoo3 hyperparameters of ``algo``, keyed by env id, from the training configs
    (default: every ``configs/train/*.yaml``, in task order)."""
    _choice(*ALGOS)(algo, "algo")
    paths = list(configs) if configs is not None else sorted(
        (config_dir() / "train").glob("*.yaml"))
    cfgs = [load_train_config(p, algo=algo) for p in paths]
    order = list(TASKS)
    cfgs.sort(key=lambda c: order.index(c.env))
    return {c.env_id: _zoo_entry(c) for c in cfgs}


def rl_zoo3_yaml(algo: str, configs: Iterable[str | Path] | None = None) -> str:
    """The text of ``configs/rl_zoo3/<algo>.yml`` (generated; see
    ``scripts/export_rl_zoo3.py``)."""
    head = (f"# rl-zoo3 hyperparameters ({algo}) of the ride_env tasks. GENERATED from "
            "configs/train/*.yaml by\n# scripts/export_rl_zoo3.py: edit those files, then "
            "re-run the script (a test checks\n# that this file is in sync). Usage:\n"
            f"#   python -m rl_zoo3.train --algo {algo} --env ride_env/SeatDamper-v0 "
            f"--gym-packages ride_env \\\n#       --conf-file configs/rl_zoo3/{algo}.yml\n"
            "# A 'residual' setting of configs/train (a correction on top of a classical\n"
            "# controller, agents/residual.py) has no rl-zoo3 form: these entries train the\n"
            "# plain policy with the same hyperparameters. A 'constraint' setting (the\n"
            "# Lagrangian stroke constraint, agents/constrained.py) has none either: these\n"
            "# entries train without it.\n")
    body = _dump_yaml(rl_zoo3_hyperparams(algo, configs))
    return head + body
