"""The checker language of the training configs and the allowed SB3 arguments.

A checker takes ``(value, key path)`` and returns the normalised value or raises
:class:`~ride_env.config.ConfigError` naming the key path, the value and what is
allowed. :data:`HYPERPARAMS` and :data:`POLICY_KWARGS` are the tables a config's
``hyperparams`` and ``policy_kwargs`` are checked against (part of :mod:`ride_env_agents.train`).
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Callable, Iterable, Mapping
from typing import Any

from ride_env._io import short_repr
from ride_env.config import ConfigError
from ride_env.metrics import A_V, A_WX, A_WZ, TRAILER_A_WZ

#: The Stable-Baselines3 algorithms (PPO, SAC, TD3): every shipped ``configs/train`` file has
#: a section for each, and each has an rl-zoo3 file (``configs/rl_zoo3/<algo>.yml``; the
#: sb3-contrib ones too, for the tasks with their section: ``tqc.yml``, ``ppo_lstm.yml``).
ALGOS = ("ppo", "sac", "td3")
#: The sb3-contrib algorithms (TQC, RecurrentPPO; the ``train`` extra installs sb3-contrib):
#: trained by ``ride-env train`` where a config has their section (the leaderboard's tasks).
CONTRIB_ALGOS = ("tqc", "recurrent_ppo")
#: Every algorithm ``ride-env train`` accepts.
ALL_ALGOS = ALGOS + CONTRIB_ALGOS
#: Algorithms with a recurrent (LSTM) policy: evaluated with their hidden state carried
#: through the episode.
RECURRENT = ("recurrent_ppo",)
#: Activation names of ``policy_kwargs.activation_fn`` -> ``torch.nn`` class names.
ACTIVATIONS = {"tanh": "Tanh", "relu": "ReLU", "elu": "ELU", "leaky_relu": "LeakyReLU",
               "gelu": "GELU", "silu": "SiLU"}
#: The ISO 2631-1 weighted RMS metrics evaluated on the validation roads (m/s²).
METRICS = (A_WZ.key, A_V.key, TRAILER_A_WZ.key, A_WX.key)
POLICIES = ("MlpPolicy", "MlpLstmPolicy")
#: The policy class each algorithm takes (RecurrentPPO: the LSTM one).
POLICY_OF_ALGO = {"ppo": "MlpPolicy", "sac": "MlpPolicy", "td3": "MlpPolicy",
                  "tqc": "MlpPolicy", "recurrent_ppo": "MlpLstmPolicy"}
#: Algorithms with a replay buffer (checkpointed with the model).
OFF_POLICY = ("sac", "td3", "tqc")
#: Algorithms that collect whole rollouts of ``n_envs × n_steps`` (PPO's rules apply).
ON_POLICY = ("ppo", "recurrent_ppo")

# --------------------------------------------------------------------------- checkers
# A checker takes (value, key path) and returns the normalised value or raises ConfigError.
Checker = Callable[[Any, str], Any]


def _hint(key: str, allowed: Iterable[str]) -> str:
    close = difflib.get_close_matches(str(key), list(allowed), n=1, cutoff=0.6)
    return f" Did you mean {short_repr(close[0])}?" if close else ""


def _bad(path: str, value: Any, allowed: str) -> ConfigError:
    return ConfigError(f"{path}: {short_repr(value)} is not allowed; {allowed}")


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
#: TQC (sb3-contrib): SAC's arguments and the number of top quantiles dropped per critic.
HYPERPARAMS["tqc"] = {**HYPERPARAMS["sac"], "top_quantiles_to_drop_per_net": _int(0)}
#: RecurrentPPO (sb3-contrib): PPO's arguments.
HYPERPARAMS["recurrent_ppo"] = dict(HYPERPARAMS["ppo"])
_ACT = _choice(*ACTIVATIONS)
#: Allowed ``policy_kwargs`` per algorithm.
POLICY_KWARGS: dict[str, dict[str, Checker]] = {
    "ppo": {"net_arch": _net_arch(("pi", "vf")), "activation_fn": _ACT,
            "log_std_init": _float(), "ortho_init": _bool},
    "sac": {"net_arch": _net_arch(("pi", "qf")), "activation_fn": _ACT,
            "log_std_init": _float(), "n_critics": _int(1)},
    "td3": {"net_arch": _net_arch(("pi", "qf")), "activation_fn": _ACT, "n_critics": _int(1)},
}
POLICY_KWARGS["tqc"] = {**POLICY_KWARGS["sac"], "n_quantiles": _int(1)}
POLICY_KWARGS["recurrent_ppo"] = {**POLICY_KWARGS["ppo"], "lstm_hidden_size": _int(1),
                                  "n_lstm_layers": _int(1), "shared_lstm": _bool,
                                  "enable_critic_lstm": _bool}
# env_kwargs that a training config may not set (identity of the task, or not YAML-able)
_FIXED_TASK_FIELDS = ("name", "dampers", "events", "description")
