"""Residual policies: a learned correction on top of a classical controller.

The residual action of a policy π is added to the base controller's action and clipped,

    a = clip(a_base(o) + scale · π(õ), −1, 1),   õ = [o, a_base(o)],

so the policy observes the environment's observation followed by the base action, and a
policy that outputs zero reproduces the base controller exactly (residual reinforcement
learning, Johannink et al. 2019; Silver et al. 2018). The base is a stateless law (its
action a function of the current observation and trailer load only: the clipped LQR
(:class:`ride_env_agents.lqr.ClippedLQR`), the clipped ISO LQR without road-severity
adaptation (:class:`ride_env_agents.iso_lqr.ClippedISOLQR`), skyhook, groundhook, hybrid or
passive) or the stateful adaptive ISO LQR
(:class:`ride_env_agents.iso_lqr.AdaptiveISOLQR`, :data:`STATEFUL_FAMILIES`: it keeps a
running road-severity estimate per environment). A stateful base is reset with the policy
(:meth:`ResidualAction.reset`, per episode, by mask in a batch); in the training wrapper
its state is cleared for every member whose episode ended, and the terminal observation
of such a member (used only to bootstrap the value of a truncated episode) is completed
with the base action of the step before, since evaluating the base on it would advance
the estimate.

With ``severity: true`` (adaptive base only) the policy also observes the base's
road-severity estimate, ``õ = [o, s, a_base]`` with ``s`` the scheduled stroke-weight
factor's log10 per member
(:meth:`ride_env_agents.iso_lqr.ClippedISOLQR.severity_feature`): the information the
adaptive law has and the instantaneous observation lacks (a memory of the road's
roughness).

With ``history: k`` (and ``history_stride: s``, default 1) the policy also observes a
frame stack of its past observations, ``õ = [o_t, o_{t−s}, …, o_{t−ks}, (s,) a_base]``
(each the env's observation at that control step; at an episode's start the missing past
is the first observation repeated, as in SB3's ``VecFrameStack``): a memory of any
base, kept per member and reset with the policy.

With ``estimate: true`` (an LQG base, :data:`ESTIMATE_FAMILIES`, on the version-1 sensor
observation) the policy also observes the base's Kalman-filter estimate ê (condensed
vehicle state, road heights and rates, the driver's ISO filter states; each entry divided
by its typical size), ``õ = [o, (frames,) ê, a_base]``: the filter's memory of the
sensors, the alternative to a frame stack (issue 21).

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

__all__ = ["ESTIMATE_FAMILIES", "STATEFUL_FAMILIES", "STATELESS_FAMILIES", "ResidualAction",
           "ResidualVecEnv", "check_residual"]

#: Base controller families a residual may use (stateless laws).
STATELESS_FAMILIES = ("passive", "passive_best", "skyhook_on_off", "skyhook_continuous",
                      "groundhook", "hybrid", "clipped_lqr", "clipped_iso_lqr",
                      "preview_iso_lqr")
#: Base families with an internal state (reset per episode): the adaptive ISO LQR's
#: road-severity estimate, the LQGs' Kalman filter (:mod:`ride_env_agents.lqg`, which read
#: the version-1 sensor observation; ``fleet_lqg_iso`` also its stroke-usage schedule).
STATEFUL_FAMILIES = ("adaptive_iso_lqr", "lqg_iso", "adaptive_lqg_iso", "fleet_lqg_iso")
#: Base families with a Kalman-filter estimate a residual may observe (``estimate: true``).
ESTIMATE_FAMILIES = ("lqg_iso", "adaptive_lqg_iso", "fleet_lqg_iso")


def check_residual(spec: Mapping[str, Any]) -> dict[str, Any]:
    """Validate ``{"family": ..., "params": {...}, "scale": s}``; returns a clean copy."""
    allowed = {"family", "params", "scale", "severity", "history", "history_stride",
               "estimate"}
    bad = [k for k in spec if k not in allowed]
    if bad:
        raise ValueError(f"residual.{bad[0]} is not allowed; allowed: {', '.join(sorted(allowed))}")
    fam = spec.get("family")
    if fam not in STATELESS_FAMILIES + STATEFUL_FAMILIES:
        raise ValueError(f"residual.family={fam!r} is not allowed; allowed: "
                         f"{', '.join(STATELESS_FAMILIES + STATEFUL_FAMILIES)}")
    params = spec.get("params") or {}
    if not isinstance(params, Mapping):
        raise ValueError(f"residual.params must be a mapping, got {params!r}")
    if fam == "clipped_iso_lqr" and float(params.get("q_stroke_gain", 0.0) or 0.0) != 0.0:
        raise ValueError("residual.params.q_stroke_gain must be 0: the road-severity "
                         "adaptation is the family adaptive_iso_lqr")
    scale = spec.get("scale", 1.0)
    if not (isinstance(scale, int | float) and np.isfinite(scale) and 0 < scale <= 2):
        raise ValueError(f"residual.scale={scale!r} is not allowed; must be in (0, 2]")
    severity = spec.get("severity", False)
    if not isinstance(severity, bool):
        raise ValueError(f"residual.severity must be true or false, got {severity!r}")
    if severity and fam != "adaptive_iso_lqr":
        raise ValueError("residual.severity=true needs a base with a severity estimate; "
                         "allowed families: adaptive_iso_lqr")
    estimate = spec.get("estimate", False)
    if not isinstance(estimate, bool):
        raise ValueError(f"residual.estimate must be true or false, got {estimate!r}")
    if estimate and fam not in ESTIMATE_FAMILIES:
        raise ValueError(f"residual.estimate=true needs a base with a Kalman filter; "
                         f"allowed families: {', '.join(ESTIMATE_FAMILIES)}")
    out = {"family": fam, "params": dict(params), "scale": float(scale)}
    if severity:  # written only when on, so that older policy files read the same
        out["severity"] = True
    if estimate:
        out["estimate"] = True
    for key, lo, hi in (("history", 0, 32), ("history_stride", 1, 100)):
        v = spec.get(key, lo)
        if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
            raise ValueError(f"residual.{key}={v!r} is not allowed; must be an integer in "
                             f"[{lo}, {hi}]")
        if v != lo:
            out[key] = v
    if "history_stride" in out and "history" not in out:
        raise ValueError("residual.history_stride needs residual.history >= 1")
    return out


class ResidualAction:
    """The base controller of a residual policy, bound to a :class:`RideBatch`."""

    def __init__(self, core: RideBatch, spec: Mapping[str, Any]) -> None:
        from ride_env_agents.tuning import make_spec

        self.spec = check_residual(spec)
        self.base = make_spec(self.spec["family"], self.spec["params"]).build(core)
        self.scale = self.spec["scale"]
        self.n_act = core.n_act
        self.severity = bool(self.spec.get("severity", False))
        self.history = int(self.spec.get("history", 0))
        self.history_stride = int(self.spec.get("history_stride", 1))
        self.estimate = bool(self.spec.get("estimate", False))
        #: entries of the filter's estimate observed (``estimate``), in units of their
        #: typical size (:attr:`ride_env_agents.lqg.SensorModel.scale`)
        self.estimate_dim = int(self.base.models[0].n_e) if self.estimate else 0
        self._estimate: NDArray[np.float32] | None = None
        #: the policy's observation has a state (a stateful base or a frame stack)
        self.stateful = self.spec["family"] in STATEFUL_FAMILIES or self.history > 0
        #: entries the policy observes beyond the env's observation
        self.extra_dim = (self.n_act + (1 if self.severity else 0)
                          + self.history * core.obs_dim + self.estimate_dim)
        self._feature: NDArray[np.float32] | None = None
        #: past observations, newest first (n, history·stride, obs_dim); NaN: none yet
        self._past: NDArray[np.float32] | None = None

    def reset(self, mask: ArrayLike | None = None) -> None:
        """Clear the base's state and the frame stack (all members, or those where
        ``mask`` is true)."""
        self.base.reset(mask)
        if self._past is not None:
            if mask is None:
                self._past = None
            else:
                self._past[np.asarray(mask, dtype=bool)] = np.nan

    def _frames(self, o: NDArray[np.float32]) -> NDArray[np.float32]:
        """The stacked past observations (n, history·obs_dim) for observations ``o``,
        then ``o`` pushed onto the stack (once per control step)."""
        n, d = o.shape
        depth = self.history * self.history_stride
        if self._past is None or self._past.shape[0] != n:
            self._past = np.full((n, depth, d), np.nan, dtype=np.float32)
        fresh = np.isnan(self._past[:, 0, 0])
        self._past[fresh] = o[fresh, None, :]
        s = self.history_stride
        out = self._past[:, s - 1::s].reshape(n, -1).copy()
        self._past = np.concatenate([o[:, None, :], self._past[:, :-1]], axis=1)
        return out

    def base_action(self, obs: ArrayLike, config_index: ArrayLike | None = None
                    ) -> NDArray[np.float32]:
        """a_base (n, n_act) for observations (n, obs_dim); a stateful base advances its
        state (call it once per control step with the whole batch)."""
        a = np.asarray(self.base(obs, config_index), dtype=np.float32)
        if self.severity:
            self._feature = np.asarray(self.base.severity_feature(), dtype=np.float32)
        if self.estimate:
            self._estimate = (np.asarray(self.base._xhat, dtype=np.float64)
                              / self.base.models[0].scale).astype(np.float32)
        return a

    def augment(self, obs: ArrayLike, a_base: ArrayLike) -> NDArray[np.float32]:
        """õ = [o, (past frames,) (severity,) (estimate,) a_base] (n, obs_dim + extra_dim)
        float32; the severity and the filter's estimate are those of the last
        :meth:`base_action` call; with a frame stack
        ``o`` is pushed onto it (call once per control step, with the whole batch)."""
        parts = [np.asarray(obs, dtype=np.float32)]
        if self.history:
            parts.append(self._frames(parts[0]))
        if self.severity:
            if self._feature is None or self._feature.shape[0] != parts[0].shape[0]:
                raise RuntimeError("augment needs the base_action of the same batch first")
            parts.append(self._feature[:, None])
        if self.estimate:
            if self._estimate is None or self._estimate.shape[0] != parts[0].shape[0]:
                raise RuntimeError("augment needs the base_action of the same batch first")
            parts.append(self._estimate)
        parts.append(np.asarray(a_base, dtype=np.float32))
        return np.concatenate(parts, axis=1)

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
            dim = core.obs_dim + self.residual.extra_dim
            obs_space = spaces.Box(-OBS_BOUND, OBS_BOUND, (dim,), np.float32)
            super().__init__(venv, observation_space=obs_space)
            self._raw: NDArray[np.float32] | None = None
            self._base: NDArray[np.float32] | None = None
            self._aug: NDArray[np.float32] | None = None
            self._ci: NDArray[np.intp] | None = None

        def _observe(self, obs: NDArray[np.float32]) -> NDArray[np.float32]:
            self._raw = obs
            self._ci = self.core.config_index.copy()
            self._base = self.residual.base_action(obs, self._ci)
            self._aug = self.residual.augment(obs, self._base)
            return self._aug

        def reset(self) -> NDArray[np.float32]:
            self.residual.reset()
            return self._observe(self.venv.reset())

        def step_async(self, actions: np.ndarray) -> None:
            if self._base is None:
                raise RuntimeError("reset the environment before stepping it")
            self.venv.step_async(self.residual.combine(self._base, actions))

        def step_wait(self) -> tuple[Any, ...]:
            ci_before = self._ci
            prev = self._aug
            obs, rew, done, infos = self.venv.step_wait()
            res = self.residual
            for i in np.flatnonzero(done):
                term = infos[i].get("terminal_observation")
                if term is None:
                    continue
                t = np.asarray(term, dtype=np.float32)
                if res.stateful:  # the extra entries of the step before (module docstring)
                    assert prev is not None
                    infos[i]["terminal_observation"] = np.concatenate(
                        [t, prev[i, t.shape[0]:]]).astype(np.float32)
                else:
                    tb = res.base_action(t[None], None if ci_before is None
                                         else ci_before[i:i + 1])
                    infos[i]["terminal_observation"] = res.augment(t[None], tb)[0]
            if res.stateful and np.any(done):
                res.reset(np.asarray(done, dtype=bool))
            return self._observe(obs), rew, done, infos

    return _ResidualVecEnv


def ResidualVecEnv(venv: Any, spec: Mapping[str, Any]) -> Any:
    """Wrap a :class:`~ride_env.envs.sb3.RideSB3VecEnv` for residual training (imports
    stable-baselines3 on use)."""
    return _vec_env_wrapper()(venv, spec)
