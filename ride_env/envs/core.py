"""The one batched ride environment (numpy only; the Gymnasium and SB3 classes wrap it).

:class:`RideBatch` holds ``n`` environments in one :class:`~ride_env.sim.Simulator`:
one state array ``(n, 30)``, one damper-command array, one batched step per control step.
Each member has its own ``numpy.random.Generator`` (the single env's ``np_random``), and
resets draw from it in a fixed order, so a batch of n equals n single environments run in
lockstep.

Reset of a member (its episode start):

1. draw, in this order, the road name, the speed, the trailer load (always all three, so
   that ``options`` fixing some of them do not shift the stream), for a task with a fleet
   (``vehicles``) the vehicle unless ``options`` name it (``{"vehicle": i}``: then nothing
   is drawn, so an episode on a named vehicle has the road of the same seed without a
   fleet), then the random road profile (:func:`ride_env.sim.random_road`, periodic over
   warm-up + episode);
2. simulate a passive warm-up of ``warmup_s`` on that road (a separate passive
   simulator), so the episode starts in stationary motion, not from rest: the state, the
   ISO filter states and the road position are handed over exactly;
3. the observation is the sensors' reading at the end of the warm-up.

With a fleet (``task.vehicles``, :mod:`ride_env.fleet`) the model batch holds every
vehicle with both trailer loads: configuration ``2 v + l`` is vehicle ``v`` with load
``l`` (0 loaded, 1 unloaded); :attr:`RideBatch.config_index` indexes that batch,
:attr:`RideBatch.vehicle_index` and :attr:`RideBatch.load_index` split it. Without a fleet
there is one vehicle and the config index is the load index, as it always was.
"""

from __future__ import annotations

import dataclasses
import functools
import numbers
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ride_env import iso2631
from ride_env._io import short_repr
from ride_env.config import load_config
from ride_env.envs.scenarios import (  # the seed ranges live there; re-exported
    EVAL_SEED_BASE,
    HELD_OUT_SET_STRIDE,
    VALIDATION_SEED_BASE,
    evaluation_scenarios,
    validation_scenarios,
)
from ride_env.envs.tasks import SPEED_RANGE_M_S, RideTask, resolve_vehicles
from ride_env.metrics import A_V, A_WX, A_WZ, ISO_METRICS, TRAILER_A_WZ
from ride_env.model import COORDINATES, N_AXLES, N_DOF, build_model
from ride_env.road import ROAD_NAMES
from ride_env.sim import RoadInput, RoadReader, SemiActiveDamper, Simulator, random_road
from ride_env.sim.engine import BlockResult

__all__ = [
    "EVAL_SEED_BASE",
    "HELD_OUT_SET_STRIDE",
    "RESET_OPTIONS",
    "STROKE_COST_LIMIT",
    "VALIDATION_SEED_BASE",
    "ObservationSpec",
    "RideBatch",
    "evaluation_scenarios",
    "observation_table",
    "validation_scenarios",
]

FloatArray = NDArray[np.float64]

#: Size limits of a batch (checked before anything is allocated): every member holds its
#: episode's road and work buffers, about 64 bytes per physics step (measured: 1.28 MB a
#: member at the registered 20.5 s at 1 kHz). 16 GB is ~12,000 members of the registered
#: episodes, far above any training run's (SB3 uses 1-1,024 environments).
MAX_ENVS = 65_536
MAX_BATCH_BYTES = 16e9
BYTES_PER_MEMBER_STEP = 64

#: The stroke rule: every damper beyond its usable stroke in at most this fraction of the
#: physics samples of an episode (0.5 % of the time). ``info["cost"]`` is the step's
#: fraction for the worst damper, so an episode keeps the rule for every damper when each
#: entry of ``info["cost_per_damper"]`` averages at most this; the mean of ``info["cost"]``
#: bounds the worst damper's from above. The nominal passive seat already exceeds its
#: ±50 mm in about 0.1 % of the held-out samples, so a zero budget would rule out the
#: passive vehicle itself.
STROKE_COST_LIMIT = 0.005


def batch_bytes(task: RideTask, n: int) -> float:
    """The estimated memory (bytes) of a batch of ``n`` members of ``task``."""
    steps = (task.warmup_s + task.episode_s) * task.physics_hz
    return float(n) * (steps * BYTES_PER_MEMBER_STEP + 100_000)


#: Reset options a user may fix (``vehicle``: an index into the task's fleet).
RESET_OPTIONS = ("road", "speed_m_s", "trailer_load", "vehicle")

_SENSORS: tuple[tuple[str, str, str, float], ...] = (
    # output name, meaning, unit, scale (observation = value / scale)
    ("driver_vertical_acc", "seat (driver) vertical acceleration", "m/s²", 1.0),
    ("zc_acc", "cab CG vertical acceleration", "m/s²", 1.0),
    ("driver_longitudinal_acc", "cab longitudinal acceleration at the driver (h1·θ̈c)",
     "m/s²", 1.0),
    ("zt_acc", "tractor frame vertical acceleration (frame CG)", "m/s²", 1.0),
)
#: Sensors added by observation version 1: what trucks carry (axle accelerometers and
#: suspension height sensors), output name, meaning, unit, scale.
_AXLE_SENSORS: tuple[tuple[str, str, str, float], ...] = (
    *((f"z{n}_acc", f"axle {n} vertical acceleration", "m/s²", 10.0)
      for n in range(1, N_AXLES + 1)),
    *((f"axle{n}_stroke", f"axle {n} suspension deflection (from static, positive = "
       "compression)", "m", 0.02) for n in range(1, N_AXLES + 1)),
)
#: The driver's ISO filters whose states version 1 full-state observations carry.
_OBS_FILTERS = (("driver_vertical_acc_wk", "Wk"), ("driver_longitudinal_acc_wd", "Wd"))
STROKE_SCALE_M = 0.02
STROKE_RATE_SCALE_M_S = 0.2
SPEED_SCALE_M_S = 30.0
STATE_SCALES = (0.01, 0.1)  # full-state observation: displacement (m or rad), rate (/s)
OBS_BOUND = 1000.0  # observations are clipped to ±OBS_BOUND (scaled units)


@dataclass(frozen=True)
class ObservationSpec:
    """One observation entry: name, meaning, unit of the physical value and its scale."""

    name: str
    meaning: str
    unit: str
    scale: float
    noisy: bool


def _filter_sections(task: RideTask) -> dict[str, int]:
    """Second-order sections of the driver's ISO filters at the task's physics rate."""
    from ride_env.iso2631 import discrete_weighting_sos

    return {key: int(discrete_weighting_sos(w, task.physics_hz).shape[0])
            for key, w in _OBS_FILTERS}


def observation_table(task: RideTask) -> tuple[ObservationSpec, ...]:
    """The observation vector of a task, entry by entry (observation = value / scale)."""
    rows: list[ObservationSpec] = []
    v1 = task.observation_version >= 1
    if task.full_state:
        for c in COORDINATES:
            rows.append(ObservationSpec(f"{c.name}", c.meaning, c.unit, STATE_SCALES[0], False))
        for c in COORDINATES:
            rows.append(ObservationSpec(f"{c.name}_rate", f"{c.meaning}, rate", f"{c.unit}/s",
                                        STATE_SCALES[1], False))
        if v1:
            for n in range(1, N_AXLES + 1):
                rows.append(ObservationSpec(f"road_height{n}", f"road height under axle {n}",
                                            "m", STATE_SCALES[0], False))
            for n in range(1, N_AXLES + 1):
                rows.append(ObservationSpec(
                    f"road_height{n}_rate", f"road height rate under axle {n} (backward "
                    "difference over the last physics step)", "m/s", STATE_SCALES[1], False))
            for key, n_sec in _filter_sections(task).items():
                for i in range(n_sec):
                    for j in range(2):
                        rows.append(ObservationSpec(
                            f"{key}_z{i}_{j}", f"ISO filter state {j} of section {i} of "
                            f"{key} (direct form II transposed, as scipy's sosfilt zi)",
                            "m/s²", 1.0, False))
    else:
        for name, meaning, unit, scale in _SENSORS:
            rows.append(ObservationSpec(name, meaning, unit, scale, True))
        # every damper's stroke, then every damper's stroke rate (the order of the
        # observation vector)
        for d in task.dampers:
            rows.append(ObservationSpec(f"{d.element}_stroke",
                                        f"{d.element} damper relative displacement "
                                        "(from static, positive = compression)", "m",
                                        STROKE_SCALE_M, True))
        for d in task.dampers:
            rows.append(ObservationSpec(f"{d.element}_stroke_rate",
                                        f"{d.element} damper relative velocity", "m/s",
                                        STROKE_RATE_SCALE_M_S, True))
        if v1:
            for name, meaning, unit, scale in _AXLE_SENSORS:
                rows.append(ObservationSpec(name, meaning, unit, scale, True))
    for k in range(1, task.preview_points + 1):
        rows.append(ObservationSpec(f"preview{k}", f"road height {k * task.preview_step_s:g} s "
                                    "ahead of axle 1 (preview sensor)", "m",
                                    STATE_SCALES[0], False))
    rows.append(ObservationSpec("speed", "forward speed", "m/s", SPEED_SCALE_M_S, False))
    for d in task.dampers:
        rows.append(ObservationSpec(f"{d.element}_previous_action",
                                    f"previous action of the {d.element} damper", "1", 1.0,
                                    False))
    return tuple(rows)


def _load_configs(config: str, overrides: Any) -> tuple[Any, Any, Any]:
    cfg = load_config(config, overrides=dict(overrides) or None)
    return (cfg, cfg.replace({"options.trailer_load": "loaded"}),
            cfg.replace({"options.trailer_load": "unloaded"}))


_cached_configs = functools.lru_cache(maxsize=64)(_load_configs)


def _task_configs(config: str, overrides: Any) -> tuple[Any, Any, Any]:
    """The task's vehicle config and its loaded and unloaded variants (cached: configs
    are frozen, and parsing the YAML costs about 0.5 s a time)."""
    from ride_env.config import list_configs

    if isinstance(config, str) and config in list_configs():  # shipped: files do not change
        try:
            return _cached_configs(config, overrides)
        except TypeError:  # an unhashable override value (a whole parameter mapping)
            pass
    return _load_configs(config, overrides)


class RideBatch:
    """``n`` ride environments stepped together (the physics of every env class).

    Args:
        task: the task preset (damper set, config, episode, randomisation, reward).
        n: number of environments.
        record_samples: keep every output of :attr:`sample_index` at every physics sample
            of a step in :attr:`last_samples` (evaluation); False (default, training):
            the sensors' outputs only at the step's last sample, the cheaper engine path.
        backend: the simulator's engine backend (``"auto"``, ``"numpy"``, ``"numba"``).
        threads: numba threads the engine spreads a batch of more than 16 environments
            over (:class:`~ride_env.sim.Simulator`'s ``threads``; the same numbers).
    """

    def __init__(self, task: RideTask, n: int = 1, *, record_samples: bool = False,
                 backend: str = "auto", threads: int = 1) -> None:
        if isinstance(n, bool) or not isinstance(n, numbers.Integral) or not 1 <= n <= MAX_ENVS:
            raise ValueError(f"the number of environments must be a whole number from 1 to "
                             f"{MAX_ENVS:,}, got {short_repr(n)}")
        need = batch_bytes(task, int(n))
        if need > MAX_BATCH_BYTES:
            raise ValueError(f"{int(n):,} environments of {task.warmup_s + task.episode_s:g} s "
                             f"episodes at {task.physics_hz:g} Hz need about {need / 1e9:,.1f} "
                             f"GB; at most {MAX_BATCH_BYTES / 1e9:g} GB are allowed "
                             "(ride_env.envs.core.MAX_BATCH_BYTES): fewer environments or "
                             "shorter episodes")
        self.task = task
        self.n = int(n)
        cfg, loaded, unloaded = _task_configs(task.config, task.overrides)
        #: the task's nominal vehicle, per trailer load
        self.configs = {"loaded": loaded, "unloaded": unloaded}
        #: the fleet's vehicles (override mappings on top of the task's vehicle); () none
        self.vehicles: tuple[dict[str, Any], ...] = resolve_vehicles(task)
        if self.vehicles:
            from ride_env.fleet import vehicle_configs

            loads = (self.configs["loaded"], self.configs["unloaded"])
            pairs = [vehicle_configs(cfg, v, loads) for v in self.vehicles]
            self.model = build_model([c for pair in pairs for c in pair])
        else:
            self.model = build_model([self.configs["loaded"], self.configs["unloaded"]])
        #: number of vehicles (1 without a fleet)
        self.n_vehicles = max(1, len(self.vehicles))
        self.dt_s = 1.0 / task.physics_hz
        self.n_sub = task.steps_per_action
        self._episode_steps = task.episode_steps
        dampers = [SemiActiveDamper(d.element, d.c_min_N_s_per_m, d.c_max_N_s_per_m, d.tau_s)
                   for d in task.dampers]
        self.n_act = len(dampers)
        self.c_min = np.array([d.c_min_N_s_per_m for d in task.dampers])
        self.c_max = np.array([d.c_max_N_s_per_m for d in task.dampers])
        self.stroke_limit = np.array([d.stroke_limit_m for d in task.dampers])
        self.obs_table = observation_table(task)
        self.obs_dim = len(self.obs_table)
        strokes = [f"{d.element}_stroke" for d in task.dampers]
        rates = [f"{d.element}_stroke_rate" for d in task.dampers]
        self._sensor_names = [s[0] for s in _SENSORS]
        forces = [f"{d.element}_damper_force" for d in task.dampers]
        v1 = task.observation_version >= 1
        # version 1: axle sensors (sensor observations), road heights (full state)
        self._axle_names = [a[0] for a in _AXLE_SENSORS] if v1 and not task.full_state else []
        self._road_names = ([f"road_height{n}" for n in range(1, N_AXLES + 1)]
                            if v1 and task.full_state else [])
        self._markov = bool(self._road_names)
        self.record_samples = bool(record_samples)
        # rows of last_samples: the weighted signals, strokes, rates and forces come from
        # the engine at every sample anyway; the sensors only when recorded per sample
        per_sample_model = ([*self._sensor_names, *self._axle_names]
                            if self.record_samples else [])
        samples = ["driver_vertical_acc_wk", "driver_longitudinal_acc_wd",
                   *per_sample_model[:len(self._sensor_names)], *strokes, *rates, *forces,
                   *per_sample_model[len(self._sensor_names):], *self._road_names]
        self._out = {name: i for i, name in enumerate(samples)}
        self._strokes, self._rates, self._forces = strokes, rates, forces
        model_outputs = [*self._sensor_names, *self._axle_names]
        self._i_sensor = np.arange(len(self._sensor_names))
        self._i_axle = np.arange(len(self._sensor_names), len(model_outputs), dtype=np.intp)
        self._road_last = np.zeros((self.n, N_AXLES))
        self.sim = Simulator(self.model, self.dt_s, dampers=dampers,
                             outputs=["driver_vertical_acc_wk", "driver_longitudinal_acc_wd",
                                      *model_outputs], backend=backend, threads=threads)
        self._res: BlockResult | None = None
        self._last_cost: FloatArray | None = None
        self._samples: FloatArray | None = None
        self._warm_outputs = [*self._sensor_names, *strokes, *rates, *self._axle_names]
        # the passive warm-up in long blocks (its outputs are read once, at its end)
        self.warm = Simulator(self.model, self.dt_s, outputs=self._warm_outputs,
                              chunk_steps=64, backend=backend, threads=threads)
        # passive coefficients of the controlled elements, per configuration (vehicle x
        # trailer load; without a fleet: per trailer load)
        self.c_passive = np.stack([np.array([self.model.elements[d.element].c_N_s_per_m[i]
                                             for d in task.dampers])
                                   for i in range(self.model.n_batch)])
        self.exact_road = (self.n <= 64) if task.exact_road is None else bool(task.exact_road)
        self._bound = False
        self.prev_action = np.zeros((self.n, self.n_act))
        self.step_count = np.zeros(self.n, dtype=np.int64)
        self.scenario: list[dict[str, Any]] = [{} for _ in range(self.n)]
        self.config_index = np.zeros(self.n, dtype=np.intp)
        self._last_obs = np.zeros((self.n, self.obs_dim), dtype=np.float32)
        self._inv_scale = np.array([1.0 / r.scale for r in self.obs_table])
        if task.noise_model == "datasheet":  # each channel's documented sigma x the factor
            from ride_env.envs.sensors import sigma

            self._noise_scale = np.array([task.sensor_noise * sigma(r.name) / r.scale
                                          if r.noisy else 0.0 for r in self.obs_table])
        else:
            self._noise_scale = np.array([task.sensor_noise if r.noisy else 0.0
                                          for r in self.obs_table])
        # one-control-step latency of the sensor entries: the readings held back
        self._latency = int(task.sensor_latency_steps)
        self._late = np.array([r.noisy for r in self.obs_table], dtype=bool)
        self._held = np.zeros((self.n, int(self._late.sum())), dtype=np.float32)
        # preview sensor: its own noise (m, as scaled units)
        self._n_preview = task.preview_points
        self._preview_t = np.arange(1, self._n_preview + 1) * task.preview_step_s
        for i, r in enumerate(self.obs_table):
            if r.name.startswith("preview"):
                self._noise_scale[i] = task.preview_noise_m / r.scale
        # reward constants: comfort = Σ(a_w²) / (n_sub a_ref²); stroke penalty =
        # w_s · Σ_dampers mean_samples ((|Δ|/Δ_max − 1)⁺)²
        self._comfort_scale = 1.0 / (self.n_sub * task.reward_reference_m_s2**2)
        self._penalty_scale = task.stroke_penalty_weight / self.n_sub
        # the penalty starts at stroke_penalty_start × the usable stroke
        self._inv_limit = (1.0 / (self.stroke_limit * task.stroke_penalty_start))[None, :, None]
        # the stroke rule's cost (Safety-Gymnasium's info["cost"]): the fraction of the
        # step's physics samples beyond the usable stroke (not the penalty start)
        self._usable = self.stroke_limit[None, :, None]
        self._half_span = 0.5 * (self.c_max - self.c_min)
        self._speed = np.zeros(self.n)
        self._compiled = self._obs_plan() if self.sim.backend == "numba" else None
        # the compiled action check and action -> coefficient map (None: numpy)
        self._in_unit_box, self._to_c = (self._compiled[5] if self._compiled is not None
                                         else (None, None))
        # the sensors' outputs: read by sensor observations, the numpy bookkeeping and
        # last_samples with record_samples; full-state observations compiled do without
        self._needs_outputs = (self._compiled is None or not task.full_state
                               or self.record_samples)
        self._no_extra = np.zeros((self.n, 0))
        unit_weights = task.reward_weights == (1.0, 1.0)
        # None: the default a_v² reward (no per-step weighting on the hot path)
        self._w_zx = (None if unit_weights else
                      np.array(task.reward_weights, dtype=np.float64)[None, :, None])

    def _obs_plan(self) -> Any:
        """``(bookkeeping, src, idx, weights, inv_limit, (in_unit_box, coefficients))``:
        the compiled bookkeeping, its observation plan (source, index per entry; see
        :data:`ride_env.envs._compiled.OBS_SOURCES`), the reward weights, the inverse
        stroke limits and the compiled action check and map; None without numba."""
        try:
            from ride_env.envs import _compiled
        except ImportError:  # pragma: no cover - numba is a dependency
            return None
        t = self.task
        src: list[tuple[int, int]] = []
        if t.full_state:
            src += [(0, i) for i in range(2 * N_DOF)]
            if t.observation_version >= 1:
                src += [(4, a) for a in range(N_AXLES)] + [(5, a) for a in range(N_AXLES)]
                n_max = self.sim.engine_state.z.shape[1]
                for q, (_, n_sec) in enumerate(_filter_sections(t).items()):
                    src += [(6, (q * n_max + i) * 2 + j) for i in range(n_sec) for j in (0, 1)]
        else:
            src += [(1, int(i)) for i in self._i_sensor]
            src += [(2, k) for k in range(self.n_act)] + [(3, k) for k in range(self.n_act)]
            src += [(1, int(i)) for i in self._i_axle]
        src += [(7, k) for k in range(self._n_preview)]
        src += [(8, 0)] + [(9, k) for k in range(self.n_act)]
        assert len(src) == self.obs_dim, (len(src), self.obs_dim)
        weights = np.array(t.reward_weights, dtype=np.float64)
        return (_compiled.bookkeeping, np.array([s_ for s_, _ in src], dtype=np.int64),
                np.array([i for _, i in src], dtype=np.int64), weights,
                np.ascontiguousarray(self._inv_limit[0, :, 0]),
                (_compiled.in_unit_box, _compiled.coefficients))

    @property
    def sample_index(self) -> dict[str, int]:
        """Row of each output in :attr:`last_samples`: ``driver_vertical_acc_wk``,
        ``driver_longitudinal_acc_wd`` (ISO-weighted, m/s²), per damper ``<element>_stroke``
        (m), ``_stroke_rate`` (m/s), ``_damper_force`` (N, c·Δ̇, positive resisting
        compression; force × stroke rate is the dissipated power), the road heights of
        version-1 full-state observations and, with ``record_samples``, the sensors."""
        return dict(self._out)

    @property
    def last_cost(self) -> FloatArray | None:
        """(n, n_act) the latest step's ``info["cost_per_damper"]``: each damper's fraction
        of the step's physics samples beyond its usable stroke (None before the first
        step; a reset does not touch it)."""
        return self._last_cost

    @property
    def last_samples(self) -> FloatArray | None:
        """The physics samples of the latest step, (n, len(sample_index),
        steps_per_action), built on first access after each step (None before the first)."""
        res = self._res
        if res is None:
            return None
        if self._samples is None:
            parts = [res.w[:, :2]]
            ns = len(self._sensor_names)
            if self.record_samples:
                parts.append(res.y[:, :ns])
            parts += [res.stroke, res.stroke_rate, res.c * res.stroke_rate]
            if self.record_samples:
                parts.append(res.y[:, ns:])
            if self._road_names:
                parts.append(np.swapaxes(res.u[:, 1:-1], 1, 2))
            self._samples = np.concatenate(parts, axis=1)
        return self._samples

    # ------------------------------------------------------------------ actions
    def passive_action(self, load: str = "loaded", vehicle: int = 0) -> NDArray[np.float32]:
        """The action that commands each damper's passive coefficient (of a load and, with
        a fleet, a vehicle)."""
        c = self.c_passive[(0 if load == "loaded" else 1) + 2 * int(vehicle)]
        return (2.0 * (c - self.c_min) / (self.c_max - self.c_min) - 1.0).astype(np.float32)

    def action_to_c(self, action: FloatArray) -> FloatArray:
        """Map actions in [−1, 1] to damper coefficients (N s/m), linearly."""
        return self.c_min + 0.5 * (action + 1.0) * (self.c_max - self.c_min)

    def check_action(self, action: Any) -> tuple[FloatArray, NDArray[np.bool_]]:
        """Actions as (n, n_act) floats, clipped to [−1, 1]; NaN raises ValueError."""
        try:
            a = np.array(action, dtype=np.float64)
        except (TypeError, ValueError, OverflowError):
            raise ValueError(f"action must be numbers in [-1, 1], shape ({self.n}, "
                             f"{self.n_act}) or ({self.n_act},) for one, got "
                             f"{short_repr(action)}") from None
        if a.size == self.n * self.n_act:
            a = a.reshape(self.n, self.n_act)
            # the common case: finite and in range
            if (self._in_unit_box(a) if self._in_unit_box is not None
                    else -1.0 <= a.min() and a.max() <= 1.0):
                return a, np.zeros(self.n, dtype=bool)
        if a.size != self.n * self.n_act:
            raise ValueError(f"action must have {self.n_act} entries per environment "
                             f"(shape ({self.n}, {self.n_act}) or ({self.n_act},) for one), got "
                             f"shape {a.shape}")
        a = a.reshape(self.n, self.n_act)
        if not np.all(np.isfinite(a)):
            bad = np.argwhere(~np.isfinite(a))[0]
            raise ValueError(f"action {a[tuple(bad)]!r} of damper "
                             f"{self.task.dampers[bad[1]].element!r} is not a finite number; "
                             "actions must lie in [-1, 1]")
        clipped = np.abs(a).max(axis=1) > 1.0
        np.clip(a, -1.0, 1.0, out=a)
        return a, clipped

    # ------------------------------------------------------------------ reset
    def _draw(self, rng: np.random.Generator, options: Mapping[str, Any] | None
              ) -> dict[str, Any]:
        t = self.task
        road = t.roads[int(rng.integers(len(t.roads)))]
        lo, hi = t.speed_range_m_s
        speed = float(rng.uniform(lo, hi))
        load = t.loads[int(rng.integers(len(t.loads)))]
        if options is not None and not isinstance(options, Mapping):
            raise TypeError(f"reset options must be a dict (keys {', '.join(RESET_OPTIONS)}), "
                            f"got {short_repr(options)}")
        opts = dict(options or {})
        bad = [k for k in opts if k not in RESET_OPTIONS]
        if bad:
            raise ValueError(f"unknown reset option {short_repr(bad[0])}; allowed: "
                             f"{', '.join(RESET_OPTIONS)}")
        road = opts.get("road", road)
        if road not in ROAD_NAMES:
            raise ValueError(f"reset option road={short_repr(road)} is not allowed; allowed: "
                             f"{', '.join(ROAD_NAMES)}")
        raw = opts.get("speed_m_s", speed)
        lo_s, hi_s = SPEED_RANGE_M_S  # the vehicle configs' sane speeds
        if isinstance(raw, bool) or not isinstance(raw, numbers.Real) \
                or not (np.isfinite(raw) and lo_s <= raw <= hi_s):
            raise ValueError(f"reset option speed_m_s={short_repr(raw)} is not allowed; must be "
                             f"a number from {lo_s:g} to {hi_s:g} m/s")
        speed = float(raw)
        load = opts.get("trailer_load", load)
        if load not in ("loaded", "unloaded"):
            raise ValueError(f"reset option trailer_load={short_repr(load)} is not allowed; "
                             "allowed: "
                             "loaded, unloaded")
        out = {"road": road, "speed_m_s": speed, "trailer_load": load}
        if "vehicle" in opts:
            v = opts["vehicle"]
            if not self.vehicles:
                raise ValueError(f"reset option vehicle={v!r} is not allowed: the task has no "
                                 "fleet (make it with vehicles='fleet_held_out' or a tuple of "
                                 "override mappings)")
            if (isinstance(v, bool) or not isinstance(v, int | np.integer)
                    or not 0 <= v < len(self.vehicles)):
                raise ValueError(f"reset option vehicle={v!r} is not allowed; must be a whole "
                                 f"number in [0, {len(self.vehicles) - 1}] (the task's fleet)")
            out["vehicle"] = int(v)
        elif self.vehicles:
            out["vehicle"] = int(rng.integers(len(self.vehicles)))
        return out

    def reset(self, members: Sequence[int], rngs: Sequence[np.random.Generator],
              options: Sequence[Mapping[str, Any] | None]) -> NDArray[np.float32]:
        """Start new episodes for ``members`` (each with its own generator and options).

        Returns their observations, (len(members), obs_dim) float32.
        """
        idx = np.asarray(members, dtype=np.intp)
        if not self._bound and idx.size != self.n:
            raise ValueError("the first reset must reset every environment")
        t = self.task
        roads, cidx, scen = [], [], []
        for m, rng, opt in zip(idx, rngs, options, strict=True):
            s = self._draw(rng, opt)
            ci = (0 if s["trailer_load"] == "loaded" else 1) + 2 * s.get("vehicle", 0)
            events = [dataclasses.replace(ev, x0_m=ev.x0_m + s["speed_m_s"] * t.warmup_s)
                      for ev in t.events]
            road = random_road(self.model.select([ci]), s["road"], t.warmup_s + t.episode_s,
                               self.dt_s, rng, speed_m_s=s["speed_m_s"], n_batch=1,
                               exact_delays=self.exact_road, events=events)
            roads.append(road)
            cidx.append(ci)
            scen.append(s)
            self.scenario[int(m)] = s
        road = RoadInput.stack(roads)
        cidx_a = np.asarray(cidx, dtype=np.intp)
        self.warm.reset(road, config_index=cidx_a)
        n_warm = round(t.warmup_s / self.dt_s)
        if n_warm >= 2:
            self.warm.simulate((n_warm - 1) * self.dt_s, record=False)
        y_last = self.warm.step(n_steps=1).y[:, :, -1] if n_warm >= 1 else None
        x0 = self.warm.state
        fstate = self.warm.filter_state
        self.warm.release_road()
        ahead = road.advanced(n_warm, self.dt_s)
        c0 = self.c_passive[cidx_a]
        if not self._bound:
            order = np.argsort(idx)
            sorted_ = bool(np.all(order == np.arange(order.size)))
            self.sim.reset(ahead if sorted_ else ahead.select(order), x0=x0[order],
                           c0=c0[order],
                           config_index=cidx_a[order],
                           filter_state={k: v[:, order] for k, v in fstate.items()})
            self._bound = True
        else:
            mask = np.zeros(self.n, dtype=bool)
            mask[idx] = True
            order = np.argsort(idx)  # mask order = ascending member index
            sorted_ = bool(np.all(order == np.arange(order.size)))
            self.sim.reset(ahead if sorted_ else ahead.select(order), mask=mask,
                           x0=x0[order], c0=c0[order],
                           config_index=cidx_a[order],
                           filter_state={k: v[:, order] for k, v in fstate.items()})
        self.config_index[idx] = cidx_a
        self._speed = self.sim.road.speed_m_s.copy()
        self.step_count[idx] = 0
        pa = np.stack([self.passive_action(s["trailer_load"], s.get("vehicle", 0))
                       for s in scen])
        self.prev_action[idx] = pa
        if y_last is None:  # no warm-up: static equilibrium, sensors read zero
            y_last = np.zeros((idx.size, len(self._warm_outputs)))
        nd = self.n_act
        ns = len(self._sensor_names)
        extra = None
        if self._markov:
            # road heights at the episode start and one physics step before, read as the
            # simulator reads them (periodic roads: step -1 is the warm-up's last sample)
            u = RoadReader(ahead, self.dt_s, 2).heights(np.full(idx.size, -1), 2)
            self._road_last[idx] = u[:, 1]
            extra = self._markov_extra(u[:, 1], u[:, 0], fstate)
        elif self._axle_names:
            extra = y_last[:, ns + 2 * nd:]
        if self._n_preview:
            pv = self._preview(ahead, np.zeros(idx.size, dtype=np.int64))
            extra = pv if extra is None else np.concatenate([extra, pv], axis=1)
        obs = self._observe(y_last[:, :ns], y_last[:, ns:ns + nd], y_last[:, ns + nd:ns + 2 * nd],
                            x0, np.array([s["speed_m_s"] for s in scen]), pa, rngs,
                            extra=extra)
        if self._latency:  # no older reading at the start: the first one is the current one
            self._held[idx] = obs[:, self._late]
        self._last_obs = self._last_obs.copy()  # never write into arrays handed out
        self._last_obs[idx] = obs
        return obs

    # ------------------------------------------------------------------ step
    def _observe(self, sensors: FloatArray, strokes: FloatArray, rates: FloatArray,
                 state: FloatArray, speed: FloatArray, prev: FloatArray,
                 rngs: Sequence[np.random.Generator],
                 active: NDArray[np.bool_] | None = None,
                 extra: FloatArray | None = None) -> NDArray[np.float32]:
        n = sensors.shape[0]
        obs = np.empty((n, self.obs_dim))
        if self.task.full_state:
            obs[:, :N_DOF] = state[:, :N_DOF]
            obs[:, N_DOF:2 * N_DOF] = state[:, N_DOF:]
            k = 2 * N_DOF
        else:
            ns, nd = sensors.shape[1], strokes.shape[1]
            obs[:, :ns] = sensors
            obs[:, ns:ns + nd] = strokes
            obs[:, ns + nd:ns + 2 * nd] = rates
            k = ns + 2 * nd
        if extra is not None:  # version 1: axle sensors, or road and ISO filter states
            obs[:, k:k + extra.shape[1]] = extra
            k += extra.shape[1]
        obs[:, k] = speed
        obs[:, k + 1:] = prev
        obs *= self._inv_scale
        if self.task.sensor_noise > 0 or self.task.preview_noise_m > 0:
            noise = np.zeros_like(obs)
            for i, rng in enumerate(rngs):
                if active is None or active[i]:
                    noise[i] = rng.standard_normal(self.obs_dim)
            obs = obs + noise * self._noise_scale
        out = np.empty(obs.shape, dtype=np.float32)
        np.clip(obs, -OBS_BOUND, OBS_BOUND, out=out)
        return out

    def _preview(self, road: RoadInput, k: NDArray[np.int64]) -> FloatArray:
        """Road heights (m) at the preview points ahead of axle 1, (n, n_preview): the road
        profile at axle 1's position at step ``k`` plus V·t for each look-ahead t."""
        x1 = road.positions_m(k, 1, self.dt_s)[0, :, 0]  # (n,)
        pos = x1[None, :] + road.speed_m_s[None, :] * self._preview_t[:, None]  # (n_p, n)
        h = road.heights_at(pos[:, :, None])[:, :, 0]  # one "axle" column: axle 1 only
        return np.ascontiguousarray(h.T)

    def _markov_extra(self, u: FloatArray, u_prev: FloatArray,
                      fstate: Mapping[str, FloatArray]) -> FloatArray:
        """Version-1 full-state entries: road heights (m), their backward-difference rates
        (m/s) and the driver's ISO filter states, (n, 10 + filter states), unscaled."""
        parts = [u, (u - u_prev) / self.dt_s]
        for key, _ in _OBS_FILTERS:
            z = fstate[key]  # (n_sections, n, 2)
            parts.append(np.transpose(z, (1, 0, 2)).reshape(z.shape[1], -1))
        return np.concatenate(parts, axis=1)

    def step(self, action: Any, rngs: Sequence[np.random.Generator],
             active: NDArray[np.bool_] | None = None
             ) -> tuple[NDArray[np.float32], FloatArray, NDArray[np.bool_], dict[str, Any]]:
        """One control step of every member.

        ``active`` (n,) marks the members whose observation noise is drawn (members about
        to be reset are stepped but draw nothing, as a single env that is reset instead).

        Returns observations (n, obs_dim) float32, rewards (n,), truncated (n,) bool and a
        dict of per-member arrays (reward terms, running ISO metrics, damper coefficients,
        strokes, whether the action was clipped).
        """
        a, clipped = self.check_action(action)
        if self._to_c is not None:
            c = self._to_c(a, self.c_min, self._half_span, self.c_max)
        else:
            c = self.c_min + (a + 1.0) * self._half_span
            np.clip(c, self.c_min, self.c_max, out=c)  # exactly inside despite rounding
        res = self.sim.advance(c, self.n_sub, per_sample=self.record_samples, validated=True,
                               outputs=self._needs_outputs)
        self._res = res
        self._samples = None
        self.prev_action = a
        self.step_count += 1
        if self._compiled is not None:
            return self._step_compiled(res, a, clipped, rngs, active)
        t = self.task
        w = res.w[:, :2]  # Wk-weighted vertical, Wd-weighted longitudinal (n, 2, n_sub)
        ww = w if self._w_zx is None else w * self._w_zx
        comfort = np.einsum("bij,bij->b", ww, w) * self._comfort_scale
        strokes = res.stroke  # (n, n_act, n_sub)
        over = np.abs(strokes) * self._inv_limit - 1.0  # beyond the limit, in limits
        np.maximum(over, 0.0, out=over)
        penalty = np.einsum("bij,bij->b", over, over) * self._penalty_scale
        reward = -comfort - penalty
        truncated = self.step_count >= self._episode_steps
        y_last = res.y[:, :, -1]
        extra = None
        if self._markov:
            u = res.u[:, -2]  # the road at the step's last sample
            u_prev = res.u[:, -3] if self.n_sub >= 2 else self._road_last
            self._road_last = u.copy()
            extra = self._markov_extra(u, u_prev, self.sim.filter_state)
        elif self._axle_names:
            extra = y_last[:, self._i_axle]
        if self._n_preview:
            k = np.rint(self.sim.time_s / self.dt_s).astype(np.int64)
            pv = self._preview(self.sim.road, k)
            extra = pv if extra is None else np.concatenate([extra, pv], axis=1)
        obs = self._observe(y_last[:, self._i_sensor], strokes[:, :, -1],
                            res.stroke_rate[:, :, -1],
                            self.sim.state if t.full_state else y_last,
                            self._speed, a, rngs, active, extra=extra)
        if self._latency:
            obs = self._delayed(obs)
        self._last_obs = obs.copy()
        iso = self.sim.weighted_rms()
        cost_d = self._stroke_cost(strokes)
        self._last_cost = cost_d
        info = {
            "reward_comfort": -comfort,
            "reward_stroke": -penalty,
            "cost": cost_d.max(axis=1),
            "cost_per_damper": cost_d,
            **{m.key: iso[m.sim_key] for m in ISO_METRICS},
            "damper_c_N_s_per_m": self.sim.damper_c,
            "stroke_m": strokes[:, :, -1],
            "stroke_over_limit": over.reshape(self.n, -1).max(axis=1) > 0.0,
            "action_clipped": clipped,
            "episode_time_s": self.step_count / t.control_hz,
        }
        return obs, reward, truncated, info

    def _step_compiled(self, res: BlockResult, a: FloatArray, clipped: NDArray[np.bool_],
                       rngs: Sequence[np.random.Generator],
                       active: NDArray[np.bool_] | None
                       ) -> tuple[NDArray[np.float32], FloatArray, NDArray[np.bool_],
                                  dict[str, Any]]:
        """The bookkeeping of :meth:`step` in one compiled call (the same arithmetic)."""
        fn, src, idx, weights, inv_limit, _ = self._compiled
        t = self.task
        n = self.n
        st = self.sim.engine_state
        extra = self._preview(self.sim.road, st.k) if self._n_preview else self._no_extra
        noisy = t.sensor_noise > 0 or t.preview_noise_m > 0
        obs = np.empty((n, self.obs_dim))
        buf = np.empty((6, n))  # comfort, penalty, reward, three RMS values: fresh arrays
        comfort, penalty, reward = buf[0], buf[1], buf[2]
        rms = buf[3:].T
        over = np.empty(n, dtype=np.bool_)
        cost_d = np.empty((n, self.n_act))
        fn(res.w, res.stroke, res.stroke_rate, res.y, st.x, st.z, res.u, self.dt_s,
           self._speed, a, extra, src, idx, self._inv_scale, weights, self._comfort_scale,
           inv_limit, self._penalty_scale, st.sum_sq, st.count,
           0.0 if noisy else OBS_BOUND, obs, comfort, penalty, reward, over, rms,
           self.stroke_limit, cost_d)
        self._last_cost = cost_d
        if noisy:
            noise = np.zeros_like(obs)
            for i, rng in enumerate(rngs):
                if active is None or active[i]:
                    noise[i] = rng.standard_normal(self.obs_dim)
            obs = obs + noise * self._noise_scale
            np.clip(obs, -OBS_BOUND, OBS_BOUND, out=obs)
        out = obs.astype(np.float32)
        if self._latency:
            out = self._delayed(out)
        self._last_obs = out.copy()
        info = {
            "reward_comfort": comfort, "reward_stroke": penalty,
            "cost": cost_d.max(axis=1), "cost_per_damper": cost_d,
            A_WZ.key: buf[3], A_WX.key: buf[4], A_V.key: iso2631.combined(buf[4], buf[3]),
            TRAILER_A_WZ.key: buf[5],
            "damper_c_N_s_per_m": self.sim.damper_c, "stroke_m": res.stroke[:, :, -1],
            "stroke_over_limit": over, "action_clipped": clipped,
            "episode_time_s": self.step_count / t.control_hz,
        }
        return out, reward, self.step_count >= self._episode_steps, info

    def _stroke_cost(self, strokes: FloatArray) -> FloatArray:
        """(n, n_act) the fraction of the step's physics samples with the damper's stroke
        beyond its usable stroke (``strokes``: (n, n_act, n_sub), m; the compiled path
        counts the same in its bookkeeping). The episode mean of
        a damper's entry is its ``_exceedance`` of :func:`ride_env_agents.evaluation.rollout`,
        so the stroke rule reads: every damper's mean cost at most
        :data:`STROKE_COST_LIMIT`."""
        return (np.abs(strokes) > self._usable).mean(axis=2)

    def _delayed(self, obs: NDArray[np.float32]) -> NDArray[np.float32]:
        """The observations with the sensor entries of the previous control step (the new
        readings held back for the next one)."""
        new = obs[:, self._late].copy()
        obs[:, self._late] = self._held
        self._held = new
        return obs

    @property
    def vehicle_index(self) -> NDArray[np.intp]:
        """(n,) the fleet vehicle of each member's episode (0 without a fleet)."""
        return self.config_index // 2

    @property
    def load_index(self) -> NDArray[np.intp]:
        """(n,) the trailer load of each member's episode: 0 loaded, 1 unloaded (what a
        controller may be told; without a fleet it equals :attr:`config_index`)."""
        return self.config_index % 2

    def passive_actions(self) -> NDArray[np.float32]:
        """(n, n_act) the actions commanding each member's own passive coefficients (its
        vehicle's and load's)."""
        c = self.c_passive[self.config_index]
        return (2.0 * (c - self.c_min) / (self.c_max - self.c_min) - 1.0).astype(np.float32)

    @property
    def observations(self) -> NDArray[np.float32]:
        """The latest observations (n, obs_dim)."""
        return self._last_obs.copy()

    def scenario_of(self, member: int) -> dict[str, Any]:
        """Road, speed and trailer load of a member's current episode."""
        return dict(self.scenario[member])

    def positions(self) -> FloatArray:
        """(n, 15) current coordinates (for rendering)."""
        return self.sim.state[:, :N_DOF]

