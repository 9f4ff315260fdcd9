"""Classical semi-active damper controllers, batched, acting on FULL-STATE observations.

Every controller here reads the ideal model state (``full_state=True`` observations:
``[X/0.01 (15), Ẋ/0.1 (15), speed/30, previous actions]``), i.e. noise-free, exact
absolute velocities of every body. Real hardware would estimate them (integrated
accelerometers, observers), so these controllers are a strong, conservative baseline: a
learned policy on the sensor observations that beats them beats an idealised classical
controller. The :class:`Passive` controller ignores the state and works with any
observation.

Body, base and relative velocity of a damper
--------------------------------------------
Each controlled element connects an upper **body** point to a lower **base** point:

=============== ===================================== =====================================
element         body (upper) point                    base (lower) point
=============== ===================================== =====================================
seat            driver zs                             cab point under the seat (zc, θc)
cab_front/rear  cab point at the mount (zc, θc)       tractor frame point (zt, θt, qt)
fifth_wheel     trailer point at the king pin          tractor frame point (zt, θt, qt)
                (ztlr, θtlr, qtlr)
=============== ===================================== =====================================

:func:`element_points` splits the element's g (deflection Δ = g·X) by coordinate
ownership into the body point's row ``g_body`` and the base point's row ``g_base`` (each
with heave coefficient +1), so that **g = s·(g_body − g_base)** with s = +1 for the seat
and cab mounts (Δ = body − base) and s = −1 for the fifth wheel (the model defines
Δ = tractor − trailer = base − body). The controllers use, per damper,

* v_body = g_body·Ẋ, v_base = g_base·Ẋ (absolute vertical velocities, m/s, positive
  down like the model's heave; every law below is a product of two velocities or a
  ratio of them, so it reads the same with either sign convention);
* **v_rel = v_body − v_base = s·Δ̇** (m/s; positive = the body approaches the base, i.e.
  the seat and cab dampers compress, whatever the sign of the model's Δ).

The damper force on the body is −c·v_rel (on the base +c·v_rel), so every law below is
written with this v_rel and is the same for all elements.

Laws (c in N s/m, clipped to the damper's [c_min, c_max]; the action is the inverse of
the env's linear map, a = 2(c − c_min)/(c_max − c_min) − 1):

* :class:`Passive`: c constant.
* :class:`SkyhookOnOff`: c = c_max if v_body·v_rel > 0 else c_off.
* :class:`SkyhookContinuous` (force tracking of a sky-hook damper c_sky): c =
  c_sky·v_body/v_rel if v_body·v_rel > 0 else c_min.
* :class:`Groundhook` (a damper c_ground from the base to the ground; the desired force
  on the base is −c_ground·v_base = +c·v_rel): c = c_ground·(−v_base)/v_rel if
  −v_base·v_rel > 0 else c_min.
* :class:`Hybrid` (Ahmadian): σ_sh = v_body if v_body·v_rel > 0 else 0, σ_gh = −v_base if
  −v_base·v_rel > 0 else 0, c = c_h·(α σ_sh + (1 − α) σ_gh)/v_rel (c_min when zero).
* :class:`ADD` (Savaresi et al. 2005): c = c_max if a_body·v_rel > 0 else c_off.
* :class:`MixedSHADD` (Savaresi & Spelta 2007): c = c_max if (a_b² − α² v_b² ≤ 0 and
  v_b·v_rel > 0) or (a_b² − α² v_b² > 0 and a_b·v_rel > 0), else c_off.

The on-off laws take ``c_off_N_s_per_m`` (default c_min): the "off" coefficient, tuned per
task to trade comfort against stroke.

Ratios c_x·v/v_rel are computed as c_x·v·v_rel / max(v_rel², ε²) with ε = 1e-6 m/s: as
v_rel → 0 with the "on" condition met they saturate at c_max; v_rel = 0 exactly gives
c_min (the condition v·v_rel > 0 fails).

Accelerations (ADD, mixed SH-ADD): the full-state observation has no accelerations, so
a_body is estimated by a backward difference of v_body over the control step,
a_body = (v_body(k) − v_body(k−1))·control_hz. The controller keeps the previous body
velocity of every env; on the first call, after :meth:`ClassicalController.reset`, or for
members reset with ``reset(mask)`` (call it with the ``truncated`` mask of a vector env's
autoreset), the estimate is a_body = 0 for that step.

Usage::

    env = RideEnv("SeatDamper", full_state=True)
    ctrl = SkyhookContinuous.for_env(env, c_sky_N_s_per_m=2000.0)
    obs, _ = env.reset(seed=0)
    action = ctrl(obs[None])[0]
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ride_env.envs.core import STATE_SCALES, RideBatch
from ride_env.model import IDX, N_DOF, VehicleModel

__all__ = [
    "ADD",
    "CONTROLLERS",
    "ClassicalController",
    "Groundhook",
    "Hybrid",
    "LeakyIntegrator",
    "MixedSHADD",
    "Passive",
    "SkyhookContinuous",
    "SkyhookOnOff",
    "SkyhookSensor",
    "element_points",
    "element_sign",
    "end_stop_override",
]

FloatArray = NDArray[np.float64]

_SEAT = ("zs",)
_CAB = ("zc", "thc")
_TRACTOR = ("zt", "tht", "qt")
_TRAILER = ("ztlr", "thtlr", "qtlr")

#: Per controllable element: (body coordinates, body heave, base coordinates, base heave, s)
#: with g = s·(g_body − g_base).
_POINTS: dict[str, tuple[tuple[str, ...], str, tuple[str, ...], str, float]] = {
    "seat": (_SEAT, "zs", _CAB, "zc", 1.0),
    "cab_front": (_CAB, "zc", _TRACTOR, "zt", 1.0),
    "cab_rear": (_CAB, "zc", _TRACTOR, "zt", 1.0),
    "fifth_wheel": (_TRAILER, "ztlr", _TRACTOR, "zt", -1.0),
}

_EPS_V = 1e-6  # m/s: guard of the ratios c·v/v_rel


def element_sign(element: str) -> float:
    """s of an element: g = s·(g_body − g_base) (+1 seat and cab mounts, −1 fifth wheel)."""
    if element not in _POINTS:
        raise ValueError(f"element {element!r} is not controllable; allowed: "
                         f"{', '.join(_POINTS)}")
    return _POINTS[element][4]


def element_points(model: VehicleModel, element: str) -> tuple[FloatArray, FloatArray]:
    """Body and base point rows of an element's g, each (n_batch, 15).

    ``g_body·X`` and ``g_base·X`` are the vertical displacements of the upper (body) and
    lower (base) points the element connects, and ``g = s·(g_body − g_base)`` with
    s = :func:`element_sign` (see the module docstring). Raises ValueError if g does not
    split that way (coefficients outside the two points' coordinates, or a point whose
    heave coefficient is not 1).
    """
    s = element_sign(element)
    body, body_heave, base, base_heave, _ = _POINTS[element]
    g = np.asarray(model.elements[element].g, dtype=np.float64)
    ib = [IDX[c] for c in body]
    ia = [IDX[c] for c in base]
    g_body = np.zeros_like(g)
    g_base = np.zeros_like(g)
    g_body[:, ib] = s * g[:, ib]
    g_base[:, ia] = -s * g[:, ia]
    rest = np.delete(g, ib + ia, axis=1)
    if np.any(rest != 0.0):
        raise ValueError(f"element {element!r}: g has coefficients outside the body "
                         f"({', '.join(body)}) and base ({', '.join(base)}) coordinates")
    if not (np.allclose(g_body[:, IDX[body_heave]], 1.0)
            and np.allclose(g_base[:, IDX[base_heave]], 1.0)):
        raise ValueError(f"element {element!r}: the body and base points of g do not have "
                         f"a unit heave coefficient (sign convention broken)")
    return g_body, g_base


def _core_of(env: Any) -> RideBatch:
    """The :class:`RideBatch` of a RideEnv / RideVectorEnv / wrapper / RideBatch."""
    if isinstance(env, RideBatch):
        return env
    for obj in (env, getattr(env, "unwrapped", None)):
        core = getattr(obj, "core", None)
        if isinstance(core, RideBatch):
            return core
    raise ValueError(f"expected a RideEnv, RideVectorEnv or RideBatch, got {type(env).__name__}")


def _per_damper(name: str, value: ArrayLike, n_act: int, lo: float = 0.0,
                hi: float = np.inf) -> FloatArray:
    """A parameter as (n_act,) floats, scalar broadcast, each in [lo, hi]."""
    v = np.array(value, dtype=np.float64).reshape(-1)
    if v.size == 1:
        v = np.full(n_act, v[0])
    if v.size != n_act:
        raise ValueError(f"{name} must be a scalar or have one value per damper ({n_act}), "
                         f"got {v.size}")
    if not (np.all(np.isfinite(v)) and np.all(v >= lo) and np.all(v <= hi)):
        raise ValueError(f"{name} must be finite and in [{lo:g}, {hi:g}], got {v.tolist()!r}")
    return v


class ClassicalController:
    """Base class: a batched semi-active law; ``__call__(obs (n, obs_dim)) -> (n, n_act)``.

    Build it with :meth:`for_env` (the env or its core give the dampers, their ranges,
    the control rate and the g rows). ``__call__`` takes an optional ``config_index``
    (n,) (0 loaded, 1 unloaded) for elements whose g depends on the trailer load (the
    fifth wheel); by default it uses the bound env's current ``config_index`` when the
    batch size matches.
    """

    name: ClassVar[str] = "classical"
    needs_state: ClassVar[bool] = True

    def __init__(self, core: RideBatch) -> None:
        task = core.task
        if self.needs_state and not task.full_state:
            raise ValueError(f"{type(self).__name__} needs full-state observations: make the "
                             f"env with full_state=True (task {task.name!r} has "
                             f"full_state=False)")
        self.core = core
        self.elements = tuple(d.element for d in task.dampers)
        self.n_act = len(self.elements)
        self.obs_dim = core.obs_dim
        self.control_hz = float(task.control_hz)
        self.c_min = np.array(core.c_min, dtype=np.float64)
        self.c_max = np.array(core.c_max, dtype=np.float64)
        #: the "off" coefficient of the on-off laws (see :meth:`_set_c_off`)
        self.c_off = self.c_min.copy()
        if self.needs_state:
            rows = [element_points(core.model, e) for e in self.elements]
            # (n_config, n_act, 15)
            self.g_body = np.stack([r[0] for r in rows], axis=1)
            self.g_base = np.stack([r[1] for r in rows], axis=1)
            self._load_dependent = not (np.allclose(self.g_body, self.g_body[:1])
                                        and np.allclose(self.g_base, self.g_base[:1]))

    @classmethod
    def for_env(cls, env: Any, **params: Any) -> ClassicalController:
        """The controller for a RideEnv / RideVectorEnv / RideBatch (full-state task)."""
        return cls(_core_of(env), **params)

    # ------------------------------------------------------------------ helpers
    def _check_obs(self, obs: ArrayLike) -> FloatArray:
        o = np.asarray(obs, dtype=np.float64)
        if o.ndim == 1:
            o = o[None]
        if o.ndim != 2 or o.shape[1] != self.obs_dim:
            raise ValueError(f"observations must have shape (n, {self.obs_dim}), got "
                             f"{np.shape(obs)}")
        return o

    def velocities(self, obs: ArrayLike, config_index: ArrayLike | None = None
                   ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(v_body, v_base, v_rel = v_body − v_base), each (n, n_act), m/s."""
        o = self._check_obs(obs)
        n = o.shape[0]
        xd = o[:, N_DOF:2 * N_DOF] * STATE_SCALES[1]
        if not self._load_dependent:
            vb = xd @ self.g_body[0].T
            va = xd @ self.g_base[0].T
        else:
            if config_index is None:
                if self.core.n != n:
                    raise ValueError(f"the g rows of {', '.join(self.elements)} depend on the "
                                     f"trailer load: pass config_index (n,) for a batch of "
                                     f"{n} (the bound env has {self.core.n})")
                config_index = self.core.config_index
            ci = np.asarray(config_index, dtype=np.intp).reshape(n)
            vb = np.einsum("naj,nj->na", self.g_body[ci], xd)
            va = np.einsum("naj,nj->na", self.g_base[ci], xd)
        return vb, va, vb - va

    def _ratio(self, force: FloatArray, v_rel: FloatArray) -> FloatArray:
        """force / v_rel with the ε guard (force·v_rel ≥ 0 by construction)."""
        return force * v_rel / np.maximum(v_rel * v_rel, _EPS_V * _EPS_V)

    def c_to_action(self, c: ArrayLike) -> NDArray[np.float32]:
        """Coefficients (n, n_act) -> actions, clipped to [c_min, c_max] first."""
        c = np.clip(np.asarray(c, dtype=np.float64), self.c_min, self.c_max)
        a = 2.0 * (c - self.c_min) / (self.c_max - self.c_min) - 1.0
        return np.clip(a, -1.0, 1.0).astype(np.float32)

    def _on_off(self, on: NDArray[np.bool_]) -> FloatArray:
        return np.where(on, self.c_max, self.c_off)

    def _set_c_off(self, c_off_N_s_per_m: ArrayLike | None) -> None:
        """The "off" coefficient of an on-off law (default c_min), inside [c_min, c_max]."""
        if c_off_N_s_per_m is None:
            self.c_off = self.c_min.copy()
            return
        c = _per_damper("c_off_N_s_per_m", c_off_N_s_per_m, self.n_act)
        if np.any(c < self.c_min) or np.any(c > self.c_max):
            raise ValueError(f"c_off_N_s_per_m {c.tolist()!r} must lie in each damper's range "
                             f"[{self.c_min.tolist()!r}, {self.c_max.tolist()!r}] N s/m")
        self.c_off = c

    # ------------------------------------------------------------------ API
    def coefficients(self, obs: ArrayLike, config_index: ArrayLike | None = None) -> FloatArray:
        """Commanded coefficients (n, n_act), N s/m, before clipping."""
        raise NotImplementedError

    def __call__(self, obs: ArrayLike, config_index: ArrayLike | None = None
                 ) -> NDArray[np.float32]:
        """Actions (n, n_act) float32 in [−1, 1] for observations (n, obs_dim)."""
        return self.c_to_action(self.coefficients(obs, config_index))

    def reset(self, mask: ArrayLike | None = None) -> None:
        """Forget internal state (all envs, or those where ``mask`` is True)."""

    def params(self) -> dict[str, Any]:
        return {}

    def describe(self) -> dict[str, Any]:
        """Name, parameters and the dampers with their ranges (plain Python types)."""
        return {"controller": self.name, "full_state": self.needs_state,
                "dampers": list(self.elements), "c_min_N_s_per_m": self.c_min.tolist(),
                "c_max_N_s_per_m": self.c_max.tolist(), "control_hz": self.control_hz,
                **self.params()}


class Passive(ClassicalController):
    """Constant coefficient per damper (default: the nominal passive one, loaded trailer).

    Args:
        c_N_s_per_m: scalar or one per damper, inside each damper's [c_min, c_max].
    """

    name = "passive"
    needs_state = False

    def __init__(self, core: RideBatch, c_N_s_per_m: ArrayLike | None = None) -> None:
        super().__init__(core)
        if c_N_s_per_m is None:
            c = np.array(core.c_passive[0], dtype=np.float64)
        else:
            c = _per_damper("c_N_s_per_m", c_N_s_per_m, self.n_act)
        if np.any(c < self.c_min) or np.any(c > self.c_max):
            raise ValueError(f"c_N_s_per_m {c.tolist()!r} must lie in each damper's range "
                             f"[{self.c_min.tolist()!r}, {self.c_max.tolist()!r}] N s/m")
        self.c = c

    def coefficients(self, obs: ArrayLike, config_index: ArrayLike | None = None) -> FloatArray:
        o = self._check_obs(obs)
        return np.broadcast_to(self.c, (o.shape[0], self.n_act)).copy()

    def params(self) -> dict[str, Any]:
        return {"c_N_s_per_m": self.c.tolist()}


class SkyhookOnOff(ClassicalController):
    """On-off skyhook: c = c_max if v_body·v_rel > 0 else c_off.

    Args:
        c_off_N_s_per_m: the "off" coefficient (default c_min), scalar or one per damper.
    """

    name = "skyhook_on_off"

    def __init__(self, core: RideBatch, c_off_N_s_per_m: ArrayLike | None = None) -> None:
        super().__init__(core)
        self._set_c_off(c_off_N_s_per_m)

    def params(self) -> dict[str, Any]:
        return {"c_off_N_s_per_m": self.c_off.tolist()}

    def coefficients(self, obs: ArrayLike, config_index: ArrayLike | None = None) -> FloatArray:
        vb, _, vr = self.velocities(obs, config_index)
        return self._on_off(vb * vr > 0.0)


class SkyhookContinuous(ClassicalController):
    """Continuous skyhook: c = c_sky·v_body/v_rel if v_body·v_rel > 0 else c_min (clipped).

    Args:
        c_sky_N_s_per_m: sky-hook coefficient (>= 0), scalar or one per damper.
    """

    name = "skyhook_continuous"

    def __init__(self, core: RideBatch, c_sky_N_s_per_m: ArrayLike = 4000.0) -> None:
        super().__init__(core)
        self.c_sky = _per_damper("c_sky_N_s_per_m", c_sky_N_s_per_m, self.n_act)

    def coefficients(self, obs: ArrayLike, config_index: ArrayLike | None = None) -> FloatArray:
        vb, _, vr = self.velocities(obs, config_index)
        on = vb * vr > 0.0
        return np.where(on, self._ratio(self.c_sky * vb, vr), self.c_min)

    def params(self) -> dict[str, Any]:
        return {"c_sky_N_s_per_m": self.c_sky.tolist()}


class Groundhook(ClassicalController):
    """Continuous groundhook: c = c_ground·(−v_base)/v_rel if −v_base·v_rel > 0 else c_min.

    Sign convention: a fictitious damper c_ground between the base point and the ground
    would put the force −c_ground·v_base on the base; the real damper puts +c·v_rel on it
    (v_rel = v_body − v_base), hence c = −c_ground·v_base/v_rel, feasible (c ≥ 0) only when
    −v_base·v_rel > 0.

    Args:
        c_ground_N_s_per_m: ground-hook coefficient (>= 0), scalar or one per damper.
    """

    name = "groundhook"

    def __init__(self, core: RideBatch, c_ground_N_s_per_m: ArrayLike = 4000.0) -> None:
        super().__init__(core)
        self.c_ground = _per_damper("c_ground_N_s_per_m", c_ground_N_s_per_m, self.n_act)

    def coefficients(self, obs: ArrayLike, config_index: ArrayLike | None = None) -> FloatArray:
        _, va, vr = self.velocities(obs, config_index)
        on = -va * vr > 0.0
        return np.where(on, self._ratio(-self.c_ground * va, vr), self.c_min)

    def params(self) -> dict[str, Any]:
        return {"c_ground_N_s_per_m": self.c_ground.tolist()}


class Hybrid(ClassicalController):
    """Hybrid skyhook-groundhook (Ahmadian): c = c_h·(α σ_sh + (1 − α) σ_gh)/v_rel.

    σ_sh = v_body if v_body·v_rel > 0 else 0; σ_gh = −v_base if −v_base·v_rel > 0 else 0;
    c_min when the bracket is zero; clipped to [c_min, c_max]. α = 1 is the continuous
    skyhook, α = 0 the groundhook.

    Args:
        alpha: weight of the skyhook term, in [0, 1].
        c_h_N_s_per_m: gain (>= 0), scalar or one per damper.
    """

    name = "hybrid"

    def __init__(self, core: RideBatch, alpha: float = 0.5,
                 c_h_N_s_per_m: ArrayLike = 4000.0) -> None:
        super().__init__(core)
        a = float(alpha)
        if not 0.0 <= a <= 1.0:
            raise ValueError(f"alpha must be in [0, 1], got {alpha!r}")
        self.alpha = a
        self.c_h = _per_damper("c_h_N_s_per_m", c_h_N_s_per_m, self.n_act)

    def coefficients(self, obs: ArrayLike, config_index: ArrayLike | None = None) -> FloatArray:
        vb, va, vr = self.velocities(obs, config_index)
        s_sh = np.where(vb * vr > 0.0, vb, 0.0)
        s_gh = np.where(-va * vr > 0.0, -va, 0.0)
        force = self.c_h * (self.alpha * s_sh + (1.0 - self.alpha) * s_gh)
        c = self._ratio(force, vr)
        return np.where(c > 0.0, c, self.c_min)

    def params(self) -> dict[str, Any]:
        return {"alpha": self.alpha, "c_h_N_s_per_m": self.c_h.tolist()}


class _AccelerationController(ClassicalController):
    """Body acceleration by backward difference of v_body over the control step."""

    def __init__(self, core: RideBatch, c_off_N_s_per_m: ArrayLike | None = None) -> None:
        super().__init__(core)
        self._set_c_off(c_off_N_s_per_m)
        self._prev_vb: FloatArray | None = None
        self._valid: NDArray[np.bool_] | None = None
        #: the latest estimate of a_body (n, n_act), m/s²
        self.last_body_acceleration: FloatArray | None = None

    def reset(self, mask: ArrayLike | None = None) -> None:
        if mask is None or self._valid is None:
            self._prev_vb = None
            self._valid = None
            return
        m = np.asarray(mask, dtype=bool).reshape(-1)
        if m.size != self._valid.size:
            raise ValueError(f"reset mask must have {self._valid.size} entries, got {m.size}")
        self._valid[m] = False

    def body_acceleration(self, v_body: FloatArray) -> FloatArray:
        """a_body = (v_body − previous v_body)·control_hz (0 without a previous value);
        updates the stored previous velocity."""
        n = v_body.shape[0]
        if self._prev_vb is None or self._prev_vb.shape != v_body.shape:
            self._prev_vb = v_body.copy()
            self._valid = np.zeros(n, dtype=bool)
        assert self._valid is not None
        acc = np.where(self._valid[:, None], (v_body - self._prev_vb) * self.control_hz, 0.0)
        self._prev_vb = v_body.copy()
        self._valid[:] = True
        self.last_body_acceleration = acc
        return acc


class ADD(_AccelerationController):
    """Acceleration-driven damper (Savaresi et al. 2005): c_max if a_body·v_rel > 0, else
    c_off (``c_off_N_s_per_m``, default c_min)."""

    name = "add"

    def params(self) -> dict[str, Any]:
        return {"c_off_N_s_per_m": self.c_off.tolist()}

    def coefficients(self, obs: ArrayLike, config_index: ArrayLike | None = None) -> FloatArray:
        vb, _, vr = self.velocities(obs, config_index)
        ab = self.body_acceleration(vb)
        return self._on_off(ab * vr > 0.0)


class MixedSHADD(_AccelerationController):
    """Mixed skyhook-ADD (Savaresi & Spelta 2007), per step and damper.

    c = c_max if (a_b² − α² v_b² ≤ 0 and v_b·v_rel > 0) or (a_b² − α² v_b² > 0 and
    a_b·v_rel > 0), else c_off (default c_min).

    Args:
        alpha_switch_rad_s: the crossover frequency α (rad/s, >= 0) between the
            skyhook (low frequency) and ADD (high frequency) rules; default 2π·1 Hz.
    """

    name = "mixed_sh_add"

    def __init__(self, core: RideBatch, alpha_switch_rad_s: float = 2.0 * np.pi,
                 c_off_N_s_per_m: ArrayLike | None = None) -> None:
        super().__init__(core, c_off_N_s_per_m)
        a = float(alpha_switch_rad_s)
        if not (np.isfinite(a) and a >= 0.0):
            raise ValueError(f"alpha_switch_rad_s must be finite and >= 0, got "
                             f"{alpha_switch_rad_s!r}")
        self.alpha = a

    def coefficients(self, obs: ArrayLike, config_index: ArrayLike | None = None) -> FloatArray:
        vb, _, vr = self.velocities(obs, config_index)
        ab = self.body_acceleration(vb)
        add_mode = ab * ab - self.alpha**2 * vb * vb > 0.0
        on = np.where(add_mode, ab * vr > 0.0, vb * vr > 0.0)
        return self._on_off(on)

    def params(self) -> dict[str, Any]:
        return {"alpha_switch_rad_s": self.alpha, "c_off_N_s_per_m": self.c_off.tolist()}


#: Per element: the sensor observation entry of the accelerometer the sensor-only law
#: integrates, and whether it sits on the damper's body (True) or base (False) point.
_SENSOR_ACC: dict[str, tuple[str, bool]] = {
    "seat": ("driver_vertical_acc", True),   # the seat (driver) accelerometer
    "cab_front": ("zc_acc", True),           # the cab's accelerometer (at its CG)
    "cab_rear": ("zc_acc", True),
    "fifth_wheel": ("zt_acc", False),        # no trailer accelerometer: the frame's, the base
}


def end_stop_override(c: FloatArray, stroke_m: FloatArray, rate_m_s: FloatArray,
                      limit_m: FloatArray, fraction: float, c_max: FloatArray,
                      horizon_s: float = 0.0) -> FloatArray:
    """End-stop control of production semi-active suspensions: where a damper's measured
    stroke is beyond ``fraction`` of its usable stroke and still moving outwards
    (Δ·Δ̇ > 0), command c_max; elsewhere ``c`` unchanged. ``fraction`` <= 0 or >= 1: off.

    ``horizon_s`` > 0 (s) makes it predictive: the stroke ``horizon_s`` ahead at the
    present rate, |Δ + horizon_s·Δ̇|, is compared with the threshold instead (a stopping
    distance: with c_max alone a mass m moving at Δ̇ stops within m|Δ̇|/c_max, so
    horizon_s ≈ m/c_max brakes a fast approach early and leaves a slow one alone)."""
    if not 0.0 < fraction < 1.0:
        return c
    ahead = stroke_m + horizon_s * rate_m_s if horizon_s > 0 else stroke_m
    out = (np.abs(ahead) > fraction * limit_m) & (stroke_m * rate_m_s > 0.0)
    return np.where(out, c_max, c)


class LeakyIntegrator:
    """The band-limited integrator of production semi-active controllers: a first-order
    leaky integrator H(s) = 1/(s + ω_c) (an integrator 1/s in series with the high-pass
    s/(s + ω_c) that removes the accelerometer's offset and drift), discretised by the
    bilinear (Tustin) map at the sample rate:

        v_k = a v_{k−1} + b (x_k + x_{k−1}),  a = (2 − ω_c T)/(2 + ω_c T),  b = T/(2 + ω_c T)

    Its frequency response is H(e^{jωT}) = b (1 + e^{−jωT}) / (1 − a e^{−jωT}) (close to
    1/(jω + ω_c) below a tenth of the sample rate). Batched over leading rows; the state
    starts (and restarts per row with :meth:`reset`) at zero with x_{−1} = x_0.
    """

    def __init__(self, corner_hz: float, sample_hz: float) -> None:
        if not (np.isfinite(corner_hz) and corner_hz > 0 and np.isfinite(sample_hz)
                and sample_hz > 2.0 * corner_hz):
            raise ValueError(f"need 0 < corner_hz < sample_hz / 2, got {corner_hz!r}, "
                             f"{sample_hz!r}")
        self.corner_hz, self.sample_hz = float(corner_hz), float(sample_hz)
        wt = 2.0 * np.pi * self.corner_hz / self.sample_hz
        T = 1.0 / self.sample_hz
        self.a = (2.0 - wt) / (2.0 + wt)
        self.b = T / (2.0 + wt)
        self._v: FloatArray | None = None
        self._x: FloatArray | None = None
        self._fresh: NDArray[np.bool_] | None = None

    def response(self, f_hz: ArrayLike) -> NDArray[np.complex128]:
        """H(e^{jωT}) at frequencies ``f_hz`` (Hz): output per input amplitude and phase."""
        zi = np.exp(-2j * np.pi * np.asarray(f_hz, dtype=float) / self.sample_hz)
        return self.b * (1.0 + zi) / (1.0 - self.a * zi)

    def reset(self, mask: ArrayLike | None = None) -> None:
        if mask is None or self._fresh is None:
            self._v = self._x = self._fresh = None
            return
        self._fresh[np.asarray(mask, dtype=bool).reshape(-1)] = True

    def __call__(self, x: ArrayLike) -> FloatArray:
        """One sample in (rows × channels), the integrated value out."""
        x = np.asarray(x, dtype=np.float64)
        if self._v is None or self._v.shape != x.shape:
            self._v = np.zeros_like(x)
            self._x = x.copy()
            self._fresh = np.zeros(x.shape[0], dtype=bool)
        assert self._x is not None and self._fresh is not None
        f = self._fresh
        self._v[f] = 0.0
        self._x[f] = x[f]
        self._fresh[:] = False
        self._v = self.a * self._v + self.b * (x + self._x)
        self._x = x.copy()
        return self._v.copy()


class SkyhookSensor(ClassicalController):
    """Sensor-only hybrid skyhook–groundhook as production semi-active seat and cab
    controllers build it: no model state, only the truck's sensors (``full_state=False``).

    Per damper, the absolute vertical velocity of its body point is the accelerometer on it
    integrated by a :class:`LeakyIntegrator` (corner ``integrator_hz``): the seat
    accelerometer for the seat, the cab's for the cab mounts; the fifth wheel's body (the
    trailer) has no accelerometer, so there the frame's is integrated (its base) and
    v_body = v_base + v_rel. The relative velocity is the damper's **measured** stroke rate,
    v_rel = s·Δ̇ (s = :func:`element_sign`), and v_base = v_body − v_rel. The law is
    :class:`Hybrid`'s: σ_sh = v_body if v_body·v_rel > 0 else 0, σ_gh = −v_base if
    −v_base·v_rel > 0 else 0, c = c_h (α σ_sh + (1 − α) σ_gh)/v_rel (c_min when zero),
    clipped to [c_min, c_max]; α = 1 is the skyhook, α = 0 the groundhook.

    Args:
        alpha: weight of the skyhook term, in [0, 1].
        c_h_N_s_per_m: gain (>= 0), scalar or one per damper.
        integrator_hz: corner of the leaky integrator (Hz, > 0): lower integrates more of
            the low-frequency body motion, higher rejects more offset and drift.
        end_stop: end-stop control (:func:`end_stop_override`): c_max where the measured
            stroke is beyond this fraction of the usable stroke and moving outwards
            (0: off).
    """

    name = "skyhook_sensor"
    needs_state = False

    def __init__(self, core: RideBatch, alpha: float = 1.0, c_h_N_s_per_m: ArrayLike = 1500.0,
                 integrator_hz: float = 0.3, end_stop: float = 0.0) -> None:
        super().__init__(core)
        if core.task.full_state:
            raise ValueError(f"{type(self).__name__} reads the sensor observation: make the env "
                             f"with full_state=False (task {core.task.name!r} has "
                             f"full_state=True)")
        a = float(alpha)
        if not 0.0 <= a <= 1.0:
            raise ValueError(f"alpha must be in [0, 1], got {alpha!r}")
        self.alpha = a
        self.c_h = _per_damper("c_h_N_s_per_m", c_h_N_s_per_m, self.n_act)
        self.integrator = LeakyIntegrator(integrator_hz, self.control_hz)
        names = [r.name for r in core.obs_table]
        scales = np.array([r.scale for r in core.obs_table])
        self._i_acc = np.array([names.index(_SENSOR_ACC[e][0]) for e in self.elements])
        self._on_body = np.array([_SENSOR_ACC[e][1] for e in self.elements])
        self._i_rate = np.array([names.index(f"{e}_stroke_rate") for e in self.elements])
        self._acc_scale = scales[self._i_acc]
        self._rate_scale = scales[self._i_rate]
        self._sign = np.array([element_sign(e) for e in self.elements])
        self._i_stroke = np.array([names.index(f"{e}_stroke") for e in self.elements])
        self._stroke_scale = scales[self._i_stroke]
        self._limit = np.array([d.stroke_limit_m for d in core.task.dampers])
        self.end_stop = float(end_stop)
        if not (np.isfinite(self.end_stop) and 0.0 <= self.end_stop < 1.0):
            raise ValueError(f"end_stop must be in [0, 1) (0: off), got {end_stop!r}")
        self._obs: FloatArray | None = None

    def reset(self, mask: ArrayLike | None = None) -> None:
        self.integrator.reset(mask)

    def velocities(self, obs: ArrayLike, config_index: ArrayLike | None = None
                   ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(v_body, v_base, v_rel) (n, n_act), m/s, from the sensors (updates the
        integrators: call once per control step)."""
        o = self._check_obs(obs)
        self._obs = o
        v_int = self.integrator(o[:, self._i_acc] * self._acc_scale)
        v_rel = self._sign * o[:, self._i_rate] * self._rate_scale
        v_body = np.where(self._on_body, v_int, v_int + v_rel)
        return v_body, v_body - v_rel, v_rel

    def coefficients(self, obs: ArrayLike, config_index: ArrayLike | None = None) -> FloatArray:
        vb, va, vr = self.velocities(obs, config_index)
        s_sh = np.where(vb * vr > 0.0, vb, 0.0)
        s_gh = np.where(-va * vr > 0.0, -va, 0.0)
        c = self._ratio(self.c_h * (self.alpha * s_sh + (1.0 - self.alpha) * s_gh), vr)
        c = np.where(c > 0.0, c, self.c_min)
        assert self._obs is not None
        return end_stop_override(c, self._obs[:, self._i_stroke] * self._stroke_scale,
                                 self._obs[:, self._i_rate] * self._rate_scale, self._limit,
                                 self.end_stop, self.c_max)

    def params(self) -> dict[str, Any]:
        return {"alpha": self.alpha, "c_h_N_s_per_m": self.c_h.tolist(),
                "integrator_hz": self.integrator.corner_hz, "end_stop": self.end_stop}


#: Controller classes by name (the full-state laws and the passive one; the sensor law
#: :class:`SkyhookSensor` is registered as the family ``skyhook_sensor`` in
#: :mod:`ride_env_agents.tuning`).
CONTROLLERS: dict[str, type[ClassicalController]] = {
    c.name: c for c in (Passive, SkyhookOnOff, SkyhookContinuous, Groundhook, Hybrid, ADD,
                        MixedSHADD)
}

