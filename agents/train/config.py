"""The training configuration: :class:`TrainConfig`, its strict loading from
``configs/train/<Task>.yaml`` (sections merged per algorithm) and its YAML form
(part of :mod:`ride_env_agents.train`; the format is in that package's docstring).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import yaml

from ride_env._io import short_repr
from ride_env.config import ConfigError, config_dir
from ride_env.envs.scenarios import VALIDATION_SEED_BASE
from ride_env.envs.tasks import OBSERVATION_VERSIONS, TASKS, RideTask, make_task
from ride_env_agents.train.checks import (
    _FIXED_TASK_FIELDS,
    _GAMMA,
    ALL_ALGOS,
    HYPERPARAMS,
    OFF_POLICY,
    ON_POLICY,
    POLICIES,
    POLICY_KWARGS,
    POLICY_OF_ALGO,
    RECURRENT,
    Checker,
    _bad,
    _bool,
    _check_keys,
    _choice,
    _float,
    _hint,
    _int,
    _optional,
)

if TYPE_CHECKING:
    from ride_env_agents.constrained import ConstraintConfig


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
        raise ConfigError(f"env: {short_repr(env)} is not allowed; allowed: {', '.join(allowed)}."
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
                raise _bad(p, value, f"must be a list like {short_repr(list(default))}")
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
    out["algo"] = _choice(*ALL_ALGOS)(v["algo"], at("algo"))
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
    if out["policy"] != POLICY_OF_ALGO[algo]:
        raise _bad(at("policy"), out["policy"], f"{algo} takes {POLICY_OF_ALGO[algo]}")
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
                   f"= {short_repr(gamma)}); omit it to use that")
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
                       c.lambda_init, f"must not exceed lambda_max ({short_repr(c.lambda_max)})")
        if algo in OFF_POLICY and c.update_freq_steps is None:  # no rollouts to follow
            c = dataclasses.replace(c, update_freq_steps=OFF_POLICY_UPDATE_STEPS)
        out["constraint"] = c

    # cross-field rules
    if out["seed"] + out["n_envs"] > VALIDATION_SEED_BASE:
        raise _bad(at("seed"), out["seed"], f"the training seeds seed .. seed + n_envs - 1 must "
                   f"lie below the validation seeds ({VALIDATION_SEED_BASE})")
    if out["residual"] is not None and algo in RECURRENT:
        raise _bad(at("residual"), v["residual"], f"{algo} cannot be a residual (its LSTM "
                   "state has no place in the residual wrapper); remove the residual block")
    if algo in ON_POLICY:
        n_steps, bs = (hp.get("n_steps", 2048), hp.get("batch_size", 64)) if algo == "ppo" else (
            hp.get("n_steps", 128), hp.get("batch_size", 128))  # RecurrentPPO's defaults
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
        algo: ``ppo``, ``sac``, ``td3`` (Stable-Baselines3), ``tqc`` or ``recurrent_ppo``
            (sb3-contrib).
        env: task name (an id ``ride_env/<task>-v0`` is accepted and stored as the name).
        n_envs: parallel environments of the batched SB3 env.
        timesteps: total environment steps to train (summed over the envs).
        seed: seed of the training envs (member i: seed + i), of torch and of SB3.
        env_kwargs: RideTask field changes (``full_state``, ``episode_s``, ...).
        normalize: VecNormalize settings.
        eval: validation settings.
        checkpoint_freq_steps: steps between checkpoints (0: only the final one).
        policy: SB3 policy name (``MlpPolicy``; ``MlpLstmPolicy`` for ``recurrent_ppo``).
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
        raise ConfigError(f"<root>: expected a mapping, got {short_repr(raw)}")
    _check_keys(raw, _TOP_KEYS, "")
    if algo is not None:
        _choice(*ALL_ALGOS)(algo, "--algo")
    chosen = algo if algo is not None else raw.get("algo")
    if chosen is None:
        raise ConfigError("algo: missing (" + ", ".join(ALL_ALGOS) + ")")
    _choice(*ALL_ALGOS)(chosen, "algo")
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
            if name not in ALL_ALGOS:
                raise ConfigError(f"algos.{name}: unknown algorithm; allowed: "
                                  f"{', '.join(ALL_ALGOS)}." + _hint(str(name), ALL_ALGOS))
        if chosen not in sections:
            raise ConfigError(f"algos: no section for {short_repr(chosen)}; this file has "
                              f"{', '.join(sections) or 'none'}")
        sec = sections[chosen]
        if not isinstance(sec, Mapping):
            raise _bad(f"algos.{chosen}", sec, "must be a mapping of settings")
        _check_keys(sec, _SECTION_KEYS, f"algos.{chosen}")
        for key, val in sec.items():
            put(key, val, f"algos.{chosen}.{key}")
    elif raw.get("algo") is not None and raw["algo"] != chosen:
        raise ConfigError(f"--algo: {short_repr(chosen)} is not allowed; this file is a resolved "
                          f"{short_repr(raw['algo'])} config without 'algos' sections")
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
    quotes; never anchors and aliases (a value used twice is written twice: the strict
    loader refuses aliases)."""

    def ignore_aliases(self, data: Any) -> bool:
        return True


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
        raise ConfigError(f"training config {short_repr(str(path))} not found")
    from ride_env.config import read_yaml_file

    raw = read_yaml_file(p)  # strict: no aliases, duplicated keys or deep nesting
    try:
        return TrainConfig.from_dict(raw, algo=algo, source=str(p))
    except ConfigError as exc:
        raise ConfigError(f"{p}: {exc}") from None
