"""Learned policies as batched controllers: network weights, normalisation statistics and
metadata in files that cannot execute code, evaluated deterministically.

Policy format
-------------
A policy directory (the shipped ones are ``agents/policies/<Task>/`` and
``agents/policies_imitation/<Task>/``; ``ride-env train`` writes one into its output
folder) holds:

``policy.json``
    the metadata (:data:`FORMAT`): ``algo`` (``ppo``, ``sac``, ``td3``; ``tqc``,
    ``recurrent_ppo`` of sb3-contrib), ``policy_class`` from an allow-list
    (:data:`POLICY_CLASSES`: SB3's ``MlpPolicy`` of the algo, for PPO also the
    oracle-imitation ``ForcePolicy`` of
    :func:`ride_env_agents.force_policy.force_policy_class`, for TQC sb3-contrib's
    ``MlpPolicy``, for RecurrentPPO its ``MlpLstmPolicy``),
    ``policy_kwargs`` (the class's constructor parameters: ``net_arch``, ``activation_fn``
    by name from :data:`ACTIVATIONS`, ``log_std_init``, ... ; TQC's ``n_quantiles``,
    ``n_critics``; RecurrentPPO's ``lstm_hidden_size``, ``n_lstm_layers``, ``shared_lstm``,
    ``enable_critic_lstm``, which sb3-contrib does not list among its constructor
    parameters and :func:`save_policy_files` records from the LSTM itself; classes only by
    allow-listed name), ``observation_space`` / ``action_space`` (Box: shape, dtype, low, high),
    ``env_kwargs`` and ``residual`` (the training config's; :mod:`ride_env_agents.residual`).
``policy.safetensors``
    the policy's ``state_dict`` (weights and buffers) in the safetensors format (a header
    of names, dtypes and shapes and raw tensor bytes: reading it cannot run code).
``vecnormalize.json``
    the frozen VecNormalize statistics: ``norm_obs``, ``norm_reward``, ``clip_obs``,
    ``clip_reward``, ``epsilon``, ``gamma``, ``obs_mean``, ``obs_var``, ``obs_count``,
    ``ret_mean``, ``ret_var``, ``ret_count`` (float64 values, which JSON round-trips
    exactly).
``train_config.yaml``, ``meta.json``, ``evaluations.json``, ``README.md``
    for people (read with ``yaml.safe_load`` if at all).

:func:`load_policy` reads these with ``json``, ``yaml.safe_load`` and
``safetensors.torch.load_file``, constructs the allow-listed class with the recorded
kwargs and loads the state dict: **nothing is unpickled**, so a policy folder from
anywhere (``ride-env benchmark --policies DIR``) cannot run code; an unknown class or a
malformed file is a ``ValueError`` naming the file and what is allowed; the declared
architecture (layer widths, critics, quantiles, LSTM size and layers: :func:`declared_shapes`)
is checked against the limits (:data:`MAX_POLICY_PARAMETERS`, ...) and against the weights'
header before anything is built. A folder that only
holds SB3's ``model.zip`` / ``vecnormalize.pkl`` (pickles) is not a policy directory here.
Those pickle-based files remain inside a user's own training runs (``--resume``,
:func:`ride_env_agents.train.load_run`): trusted files only. ``scripts/convert_policy.py`` converts
such a (trusted) folder to this format and checks that the actions agree.

Evaluation
----------
:class:`LearnedPolicy` maps observations (n, obs_dim) to actions (n, n_act) in one
forward pass:

    a = π_det((clip((o − μ)/√(σ² + ε), ±clip_obs))

(the frozen VecNormalize's ``normalize_obs``, same arithmetic), and for a residual policy
(:mod:`ride_env_agents.residual`) the base action is appended to ``o`` first and added to the
output. TQC's action is its actor's deterministic one (tanh of the mean). A recurrent policy
(RecurrentPPO) carries its LSTM hidden and cell states per member of the batch: the first
call after :meth:`ModelPolicy.reset` (every member) or ``reset(mask)`` (the masked members)
starts those members' episodes (SB3's ``episode_start``: their states are zeroed), the
other members keep theirs, exactly as sb3-contrib's own ``predict(obs, state,
episode_start, deterministic=True)`` loop. Evaluation is deterministic: the same
observations (and, for a recurrent policy, the same history since the episode start) give
the same actions, bit for bit (CPU torch, one thread).
"""

from __future__ import annotations

import inspect
import itertools
import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ride_env._io import one_line, short_repr
from ride_env.envs.core import RideBatch
from ride_env_agents.evaluation import ControllerSpec

__all__ = [
    "ACTIVATIONS",
    "FORMAT",
    "POLICY_CLASSES",
    "POLICY_FILES",
    "FrozenNormalize",
    "LearnedPolicy",
    "ModelPolicy",
    "PolicyFiles",
    "check_policy_folders",
    "declared_shapes",
    "files_spec",
    "load_policy",
    "policy_spec",
    "read_safetensors_header",
    "save_policy_files",
    "sensor_policies",
    "shipped_policies",
    "shipped_policy_dir",
]

SHIPPED_DIR = Path(__file__).resolve().parent / "policies"
#: Policies cloned from the clairvoyant oracle (:mod:`ride_env_agents.imitation`,
#: ``scripts/train_imitation.py``; their ``meta.json`` has the reproducing command).
IMITATION_DIR = Path(__file__).resolve().parent / "policies_imitation"
#: Benchmark label of the imitation policies.
IMITATION_LABEL = "learned (oracle imitation)"
#: Students of the oracle on the truck's sensors, trained on the training fleet under the
#: datasheet noise (issue 21; ``scripts/train_imitation.py --information sensors``): they
#: read the version-1 sensor observation and run in the benchmark's sensors cells.
SENSOR_DIR = SHIPPED_DIR / "sensors"
#: Benchmark label of the sensor students.
SENSOR_LABEL = "learned (sensor student)"

#: ``policy.json``'s ``format``.
FORMAT = "ride_env.policy/1"
META_FILE, WEIGHTS_FILE, NORM_FILE = "policy.json", "policy.safetensors", "vecnormalize.json"
#: The files a policy directory needs (and the ones a benchmark cache key hashes).
POLICY_FILES = (META_FILE, WEIGHTS_FILE, NORM_FILE)
#: (algo, policy_class) allowed in ``policy.json``.
POLICY_CLASSES = (("ppo", "MlpPolicy"), ("ppo", "ForcePolicy"), ("sac", "MlpPolicy"),
                  ("td3", "MlpPolicy"), ("tqc", "MlpPolicy"),
                  ("recurrent_ppo", "MlpLstmPolicy"))
#: The sb3-contrib algorithms of :data:`POLICY_CLASSES` (their classes need sb3-contrib).
CONTRIB = ("tqc", "recurrent_ppo")
#: Recurrent policy constructor parameters that sb3-contrib's
#: ``_get_constructor_parameters`` leaves out; :func:`save_policy_files` records them.
LSTM_KWARGS = ("lstm_hidden_size", "n_lstm_layers", "shared_lstm", "enable_critic_lstm")
#: ``activation_fn`` names allowed (torch.nn classes).
ACTIVATIONS = ("Tanh", "ReLU", "ELU", "LeakyReLU", "GELU", "SiLU", "Sigmoid", "Identity")
#: ``features_extractor_class`` names allowed.
FEATURE_EXTRACTORS = ("FlattenExtractor",)
#: Constructor parameters not recorded (training only, or given by the spaces).
_NOT_RECORDED = ("observation_space", "action_space", "lr_schedule", "optimizer_class",
                 "optimizer_kwargs")

#: Task fields a policy may have been trained with differently from the task itself: the
#: reward and the training distribution. They do not change what the policy observes or
#: the vehicle it acts on, so it is evaluated on the task as registered.
TRAINING_ONLY_FIELDS = ("reward_reference_m_s2", "reward_weights", "stroke_penalty_weight",
                        "stroke_penalty_start", "episode_s", "warmup_s", "roads",
                        "speed_range_m_s", "loads", "exact_road")


class _Stats:
    """Running mean/var/count (the fields of SB3's ``RunningMeanStd`` that are read)."""

    def __init__(self, mean: NDArray[np.float64], var: NDArray[np.float64],
                 count: float) -> None:
        self.mean, self.var, self.count = mean, var, count


class FrozenNormalize:
    """Frozen VecNormalize statistics (``vecnormalize.json``): ``normalize_obs`` is SB3's
    ``VecNormalize.normalize_obs`` (same arithmetic, so the same float32 result)."""

    FIELDS = ("norm_obs", "norm_reward", "clip_obs", "clip_reward", "epsilon", "gamma",
              "obs_mean", "obs_var", "obs_count", "ret_mean", "ret_var", "ret_count")

    def __init__(self, d: Mapping[str, Any], source: str = NORM_FILE) -> None:
        missing = [k for k in self.FIELDS if k not in d]
        unknown = sorted(set(d) - set(self.FIELDS))
        if missing or unknown:
            raise ValueError(f"{source}: " + (f"lacks {', '.join(missing)}" if missing else
                                              f"unknown keys {unknown}")
                             + f" (allowed: {', '.join(self.FIELDS)})")
        try:
            for k in ("norm_obs", "norm_reward"):
                if not isinstance(d[k], bool):
                    raise ValueError(f"{k} must be true or false")
            self.norm_obs, self.norm_reward = d["norm_obs"], d["norm_reward"]
            self.clip_obs, self.clip_reward, self.epsilon, self.gamma = (
                _finite(d[k], k) for k in ("clip_obs", "clip_reward", "epsilon", "gamma"))
            mean = _vector(d["obs_mean"], "obs_mean")
            var = _vector(d["obs_var"], "obs_var")
            if mean.shape != var.shape or (var < 0).any():
                raise ValueError("obs_mean and obs_var must have one length, obs_var >= 0")
            self.obs_rms = _Stats(mean, var, _finite(d["obs_count"], "obs_count"))
            self.ret_rms = _Stats(np.float64(_finite(d["ret_mean"], "ret_mean")),
                                  np.float64(_finite(d["ret_var"], "ret_var")),
                                  _finite(d["ret_count"], "ret_count"))
        except (TypeError, ValueError) as e:
            raise ValueError(f"{source}: {e}") from None
        self.training = False

    @classmethod
    def from_vecnormalize(cls, vn: Any) -> FrozenNormalize:
        """The statistics of an SB3 ``VecNormalize`` (Box observations only)."""
        if isinstance(vn.obs_rms, dict):
            raise ValueError("VecNormalize of dict observations is not supported")
        return cls(cls.to_dict(vn))

    @staticmethod
    def to_dict(vn: Any) -> dict[str, Any]:
        """The ``vecnormalize.json`` content of a VecNormalize (or FrozenNormalize)."""
        return {"norm_obs": bool(vn.norm_obs), "norm_reward": bool(vn.norm_reward),
                "clip_obs": float(vn.clip_obs), "clip_reward": float(vn.clip_reward),
                "epsilon": float(vn.epsilon), "gamma": float(vn.gamma),
                "obs_mean": np.asarray(vn.obs_rms.mean, np.float64).tolist(),
                "obs_var": np.asarray(vn.obs_rms.var, np.float64).tolist(),
                "obs_count": float(vn.obs_rms.count),
                "ret_mean": float(np.asarray(vn.ret_rms.mean)),
                "ret_var": float(np.asarray(vn.ret_rms.var)),
                "ret_count": float(vn.ret_rms.count)}

    def normalize_obs(self, obs: NDArray[Any]) -> NDArray[Any]:
        if not self.norm_obs:
            return np.array(obs, copy=True)
        r = self.obs_rms
        return np.clip((obs - r.mean) / np.sqrt(r.var + self.epsilon), -self.clip_obs,
                       self.clip_obs).astype(np.float32)


def _finite(v: Any, name: str) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise ValueError(f"{name} must be a finite number, got {short_repr(v)}")
    return float(v)


def _vector(v: Any, name: str) -> NDArray[np.float64]:
    if not isinstance(v, list) or not v or not all(
            isinstance(x, int | float) and not isinstance(x, bool) for x in v):
        raise ValueError(f"{name} must be a non-empty list of numbers")
    a = np.asarray(v, dtype=np.float64)
    if not np.isfinite(a).all():
        raise ValueError(f"{name} must be finite")
    return a


def _encode_bound(a: NDArray[Any]) -> list[Any]:
    return [x if math.isfinite(x) else ("inf" if x > 0 else "-inf")
            for x in np.asarray(a, np.float64).ravel().tolist()]


def _space_to_json(space: Any) -> dict[str, Any]:
    from gymnasium import spaces

    if type(space) is not spaces.Box:
        raise ValueError(f"only Box spaces can be saved, got {space}")
    return {"type": "Box", "shape": list(space.shape), "dtype": str(space.dtype),
            "low": _encode_bound(space.low), "high": _encode_bound(space.high)}


def _space_from_json(d: Any, name: str) -> Any:
    from gymnasium import spaces

    keys = {"type", "shape", "dtype", "low", "high"}
    if not isinstance(d, dict) or set(d) != keys or d["type"] != "Box":
        raise ValueError(f"{name} must be {{type: Box, shape, dtype, low, high}}")
    if d["dtype"] not in ("float32", "float64"):
        raise ValueError(f"{name}.dtype must be float32 or float64, got {short_repr(d['dtype'])}")
    shape = d["shape"]
    if (not isinstance(shape, list) or len(shape) != 1 or not isinstance(shape[0], int)
            or isinstance(shape[0], bool) or not 0 < shape[0] <= 100_000):
        raise ValueError(f"{name}.shape must be [n] with 0 < n <= 100000, got {short_repr(shape)}")

    def bound(v: Any, key: str) -> NDArray[Any]:
        ok = isinstance(v, list) and len(v) == shape[0] and all(
            x in ("inf", "-inf") or (isinstance(x, int | float) and not isinstance(x, bool)
                                     and math.isfinite(x)) for x in v)
        if not ok:
            raise ValueError(f"{name}.{key} must be {shape[0]} numbers (or 'inf', '-inf')")
        return np.array([float(x) for x in v], dtype=d["dtype"])

    low, high = bound(d["low"], "low"), bound(d["high"], "high")
    if not (low <= high).all():
        raise ValueError(f"{name}: low must be <= high")
    return spaces.Box(low, high, dtype=d["dtype"])


def _policy_class(algo: str, name: str, source: str) -> type:
    if (algo, name) not in POLICY_CLASSES:
        allowed = ", ".join(f"{a}/{c}" for a, c in POLICY_CLASSES)
        raise ValueError(f"{source}: algo {short_repr(algo)} with policy_class "
                         f"{short_repr(name)} is not allowed; allowed: {allowed}")
    if name == "ForcePolicy":
        from ride_env_agents.force_policy import force_policy_class

        return force_policy_class()
    if algo in CONTRIB:
        try:
            from sb3_contrib import TQC, RecurrentPPO
        except ImportError:
            raise ValueError(f"{source}: algo {algo!r} needs sb3-contrib (pip install "
                             "'ride_env[train]')") from None
        return {"tqc": TQC, "recurrent_ppo": RecurrentPPO}[algo].policy_aliases[name]
    from stable_baselines3 import PPO, SAC, TD3

    return {"ppo": PPO, "sac": SAC, "td3": TD3}[algo].policy_aliases[name]


def _class_name(algo: str, policy: Any) -> str:
    """The allow-listed name of an SB3 policy object's class."""
    for a, name in POLICY_CLASSES:
        if a == algo and type(policy) is _policy_class(a, name, "policy"):
            return name
    raise ValueError(f"cannot save a {type(policy).__name__} of algo {short_repr(algo)}; allowed: "
                     + ", ".join(f"{a}/{c}" for a, c in POLICY_CLASSES))


def _encode_kwargs(params: Mapping[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in params.items():
        if k in _NOT_RECORDED:
            continue
        if k == "activation_fn":
            v = v.__name__
            if v not in ACTIVATIONS:
                raise ValueError(f"activation_fn {short_repr(v)} is not allowed; allowed: "
                                 f"{', '.join(ACTIVATIONS)}")
        elif k == "features_extractor_class":
            v = v.__name__
            if v not in FEATURE_EXTRACTORS:
                raise ValueError(f"features_extractor_class {short_repr(v)} is not allowed; "
                                 f"allowed: {', '.join(FEATURE_EXTRACTORS)}")
        out[k] = v
    json.dumps(out, allow_nan=False)  # only JSON values
    return out


def _plain(v: Any) -> bool:
    """A JSON value without classes (numbers, strings, bools, None, lists, dicts)."""
    if v is None or isinstance(v, bool | int | str):
        return True
    if isinstance(v, float):
        return math.isfinite(v)
    if isinstance(v, list):
        return all(_plain(x) for x in v)
    if isinstance(v, dict):
        return all(isinstance(k, str) and _plain(x) for k, x in v.items())
    return False


def _decode_kwargs(cls: type, kw: Any, source: str) -> dict[str, Any]:
    import torch.nn as nn
    from stable_baselines3.common import torch_layers

    if not isinstance(kw, dict):
        raise ValueError(f"{source}: policy_kwargs must be a mapping")
    allowed = [p for p in inspect.signature(cls.__init__).parameters
               if p not in ("self", "args", "kwargs", *_NOT_RECORDED)]
    if cls.__name__ == "ForcePolicy":  # its (*args, **kwargs) are ActorCriticPolicy's
        allowed = [p for p in inspect.signature(cls.__mro__[1].__init__).parameters
                   if p not in ("self", *_NOT_RECORDED)]
    out: dict[str, Any] = {}
    for k, v in kw.items():
        if k not in allowed:
            raise ValueError(f"{source}: policy_kwargs {short_repr(k)} is not allowed for "
                             f"{cls.__name__}; allowed: {', '.join(allowed)}")
        if k == "activation_fn":
            if v not in ACTIVATIONS:
                raise ValueError(f"{source}: activation_fn {short_repr(v)} is not allowed; "
                                 f"allowed: {', '.join(ACTIVATIONS)}")
            v = getattr(nn, v)
        elif k == "features_extractor_class":
            if v not in FEATURE_EXTRACTORS:
                raise ValueError(f"{source}: features_extractor_class {short_repr(v)} is not "
                                 f"allowed; allowed: {', '.join(FEATURE_EXTRACTORS)}")
            v = getattr(torch_layers, v)
        elif not _plain(v):
            raise ValueError(f"{source}: policy_kwargs {short_repr(k)} must be a plain JSON value")
        out[k] = v
    return out


def save_policy_files(out_dir: str | Path, policy: Any, vecnormalize: Any, *, algo: str,
                      env_kwargs: Mapping[str, Any] | None = None,
                      residual: Mapping[str, Any] | None = None) -> Path:
    """Write ``policy.json``, ``policy.safetensors`` and ``vecnormalize.json`` (the module
    docstring's format) of an SB3 policy (``model.policy``) and its VecNormalize (or
    :class:`FrozenNormalize`) into ``out_dir``; returns ``out_dir``."""
    from safetensors.torch import save

    from ride_env._io import atomic_write_bytes, atomic_write_json, to_jsonable

    algo = str(algo).lower()
    params = dict(policy._get_constructor_parameters())
    lstm = getattr(policy, "lstm_actor", None)
    if lstm is not None:  # sb3-contrib does not list its LSTM's parameters: read them
        if policy.lstm_kwargs:
            raise ValueError(f"cannot save lstm_kwargs {short_repr(policy.lstm_kwargs)}: the "
                             "policy format records the LSTM's size and layers only")
        params.update(lstm_hidden_size=int(lstm.hidden_size), n_lstm_layers=int(lstm.num_layers),
                      shared_lstm=bool(policy.shared_lstm),
                      enable_critic_lstm=bool(policy.enable_critic_lstm))
    meta = {"format": FORMAT, "algo": algo, "policy_class": _class_name(algo, policy),
            "policy_kwargs": _encode_kwargs(params),
            "observation_space": _space_to_json(policy.observation_space),
            "action_space": _space_to_json(policy.action_space),
            "env_kwargs": to_jsonable(dict(env_kwargs or {})),
            "residual": to_jsonable(dict(residual)) if residual else None}
    tensors = {k: v.detach().cpu().contiguous().clone()
               for k, v in policy.state_dict().items()}
    out = Path(out_dir)
    atomic_write_bytes(out / WEIGHTS_FILE, save(tensors, metadata={"format": FORMAT}))
    atomic_write_json(out / NORM_FILE, FrozenNormalize.to_dict(vecnormalize))
    atomic_write_json(out / META_FILE, meta)
    return out


def _no_constant(c: str) -> Any:
    raise ValueError(f"{c} is not allowed")


# --------------------------------------------------------------------------- limits

#: Limits of an (untrusted) policy directory, checked before anything is built or read in
#: full. The shipped policies have 34,000-90,000 parameters in 2 layers of 128-256 units
#: and files of a few kB to 1 MB; the limits leave 100x room (a 10-million-parameter
#: network is 40 MB of float32) and refuse what would exhaust the memory
#: (``net_arch: [200000, 200000]`` declared 160 GB).
MAX_POLICY_PARAMETERS = 10_000_000
MAX_LAYER_WIDTH = 8192
MAX_LAYERS = 16
MAX_CRITICS = 10
#: TQC's quantiles per critic and the stacked LSTM layers of a recurrent policy (its
#: hidden size is a layer width: at most :data:`MAX_LAYER_WIDTH`)
MAX_QUANTILES = 1000
MAX_LSTM_LAYERS = 8
#: the largest ``policy.json`` / ``vecnormalize.json`` read, and safetensors header
MAX_JSON_BYTES = 16_000_000
MAX_HEADER_BYTES = 1_000_000
#: the deepest nesting of a JSON value in policy.json (the format needs 3 levels)
MAX_JSON_DEPTH = 32
#: safetensors dtypes a policy may hold, with their sizes (bytes)
TENSOR_DTYPES = {"F32": 4, "F64": 8, "F16": 2, "BF16": 2, "I64": 8, "I32": 4, "BOOL": 1}


def _read_json(path: Path) -> Any:
    try:
        size = path.stat().st_size
        if size > MAX_JSON_BYTES:
            raise ValueError(f"{size:,} bytes; at most {MAX_JSON_BYTES:,} are read")
        return json.loads(path.read_bytes().decode("utf-8"), parse_constant=_no_constant)
    except RecursionError:
        raise ValueError(f"{path}: not valid JSON (nested too deeply)") from None
    except (ValueError, UnicodeDecodeError, OSError) as e:
        raise ValueError(f"{path}: not valid JSON ({short_repr(str(e), 200)})") from None


def _depth(v: Any, limit: int = MAX_JSON_DEPTH) -> int:
    """The nesting depth of a JSON value, counted up to ``limit + 1`` (no recursion)."""
    todo, deepest = [(v, 0)], 0
    while todo:
        x, d = todo.pop()
        deepest = max(deepest, d)
        if deepest > limit:
            break
        if isinstance(x, dict):
            todo.extend((y, d + 1) for y in x.values())
        elif isinstance(x, list):
            todo.extend((y, d + 1) for y in x)
    return deepest


def _widths(v: Any, what: str) -> list[int]:
    if not isinstance(v, list) or len(v) > MAX_LAYERS or not all(
            isinstance(w, int) and not isinstance(w, bool) and 1 <= w <= MAX_LAYER_WIDTH
            for w in v):
        raise ValueError(f"{what} must be a list of at most {MAX_LAYERS} layer widths from 1 "
                         f"to {MAX_LAYER_WIDTH}, got {short_repr(v)}")
    return list(v)


def _mlp(n_in: int, widths: list[int], n_out: int | None, prefix: str, step: int = 2
         ) -> dict[str, list[int]]:
    """Weight and bias shapes of SB3's ``create_mlp`` (a Linear every ``step`` modules)."""
    out: dict[str, list[int]] = {}
    prev = n_in
    dims = widths + ([n_out] if n_out is not None else [])
    for i, w in enumerate(dims):
        out[f"{prefix}.{step * i}.weight"] = [w, prev]
        out[f"{prefix}.{step * i}.bias"] = [w]
        prev = w
    return out


def _whole(kw: Mapping[str, Any], key: str, default: int, lo: int, hi: int) -> int:
    v = kw.get(key, default)
    if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
        raise ValueError(f"policy_kwargs {key} must be a whole number from {lo} to {hi}, got "
                         f"{short_repr(v)}")
    return v


def _flag(kw: Mapping[str, Any], key: str, default: bool) -> bool:
    v = kw.get(key, default)
    if not isinstance(v, bool):
        raise ValueError(f"policy_kwargs {key} must be true or false, got {short_repr(v)}")
    return v


def _lstm(n_in: int, hidden: int, layers: int, prefix: str) -> dict[str, list[int]]:
    """Weight and bias shapes of ``torch.nn.LSTM(n_in, hidden, num_layers=layers)``."""
    out: dict[str, list[int]] = {}
    for k in range(layers):
        out[f"{prefix}.weight_ih_l{k}"] = [4 * hidden, n_in if k == 0 else hidden]
        out[f"{prefix}.weight_hh_l{k}"] = [4 * hidden, hidden]
        out[f"{prefix}.bias_ih_l{k}"] = [4 * hidden]
        out[f"{prefix}.bias_hh_l{k}"] = [4 * hidden]
    return out


def declared_shapes(algo: str, policy_kwargs: Any, obs_dim: int, act_dim: int
                    ) -> dict[str, list[int]]:
    """The shapes of the network tensors a policy's declared architecture implies (SB3's
    MLP policies: ``net_arch`` as a list or as ``{pi, vf}`` / ``{pi, qf}``; TQC's
    ``n_quantiles`` per critic; RecurrentPPO's LSTMs: ``lstm_hidden_size``,
    ``n_lstm_layers``, ``shared_lstm``, ``enable_critic_lstm``), computed without torch,
    so that a policy directory can be checked before anything is built.

    Raises:
        ValueError: a ``net_arch`` that is not a list of widths (1 to
            :data:`MAX_LAYER_WIDTH`, at most :data:`MAX_LAYERS`), ``n_critics`` beyond
            :data:`MAX_CRITICS`, ``n_quantiles`` beyond :data:`MAX_QUANTILES`, an LSTM
            wider than :data:`MAX_LAYER_WIDTH` or deeper than :data:`MAX_LSTM_LAYERS` (or
            with both ``shared_lstm`` and ``enable_critic_lstm``, or ``lstm_kwargs``), or
            more than :data:`MAX_POLICY_PARAMETERS` parameters.
    """
    kw = policy_kwargs if isinstance(policy_kwargs, dict) else {}
    arch = kw.get("net_arch")
    off_policy = algo in ("sac", "td3", "tqc")
    recurrent = algo == "recurrent_ppo"
    second = "qf" if off_policy else "vf"
    if arch is None:
        arch = [256, 256] if off_policy else [64, 64]
        if algo == "td3":
            arch = [400, 300]
    if isinstance(arch, dict):
        extra = sorted(set(arch) - {"pi", second})
        if extra:
            raise ValueError(f"policy_kwargs net_arch: unknown keys {short_repr(extra)}; "
                             f"allowed: pi, {second}")
        pi = _widths(arch.get("pi", []), "policy_kwargs net_arch.pi")
        other = _widths(arch.get(second, []), f"policy_kwargs net_arch.{second}")
    else:
        pi = other = _widths(arch, "policy_kwargs net_arch")
    n_critics = _whole(kw, "n_critics", 2, 1, MAX_CRITICS) if off_policy else 0
    n_q = _whole(kw, "n_quantiles", 25, 1, MAX_QUANTILES) if algo == "tqc" else 1
    hidden = layers = 0
    shared = critic_lstm = False
    if recurrent:
        hidden = _whole(kw, "lstm_hidden_size", 256, 1, MAX_LAYER_WIDTH)
        layers = _whole(kw, "n_lstm_layers", 1, 1, MAX_LSTM_LAYERS)
        shared = _flag(kw, "shared_lstm", False)
        critic_lstm = _flag(kw, "enable_critic_lstm", True)
        if shared and critic_lstm:
            raise ValueError("policy_kwargs shared_lstm and enable_critic_lstm cannot both be "
                             "true (one LSTM shared with the critic, or a critic LSTM)")
        if kw.get("lstm_kwargs"):
            raise ValueError(f"policy_kwargs lstm_kwargs {short_repr(kw['lstm_kwargs'])} is "
                             "not allowed (the format records the LSTM's size and layers)")
    # the parameter count first, in closed form (the shapes below are then small to list)
    def count(n_in: int, widths: list[int], n_out: int) -> int:
        dims = [n_in, *widths, n_out]
        return sum((a + 1) * b for a, b in itertools.pairwise(dims))

    def lstm_count() -> int:
        return sum(4 * hidden * ((obs_dim if k == 0 else hidden) + hidden + 2)
                   for k in range(layers))

    if algo == "tqc":
        total = count(obs_dim, pi, act_dim * 2) + 2 * n_critics * count(obs_dim + act_dim,
                                                                        other, n_q)
    elif off_policy:
        total = (2 if algo == "td3" else 1) * count(obs_dim, pi, act_dim * 2) \
            + 2 * n_critics * count(obs_dim + act_dim, other, 1)
    elif recurrent:
        total = (lstm_count() * (2 if critic_lstm else 1) + count(hidden, pi, act_dim)
                 + count(hidden, other, 1) + act_dim
                 + (0 if shared or critic_lstm else (obs_dim + 1) * hidden))
    else:
        total = count(obs_dim, pi, act_dim) + count(obs_dim, other, 1)
    if total > MAX_POLICY_PARAMETERS:
        what = (f"net_arch {short_repr(arch)}" + (f" with an LSTM of {layers} x {hidden}"
                                                  if recurrent else "")
                + (f" with {n_critics} critics of {n_q} quantiles" if algo == "tqc" else ""))
        raise ValueError(f"policy_kwargs {what} declares about {total:,} parameters; at most "
                         f"{MAX_POLICY_PARAMETERS:,} are allowed "
                         "(ride_env_agents.policies.MAX_POLICY_PARAMETERS)")
    shapes: dict[str, list[int]] = {}
    if algo in ("ppo", "recurrent_ppo"):
        n_in = hidden if recurrent else obs_dim
        shapes.update(_mlp(n_in, pi, None, "mlp_extractor.policy_net"))
        shapes.update(_mlp(n_in, other, None, "mlp_extractor.value_net"))
        shapes["action_net.weight"] = [act_dim, pi[-1] if pi else n_in]
        shapes["value_net.weight"] = [1, other[-1] if other else n_in]
        if recurrent:
            shapes.update(_lstm(obs_dim, hidden, layers, "lstm_actor"))
            if critic_lstm:
                shapes.update(_lstm(obs_dim, hidden, layers, "lstm_critic"))
            elif not shared:
                shapes["critic.weight"] = [hidden, obs_dim]
        return shapes
    last_pi = pi[-1] if pi else obs_dim
    for k in range(n_critics):
        for net in ("critic", "critic_target"):
            shapes.update(_mlp(obs_dim + act_dim, other, n_q, f"{net}.qf{k}"))
    if algo in ("sac", "tqc"):
        shapes.update(_mlp(obs_dim, pi, None, "actor.latent_pi"))
        clip = kw.get("clip_mean", 2.0)
        gsde_clip = (kw.get("use_sde") is True and isinstance(clip, int | float)
                     and clip > 0)
        shapes["actor.mu.0.weight" if algo == "tqc" and gsde_clip
               else "actor.mu.weight"] = [act_dim, last_pi]
    else:
        for net in ("actor", "actor_target"):
            shapes.update(_mlp(obs_dim, pi, act_dim, f"{net}.mu"))
    return shapes


def read_safetensors_header(path: Path) -> dict[str, list[int]]:
    """The tensor shapes of a safetensors file, from its header alone (8-byte little-endian
    length, then JSON), checked: at most :data:`MAX_HEADER_BYTES` of header, allowed dtypes
    (:data:`TENSOR_DTYPES`), each tensor's byte range the size of its shape and inside the
    file, at most :data:`MAX_POLICY_PARAMETERS` values in all. Nothing else is read.

    Raises:
        ValueError: naming the file and what is wrong.
    """
    try:
        size = path.stat().st_size
        with path.open("rb") as fh:
            head = fh.read(8)
            if len(head) < 8:
                raise ValueError("shorter than a safetensors header")
            n = int.from_bytes(head, "little")
            if n > MAX_HEADER_BYTES or n > size - 8:
                raise ValueError(f"a header of {n:,} bytes (file {size:,} bytes; at most "
                                 f"{MAX_HEADER_BYTES:,} are read)")
            header = json.loads(fh.read(n).decode("utf-8"))
    except RecursionError:
        raise ValueError(f"{path}: not a safetensors file (header nested too deeply)") from None
    except (OSError, ValueError, UnicodeDecodeError) as e:
        raise ValueError(f"{path}: not a safetensors file ({short_repr(str(e), 200)})") from None
    if not isinstance(header, dict):
        raise ValueError(f"{path}: not a safetensors file (header is not a JSON object)")
    shapes: dict[str, list[int]] = {}
    total, end = 0, 0
    data = size - 8 - n
    for name, t in header.items():
        if name == "__metadata__":
            continue
        ok = (isinstance(t, dict) and set(t) == {"dtype", "shape", "data_offsets"}
              and t["dtype"] in TENSOR_DTYPES and isinstance(t["shape"], list)
              and len(t["shape"]) <= 4 and all(isinstance(d, int) and not isinstance(d, bool)
                                               and 0 <= d <= MAX_POLICY_PARAMETERS
                                               for d in t["shape"])
              and isinstance(t["data_offsets"], list) and len(t["data_offsets"]) == 2
              and all(isinstance(o, int) and not isinstance(o, bool) and o >= 0
                      for o in t["data_offsets"]))
        if not ok:
            raise ValueError(f"{path}: tensor {short_repr(name)} has a malformed header entry "
                             f"{short_repr(t)} (dtype one of {', '.join(TENSOR_DTYPES)}, "
                             "shape, data_offsets)")
        count = math.prod(t["shape"])
        total += count
        if total > MAX_POLICY_PARAMETERS:
            raise ValueError(f"{path}: more than {MAX_POLICY_PARAMETERS:,} values in its "
                             "tensors (ride_env_agents.policies.MAX_POLICY_PARAMETERS)")
        a, b = t["data_offsets"]
        if b - a != count * TENSOR_DTYPES[t["dtype"]] or b > data:
            raise ValueError(f"{path}: tensor {short_repr(name)}'s bytes {a}-{b} do not fit "
                             f"its shape {t['shape']} or the file ({data:,} data bytes)")
        end = max(end, b)
        shapes[str(name)] = list(t["shape"])
    if end != data:
        raise ValueError(f"{path}: {data - end:,} bytes after the last tensor; not a "
                         "safetensors file written by save_policy_files")
    return shapes


class PolicyFiles:
    """The files of a policy directory (module docstring), read once; the network is built
    on first use of :attr:`model`."""

    META_KEYS = ("format", "algo", "policy_class", "policy_kwargs", "observation_space",
                 "action_space", "env_kwargs", "residual")

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        missing = [f for f in POLICY_FILES if not (self.path / f).is_file()]
        if missing:
            old = [f for f in ("model.zip", "vecnormalize.pkl") if (self.path / f).exists()]
            raise ValueError(
                f"policy directory {short_repr(str(self.path))} lacks {', '.join(missing)} (a "
                f"policy needs {', '.join(POLICY_FILES)})"
                + (f"; its {', '.join(old)} are pickles, which are never loaded from a "
                   "policy directory: convert a run you trust with scripts/convert_policy.py"
                   if old else ""))
        src = self.path / META_FILE
        meta = _read_json(src)
        if not isinstance(meta, dict):
            raise ValueError(f"{src}: must be a JSON object")
        if _depth(meta) > MAX_JSON_DEPTH:
            raise ValueError(f"{src}: nested more than {MAX_JSON_DEPTH} levels deep")
        lack = [k for k in self.META_KEYS if k not in meta]
        extra = sorted(set(meta) - set(self.META_KEYS))
        if lack or extra:
            raise ValueError(f"{src}: " + (f"lacks {', '.join(lack)}" if lack
                                           else f"unknown keys {extra}")
                             + f" (keys: {', '.join(self.META_KEYS)})")
        if meta["format"] != FORMAT:
            raise ValueError(f"{src}: format {short_repr(meta['format'])} is not "
                             f"{short_repr(FORMAT)}")
        self.meta: dict[str, Any] = meta
        self.algo = str(meta["algo"]).lower()
        if (self.algo, meta["policy_class"]) not in POLICY_CLASSES:
            _policy_class(self.algo, str(meta["policy_class"])[:100], str(src))  # raises
        self._class_name = str(meta["policy_class"])
        self.observation_space = _space_from_json(meta["observation_space"],
                                                  f"{src}: observation_space")
        self.action_space = _space_from_json(meta["action_space"], f"{src}: action_space")
        for k in ("env_kwargs", "residual"):
            if not (_plain(meta[k]) and (meta[k] is None or isinstance(meta[k], dict))):
                raise ValueError(f"{src}: {k} must be a mapping of plain JSON values or null")
        self.env_kwargs: dict[str, Any] = dict(meta["env_kwargs"] or {})
        self.residual: Mapping[str, Any] | None = meta["residual"] or None
        norm = _read_json(self.path / NORM_FILE)
        if not isinstance(norm, dict):
            raise ValueError(f"{self.path / NORM_FILE}: must be a JSON object")
        self.vecnormalize = FrozenNormalize(norm, str(self.path / NORM_FILE))
        self.obs_dim = int(self.vecnormalize.obs_rms.mean.shape[0])
        if (self.observation_space.shape[0],) != (self.obs_dim,):
            raise ValueError(f"{self.path / NORM_FILE}: {self.obs_dim} observation entries, "
                             f"{src} says {self.observation_space.shape[0]}")
        cfg = self.path / "train_config.yaml"
        #: the training config (for people; the policy is defined by policy.json)
        self.config: dict[str, Any] = {}
        if cfg.is_file():
            from ride_env.config import read_yaml_file

            raw = read_yaml_file(cfg)  # ConfigError (a ValueError) naming the file
            if raw is not None and not isinstance(raw, dict):
                raise ValueError(f"{cfg}: expected a mapping, got {short_repr(raw)}")
            self.config = raw or {}
        # the declared architecture and the weights' header agree, within the limits,
        # before anything is built or the tensors are read
        self.act_dim = int(self.action_space.shape[0])
        try:
            expected = declared_shapes(self.algo, meta["policy_kwargs"],
                                       int(self.observation_space.shape[0]), self.act_dim)
        except ValueError as e:
            raise ValueError(f"{src}: {e}") from None
        wf = self.path / WEIGHTS_FILE
        self.tensor_shapes = read_safetensors_header(wf)
        for name, shape in expected.items():
            got = self.tensor_shapes.get(name)
            if got != shape:
                raise ValueError(f"{wf}: the tensors do not fit the architecture of "
                                 f"{src.name}: {name} " + (
                                     "is missing" if got is None else f"has shape {got}")
                                 + f", the architecture needs {shape}")
        self._model: Any = None

    @property
    def policy_class(self) -> type:
        """The allow-listed SB3 policy class (imports Stable-Baselines3)."""
        return _policy_class(self.algo, self._class_name, str(self.path / META_FILE))

    @property
    def model(self) -> Any:
        """The SB3 policy (on the CPU, in evaluation mode; ``predict`` as the model's)."""
        if self._model is None:
            import torch
            from safetensors import SafetensorError
            from safetensors.torch import load_file

            torch.set_num_threads(1)
            src = f"{self.path / META_FILE}"
            cls = self.policy_class
            kw = _decode_kwargs(cls, self.meta["policy_kwargs"], src)
            if "ortho_init" in kw:
                kw["ortho_init"] = False  # the weights are loaded next (saves the RNG)
            try:
                policy = cls(self.observation_space, self.action_space,
                                           lambda _: 0.0, **kw)
            except (TypeError, ValueError, KeyError, RuntimeError, AttributeError,
                    AssertionError) as e:
                raise ValueError(f"{src}: cannot build {self.meta['policy_class']} from "
                                 f"policy_kwargs {short_repr(self.meta['policy_kwargs'])}: "
                                 f"{short_repr(str(e), 200)}") from None
            wf = self.path / WEIGHTS_FILE
            try:
                state = load_file(wf, device="cpu")
            except (SafetensorError, OSError, ValueError) as e:
                raise ValueError(f"{wf}: not a safetensors file ({e})") from None
            try:
                policy.load_state_dict(state, strict=True)
            except RuntimeError as e:
                raise ValueError(f"{wf}: the tensors do not fit {self.meta['policy_class']}"
                                 f" with {short_repr(self.meta['policy_kwargs'])}: "
                                 f"{short_repr(str(e), 200)}") from None
            policy.set_training_mode(False)
            self._model = policy
        return self._model


class ModelPolicy:
    """An SB3 model as a batched controller: deterministic actions on observations
    normalised by frozen VecNormalize statistics, optionally as a residual on a base law
    (the one action path of the shipped policies and of the validation during training).

    A recurrent model (sb3-contrib's RecurrentPPO, or its ``MlpLstmPolicy``: it has an
    ``lstm_actor``) carries its LSTM states per member of the batch: ``predict`` is called
    with the states it returned last and ``episode_start`` true for the members whose
    episode starts (every member on the first call after :meth:`reset`, the masked ones
    after ``reset(mask)``), as sb3-contrib's own evaluation loop does.

    Args:
        model: the SB3 model or policy (anything with ``predict(obs, deterministic=True)``;
            a recurrent one: ``predict(obs, state, episode_start, deterministic=True)``).
        vecnormalize: the VecNormalize (or :class:`FrozenNormalize`) whose
            ``normalize_obs`` is applied, or None.
        residual: the bound base law of a residual policy, or None.
    """

    name = "learned"

    def __init__(self, model: Any, vecnormalize: Any = None, residual: Any = None) -> None:
        self.model = model
        self.vecnormalize = vecnormalize
        self.residual = residual
        #: whether the model is recurrent (then: its LSTM states and episode starts)
        self.recurrent = hasattr(getattr(model, "policy", model), "lstm_actor")
        self.state: tuple[NDArray[Any], ...] | None = None
        self.starts: NDArray[np.bool_] | None = None

    def __call__(self, obs: ArrayLike, config_index: ArrayLike | None = None
                 ) -> NDArray[np.float32]:
        o = np.asarray(obs, dtype=np.float32)
        if o.ndim == 1:
            o = o[None]
        base = None
        if self.residual is not None:
            base = self.residual.base_action(o, config_index)
            o = self.residual.augment(o, base)
        x = self.vecnormalize.normalize_obs(o) if self.vecnormalize is not None else o
        if self.recurrent:
            n = o.shape[0]
            if self.starts is None or self.starts.shape[0] != n:
                self.starts, self.state = np.ones(n, dtype=bool), None
            act, self.state = self.model.predict(x, state=self.state,
                                                 episode_start=self.starts,
                                                 deterministic=True)
            self.starts = np.zeros(n, dtype=bool)
        else:
            act, _ = self.model.predict(x, deterministic=True)
        act = np.asarray(act, dtype=np.float32).reshape(o.shape[0], -1)
        if base is not None:
            return self.residual.combine(base, act)
        return np.clip(act, -1.0, 1.0)

    def reset(self, mask: ArrayLike | None = None) -> None:
        """Start new episodes: every member (``mask`` None) or the masked ones. A recurrent
        network's LSTM states of those members start from zero on the next call (the other
        members keep theirs); a feed-forward network is stateless. A stateful residual base
        (the adaptive ISO LQR's road-severity estimate) is reset."""
        if self.recurrent:
            if mask is None or self.starts is None:
                self.starts, self.state = None, None
            else:
                m = np.asarray(mask, dtype=bool).reshape(-1)
                if m.size != self.starts.size:
                    raise ValueError(f"reset mask must have {self.starts.size} entries, got "
                                     f"{m.size}")
                self.starts = self.starts | m
        if self.residual is not None:
            self.residual.reset(mask)


class LearnedPolicy(ModelPolicy):
    """A loaded policy directory bound to a :class:`RideBatch`."""

    def __init__(self, files: Any, core: RideBatch) -> None:
        residual = None
        if files.residual:
            from ride_env_agents.residual import ResidualAction

            residual = ResidualAction(core, files.residual)
        dim = core.obs_dim + (residual.extra_dim if residual else 0)
        if files.obs_dim != dim:
            raise ValueError(f"policy {files.path} expects {files.obs_dim} "
                             f"observation entries, the env gives {dim}: make the env with "
                             f"the policy's env_kwargs {short_repr(files.env_kwargs)}")
        self.files = files
        self.core = core
        super().__init__(files.model, files.vecnormalize, residual)


def load_policy(path: str | Path) -> PolicyFiles:
    """The files of a policy directory (see the module docstring)."""
    return PolicyFiles(path)


def policy_spec(path: str | Path, label: str | None = None) -> ControllerSpec:
    """A :class:`ControllerSpec` of a policy directory for the evaluation protocol."""
    return files_spec(load_policy(path), path, label)


def files_spec(files: Any, path: str | Path, label: str | None = None) -> ControllerSpec:
    """:func:`policy_spec` of loaded files (a :class:`PolicyFiles` or an object with its
    attributes ``model``, ``vecnormalize``, ``residual``, ``env_kwargs``, ``algo``)."""
    full = bool(files.env_kwargs.get("full_state", False))
    version = int(files.env_kwargs.get("observation_version", 0))
    extra = (set(files.env_kwargs) - set(TRAINING_ONLY_FIELDS)
             - {"full_state", "observation_version"})
    if extra:
        raise ValueError(f"policy {path}: env_kwargs {sorted(extra)} change the vehicle, the "
                         "dampers or the observation; the benchmark evaluates policies on the "
                         "task's own hardware (allowed to differ in training: "
                         f"{', '.join(TRAINING_ONLY_FIELDS)})")

    def build(core: RideBatch) -> LearnedPolicy:
        return LearnedPolicy(files, core)

    params = {"path": str(path), "algo": files.algo}
    if files.residual:
        params["residual"] = dict(files.residual)
    return ControllerSpec(label or ("learned residual" if files.residual else "learned"),
                          build, full_state=full, kind="learned", params=params,
                          observation_version=version)


def shipped_policy_dir(task: str) -> Path:
    """``agents/policies/<task>`` (may not exist)."""
    return SHIPPED_DIR / task


def shipped_policies() -> dict[str, Path]:
    """Task -> directory of every shipped policy (trained by ``ride-env train``)."""
    return policy_dirs(SHIPPED_DIR)


def imitation_policies() -> dict[str, Path]:
    """Task -> directory of every shipped oracle-imitation policy."""
    return policy_dirs(IMITATION_DIR)


def sensor_policies() -> dict[str, Path]:
    """Task -> directory of every shipped sensor student (:data:`SENSOR_DIR`)."""
    return policy_dirs(SENSOR_DIR)


def check_policy_folders(root: str | Path, option: str = "--policies",
                         tasks: Sequence[str] | None = None) -> dict[str, Path]:
    """The policy directories of a user's folder (named by task), each one checked in full
    before a benchmark starts: its files read and validated, the network built and its
    weights loaded (a foreign folder is untrusted; nothing in it can run code and nothing
    is built beyond the limits of :func:`declared_shapes`).

    Raises:
        ValueError: one line naming ``option``, the task folder and what is wrong: a folder
            that is not a directory or holds no policy named by a task; a task folder that
            only holds SB3's pickles (say how to convert them) or a malformed policy.
    """
    from ride_env.envs.tasks import TASKS

    root = Path(root)
    if not root.is_dir():
        raise ValueError(f"{option} {short_repr(str(root))} is not a directory")
    wanted = list(TASKS) if tasks is None else list(tasks)
    found: dict[str, Path] = {}
    for name in wanted:
        d = root / name
        if not d.is_dir():
            continue
        try:
            files = PolicyFiles(d)
            _ = files.model
        except (ValueError, TypeError, KeyError, OSError) as e:
            raise ValueError(f"{option} {short_repr(str(root))}: the policy folder {name} is "
                             f"refused: {one_line(e, 400)}") from None
        found[name] = d
    if not found:
        others = sorted(p.name for p in root.iterdir() if p.is_dir()) if root.is_dir() else []
        import difflib

        close = [m for o in others for m in difflib.get_close_matches(o, list(TASKS), n=1)]
        raise ValueError(f"{option} {short_repr(str(root))} holds no policy folder named by "
                         f"a task ({', '.join(wanted)})"
                         + (f"; it has {short_repr(others)}" if others else "")
                         + (f". Did you mean {short_repr(close[0])}?" if close else ""))
    return found


def policy_dirs(root: str | Path) -> dict[str, Path]:
    """Task -> policy directory (one with a ``policy.json``) of a folder named by task.
    A folder with only SB3's pickles (``model.zip``) is not one (see the module docstring)."""
    root = Path(root)
    if not root.is_dir():
        return {}
    return {p.name: p for p in sorted(root.iterdir()) if (p / META_FILE).is_file()}
