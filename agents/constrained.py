"""Stroke as a constraint: a Lagrange multiplier on the fraction of time beyond the usable stroke.

The benchmark's stroke rule (:data:`ride_env_agents.evaluation.STROKE_EXCEEDANCE_LIMIT`) asks that,
for every damper, the fraction of physics samples with |stroke| beyond the usable stroke
(``RideTask.dampers[j].stroke_limit_m``) be at most 0.5 %. Constrained training poses
that rule as the constraint of a constrained MDP,

    maximise E[Σ r_t]   subject to   E[c_t] <= d,
    c_t = max_j (1/K) Σ_k 1{|Δ_j(t, k)| > Δ_max,j}     (the K physics samples of step t),

and solves its Lagrangian relaxation (Altman 1999; Ray, Achiam & Amodei 2019): the agent
maximises the shaped reward

    r'_t = r_t − λ · s · c_t

(``s``: ``cost_scale``, reward units per unit of exceedance fraction), and the multiplier
follows projected dual ascent on the mean cost of the samples collected since its last
update,

    λ <- clip(λ + η · (mean c − d) / d, 0, λ_max),

the violation taken relative to the target d so that η (``lambda_lr``) is scale-free.
PPO updates λ after every rollout; SAC and TD3 every ``update_freq_steps`` timesteps.

The cost is the environments' own ``info["cost"]`` (:attr:`RideBatch.last_cost`, the
same samples and the same comparison |Δ| > Δ_max as the benchmark's
:func:`ride_env_agents.evaluation.rollout`), so the training signal is the rule itself;
:func:`stroke_cost` recomputes it from recorded samples. The cost of
the whole episode is the mean of the per-step costs (every step has the same number of
samples), so E[c_t] is the expected exceedance fraction.

:class:`StrokeConstraint` holds λ, its update and history (saved in training checkpoints);
:func:`StrokeCostVecEnv` is the SB3 ``VecEnvWrapper`` that copies the cost into
``info["stroke_cost"]`` and shapes the reward. It goes *inside* ``VecNormalize``: the
reward normaliser sees the shaped reward,
and the cost never sees a normalised quantity. :func:`lagrange_callback` updates λ.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ride_env.envs.core import RideBatch

__all__ = ["OFF_POLICY_UPDATE_STEPS", "ConstraintConfig", "StrokeConstraint",
           "StrokeCostVecEnv", "lagrange_callback", "stroke_cost"]

#: Steps between multiplier updates of SAC and TD3 when ``update_freq_steps`` is null.
OFF_POLICY_UPDATE_STEPS = 16_384


@dataclass(frozen=True)
class ConstraintConfig:
    """The ``constraint`` block of a training config (checked by :mod:`ride_env_agents.train`).

    Attributes:
        exceedance_limit: target d of the expected exceedance fraction (max over
            dampers), in (0, 1]; below the benchmark's 0.005 for a margin.
        lambda_init: λ at the start of training (>= 0).
        lambda_lr: η of the dual ascent (> 0), per unit of relative violation.
        lambda_max: upper bound of λ (>= lambda_init).
        cost_scale: s, reward units per unit of exceedance fraction (> 0).
        update_freq_steps: timesteps between updates; None: every PPO rollout (SAC/TD3:
            resolved to :data:`OFF_POLICY_UPDATE_STEPS` on loading).
    """

    exceedance_limit: float = 0.004
    lambda_init: float = 0.0
    lambda_lr: float = 0.05
    lambda_max: float = 10.0
    cost_scale: float = 100.0
    update_freq_steps: int | None = None

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


def stroke_cost(samples: ArrayLike, stroke_rows: ArrayLike, stroke_limit_m: ArrayLike
                ) -> NDArray[np.float64]:
    """c (n,): per member, the largest fraction over dampers of the step's physics samples
    with |stroke| > the usable stroke.

    ``samples`` (n, n_outputs, K) as :attr:`RideBatch.last_samples`, ``stroke_rows`` the
    rows of the dampers' strokes in it, ``stroke_limit_m`` (n_dampers,) their limits (m).
    """
    y = np.asarray(samples)
    d = y[:, np.asarray(stroke_rows, dtype=np.intp)]  # (n, n_dampers, K)
    lim = np.asarray(stroke_limit_m, dtype=np.float64)[None, :, None]
    return (np.abs(d) > lim).mean(axis=2).max(axis=1)


class StrokeConstraint:
    """The multiplier λ of the stroke constraint, the cost collected since its last update
    and the history of its updates."""

    def __init__(self, config: ConstraintConfig) -> None:
        self.config = config
        self.value = float(config.lambda_init)
        self.last_update_steps = 0
        self.history: dict[str, list[float]] = {"steps": [], "cost": [], "lambda": []}
        self._sum = 0.0
        self._count = 0

    @property
    def penalty_per_cost(self) -> float:
        """λ · s: reward units subtracted per unit of exceedance fraction."""
        return self.value * self.config.cost_scale

    def observe(self, cost: ArrayLike) -> None:
        """Add the per-member costs of one vectorised step."""
        c = np.asarray(cost, dtype=np.float64)
        self._sum += float(c.sum())
        self._count += int(c.size)

    @property
    def pending(self) -> int:
        """Cost samples (member steps) collected since the last update."""
        return self._count

    def due(self, steps: int) -> bool:
        """Whether an update is due at ``steps`` (every call if ``update_freq_steps`` is
        None; else once ``update_freq_steps`` have passed since the last update)."""
        f = self.config.update_freq_steps
        return self._count > 0 and (f is None or steps - self.last_update_steps >= f)

    def update(self, steps: int) -> tuple[float, float]:
        """One dual-ascent step from the mean cost since the last update; returns
        ``(mean cost, new λ)`` and clears the collected cost."""
        if self._count == 0:
            raise RuntimeError("no cost observed since the last multiplier update")
        cfg = self.config
        mean = self._sum / self._count
        step = cfg.lambda_lr * (mean - cfg.exceedance_limit) / cfg.exceedance_limit
        self.value = float(np.clip(self.value + step, 0.0, cfg.lambda_max))
        self._sum, self._count = 0.0, 0
        self.last_update_steps = int(steps)
        for k, v in (("steps", int(steps)), ("cost", mean), ("lambda", self.value)):
            self.history[k].append(v)
        return mean, self.value

    def state(self) -> dict[str, Any]:
        """JSON state (λ, the step of its last update, the update history)."""
        return {"lambda": self.value, "last_update_steps": self.last_update_steps,
                "history": {k: list(v) for k, v in self.history.items()}}

    def load_state(self, state: Mapping[str, Any]) -> None:
        """Restore :meth:`state` (the cost collected after it is lost, like the PPO
        rollout in progress at a checkpoint)."""
        self.value = float(state["lambda"])
        self.last_update_steps = int(state["last_update_steps"])
        self.history = {k: list(state["history"][k]) for k in ("steps", "cost", "lambda")}
        self._sum, self._count = 0.0, 0


def _core_of(venv: Any) -> RideBatch:
    core = getattr(venv.unwrapped, "core", None)
    if not isinstance(core, RideBatch):
        raise TypeError(f"the stroke constraint needs a RideSB3VecEnv at the bottom of the "
                        f"wrapper chain (its .core), got {type(venv.unwrapped).__name__}")
    return core


def _vec_env_wrapper() -> type:
    from stable_baselines3.common.vec_env import VecEnvWrapper

    class _StrokeCostVecEnv(VecEnvWrapper):
        """SB3 wrapper: ``info["stroke_cost"]`` and the reward r − λ·s·c (see the module)."""

        def __init__(self, venv: Any, constraint: StrokeConstraint,
                     core: RideBatch | None = None) -> None:
            super().__init__(venv)
            self.constraint = constraint
            self.core = _core_of(venv) if core is None else core

        def reset(self) -> Any:
            return self.venv.reset()

        def step_async(self, actions: np.ndarray) -> None:
            self.venv.step_async(actions)

        def step_wait(self) -> tuple[Any, ...]:
            obs, rew, done, infos = self.venv.step_wait()
            per_damper = self.core.last_cost  # this step's (a reset does not touch it)
            if per_damper is None:
                raise RuntimeError("the env has not been stepped")
            cost = per_damper.max(axis=1)  # the env's info["cost"]
            self.constraint.observe(cost)
            shaped = (np.asarray(rew, dtype=np.float64)
                      - self.constraint.penalty_per_cost * cost).astype(np.float32)
            for i, info in enumerate(infos):
                info["stroke_cost"] = float(cost[i])
                info["reward_unshaped"] = float(rew[i])
            return obs, shaped, done, infos

    return _StrokeCostVecEnv


def StrokeCostVecEnv(venv: Any, constraint: StrokeConstraint,
                     core: RideBatch | None = None) -> Any:
    """Wrap a :class:`~ride_env.envs.sb3.RideSB3VecEnv` (or a wrapper of one, e.g.
    :func:`ride_env_agents.residual.ResidualVecEnv`) for constrained training; ``core`` defaults to
    ``venv.unwrapped.core``. Imports stable-baselines3 on use."""
    return _vec_env_wrapper()(venv, constraint, core)


def lagrange_callback(constraint: StrokeConstraint) -> Any:
    """An SB3 callback updating λ at the end of every rollout at which an update is due
    (:meth:`StrokeConstraint.due`), logging ``constraint/lambda`` and ``constraint/cost``
    (the mean cost since the previous update) to TensorBoard."""
    from stable_baselines3.common.callbacks import BaseCallback

    class _Lagrange(BaseCallback):
        def _on_step(self) -> bool:
            return True

        def _on_rollout_end(self) -> None:
            n = self.num_timesteps
            if constraint.due(n):
                cost, lam = constraint.update(n)
                self.logger.record("constraint/cost", cost)
                self.logger.record("constraint/lambda", lam)

    return _Lagrange()
