"""The evaluation protocol: batched rollouts of a controller on fixed roads, per-episode
metrics and their aggregation with confidence intervals.

A **controller** is anything with ``__call__(obs (n, obs_dim)) -> actions (n, n_act)`` and
``reset(mask=None)`` (the classical controllers of :mod:`ride_env_agents.classical`, the clipped
LQR of :mod:`ride_env_agents.lqr`, a learned policy of :mod:`ride_env_agents.policies`).
It is described by a
:class:`ControllerSpec`: a label, a factory that builds it for a
:class:`~ride_env.envs.RideBatch`, and the observation it reads (``full_state``).

Episodes are ``(seed, options)`` pairs (:mod:`ride_env.envs.scenarios`:
:func:`~ride_env.envs.evaluation_scenarios` for the held-out benchmark roads,
:func:`~ride_env.envs.validation_scenarios` for tuning and model selection,
:func:`~ride_env.envs.training_scenarios` for anything else). Every member of the batch gets a
generator ``numpy.random.default_rng(seed)`` — what ``RideEnv.reset(seed=seed)`` uses — so
the roads, speeds and loads are the same for every controller (paired comparisons), and
the observation kind does not change the physics.

Per-episode metrics (:data:`BASE_METRICS`, named in :mod:`ride_env.metrics`), all over the
whole episode after the warm-up:

* ``a_wz_m_s2``, ``a_wx_m_s2``, ``a_v_m_s2`` (driver Wk vertical, Wd longitudinal and
  √(a_wx² + a_wz²)), ``trailer_a_wz_m_s2``: ISO 2631-1 weighted RMS from the
  environment's running RMS (the causal filters at the physics rate);
* ``vdv_z_m_s175``: driver vertical vibration dose value (ISO 2631-1 §6.3.2),
  (Σ a_wz⁴ Δt)^¼ over the episode, m/s^1.75;
* per damper ``<element>_stroke_rms_m``, ``_stroke_peak_m`` (max |Δ|),
  ``_exceedance`` (fraction of physics samples with |Δ| beyond the usable stroke),
  ``_power_W`` (mean dissipated power, force × stroke rate);
* ``stroke_peak_ratio``: max over dampers of peak / usable stroke (> 1: the limit was
  reached); ``exceedance``: max over dampers of the exceedance fraction;
  ``reward``: mean reward per control step.

**Information and vehicles** (the benchmark's cells, :func:`cell_task`): the
*information* a controller reads is ``full_state`` (the model state, clean) or
``sensors`` (the truck's sensors with the documented per-channel noise of
:mod:`ride_env.envs.sensors`, :data:`SENSORS`); the *vehicles* it drives are ``nominal``
(the task's vehicle, the one it was designed on) or ``fleet`` (held-out vehicles of
:mod:`ride_env.fleet`, episode i on vehicle i mod n, :func:`cell_scenarios`).
:func:`rollout` uses the task's noise as it is (noise drawn from each episode's
generator, so paired comparisons stay paired) and, on a task with a fleet, hands
``spec.build`` a **design core**: a :class:`RideBatch` of the same task on the nominal
vehicle, never reset or stepped, so a controller is designed on the nominal model and
cannot reach the simulated vehicle's parameters or state; at run time it is called with
the observation and the trailer-load index (0 loaded, 1 unloaded) only. The one
exception is a spec with ``true_vehicle=True`` (only ``kind="passive"``: the vehicle's
own passive dampers, :func:`vehicle_passive_spec`).

Aggregates (:func:`summarize`): mean, sample standard deviation and the half-width of the
95 % Student-t confidence interval of the mean over episodes. Comparisons
(:func:`paired_change`) are paired by episode: the mean of the per-episode ratios
``m_i / m_ref,i − 1`` with its 95 % t interval.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ride_env.envs.core import STROKE_COST_LIMIT, RideBatch
from ride_env.envs.tasks import RideTask, make_task
from ride_env.metrics import (
    EPISODE_METRICS,
    EXCEEDANCE,
    ISO_KEYS,
    REWARD,
    STROKE_PEAK_RATIO,
    VDV_Z,
)
from ride_env.metrics import labels as metric_labels

__all__ = [
    "BASE_METRICS",
    "INFORMATION",
    "SENSORS",
    "STROKE_EXCEEDANCE_LIMIT",
    "VEHICLES",
    "Controller",
    "ControllerSpec",
    "Rollout",
    "cell_scenarios",
    "cell_task",
    "damper_metrics",
    "evaluate_rows",
    "normalised_score",
    "paired_change",
    "rollout",
    "summarize",
    "vehicle_passive_spec",
    "within_stroke_limits",
]

FloatArray = NDArray[np.float64]

#: Whole-vehicle metrics of every episode: key -> (label, unit)
#: (:data:`ride_env.metrics.EPISODE_METRICS`).
BASE_METRICS: dict[str, tuple[str, str]] = metric_labels(EPISODE_METRICS)

#: Per-damper metrics: suffix -> (label, unit); the key is ``<element>_<suffix>``.
DAMPER_METRICS: dict[str, tuple[str, str]] = {
    "stroke_rms_m": ("stroke RMS", "m"),
    "stroke_peak_m": ("stroke peak |Δ|", "m"),
    "exceedance": ("fraction of samples beyond the usable stroke", "1"),
    "power_W": ("mean dissipated power", "W"),
}

#: A controller is "within the stroke limits" on a set of episodes when the mean fraction
#: of physics samples beyond the usable stroke is at most this (0.5 % of the time), for
#: every damper: the environments' :data:`ride_env.envs.core.STROKE_COST_LIMIT`, the
#: budget of their ``info["cost"]``.
STROKE_EXCEEDANCE_LIMIT = STROKE_COST_LIMIT

#: Information levels of the benchmark's cells.
INFORMATION = ("full_state", "sensors")
#: Vehicle sets of the benchmark's cells.
VEHICLES = ("nominal", "fleet")
#: The sensors information level: every sensor channel with its documented noise
#: (:mod:`ride_env.envs.sensors`, typical hardware), no latency.
SENSORS: dict[str, Any] = {"noise_model": "datasheet", "sensor_noise": 1.0,
                           "sensor_latency_steps": 0}
#: The fleet of each split (:data:`ride_env.fleet.NAMED_FLEETS`).
_FLEET_OF_SPLIT = {"train": "fleet_train", "validation": "fleet_validation",
                   "held_out": "fleet_held_out"}


class Controller(Protocol):
    """What the evaluation needs of a controller."""

    def __call__(self, obs: ArrayLike, config_index: ArrayLike | None = None) -> Any: ...

    def reset(self, mask: ArrayLike | None = None) -> None: ...


@dataclass(frozen=True)
class ControllerSpec:
    """A controller to evaluate.

    Attributes:
        label: name in tables and plots.
        build: ``build(core) -> Controller`` for a :class:`RideBatch` of the task.
        full_state: the observation the controller reads (the env's ``full_state``).
        kind: ``passive``, ``classical``, ``learned`` or ``reference``.
        params: parameters, for the record (plain Python types).
        vehicle_task: evaluate on this task's vehicle instead (same roads, speeds, loads and
            episode): the thesis's nominal passive vehicle as a reference row.
        observation_version: the env's ``observation_version`` the controller reads (1:
            Markov observations, with the road under each axle and the ISO filter states);
            None: the task's own (for controllers that read either).
        family: rows of one family in different cells are compared for the benchmark's
            "cost of information" (e.g. an LQR on the full state and the same LQR on a
            Kalman filter's estimate from the sensors); None: the label.
        true_vehicle: build on the simulated vehicle itself instead of the nominal design
            core (only ``kind="passive"``: the vehicle's own passive dampers).
    """

    label: str
    build: Callable[[RideBatch], Controller]
    full_state: bool = True
    kind: str = "classical"
    params: Mapping[str, Any] = field(default_factory=dict)
    vehicle_task: str | None = None
    observation_version: int | None = None
    family: str | None = None
    true_vehicle: bool = False

    def __post_init__(self) -> None:
        if self.true_vehicle and self.kind != "passive":
            raise ValueError(f"spec {self.label!r}: only a passive row may be built on the "
                             f"true vehicle (true_vehicle=True), not kind {self.kind!r}")


class _VehiclePassive:
    """Each member's own passive coefficients (its vehicle's and load's)."""

    def __init__(self, core: RideBatch) -> None:
        self.core = core

    def __call__(self, obs: ArrayLike, config_index: ArrayLike | None = None) -> Any:
        return self.core.passive_actions()

    def reset(self, mask: ArrayLike | None = None) -> None:
        pass


def vehicle_passive_spec(label: str = "passive") -> ControllerSpec:
    """The passive row on a fleet: every vehicle with its own passive dampers (worn ones
    included); on the nominal vehicle the same as the nominal passive coefficients."""
    return ControllerSpec(label, _VehiclePassive, full_state=False, kind="passive",
                          true_vehicle=True)


def _information_changes(information: str) -> dict[str, Any]:
    if information not in INFORMATION:
        raise ValueError(f"information {information!r} is not allowed; allowed: "
                         f"{', '.join(INFORMATION)}")
    return dict(SENSORS) if information == "sensors" else {}


def cell_task(task: RideTask | str, information: str = "full_state",
              vehicles: str = "nominal", split: str = "held_out") -> RideTask:
    """The task of one benchmark cell: ``information`` ``full_state`` (clean observations;
    a spec's ``full_state`` picks the observation) or ``sensors`` (:data:`SENSORS`: the
    documented sensor noise); ``vehicles`` ``nominal`` or ``fleet`` (the named fleet of
    ``split``: ``held_out`` for the benchmark, ``train`` / ``validation`` for tuning)."""
    t = make_task(task) if isinstance(task, str) else task
    changes = _information_changes(information)
    if vehicles not in VEHICLES:
        raise ValueError(f"vehicles {vehicles!r} is not allowed; allowed: {', '.join(VEHICLES)}")
    if split not in _FLEET_OF_SPLIT:
        raise ValueError(f"split {split!r} is not allowed; allowed: {', '.join(_FLEET_OF_SPLIT)}")
    if vehicles == "fleet":
        changes["vehicles"] = _FLEET_OF_SPLIT[split]
    return make_task(t, **changes) if changes else t


def cell_scenarios(n: int, task: RideTask, roads: str = "held_out", held_out_set: int = 1,
                   offset: int = 0) -> list[tuple[int, dict[str, Any]]]:
    """``n`` episodes of a cell, and on a task with a fleet episode i on vehicle
    ``i mod n_vehicles`` (the option ``vehicle``).

    ``roads``: ``"held_out"`` (held-out set ``held_out_set`` of
    :func:`ride_env.envs.evaluation_scenarios`), ``"validation"``
    (:func:`~ride_env.envs.validation_scenarios` from ``offset``) or ``"ood"``: the
    out-of-distribution episodes of :func:`ride_env.envs.ood_scenarios`, roads and speeds
    that no training, tuning or selection saw (``iso_a`` and ``highway_with_gravel``
    besides the task's roads, speeds 7.5–12.5 and 32.5–35 m/s outside its 15–30 m/s; the
    (road, speed) pairs of ``OOD_CONDITIONS``; seeds from ``OOD_SEED_BASE`` = 1,050,000,
    apart from every other set's). The task is not changed: its speed range (and the
    design speed of the controllers built from it) stays as it is.
    """
    from ride_env.envs.scenarios import (
        evaluation_scenarios,
        ood_scenarios,
        validation_scenarios,
    )
    from ride_env.envs.tasks import resolve_vehicles

    if roads == "held_out":
        scen = evaluation_scenarios(n, task, held_out_set)
    elif roads == "validation":
        scen = validation_scenarios(n, task, offset)
    elif roads == "ood":
        scen = ood_scenarios(n, task)
    else:
        raise ValueError(f"roads {roads!r} is not allowed; allowed: held_out, validation, ood")
    nv = len(resolve_vehicles(task))
    if nv:
        scen = [(s, {**o, "vehicle": i % nv}) for i, (s, o) in enumerate(scen)]
    return scen


@dataclass
class Rollout:
    """Per-episode metrics (``metrics[key]`` is (n_episodes,)) and optional recordings.

    Attributes:
        scenarios: the ``(seed, options)`` of each episode.
        metrics: per-episode values, keys of :data:`BASE_METRICS` and
            ``<element>_<suffix>`` of :data:`DAMPER_METRICS`.
        elements: the controlled dampers.
        dt_s: physics step (s) of the recordings.
        recordings: name -> (n_episodes, n_samples) physics-rate series when asked for.
    """

    scenarios: list[tuple[int, dict[str, Any]]]
    metrics: dict[str, FloatArray]
    elements: tuple[str, ...]
    dt_s: float
    recordings: dict[str, FloatArray] = field(default_factory=dict)


def damper_metrics(elements: Sequence[str]) -> dict[str, tuple[str, str]]:
    """The per-damper metric keys of a damper set: key -> (label, unit)."""
    return {f"{e}_{k}": (f"{e} {lab}", unit) for e in elements
            for k, (lab, unit) in DAMPER_METRICS.items()}


def rollout(task: RideTask | str, spec: ControllerSpec,
            scenarios: Sequence[tuple[int, Mapping[str, Any]]], *,
            record: Sequence[str] = (), progress: Callable[[int], None] | None = None
            ) -> Rollout:
    """Run one episode per scenario, all in one batch, with the controller of ``spec``.

    Args:
        task: the task (its roads/speeds/loads are replaced by each scenario's options);
            its sensor noise (``sensor_noise``, ``noise_model``, ``sensor_latency_steps``)
            and its fleet (``vehicles``) apply as they are.
        spec: the controller; its ``full_state`` and ``observation_version`` set the
            observation, its ``vehicle_task`` (if any) the vehicle. On a task with a
            fleet ``spec.build`` gets the nominal design core (module docstring).
        scenarios: ``(seed, options)`` per episode.
        record: names of :attr:`RideBatch.sample_index` outputs to keep at the physics
            rate (e.g. ``driver_vertical_acc``).
        progress: called with the number of control steps done after each step.
    """
    task = make_task(task) if isinstance(task, str) else task
    if spec.vehicle_task is not None:
        v = make_task(spec.vehicle_task)
        task = make_task(v, roads=task.roads, loads=task.loads,
                         speed_range_m_s=task.speed_range_m_s, episode_s=task.episode_s,
                         warmup_s=task.warmup_s, control_hz=task.control_hz,
                         physics_hz=task.physics_hz, events=task.events,
                         sensor_noise=task.sensor_noise, noise_model=task.noise_model,
                         sensor_latency_steps=task.sensor_latency_steps,
                         vehicles=task.vehicles)
    task = make_task(task, full_state=spec.full_state)
    if spec.observation_version is not None:
        task = make_task(task, observation_version=spec.observation_version)
    scen = [(int(s), dict(o)) for s, o in scenarios]
    if not scen:
        raise ValueError("rollout needs at least one scenario")
    n = len(scen)
    core = RideBatch(task, n, record_samples=bool(record))
    if core.vehicles and not spec.true_vehicle:
        # designed on the nominal vehicle: a core of the same task without the fleet,
        # never reset or stepped (the simulated vehicles stay out of the controller's reach)
        ctrl = spec.build(RideBatch(make_task(task, vehicles=()), n))
    else:
        ctrl = spec.build(core)
    rngs = [np.random.default_rng(seed) for seed, _ in scen]
    obs = core.reset(list(range(n)), rngs, [o for _, o in scen])
    ctrl.reset()
    idx = core.sample_index
    elements = tuple(d.element for d in task.dampers)
    i_stroke = np.array([idx[f"{e}_stroke"] for e in elements])
    i_rate = np.array([idx[f"{e}_stroke_rate"] for e in elements])
    i_force = np.array([idx[f"{e}_damper_force"] for e in elements])
    i_wz = idx["driver_vertical_acc_wk"]
    limit = np.array([d.stroke_limit_m for d in task.dampers])[None, :, None]
    nd = len(elements)
    sum4 = np.zeros(n)
    sum_sq = np.zeros((n, nd))
    peak = np.zeros((n, nd))
    over = np.zeros((n, nd))
    energy = np.zeros((n, nd))
    reward = np.zeros(n)
    rec: dict[str, list[FloatArray]] = {name: [] for name in record}
    for name in record:
        if name not in idx:
            raise ValueError(f"cannot record {name!r}; allowed: {', '.join(idx)}")
    info: dict[str, Any] = {}
    for k in range(task.episode_steps):
        action = ctrl(obs, core.load_index)
        obs, r, _, info = core.step(action, rngs)
        y = core.last_samples
        assert y is not None
        wz = y[:, i_wz]
        sum4 += np.einsum("ij,ij,ij,ij->i", wz, wz, wz, wz)
        d = y[:, i_stroke]
        sum_sq += np.einsum("ijk,ijk->ij", d, d)
        np.maximum(peak, np.abs(d).max(axis=2), out=peak)
        over += (np.abs(d) > limit).sum(axis=2)
        energy += np.einsum("ijk,ijk->ij", y[:, i_force], y[:, i_rate])
        reward += r
        for name in record:
            rec[name].append(y[:, idx[name]].copy())
        if progress is not None:
            progress(k + 1)
    n_samples = task.episode_steps * task.steps_per_action
    dt = 1.0 / task.physics_hz
    m: dict[str, FloatArray] = {k: np.asarray(info[k], dtype=float).copy() for k in ISO_KEYS}
    m[VDV_Z.key] = (sum4 * dt) ** 0.25
    rms = np.sqrt(sum_sq / n_samples)
    frac = over / n_samples
    power = energy / n_samples
    lim = limit[0, :, 0]
    m[STROKE_PEAK_RATIO.key] = (peak / lim).max(axis=1)
    m[EXCEEDANCE.key] = frac.max(axis=1)
    m[REWARD.key] = reward / task.episode_steps
    for j, e in enumerate(elements):
        m[f"{e}_stroke_rms_m"] = rms[:, j]
        m[f"{e}_stroke_peak_m"] = peak[:, j]
        m[f"{e}_exceedance"] = frac[:, j]
        m[f"{e}_power_W"] = power[:, j]
    recordings = {name: np.concatenate(v, axis=1) for name, v in rec.items()}
    return Rollout(scen, m, elements, dt, recordings)


def _t_half_width(x: FloatArray, confidence: float) -> float:
    from scipy import stats

    n = x.size
    if n < 2:
        return float("nan")
    return float(stats.t.ppf(0.5 + confidence / 2.0, n - 1) * x.std(ddof=1) / np.sqrt(n))


def summarize(metrics: Mapping[str, ArrayLike], confidence: float = 0.95
              ) -> dict[str, dict[str, float]]:
    """Mean, standard deviation, CI half-width (Student t) and n of every metric."""
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence must lie in (0, 1), got {confidence!r}")
    out = {}
    for k, v in metrics.items():
        x = np.asarray(v, dtype=float).reshape(-1)
        out[k] = {"mean": float(x.mean()), "std": float(x.std(ddof=1)) if x.size > 1 else 0.0,
                  "ci": _t_half_width(x, confidence), "n": int(x.size)}
    return out


def paired_change(values: ArrayLike, reference: ArrayLike, confidence: float = 0.95
                  ) -> dict[str, float]:
    """Paired relative change: mean of ``values_i / reference_i − 1`` over episodes, with
    the half-width of its Student-t confidence interval (fractions, −0.1 = 10 % lower)."""
    a = np.asarray(values, dtype=float).reshape(-1)
    b = np.asarray(reference, dtype=float).reshape(-1)
    if a.shape != b.shape or a.size == 0:
        raise ValueError(f"paired_change needs two equal-length, non-empty series, got "
                         f"{a.shape} and {b.shape}")
    if np.any(b <= 0):
        raise ValueError("paired_change needs a positive reference in every episode")
    r = a / b - 1.0
    return {"mean": float(r.mean()), "ci": _t_half_width(r, confidence), "n": int(r.size)}


def normalised_score(values: ArrayLike, passive: ArrayLike, oracle: ArrayLike,
                     confidence: float = 0.95) -> dict[str, Any] | None:
    """The normalised score of a controller on a set of episodes: 0 = the passive vehicle,
    100 = the clairvoyant oracle on the same episodes (lower metric is better).

    Per episode ``100 (p_i − x_i) / (p_i − o_i)``; returns ``mean`` (of the episodes'
    scores), ``ci`` (its Student-t half-width), ``n``, ``of_means`` (the score of the
    means, ``100 (p̄ − x̄) / (p̄ − ō)``: the benchmark's headroom share in points) and
    ``per_episode``. None when the oracle is not below passive in every episode (the
    score is undefined there). Reported beside the physical metric, never instead of it.
    """
    x = np.asarray(values, dtype=float).reshape(-1)
    p = np.asarray(passive, dtype=float).reshape(-1)
    o = np.asarray(oracle, dtype=float).reshape(-1)
    if not (x.shape == p.shape == o.shape) or x.size == 0:
        raise ValueError(f"normalised_score needs three equal-length, non-empty series, got "
                         f"{x.shape}, {p.shape} and {o.shape}")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(p)) and np.all(np.isfinite(o))):
        raise ValueError("normalised_score needs finite values")
    gap = p - o
    if np.any(gap <= 0.0):
        return None
    per = 100.0 * (p - x) / gap
    return {"mean": float(per.mean()), "ci": _t_half_width(per, confidence), "n": int(per.size),
            "of_means": float(100.0 * (p.mean() - x.mean()) / gap.mean()),
            "per_episode": per.tolist()}


def evaluate_rows(task: RideTask, specs: Sequence[tuple[str, ControllerSpec]],
                  scenarios: Sequence[tuple[int, Mapping[str, Any]]], *,
                  progress: Callable[[str, float, float], None] | None = None
                  ) -> tuple[dict[str, dict[str, Any]], dict[str, FloatArray]]:
    """Roll out each named spec on the same episodes (paired): per name a row of the target
    metric (``mean``, ``ci``), each damper's mean ``exceedance``, ``max_exceedance``,
    ``within_rule`` (the stroke rule), ``per_episode`` and ``eval_s`` (wall clock), and the
    per-episode target values (for :func:`paired_change`). ``progress(name, mean, s)`` is
    called after each row."""
    m = task.target_metric
    rows: dict[str, dict[str, Any]] = {}
    values: dict[str, FloatArray] = {}
    for name, spec in specs:
        t0 = time.perf_counter()
        r = rollout(task, spec, scenarios)
        s = summarize(r.metrics)
        exc = {e: float(np.mean(r.metrics[f"{e}_exceedance"])) for e in r.elements}
        values[name] = np.asarray(r.metrics[m], dtype=float)
        rows[name] = {"mean": s[m]["mean"], "ci": s[m]["ci"], "exceedance": exc,
                      "max_exceedance": max(exc.values()),
                      "within_rule": max(exc.values()) <= STROKE_EXCEEDANCE_LIMIT,
                      "per_episode": values[name].tolist(),
                      "eval_s": time.perf_counter() - t0}
        if progress is not None:
            progress(name, s[m]["mean"], rows[name]["eval_s"])
    return rows, values


def within_stroke_limits(metrics: Mapping[str, ArrayLike], elements: Sequence[str],
                         limit: float = STROKE_EXCEEDANCE_LIMIT) -> bool:
    """True when every damper's mean exceedance fraction is at most ``limit``."""
    return all(float(np.mean(metrics[f"{e}_exceedance"])) <= limit for e in elements)
