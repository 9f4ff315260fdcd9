"""Reproducible tuning of the classical controllers, per task, on validation roads.

Each controller family has a search space (:data:`SEARCH_SPACES`): per-damper
coefficients on geometric grids between the damper's c_min and c_max, switching
frequencies and blend factors on fixed grids, the LQR weights on log grids. The search is
a deterministic coordinate descent: starting from the defaults (or, for families with a
coarse joint start grid, :data:`_GRID_START`, from its best point), each parameter (each
damper's entry separately) is set in turn to the best value of its grid with the others
held, for ``passes`` passes, stopping early when a pass changes nothing.

Objective (lower is better): the paired mean of ``m_i / m_passive,i`` over the tuning
episodes, ``m`` the task's ``target_metric`` (driver a_wz for the seat, a_v otherwise)
and ``m_passive`` the nominal passive vehicle on the same episode; a candidate whose mean
exceedance fraction of any damper is above the tuning limit
(:data:`TUNING_EXCEEDANCE_LIMIT`, 0.4 % of the time: a margin below the benchmark's 0.5 %
rule, :data:`ride_env_agents.evaluation.STROKE_EXCEEDANCE_LIMIT`, so that a controller tuned to
the edge does not drop out of the rule on another road set) scores
``1 + ratio + excess/limit``, so any feasible candidate beats every infeasible one.
(Families tuned before the margin was introduced record ``exceedance_limit`` 0.005 in
``tuned.yaml``, or none.)

Episodes: :func:`ride_env.envs.validation_scenarios` (never the held-out benchmark
roads), by default 30 episodes of 20 s (every road × load × speed of the task once, as
long as the benchmark's episodes, so that the stroke rule is judged alike). The
result is written to ``configs/baselines/tuned.yaml`` by ``scripts/tune_baselines.py``
with the command, the episodes and the objective of every controller, and read back by
:func:`load_tuned` / :func:`controller_specs`.
"""

from __future__ import annotations

import dataclasses
import itertools
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ride_env.envs.core import RideBatch
from ride_env.envs.scenarios import validation_scenarios
from ride_env.envs.tasks import TASKS, RideTask, make_task
from ride_env_agents.classical import CONTROLLERS, ClassicalController, SkyhookSensor
from ride_env_agents.evaluation import (
    ControllerSpec,
    rollout,
)
from ride_env_agents.iso_lqr import AdaptiveISOLQR, ClippedISOLQR, PreviewISOLQR
from ride_env_agents.lqg import LQGISO, AdaptiveLQGISO, FleetLQGISO
from ride_env_agents.lqr import ClippedLQR
from ride_env_agents.receding import RecedingLQGISO

__all__ = ["FAMILIES", "FLEET_FAMILIES", "PREVIEW_FAMILIES", "SEARCH_SPACES", "SENSOR_FAMILIES",
           "TUNING_EXCEEDANCE_LIMIT",
           "Candidate", "controller_specs", "default_params", "default_tuned_path",
           "load_tuned", "make_spec", "physics_twin", "tune_controller", "tune_task"]

#: Controller families the benchmark evaluates, in table order.
FAMILIES = ("passive_best", "skyhook_on_off", "skyhook_continuous", "groundhook", "hybrid",
            "add", "mixed_sh_add", "clipped_lqr", "clipped_iso_lqr", "adaptive_iso_lqr",
            "preview_iso_lqr", "fleet_iso_lqr", "skyhook_sensor", "lqg_iso", "adaptive_lqg_iso",
            "fleet_lqg_iso", "receding_lqg_iso")
#: Families tuned on the training fleet (issue 21): the benchmark runs them only where a
#: task has a tuned entry (never with defaults tuned for nobody).
FLEET_FAMILIES = ("fleet_iso_lqr", "skyhook_sensor", "lqg_iso", "adaptive_lqg_iso",
                  "fleet_lqg_iso", "receding_lqg_iso")
#: Families that read the sensor observation (``full_state=False``): the benchmark's
#: sensors cells run them (issue 21).
SENSOR_FAMILIES = ("skyhook_sensor", "lqg_iso", "adaptive_lqg_iso", "fleet_lqg_iso",
                   "receding_lqg_iso")
#: Families that need the road preview sensor (only the preview tasks have them).
PREVIEW_FAMILIES = ("preview_iso_lqr",)

_CLASS = {**CONTROLLERS, "passive_best": CONTROLLERS["passive"], "clipped_lqr": ClippedLQR,
          "clipped_iso_lqr": ClippedISOLQR, "adaptive_iso_lqr": AdaptiveISOLQR,
          "preview_iso_lqr": PreviewISOLQR, "skyhook_sensor": SkyhookSensor, "lqg_iso": LQGISO,
          "adaptive_lqg_iso": AdaptiveLQGISO, "fleet_lqg_iso": FleetLQGISO,
          "fleet_iso_lqr": AdaptiveISOLQR, "receding_lqg_iso": RecedingLQGISO}

_FULL_STATE = {"passive_best": False}


def _c_grid(task: RideTask, j: int, n: int = 7) -> list[float]:
    d = task.dampers[j]
    return [float(v) for v in np.geomspace(d.c_min_N_s_per_m, d.c_max_N_s_per_m, n)]


def _q_grid(task: RideTask, j: int) -> list[float]:
    return [0.0, 0.01, 0.03, 0.05, 0.07, 0.1, 0.14, 0.2, 0.3, 0.5, 1.0]


#: The search space of the ISO LQRs (the adaptive one adds its gain).
_ISO_SPACE: dict[str, tuple[str, Any]] = {
    "rho": ("scalar", [float(v) for v in np.geomspace(1e-3, 1.0, 13)]),
    "q_stroke": ("per_damper", _q_grid),
    "w_x": ("scalar", [0.0, 0.5, 1.0, 2.0]),
    "road_pole_hz": ("scalar", [0.02, 0.1, 0.5])}

#: Per family: parameter name -> ("per_damper", grid function) or ("scalar", values).
SEARCH_SPACES: dict[str, dict[str, tuple[str, Any]]] = {
    "passive_best": {"c_N_s_per_m": ("per_damper", _c_grid)},
    "skyhook_on_off": {"c_off_N_s_per_m": ("per_damper", _c_grid)},
    "skyhook_continuous": {"c_sky_N_s_per_m": ("per_damper", _c_grid)},
    "groundhook": {"c_ground_N_s_per_m": ("per_damper", _c_grid)},
    "hybrid": {"alpha": ("scalar", [0.0, 0.25, 0.5, 0.75, 0.9, 1.0]),
               "c_h_N_s_per_m": ("per_damper", _c_grid)},
    "add": {"c_off_N_s_per_m": ("per_damper", _c_grid)},
    "mixed_sh_add": {"alpha_switch_rad_s": ("scalar", [float(v) for v in
                                                       2 * np.pi * np.geomspace(0.25, 16, 7)]),
                     "c_off_N_s_per_m": ("per_damper", _c_grid)},
    "clipped_lqr": {"rho": ("scalar", [float(v) for v in np.geomspace(1e-2, 1e2, 9)]),
                    "q_stroke": ("scalar", [0.0, 0.03, 0.1, 0.3, 1.0, 3.0]),
                    "w_x": ("scalar", [0.0, 0.5, 1.0, 2.0])},
    # finer grids: the best designs sit on the stroke rule's edge, where a coarse step
    # jumps from feasible to infeasible
    "clipped_iso_lqr": _ISO_SPACE,
    "preview_iso_lqr": _ISO_SPACE,
    "adaptive_iso_lqr": {**_ISO_SPACE,
                         "q_stroke_gain": ("scalar", [0.1, 0.2, 0.3, 0.5, 1.0])},
    "skyhook_sensor": {"alpha": ("scalar", [0.5, 0.75, 0.9, 1.0]),
                       "c_h_N_s_per_m": ("per_damper", _c_grid),
                       "integrator_hz": ("scalar", [0.1, 0.3, 1.0])},
    "lqg_iso": {**_ISO_SPACE, "model_noise_m_s": ("scalar", [1e-3, 3e-3, 1e-2])},
    "adaptive_lqg_iso": {**_ISO_SPACE, "model_noise_m_s": ("scalar", [1e-3, 3e-3, 1e-2]),
                         "q_stroke_gain": ("scalar", [0.1, 0.2, 0.3, 0.5, 1.0])},
    "fleet_lqg_iso": {**_ISO_SPACE, "model_noise_m_s": ("scalar", [1e-3, 3e-3, 1e-2]),
                      "q_stroke_gain": ("scalar", [0.1, 0.2, 0.3, 0.5, 1.0]),
                      "usage_gain": ("scalar", [5.0, 10.0, 20.0, 40.0])},
}
SEARCH_SPACES["fleet_iso_lqr"] = SEARCH_SPACES["adaptive_iso_lqr"]
SEARCH_SPACES["receding_lqg_iso"] = {**SEARCH_SPACES["fleet_lqg_iso"],
                                     "horizon_steps": ("scalar", [4, 6, 8, 10, 12])}

#: Starting points that differ from the grid's middle: family -> parameter -> value (a
#: per-damper value is repeated for every damper).
_ISO_START = {"rho": 0.01, "q_stroke": 0.1, "w_x": 1.0, "road_pole_hz": 0.1}
_START: dict[str, dict[str, float]] = {
    "clipped_iso_lqr": _ISO_START,
    "preview_iso_lqr": _ISO_START,
    "adaptive_iso_lqr": {**_ISO_START, "q_stroke": 0.05, "q_stroke_gain": 0.3},
    "skyhook_sensor": {"alpha": 1.0, "integrator_hz": 0.3},
    "lqg_iso": {**_ISO_START, "model_noise_m_s": 3e-3},
    "adaptive_lqg_iso": {**_ISO_START, "q_stroke": 0.05, "q_stroke_gain": 0.3,
                         "model_noise_m_s": 3e-3},
    "fleet_lqg_iso": {**_ISO_START, "q_stroke": 0.05, "q_stroke_gain": 0.3,
                      "model_noise_m_s": 3e-3, "usage_gain": 20.0},
}
_START["fleet_iso_lqr"] = _START["adaptive_iso_lqr"]
_START["receding_lqg_iso"] = {**_START["fleet_lqg_iso"], "horizon_steps": 8}

#: A coarse joint grid evaluated before the coordinate descent, whose best point is the
#: descent's start: family -> parameter -> values (per-damper values repeated for every
#: damper). Where the stroke rule cuts the space diagonally (a cheaper force needs a
#: larger stroke weight), one coordinate at a time cannot cross from one feasible design
#: to a better one.
_ISO_GRID = {"rho": [0.01, 0.03, 0.1, 0.3], "q_stroke": [0.03, 0.05, 0.1, 0.2]}
_GRID_START: dict[str, dict[str, list[float]]] = {
    "clipped_iso_lqr": _ISO_GRID,
    "preview_iso_lqr": _ISO_GRID,
    "adaptive_iso_lqr": {"rho": [0.01, 0.03, 0.1], "q_stroke": [0.02, 0.05, 0.1],
                         "q_stroke_gain": [0.2, 0.5]},
}

#: Tuning keeps this margin below the benchmark's stroke rule
#: (:data:`ride_env_agents.evaluation.STROKE_EXCEEDANCE_LIMIT`, 0.5 % of the time): a candidate is
#: feasible when every damper is beyond its usable stroke at most 0.4 % of the time on
#: the validation roads, so that the verdict does not flip on another road set.
TUNING_EXCEEDANCE_LIMIT = 0.004


def default_params(family: str, task: RideTask, core_c_passive: np.ndarray
                   ) -> dict[str, Any]:
    """The coordinate descent's starting parameters of a family (``core_c_passive``: the
    task's passive coefficients, for the constant damping)."""
    n = len(task.dampers)
    if family == "passive_best":
        return {"c_N_s_per_m": [float(v) for v in core_c_passive]}
    d: dict[str, Any] = {}
    start = _START.get(family, {})
    for name, (kind, grid) in SEARCH_SPACES[family].items():
        if name in start:
            d[name] = [start[name]] * n if kind == "per_damper" else start[name]
        elif name == "c_off_N_s_per_m":  # the on-off laws start from their textbook form
            d[name] = [float(task.dampers[j].c_min_N_s_per_m) for j in range(n)]
        elif kind == "per_damper":
            d[name] = [float(np.sqrt(task.dampers[j].c_min_N_s_per_m
                                     * task.dampers[j].c_max_N_s_per_m)) for j in range(n)]
        else:
            d[name] = grid[len(grid) // 2]
    return d


def make_spec(family: str, params: Mapping[str, Any] | None = None,
              label: str | None = None) -> ControllerSpec:
    """The :class:`ControllerSpec` of a family with parameters (defaults if None)."""
    if family not in _CLASS:
        raise ValueError(f"unknown controller family {family!r}; allowed: "
                         f"{', '.join(sorted(_CLASS))}")
    cls = _CLASS[family]
    p = dict(params or {})

    def build(core: RideBatch) -> ClassicalController:
        return cls(core, **p)

    full = _FULL_STATE.get(family, cls.needs_state)
    return ControllerSpec(label or family, build, full_state=full,
                          kind="passive" if family.startswith("passive") else "classical",
                          params=p, observation_version=getattr(cls, "observation_version", None))


@dataclasses.dataclass
class Candidate:
    """One evaluated parameter set."""

    params: dict[str, Any]
    score: float
    ratio: float
    exceedance: float


def _score(task: RideTask, spec: ControllerSpec, scenarios: Sequence[tuple[int, dict]],
           reference: np.ndarray, limit: float = TUNING_EXCEEDANCE_LIMIT) -> Candidate:
    r = rollout(task, spec, scenarios)
    ratio = float(np.mean(r.metrics[task.target_metric] / reference))
    exc = max(float(np.mean(r.metrics[f"{e}_exceedance"])) for e in r.elements)
    score = ratio
    if exc > limit:
        score = 1.0 + ratio + (exc - limit) / limit
    return Candidate(dict(spec.params), score, ratio, exc)


def tune_controller(task: RideTask, family: str, scenarios: Sequence[tuple[int, dict]],
                    reference: np.ndarray, *, passes: int = 2,
                    exceedance_limit: float = TUNING_EXCEEDANCE_LIMIT,
                    progress: Callable[[str], None] | None = None) -> dict[str, Any]:
    """Coordinate descent of one family (module docstring); returns the best parameters,
    their objective and every evaluated candidate."""
    if not 0.0 < exceedance_limit <= 1.0:
        raise ValueError(f"exceedance_limit must lie in (0, 1], got {exceedance_limit!r}")
    core_c = RideBatch(make_task(task, exact_road=False), 1).c_passive[0]
    params = default_params(family, task, core_c)
    cache: dict[str, Candidate] = {}

    def evaluate(p: dict[str, Any]) -> Candidate:
        key = repr(sorted(p.items()))
        if key not in cache:
            try:
                cache[key] = _score(task, make_spec(family, p), scenarios, reference,
                                    exceedance_limit)
            except ValueError as exc:  # e.g. an LQR design without a stabilising solution
                cache[key] = Candidate(dict(p), float("inf"), float("nan"), float("nan"))
                if progress:
                    progress(f"{family} {p}: {exc}")
            if progress:
                progress(f"{family}: {cache[key].score:.4f} {p}")
        return cache[key]

    best = evaluate(params)
    space = SEARCH_SPACES[family]
    grid = _GRID_START.get(family, {})
    if grid:
        n = len(task.dampers)
        names = list(grid)
        for combo in itertools.product(*(grid[k] for k in names)):
            p = dict(params)
            for k, v in zip(names, combo, strict=True):
                p[k] = [v] * n if space[k][0] == "per_damper" else v
            cand = evaluate(p)
            if cand.score < best.score - 1e-9:
                best = cand
    coords: list[tuple[str, int | None, list[Any]]] = []
    for name, (kind, grid) in space.items():
        if kind == "per_damper":
            coords += [(name, j, grid(task, j)) for j in range(len(task.dampers))]
        else:
            coords.append((name, None, list(grid)))
    for _ in range(passes if coords else 0):
        changed = False
        for name, j, values in coords:
            for v in values:
                p = {k: (list(val) if isinstance(val, list) else val)
                     for k, val in best.params.items()}
                if j is None:
                    p[name] = v
                else:
                    p[name][j] = v
                cand = evaluate(p)
                if cand.score < best.score - 1e-9:
                    best, changed = cand, True
        if not changed:
            break
    return {"params": best.params, "objective": best.score, "ratio_to_passive": best.ratio,
            "exceedance": best.exceedance, "exceedance_limit": exceedance_limit,
            "evaluations": len(cache)}


def tune_task(task: RideTask | str, families: Sequence[str] = FAMILIES, *,
              n_episodes: int = 30, episode_s: float = 20.0, passes: int = 2,
              exceedance_limit: float = TUNING_EXCEEDANCE_LIMIT,
              progress: Callable[[str], None] | None = None) -> dict[str, Any]:
    """Tune every family for a task on validation episodes; returns a YAML-ready dict."""
    task = make_task(task) if isinstance(task, str) else task
    bad = [f for f in families if f not in SEARCH_SPACES]
    if bad:
        raise ValueError(f"unknown controller family {bad[0]!r}; allowed: "
                         f"{', '.join(FAMILIES)}")
    if not task.preview_s:  # the preview laws need the preview sensor
        families = [f for f in families if f not in PREVIEW_FAMILIES]
    t = make_task(task, episode_s=episode_s)
    scen = validation_scenarios(n_episodes, t)
    ref = rollout(t, make_spec("passive"), scen).metrics[t.target_metric]
    out: dict[str, Any] = {"target_metric": t.target_metric, "episodes": n_episodes,
                           "episode_s": episode_s, "seeds": [s for s, _ in scen],
                           "passive_target_mean": float(np.mean(ref)), "controllers": {}}
    for fam in families:
        out["controllers"][fam] = tune_controller(t, fam, scen, ref, passes=passes,
                                                  exceedance_limit=exceedance_limit,
                                                  progress=progress)
    return out


def default_tuned_path() -> Path:
    """``configs/baselines/tuned.yaml`` of the repository (or of the installed wheel)."""
    from ride_env.config import config_dir

    return Path(config_dir()) / "baselines" / "tuned.yaml"


def load_tuned(path: str | Path | None = None) -> dict[str, Any]:
    """The tuned parameters, ``{task: {"controllers": {family: {"params": ...}}}}``;
    an empty dict when the file does not exist."""
    import yaml

    p = Path(path) if path is not None else default_tuned_path()
    if not p.exists():
        if path is not None:
            raise ValueError(f"tuned-parameter file {str(p)!r} does not exist")
        return {}
    data = yaml.safe_load(p.read_text()) or {}
    tasks = data.get("tasks", {})
    bad = [k for k in tasks if k not in TASKS]
    if bad:
        raise ValueError(f"{p}: tasks.{bad[0]} is not a task; allowed: {', '.join(TASKS)}")
    return tasks


def physics_twin(task: str) -> str:
    """The task with the same vehicle, dampers and episodes but no preview sensor (a
    preview task's classical laws without preview are tuned there); the task itself
    otherwise."""
    t = TASKS.get(task)
    if t is None or not t.preview_s:
        return task
    for name, other in TASKS.items():
        if other.preview_s:
            continue
        same = dataclasses.replace(t, name=name, preview_s=0.0,
                                   observation_version=other.observation_version,
                                   preview_step_s=other.preview_step_s,
                                   preview_noise_m=other.preview_noise_m)
        if same == other:
            return name
    return task


def controller_specs(task: str, tuned: Mapping[str, Any] | None = None,
                     families: Sequence[str] = FAMILIES) -> list[ControllerSpec]:
    """Passive (nominal) plus every family with its tuned parameters (defaults when the
    task was not tuned), in table order. A preview task takes the parameters of its
    :func:`physics_twin` for the families it was not tuned for itself. The families tuned
    on the training fleet (:data:`FLEET_FAMILIES`) are left out of a task without their
    tuned entry: their defaults were tuned for no vehicle (the sensor laws ran 45 % worse
    than passive on CabDampers with them)."""
    tuned = load_tuned() if tuned is None else tuned
    entry = dict(tuned.get(physics_twin(task), {}).get("controllers", {}))
    entry.update(tuned.get(task, {}).get("controllers", {}))
    specs = [make_spec("passive", label="passive")]
    has_preview = task in TASKS and TASKS[task].preview_s > 0
    for fam in families:
        params = entry.get(fam, {}).get("params")
        if fam == "passive_best" and params is None:
            continue  # without tuning there is no "best" constant damping
        if fam in PREVIEW_FAMILIES and not has_preview:
            continue  # these read a preview sensor the task does not have
        if fam in FLEET_FAMILIES and params is None:
            continue  # never run with defaults tuned for no vehicle
        specs.append(make_spec(fam, params))
    return specs
