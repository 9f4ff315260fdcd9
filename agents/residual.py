"""Residual policies: a learned correction on top of a classical controller.

The residual action of a policy π is added to the base controller's action and clipped,

    a = clip(a_base(o) + scale · π(õ), −1, 1),   õ = [o, a_base(o)],

so the policy observes the environment's observation followed by the base action, and a
policy that outputs zero reproduces the base controller exactly (residual reinforcement
learning, Johannink et al. 2019; Silver et al. 2018). The base must be stateless (its
action a function of the current observation and trailer load only), so that the
terminal observation of an episode can be completed exactly: the clipped LQR
(:class:`ride_env_agents.lqr.ClippedLQR`), the clipped ISO LQR without road-severity adaptation
(:class:`ride_env_agents.iso_lqr.ClippedISOLQR`), skyhook, groundhook, hybrid or passive.

:class:`ResidualVecEnv` is the training-time wrapper (an SB3 ``VecEnvWrapper`` around
:class:`ride_env.envs.sb3.RideSB3VecEnv`); :class:`ResidualAction` is the same arithmetic
for deployment (used by :class:`ride_env_agents.policies.LearnedPolicy`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ride_env.envs.core import RideBatch

__all__ = ["STATELESS_FAMILIES", "ResidualAction", "ResidualVecEnv", "check_residual"]

#: Base controller families a residual may use (stateless laws).
STATELESS_FAMILIES = ("passive", "passive_best", "skyhook_on_off", "skyhook_continuous",
                      "groundhook", "hybrid", "clipped_lqr", "clipped_iso_lqr",
                      "preview_iso_lqr")


def check_residual(spec: Mapping[str, Any]) -> dict[str, Any]:
    """Validate ``{"family": ..., "params": {...}, "scale": s}``; returns a clean copy."""
    allowed = {"family", "params", "scale"}
    bad = [k for k in spec if k not in allowed]
    if bad:
        raise ValueError(f"residual.{bad[0]} is not allowed; allowed: {', '.join(sorted(allowed))}")
    fam = spec.get("family")
    if fam not in STATELESS_FAMILIES:
        raise ValueError(f"residual.family={fam!r} is not allowed; allowed (stateless "
                         f"controllers): {', '.join(STATELESS_FAMILIES)}")
    params = spec.get("params") or {}
    if not isinstance(params, Mapping):
        raise ValueError(f"residual.params must be a mapping, got {params!r}")
    if fam == "clipped_iso_lqr" and float(params.get("q_stroke_gain", 0.0) or 0.0) != 0.0:
        raise ValueError("residual.params.q_stroke_gain must be 0: the road-severity "
                         "adaptation keeps a running estimate, and a residual's base must be "
                         "stateless")
    scale = spec.get("scale", 1.0)
    if not (isinstance(scale, int | float) and np.isfinite(scale) and 0 < scale <= 2):
        raise ValueError(f"residual.scale={scale!r} is not allowed; must be in (0, 2]")
    return {"family": fam, "params": dict(params), "scale": float(scale)}


class ResidualAction:
    """The base controller of a residual policy, bound to a :class:`RideBatch`."""

    def __init__(self, core: RideBatch, spec: Mapping[str, Any]) -> None:
        from ride_env_agents.tuning import make_spec

        self.spec = check_residual(spec)
        self.base = make_spec(self.spec["family"], self.spec["params"]).build(core)
        self.scale = self.spec["scale"]
        self.n_act = core.n_act

    def base_action(self, obs: ArrayLike, config_index: ArrayLike | None = None
                    ) -> NDArray[np.float32]:
        """a_base (n, n_act) for observations (n, obs_dim)."""
        return np.asarray(self.base(obs, config_index), dtype=np.float32)

    @staticmethod
    def augment(obs: ArrayLike, a_base: ArrayLike) -> NDArray[np.float32]:
        """õ = [o, a_base] (n, obs_dim + n_act) float32."""
        return np.concatenate([np.asarray(obs, dtype=np.float32),
                               np.asarray(a_base, dtype=np.float32)], axis=1)

    def combine(self, a_base: ArrayLike, residual: ArrayLike) -> NDArray[np.float32]:
        """clip(a_base + scale·residual, −1, 1)."""
        a = np.asarray(a_base, dtype=np.float64) + self.scale * np.asarray(residual,
                                                                          dtype=np.float64)
        return np.clip(a, -1.0, 1.0).astype(np.float32)


def _vec_env_wrapper() -> type:
    from gymnasium import spaces
    from stable_baselines3.common.vec_env import VecEnvWrapper

    from ride_env.envs.core import OBS_BOUND

    class _ResidualVecEnv(VecEnvWrapper):
        """SB3 wrapper: the agent's action is the residual; observations get a_base."""

        def __init__(self, venv: Any, spec: Mapping[str, Any]) -> None:
            core = venv.core
            self.residual = ResidualAction(core, spec)
            self.core = core
            dim = core.obs_dim + core.n_act
            obs_space = spaces.Box(-OBS_BOUND, OBS_BOUND, (dim,), np.float32)
            super().__init__(venv, observation_space=obs_space)
            self._raw: NDArray[np.float32] | None = None
            self._base: NDArray[np.float32] | None = None
            self._ci: NDArray[np.intp] | None = None

        def _observe(self, obs: NDArray[np.float32]) -> NDArray[np.float32]:
            self._raw = obs
            self._ci = self.core.config_index.copy()
            self._base = self.residual.base_action(obs, self._ci)
            return self.residual.augment(obs, self._base)

        def reset(self) -> NDArray[np.float32]:
            return self._observe(self.venv.reset())

        def step_async(self, actions: np.ndarray) -> None:
            if self._base is None:
                raise RuntimeError("reset the environment before stepping it")
            self.venv.step_async(self.residual.combine(self._base, actions))

        def step_wait(self) -> tuple[Any, ...]:
            ci_before = self._ci
            obs, rew, done, infos = self.venv.step_wait()
            for i in np.flatnonzero(done):
                term = infos[i].get("terminal_observation")
                if term is not None:
                    t = np.asarray(term, dtype=np.float32)[None]
                    tb = self.residual.base_action(t, None if ci_before is None
                                                   else ci_before[i:i + 1])
                    infos[i]["terminal_observation"] = self.residual.augment(t, tb)[0]
            return self._observe(obs), rew, done, infos

    return _ResidualVecEnv


def ResidualVecEnv(venv: Any, spec: Mapping[str, Any]) -> Any:
    """Wrap a :class:`~ride_env.envs.sb3.RideSB3VecEnv` for residual training (imports
    stable-baselines3 on use)."""
    return _vec_env_wrapper()(venv, spec)
