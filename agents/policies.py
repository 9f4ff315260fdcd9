"""Learned policies as batched controllers: an SB3 model, its VecNormalize statistics and
the training config, evaluated deterministically.

A policy directory (written by ``ride-env train``; the shipped ones are under
``agents/policies/<Task>/``) holds ``model.zip``, ``vecnormalize.pkl`` and
``train_config.yaml``. :func:`load_policy` reads it; :class:`LearnedPolicy` maps
observations (n, obs_dim) to actions (n, n_act) in one forward pass:

    a = π_det((clip((o − μ)/√(σ² + ε), ±clip_obs))

(the saved VecNormalize's own ``normalize_obs``, statistics frozen), and for a
residual policy (:mod:`agents.residual`) the base action is appended to ``o`` first and
added to the output. Evaluation is deterministic: the same observations give the same
actions, bit for bit (CPU torch, one thread).
"""

from __future__ import annotations

import pickle
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from agents.evaluation import ControllerSpec
from ride_env.envs.core import RideBatch

__all__ = ["LearnedPolicy", "ModelPolicy", "PolicyFiles", "load_policy", "policy_spec",
           "shipped_policies", "shipped_policy_dir"]

SHIPPED_DIR = Path(__file__).resolve().parent / "policies"
#: Policies cloned from the clairvoyant oracle (:mod:`agents.imitation`,
#: ``scripts/train_imitation.py``; their ``meta.json`` has the reproducing command).
IMITATION_DIR = Path(__file__).resolve().parent / "policies_imitation"
#: Benchmark label of the imitation policies.
IMITATION_LABEL = "learned (oracle imitation)"

#: Task fields a policy may have been trained with differently from the task itself: the
#: reward and the training distribution. They do not change what the policy observes or
#: the vehicle it acts on, so it is evaluated on the task as registered.
TRAINING_ONLY_FIELDS = ("reward_reference_m_s2", "reward_weights", "stroke_penalty_weight",
                        "stroke_penalty_start", "episode_s", "warmup_s", "roads",
                        "speed_range_m_s", "loads", "exact_road")


class PolicyFiles:
    """The files of a policy directory, loaded once (model, normalisation, config)."""

    def __init__(self, path: str | Path) -> None:
        import yaml

        self.path = Path(path)
        need = ["model.zip", "vecnormalize.pkl", "train_config.yaml"]
        missing = [f for f in need if not (self.path / f).exists()]
        if missing:
            raise ValueError(f"policy directory {str(self.path)!r} lacks {', '.join(missing)}"
                             f" (a policy needs {', '.join(need)})")
        self.config: dict[str, Any] = yaml.safe_load((self.path / "train_config.yaml")
                                                     .read_text()) or {}
        with open(self.path / "vecnormalize.pkl", "rb") as fh:
            #: the frozen VecNormalize (SB3 pickles it without its venv); its
            #: ``normalize_obs`` is pure: it never updates the statistics
            self.vecnormalize: Any = pickle.load(fh)
        self.obs_dim = int(np.shape(self.vecnormalize.obs_rms.mean)[0])
        self.algo = str(self.config.get("algo", "ppo")).lower()
        self.env_kwargs: dict[str, Any] = dict(self.config.get("env_kwargs") or {})
        self.residual: Mapping[str, Any] | None = self.config.get("residual")
        self._model: Any = None

    @property
    def model(self) -> Any:
        """The SB3 model (loaded on first use, on the CPU)."""
        if self._model is None:
            import torch
            from stable_baselines3 import PPO, SAC, TD3

            torch.set_num_threads(1)
            algos = {"ppo": PPO, "sac": SAC, "td3": TD3}
            if self.algo not in algos:
                raise ValueError(f"{self.path}/train_config.yaml: algo {self.algo!r} is not "
                                 f"allowed; allowed: {', '.join(algos)}")
            self._model = algos[self.algo].load(self.path / "model.zip", device="cpu")
        return self._model


class ModelPolicy:
    """An SB3 model as a batched controller: deterministic actions on observations
    normalised by frozen VecNormalize statistics, optionally as a residual on a base law
    (the one action path of the shipped policies and of the validation during training).

    Args:
        model: the SB3 model (anything with ``predict(obs, deterministic=True)``).
        vecnormalize: the VecNormalize whose ``normalize_obs`` is applied, or None.
        residual: the bound base law of a residual policy, or None.
    """

    name = "learned"

    def __init__(self, model: Any, vecnormalize: Any = None, residual: Any = None) -> None:
        self.model = model
        self.vecnormalize = vecnormalize
        self.residual = residual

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
        act, _ = self.model.predict(x, deterministic=True)
        act = np.asarray(act, dtype=np.float32).reshape(o.shape[0], -1)
        if base is not None:
            return self.residual.combine(base, act)
        return np.clip(act, -1.0, 1.0)

    def reset(self, mask: ArrayLike | None = None) -> None:
        """Stateless (nothing to forget)."""


class LearnedPolicy(ModelPolicy):
    """A loaded policy directory bound to a :class:`RideBatch`."""

    def __init__(self, files: PolicyFiles, core: RideBatch) -> None:
        residual = None
        if files.residual:
            from agents.residual import ResidualAction

            residual = ResidualAction(core, files.residual)
        dim = core.obs_dim + (core.n_act if residual else 0)
        if files.obs_dim != dim:
            raise ValueError(f"policy {files.path} expects {files.obs_dim} "
                             f"observation entries, the env gives {dim}: make the env with "
                             f"the policy's env_kwargs {files.env_kwargs!r}")
        self.files = files
        self.core = core
        super().__init__(files.model, files.vecnormalize, residual)


def load_policy(path: str | Path) -> PolicyFiles:
    """The files of a policy directory (see the module docstring)."""
    return PolicyFiles(path)


def policy_spec(path: str | Path, label: str | None = None) -> ControllerSpec:
    """A :class:`ControllerSpec` of a policy directory for the evaluation protocol."""
    files = load_policy(path)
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


def policy_dirs(root: str | Path) -> dict[str, Path]:
    """Task -> policy directory (one with a ``model.zip``) of a folder named by task."""
    root = Path(root)
    if not root.is_dir():
        return {}
    return {p.name: p for p in sorted(root.iterdir()) if (p / "model.zip").exists()}
