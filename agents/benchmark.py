"""The passive-versus-semi-active benchmark: every controller of every task on the
held-out roads, with confidence intervals, a table, ``benchmark.md``, ``benchmark.json``
and plots.

Per task (:func:`run_task`):

* controllers: the nominal passive vehicle, the best constant damping (tuned), every
  tuned classical controller (:func:`ride_env_agents.tuning.controller_specs`), the shipped learned
  policy of the task (:mod:`ride_env_agents.policies`) and, for tasks whose vehicle is not the
  thesis's nominal one, the **thesis nominal passive vehicle** (the SeatDamper vehicle,
  passive) on the same roads, as a reference row;
* episodes: :func:`ride_env.envs.evaluation_scenarios` (seeds from ``EVAL_SEED_BASE``,
  every road × load × speed once for 30 episodes), never used in training or tuning;
* metrics: :mod:`ride_env_agents.evaluation` (per episode, then mean ± 95 % t interval), and paired
  changes of the task's target metric versus passive and versus the best classical
  controller (the lowest target mean among the tuned classical controllers and the best
  constant damping that stay within the stroke limits);
* recordings: the driver's vertical and longitudinal accelerations (one-third-octave band
  RMS from Welch PSDs averaged over the episodes, plotted against the ISO 2631 (1974)
  reduced-comfort boundaries) and a bump crossing (time traces);
* the **clairvoyant ceiling** (:mod:`ride_env_agents.oracle`, kind ``oracle``): damper commands
  optimised per held-out episode with the whole road known, replayed in the simulator. It
  is a reference, not a controller (nothing is tuned on it); it is read from the cache in
  the repository (``scripts/compute_oracle.py``) and shown only when that cache holds
  exactly these episodes. Every row reports the **share of the headroom** it captures,
  (passive − x)/(passive − oracle) of the target metric's means, and its **normalised
  score** (:func:`ride_env_agents.evaluation.normalised_score`: 0 = passive, 100 = the
  oracle, per episode, with the episodes' mean and interval; row ``score``), beside the
  physical metric, never instead of it. Cells without a ceiling (the fleet's) have none.

**Cells** (issue 21): the benchmark runs in one cell of information × vehicles
(:func:`ride_env_agents.evaluation.cell_task`): ``information`` ``full_state`` (clean
observations, every controller) or ``sensors`` (the truck's sensors with the documented
noise; a controller that reads the full state is left out with a note, never run on
it), ``vehicles`` ``nominal`` (the task's vehicle) or ``fleet`` (the held-out fleet of
:mod:`ride_env.fleet`, episode i on vehicle i mod n, every controller designed on the
nominal vehicle; the passive row is each vehicle with its own passive dampers, paired by
episode; the thesis-nominal reference row is left out). The default cell, full state ×
nominal, is the benchmark as it always was. :func:`benchmark_cells` runs several cells and
reports per controller the **cost of information** (its paired change from the
full-state cell to the sensors cell on the same vehicles and roads, per family,
:attr:`~ride_env_agents.evaluation.ControllerSpec.family`) and the **cost of model
error** (its change versus passive on the fleet minus that on the nominal vehicle, in
points of the target metric).

**RL leaderboard rows** (issue 23, kind ``rl``; ``ride-env benchmark --rl-runs DIR``,
:func:`rl_runs`): ``DIR`` is a leaderboard's output folder
(:mod:`ride_env_agents.train.leaderboard`, ``scripts/rl_leaderboard.py``), whose row
folders ``<task>_<observation>_<algo>_seed<k>`` are ``ride-env train`` runs. Every finished
row (its ``meta.json`` written) is checked in full like ``--policies`` (the pickle-free
files of its kept policy, the best validation model; nothing unpickled) before the
benchmark starts; unfinished rows are left out with a warning. Per task, observation and
algorithm one row of kind ``rl``: each seed's policy is rolled out on the same held-out
episodes (cached like any row), and the row's per-episode metrics are the **mean over the
seeds** of each episode's metrics, so its interval and its paired changes are those of the
algorithm's seed-averaged controller. It records ``algo``, ``observation``, ``seeds``,
``uses_oracle`` (false: a leaderboard row learns from the reward alone, its training
config has ``residual: null`` and no oracle data) and ``per_seed`` (each seed's target
mean, largest exceedance, within the stroke rule or not, changes versus passive and the
best classical row, score) with ``seed_spread`` (mean, std, min, max over the seeds of
those). A ``sensors`` row reads the sensors (it also runs in the full-state cell, on clean
sensors, like every controller that does not read the full state); a ``full_state`` row
is left out of the sensors cells with a note. The rows take no part in the learned
verdict (the shipped policies') or the best classical row.

Rollouts are cached in ``<out>/cache`` (one JSON per task, controller and settings; written
atomically), so an interrupted benchmark resumes where it stopped; ``fresh=True`` ignores
the cache.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import json
import os
import re
import time
import warnings
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ride_env import iso2631
from ride_env._io import (
    atomic_write_json,
    atomic_write_text,
    one_line,
    safe_filename,
    to_jsonable,
)
from ride_env.envs.scenarios import EVAL_SEED_BASE
from ride_env.envs.tasks import BENCHMARK_VEHICLE, TASKS, RideTask, make_task
from ride_env.metrics import EXCEEDANCE, ISO_METRICS, STROKE_PEAK_RATIO, VDV_Z, metric
from ride_env.road import bump
from ride_env_agents.evaluation import (
    INFORMATION,
    STROKE_EXCEEDANCE_LIMIT,
    VEHICLES,
    ControllerSpec,
    cell_scenarios,
    cell_task,
    normalised_score,
    paired_change,
    rollout,
    summarize,
    vehicle_passive_spec,
    within_stroke_limits,
)
from ride_env_agents.policies import (
    IMITATION_LABEL,
    SENSOR_LABEL,
    PolicyFiles,
    imitation_policies,
    policy_spec,
    sensor_policies,
    shipped_policies,
)
from ride_env_agents.tuning import controller_specs, load_tuned, make_spec

__all__ = ["BUMP", "TABLE_METRICS", "benchmark", "benchmark_cells", "cell_specs",
           "cells_report", "markdown_report", "rl_runs", "run_task", "student_specs"]

#: The bump of the time traces: 1 s after the episode start at 20 m/s, 1 m long, 30 mm.
BUMP = {"delay_s": 1.0, "speed_m_s": 20.0, "length_m": 1.0, "height_m": 0.03,
        "duration_s": 4.0}

_TABLE = (*ISO_METRICS, VDV_Z, STROKE_PEAK_RATIO, EXCEEDANCE)
#: Columns of the table (besides the target metric and the changes): metric keys of
#: :mod:`ride_env.metrics`.
TABLE_METRICS: tuple[str, ...] = tuple(m.key for m in _TABLE)
#: Their column heads.
_HEADS = (*(m.short for m in ISO_METRICS), f"{VDV_Z.short} ({VDV_Z.unit})",
          STROKE_PEAK_RATIO.short, f"{EXCEEDANCE.short} (%)")

_RECORD = ("driver_vertical_acc", "driver_longitudinal_acc")
#: Rollout-cache format; bumped when a controller's behaviour changes under the same family
#: and parameters (2: the clipped LQR condensed on the rigid joints, issue 21).
_CACHE_VERSION = 2


def _band_spectra(rec: Mapping[str, np.ndarray], fs_hz: float) -> dict[str, Any]:
    """One-third-octave band RMS (m/s², unweighted) of the mean Welch PSD over episodes."""
    from scipy import signal

    fc, _, _ = iso2631.third_octave_bands(0.5, 31.5, "exact")
    out: dict[str, Any] = {"fc_hz": fc.tolist()}
    for name in _RECORD:
        x = rec[name]
        nper = min(4096, x.shape[1])
        f, p = signal.welch(x, fs=fs_hz, nperseg=nper, axis=-1)
        band = iso2631.band_rms_exact(f, p.mean(axis=0), fc, edges="exact")
        out[name] = band.tolist()
    return out


def _bump_trace(task: RideTask, spec: ControllerSpec) -> dict[str, Any]:
    b = BUMP
    ev = bump(b["delay_s"] * b["speed_m_s"], b["length_m"], b["height_m"])
    t = make_task(task, events=(ev,), roads=("smooth_highway",), episode_s=b["duration_s"])
    vehicle = make_task(spec.vehicle_task) if spec.vehicle_task else t
    elements = [d.element for d in vehicle.dampers]
    rec = (*_RECORD, f"{elements[0]}_stroke")
    scen = [(EVAL_SEED_BASE, {"road": "smooth_highway", "trailer_load": "loaded",
                              "speed_m_s": b["speed_m_s"]})]
    r = rollout(t, spec, scen, record=rec)
    step = 5  # 200 Hz is plenty for a plot
    return {"time_s": (np.arange(r.recordings[rec[0]].shape[1]) * r.dt_s)[::step].tolist(),
            **{k: r.recordings[k][0, ::step].tolist() for k in rec},
            "stroke_element": elements[0]}


def _spec_key(task: RideTask, spec: ControllerSpec, episodes: int) -> str:
    extra = ""
    path = spec.params.get("path") if spec.kind in ("learned", "rl") else None
    if path:  # a retrained or re-normalised policy must not hit an old rollout
        h = hashlib.sha256()
        from ride_env_agents.policies import POLICY_FILES

        for name in POLICY_FILES:
            h.update((Path(path) / name).read_bytes())
        extra = h.hexdigest()[:16]
    if spec.kind == "oracle" and spec.params.get("cache"):  # recomputed commands: a new key
        extra = hashlib.sha256(Path(spec.params["cache"]).read_bytes()).hexdigest()[:16]
    blob = json.dumps([_CACHE_VERSION, task.name, repr(task), spec.label, spec.kind,
                       to_jsonable(dict(spec.params)), spec.vehicle_task, spec.full_state,
                       episodes, BUMP, extra]
                      + ([spec.observation_version] if spec.observation_version else []),
                      sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:20]


def _evaluate(task: RideTask, spec: ControllerSpec, scen: list, cache: Path | None,
              fresh: bool) -> dict[str, Any]:
    key = _spec_key(task, spec, len(scen))
    path = cache / f"{safe_filename(task.name)}_{key}.json" if cache else None
    if path is not None and path.exists() and not fresh:
        try:
            cached = json.loads(path.read_text())
            if not (isinstance(cached, dict) and cached.get("label") == spec.label
                    and isinstance(cached.get("per_episode"), dict)):
                raise ValueError("not a rollout of this controller")
            return cached
        except (ValueError, OSError) as exc:  # a damaged file: say so, recompute it
            warnings.warn(f"benchmark cache {path} is unreadable ({exc}); recomputing it",
                          stacklevel=2)
    t0 = time.perf_counter()
    r = rollout(task, spec, scen, record=_RECORD)
    res = {"label": spec.label, "kind": spec.kind, "params": to_jsonable(dict(spec.params)),
           "family": spec.family or spec.label,
           "vehicle_task": spec.vehicle_task, "full_state": spec.full_state,
           "observation_version": spec.observation_version,
           "per_episode": {k: v.tolist() for k, v in r.metrics.items()},
           "spectra": _band_spectra(r.recordings, 1.0 / r.dt_s),
           # the oracle's commands exist for the held-out episodes only, not for the bump
           "bump": None if spec.kind == "oracle" else _bump_trace(task, spec),
           "elements": list(r.elements), "wall_clock_s": time.perf_counter() - t0}
    if path is not None:
        atomic_write_json(path, res)
    return res


def _score(score: Mapping[str, Any] | None) -> str:
    """The normalised score's table cell: the episodes' mean ± its interval (points)."""
    return "–" if score is None else f"{score['mean']:.0f} ± {score['ci']:.0f}"


def _oracle_mismatch(spec: ControllerSpec, row: Mapping[str, Any], target: str) -> str | None:
    """Why a cache hit of the oracle is not trusted (its replay differs from the metrics
    stored with it: :func:`ride_env_agents.oracle.verify_replay`), or None."""
    from ride_env_agents.oracle import verify_replay

    return verify_replay(spec.params["cache"], row["per_episode"][target])


#: modules of the ``train`` extra that learned policies need
_TRAIN_EXTRA = ("torch", "stable_baselines3", "safetensors")


def _specs(task: str, tuned: Mapping[str, Any], policies: Mapping[str, Path],
           imitation: Mapping[str, Path] | None = None) -> list[ControllerSpec]:
    specs = controller_specs(task, tuned)
    learned = []
    if task in policies:
        learned.append((policies[task], None))
    if imitation and task in imitation:
        learned.append((imitation[task], IMITATION_LABEL))
    for path, label in learned:
        try:
            specs.append(policy_spec(path, label=label))
        except ModuleNotFoundError as exc:  # without the train extra: classical rows only
            if exc.name not in _TRAIN_EXTRA:
                raise
            warnings.warn(f"{task}: the learned policy {path} needs the 'train' extra "
                          f"({exc.name} is not installed: pip install 'ride_env[train]'); "
                          "its row is left out", stacklevel=2)
    if TASKS[task].overrides or TASKS[task].config != BENCHMARK_VEHICLE:
        specs.append(ControllerSpec("thesis nominal passive", make_spec("passive").build,
                                    full_state=False, kind="reference",
                                    vehicle_task="SeatDamper"))
    return specs


#: A leaderboard row's folder name (:attr:`ride_env_agents.train.leaderboard.Row.name`).
_RL_ROW = re.compile(r"^(?P<task>[A-Za-z0-9]+)_(?P<observation>full_state|sensors)_"
                     r"(?P<algo>[a-z0-9_]+)_seed(?P<seed>[0-9]+)$")


def rl_runs(root: str | Path, tasks: Sequence[str] | None = None, option: str = "--rl-runs"
            ) -> dict[str, list[dict[str, Any]]]:
    """The finished rows of a leaderboard output folder, grouped for the benchmark's rows of
    kind ``rl`` (module docstring): task -> ``[{observation, algo, seeds, paths}]``, every
    row's policy checked in full first (:class:`~ride_env_agents.policies.PolicyFiles` and
    its network built; a foreign folder is untrusted and nothing in it is unpickled).

    Raises:
        ValueError: one line naming ``option`` and the row folder: not a directory, no
            finished row of ``tasks``, a row whose policy files are missing or malformed,
            or whose ``policy.json`` disagrees with its name (algorithm, observation).
    """
    root = Path(root)
    if not root.is_dir():
        raise ValueError(f"{option} {str(root)!r} is not a directory")
    wanted = list(TASKS) if tasks is None else list(tasks)
    groups: dict[tuple[str, str, str], list[tuple[int, Path]]] = {}
    for d in sorted(root.iterdir()):
        m = _RL_ROW.match(d.name)
        if not (d.is_dir() and m and m["task"] in wanted):
            continue
        if not (d / "meta.json").is_file():
            warnings.warn(f"{option}: row {d.name} is not finished (no meta.json); left out",
                          stacklevel=2)
            continue
        try:
            files = PolicyFiles(d)
            _ = files.model
            full = bool(files.env_kwargs.get("full_state", False))
            if files.algo != m["algo"] or full != (m["observation"] == "full_state"):
                raise ValueError(f"its policy.json says algo {files.algo!r}, full_state {full}, "
                                 "which its name does not")
        except (ValueError, TypeError, KeyError, OSError) as e:
            raise ValueError(f"{option} {str(root)!r}: the row {d.name} is refused: "
                             f"{one_line(e, 400)}") from None
        groups.setdefault((m["task"], m["observation"], m["algo"]), []).append(
            (int(m["seed"]), d))
    if not groups:
        raise ValueError(f"{option} {str(root)!r} holds no finished leaderboard row "
                         f"(<task>_<observation>_<algo>_seed<k>/ with meta.json) of "
                         f"{', '.join(wanted)}")
    out: dict[str, list[dict[str, Any]]] = {}
    for (task, obs, algo), members in groups.items():
        members.sort()
        out.setdefault(task, []).append({"observation": obs, "algo": algo,
                                         "seeds": [k for k, _ in members],
                                         "paths": [str(d) for _, d in members]})
    return out


def _rl_label(group: Mapping[str, Any]) -> str:
    return f"rl {group['algo']} ({group['observation'].replace('_', ' ')})"


def _rl_seed_spec(group: Mapping[str, Any], seed: int, path: str) -> ControllerSpec:
    spec = policy_spec(path, label=f"{_rl_label(group)} seed {seed}")
    return dataclasses.replace(spec, kind="rl", family=_rl_label(group),
                               params={**spec.params, "seed": seed,
                                       "observation": group["observation"]})


def _rl_row(group: Mapping[str, Any], per: Sequence[Mapping[str, Any]],
            seeds: Sequence[int]) -> dict[str, Any]:
    """One ``rl`` row from its seeds' rollouts (the same episodes): per-episode metrics
    and spectra averaged over the seeds, the bump trace of the first seed."""
    first = per[0]
    pe = {k: np.mean([r["per_episode"][k] for r in per], axis=0).tolist()
          for k in first["per_episode"]}
    spectra = {"fc_hz": first["spectra"]["fc_hz"],
               **{n: np.mean([r["spectra"][n] for r in per], axis=0).tolist()
                  for n in _RECORD}}
    return {"label": _rl_label(group), "kind": "rl", "algo": group["algo"],
            "observation": group["observation"], "seeds": list(seeds), "uses_oracle": False,
            "params": {"algo": group["algo"], "observation": group["observation"],
                       "seeds": list(seeds), "paths": [r["params"]["path"] for r in per]},
            "family": _rl_label(group), "vehicle_task": None,
            "full_state": first["full_state"],
            "observation_version": first["observation_version"], "per_episode": pe,
            "spectra": spectra, "bump": first["bump"], "elements": first["elements"],
            "wall_clock_s": float(sum(r["wall_clock_s"] for r in per)),
            "per_seed": [{"seed": k, "path": r["params"]["path"],
                          "per_episode": r["per_episode"]} for k, r in zip(seeds, per,
                                                                         strict=True)]}


def _seed_stats(values: Sequence[float]) -> dict[str, Any]:
    x = np.asarray(values, dtype=float)
    return {"mean": float(x.mean()), "std": float(x.std(ddof=1)) if x.size > 1 else None,
            "min": float(x.min()), "max": float(x.max()), "n": int(x.size)}


def _finish_rl_row(row: dict[str, Any], target: str, passive: Mapping[str, Any],
                   best: Mapping[str, Any] | None, oracle: Mapping[str, Any] | None) -> None:
    """Each seed's own numbers (``per_seed``, its per-episode metrics dropped) and their
    spread over the seeds (``seed_spread``)."""
    for ps in row["per_seed"]:
        pe = {k: np.asarray(v) for k, v in ps.pop("per_episode").items()}
        v = pe[target]
        ps["target"] = float(v.mean())
        ps["exceedance"] = float(max(np.mean(pe[f"{e}_exceedance"]) for e in row["elements"]))
        ps["within_stroke_limits"] = within_stroke_limits(pe, row["elements"])
        ps["vs_passive"] = paired_change(v, passive["per_episode"][target])["mean"]
        ps["vs_best_classical"] = (paired_change(v, best["per_episode"][target])["mean"]
                                   if best else None)
        sc = (normalised_score(v, passive["per_episode"][target], oracle["per_episode"][target])
              if oracle is not None else None)
        ps["score"] = sc["mean"] if sc else None
    row["seed_spread"] = {k: _seed_stats([ps[k] for ps in row["per_seed"]])
                          for k in ("target", "exceedance", "vs_passive", "vs_best_classical",
                                    "score")
                          if all(ps[k] is not None for ps in row["per_seed"])}


def student_specs(task: str, information: str,
                  students: Mapping[str, Path] | None = None) -> list[ControllerSpec]:
    """The sensor student of ``task`` (``students``, default the shipped
    ``agents/policies/sensors``) as a row of a ``sensors`` cell; none in a full-state cell
    (it was trained under the datasheet noise: the full-state cells keep the full-state
    clones)."""
    students = sensor_policies() if students is None else students
    if information != "sensors" or task not in students:
        return []
    return [policy_spec(students[task], label=SENSOR_LABEL)]


def cell_specs(specs: Sequence[ControllerSpec], information: str = "full_state",
               vehicles: str = "nominal") -> tuple[list[ControllerSpec], list[str]]:
    """The specs of one cell and the notes on those left out: on sensors, every spec that
    reads the full state is left out (never run on it); on the fleet, the passive row is
    each vehicle's own passive dampers and reference rows on another vehicle are left
    out."""
    if information not in INFORMATION or vehicles not in VEHICLES:
        raise ValueError(f"cell ({information!r}, {vehicles!r}) is not allowed; information: "
                         f"{', '.join(INFORMATION)}; vehicles: {', '.join(VEHICLES)}")
    out, notes = [], []
    for spec in specs:
        if information == "sensors" and spec.full_state:
            notes.append(f"{spec.label}: left out (it reads the full model state, which the "
                         "sensors cell does not give)")
            continue
        if vehicles == "fleet" and spec.vehicle_task is not None:
            notes.append(f"{spec.label}: left out (a reference on another vehicle)")
            continue
        if vehicles == "fleet" and spec.kind == "passive" and spec.label == "passive":
            spec = vehicle_passive_spec(spec.label)
        out.append(spec)
    return out, notes


def run_task(task_name: str, *, episodes: int = 30, tuned: Mapping[str, Any] | None = None,
             policies: Mapping[str, Path] | None = None, cache: Path | None = None,
             fresh: bool = False, task_changes: Mapping[str, Any] | None = None,
             held_out_set: int = 1, oracle_dir: str | Path | None = None,
             imitation: Mapping[str, Path] | None = None,
             progress: Callable[[str], None] | None = None,
             information: str = "full_state", vehicles: str = "nominal",
             extra_specs: Sequence[ControllerSpec] = (),
             sensor_students: Mapping[str, Path] | None = None,
             rl: Mapping[str, Sequence[Mapping[str, Any]]] | None = None) -> dict[str, Any]:
    """Evaluate every controller of one task in one cell (module docstring); a JSON-ready
    dict.

    ``policies`` (default: the shipped ``agents/policies``) and ``imitation`` (default:
    ``agents/policies_imitation``) map tasks to policy directories. The verdict is about the
    imitation policy where there is one (it was chosen over the PPO residual on the
    validation roads), else the PPO policy. ``extra_specs``: further controllers (after
    the task's own; e.g. new families under test). ``sensor_students`` (default: the
    shipped ``agents/policies/sensors``) run in the sensors cells only (they were trained
    under the datasheet noise); there the verdict is about them (every full-state policy
    is left out). ``rl``: the groups of :func:`rl_runs` (task -> groups), one row of kind
    ``rl`` each (module docstring).
    """
    task = cell_task(make_task(task_name, **dict(task_changes or {})), information, vehicles)
    tuned = load_tuned() if tuned is None else tuned
    policies = shipped_policies() if policies is None else policies
    imitation = imitation_policies() if imitation is None else imitation
    scen = cell_scenarios(episodes, task, held_out_set=held_out_set)
    rows: list[dict[str, Any]] = []
    student = student_specs(task_name, information, sensor_students)
    specs, notes = cell_specs([*_specs(task_name, tuned, policies, imitation), *student,
                               *extra_specs], information, vehicles)
    from ride_env_agents.oracle import oracle_spec

    oracle = oracle_spec(task, scen, oracle_dir)
    if oracle is not None:
        specs.append(oracle)
    target = task.target_metric
    for spec in specs:
        if progress:
            progress(f"{task_name}: {spec.label}")
        row = _evaluate(task, spec, scen, cache, fresh)
        if spec.kind == "oracle" and (why := _oracle_mismatch(spec, row, target)):
            warnings.warn(f"{task_name}: the clairvoyant ceiling's cache is left out: {why}",
                          stacklevel=2)
            continue
        rows.append(row)
    rl_rows = []
    for group in (rl or {}).get(task_name, ()):
        seed_specs = [_rl_seed_spec(group, k, p) for k, p in zip(group["seeds"], group["paths"],
                                                                 strict=True)]
        kept, _ = cell_specs(seed_specs, information, vehicles)
        if not kept:
            notes.append(f"{_rl_label(group)}: left out (it reads the full model state, "
                         "which the sensors cell does not give)")
            continue
        if progress:
            progress(f"{task_name}: {_rl_label(group)}")
        per = [_evaluate(task, spec, scen, cache, fresh) for spec in kept]
        rl_rows.append(_rl_row(group, per, [spec.params["seed"] for spec in kept]))
    at = next((i for i, r in enumerate(rows) if r["kind"] == "oracle"), len(rows))
    rows[at:at] = rl_rows
    elements = [d.element for d in task.dampers]
    for row in rows:
        pe = {k: np.asarray(v) for k, v in row["per_episode"].items()}
        row["summary"] = summarize(pe)
        els = row["elements"]
        row["within_stroke_limits"] = within_stroke_limits(pe, els)
        row["power_W"] = float(sum(np.mean(pe[f"{e}_power_W"]) for e in els))
    passive = next(r for r in rows if r["label"] == "passive")
    candidates = [r for r in rows if r["kind"] in ("classical", "passive")
                  and r["label"] != "passive" and r["within_stroke_limits"]]
    best = min(candidates, key=lambda r: r["summary"][target]["mean"]) if candidates else None
    for row in rows:
        v = np.asarray(row["per_episode"][target])
        row["vs_passive"] = paired_change(v, passive["per_episode"][target])
        row["vs_best_classical"] = (paired_change(v, best["per_episode"][target])
                                    if best else None)
    reference = next((r for r in rows if r["kind"] == "reference"), None)
    best_passive = next((r for r in rows if r["label"] == "passive_best"), None)
    for row in rows:
        v = np.asarray(row["per_episode"][target])
        row["vs_reference"] = (paired_change(v, reference["per_episode"][target])
                               if reference else None)
        row["vs_best_passive"] = (paired_change(v, best_passive["per_episode"][target])
                                  if best_passive else None)
    oracle_row = next((r for r in rows if r["kind"] == "oracle"), None)
    for row in rl_rows:
        _finish_rl_row(row, target, passive, best, oracle_row)
    p_mean = passive["summary"][target]["mean"]
    for row in rows:
        row["headroom_share"] = None
        row["score"] = None
        if oracle_row is not None and row["vehicle_task"] is None:
            gap = p_mean - oracle_row["summary"][target]["mean"]
            row["headroom_share"] = ((p_mean - row["summary"][target]["mean"]) / gap
                                     if gap > 0 else None)
            row["score"] = normalised_score(row["per_episode"][target],
                                            passive["per_episode"][target],
                                            oracle_row["per_episode"][target])
    learned = next((r for r in rows if r["label"] in (IMITATION_LABEL, SENSOR_LABEL)),
                   next((r for r in rows if r["kind"] == "learned"), None))
    verdict = None
    if learned is not None and best is not None:
        ch = learned["vs_best_classical"]
        verdict = {"learned_beats_best_classical": bool(ch["mean"] + ch["ci"] < 0.0
                                                         and learned["within_stroke_limits"]),
                   "change": ch, "best_classical": best["label"]}
    classical = _classical_verdict(rows, best, target)
    return {"task": task_name, "target_metric": target, "elements": elements,
            "information": information, "vehicles": vehicles, "notes": notes,
            "fleet": task.vehicles if isinstance(task.vehicles, str) else None,
            "classical_verdict": classical,
            "episodes": episodes, "held_out_set": held_out_set, "seeds": [s for s, _ in scen],
            "scenarios": [o for _, o in scen], "rows": rows,
            "best_classical": best["label"] if best else None, "verdict": verdict,
            "oracle": oracle_row["label"] if oracle_row else None,
            "stroke_exceedance_limit": STROKE_EXCEEDANCE_LIMIT}


def _classical_verdict(rows: Sequence[Mapping[str, Any]], best: Mapping[str, Any] | None,
                       target: str) -> dict[str, Any]:
    """The cell's verdict on the classical rows: the best one (within the stroke rule),
    its change versus passive, and which controlled rows fail to beat the best constant
    damping (paired 95 % interval below zero) or break the stroke rule."""
    const = next((r for r in rows if r["label"] == "passive_best"), None)
    controlled = [r for r in rows if r["kind"] in ("classical", "learned")]
    not_better = []
    if const is not None:
        for r in controlled:
            ch = paired_change(r["per_episode"][target], const["per_episode"][target])
            if not ch["mean"] + ch["ci"] < 0.0:
                not_better.append(r["label"])
    return {"best_classical": best["label"] if best else None,
            "best_vs_passive": best["vs_passive"] if best else None,
            "not_better_than_constant_damping": not_better,
            "beyond_stroke_rule": [r["label"] for r in controlled
                                   if not r["within_stroke_limits"]]}


def _fmt(s: Mapping[str, float], scale: float = 1.0, digits: int = 3) -> str:
    return f"{s['mean'] * scale:.{digits}f} ± {s['ci'] * scale:.{digits}f}"


def _pct(ch: Mapping[str, float] | None) -> str:
    if ch is None:
        return "–"
    return f"{100 * ch['mean']:+.1f} ± {100 * ch['ci']:.1f} %"


def markdown_report(results: Sequence[Mapping[str, Any]], meta: Mapping[str, Any]) -> str:
    """``benchmark.md``: one table per task and the verdicts."""
    lines = ["# Benchmark: passive versus semi-active damping", "",
             "Rows: the nominal passive vehicle of the task, the best constant damping "
             "(passive_best), the tuned classical controllers, the shipped learned policies "
             "(the PPO residual of `agents/policies` and, where there is one, the policy "
             "cloned from the oracle on training roads, `agents/policies_imitation`; the "
             "verdict is about the latter), the clairvoyant ceiling (oracle: commands "
             "optimised per episode with the whole road known; a reference, not a "
             "controller) and, for tasks on another vehicle, "
             "the thesis's nominal passive vehicle on the same roads (its power column is its "
             "seat damper's). 'Headroom': the share of the passive-to-oracle gap of the "
             "target metric a row closes.", "",
             f"Command: `{meta['command']}`; {meta['episodes']} held-out episodes per task "
             f"(held-out set {meta.get('held_out_set', 1)}, seeds "
             f"{results[0]['seeds'][0] if results else EVAL_SEED_BASE}…, every road × load × "
             "speed), 95 % Student-t intervals; "
             "changes are paired by episode. 'Within limits': every damper beyond its usable "
             f"stroke in at most {100 * STROKE_EXCEEDANCE_LIMIT:.1f} % of the samples.", ""]
    for res in results:
        tgt = res["target_metric"]
        lab = metric(tgt).label
        lines += [f"## {res['task']} (target: {lab})", ""]
        cell = (res.get("information", "full_state"), res.get("vehicles", "nominal"))
        if cell != ("full_state", "nominal"):
            lines += [f"Cell: information **{cell[0]}**, vehicles **{cell[1]}**"
                      + (f" ({res['fleet']}: episode i on vehicle i mod n, every controller "
                         "designed on the nominal vehicle, passive = each vehicle's own "
                         "dampers)" if res.get("fleet") else "")
                      + (" (sensor noise: the documented datasheet model)"
                         if cell[0] == "sensors" else "") + ".", ""]
            lines += [f"- {n}" for n in res.get("notes", [])]
            if res.get("notes"):
                lines.append("")
        lines += [f"| controller | {lab} ({metric(tgt).unit}) | vs passive | "
                  "vs best classical | score | " + " | ".join(_HEADS)
                  + " | power (W) | within limits |",
                  "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for row in res["rows"]:
            s = row["summary"]
            cells = [row["label"] + (" (best classical)" if row["label"] ==
                                     res["best_classical"] else ""),
                     _fmt(s[tgt]), _pct(row["vs_passive"]), _pct(row["vs_best_classical"]),
                     _score(row.get("score")),
                     *(f"{s[k]['mean']:.3f}" for k in TABLE_METRICS[:5]),
                     f"{s[STROKE_PEAK_RATIO.key]['mean']:.2f}",
                     f"{100 * s[EXCEEDANCE.key]['mean']:.2f}", f"{row['power_W']:.0f}",
                     "yes" if row["within_stroke_limits"] else "no"]
            lines.append("| " + " | ".join(cells) + " |")
        v = res["verdict"]
        lines.append("")
        for row in res["rows"]:
            if row["kind"] == "rl":
                sp = row["seed_spread"]
                seeds = ", ".join(map(str, row["seeds"]))
                lines.append(
                    f"{row['label']} (from the reward alone, the mean over seeds {seeds}): "
                    f"per seed {lab} {sp['target']['mean']:.3f} [{sp['target']['min']:.3f}, "
                    f"{sp['target']['max']:.3f}], beyond the stroke "
                    f"{100 * sp['exceedance']['max']:.2f} % at most"
                    + (f", vs best classical {100 * sp['vs_best_classical']['mean']:+.1f} % "
                       f"[{100 * sp['vs_best_classical']['min']:+.1f}, "
                       f"{100 * sp['vs_best_classical']['max']:+.1f}]"
                       if "vs_best_classical" in sp else "") + ".")
        if any(row["kind"] == "rl" for row in res["rows"]):
            lines.append("")
        cv = res.get("classical_verdict")
        if cv and cell != ("full_state", "nominal"):
            lines.append(f"Best classical within the stroke rule: {cv['best_classical']} "
                         f"({_pct(cv['best_vs_passive'])} vs passive); not better than the best "
                         "constant damping: "
                         + (", ".join(cv["not_better_than_constant_damping"]) or "none")
                         + "; beyond the stroke rule: "
                         + (", ".join(cv["beyond_stroke_rule"]) or "none") + ".")
        if res.get("oracle") is None:
            lines.append("No clairvoyant ceiling is cached for these episodes "
                         "(`python scripts/compute_oracle.py`).")
        if v is None:
            lines.append("No learned policy was evaluated for this task.")
        else:
            word = "beats" if v["learned_beats_best_classical"] else "does not beat"
            lines.append(f"The learned policy {word} the best classical controller "
                         f"({v['best_classical']}) on {lab}: {_pct(v['change'])} "
                         "(significant only if the interval excludes zero).")
            learned = next(r for r in res["rows"] if r["kind"] == "learned")
            extra = []
            if learned.get("vs_best_passive"):
                extra.append(f"against the best constant damping of the same hardware "
                             f"{_pct(learned['vs_best_passive'])}")
            if learned.get("vs_reference"):
                extra.append(f"against the thesis's nominal passive vehicle "
                             f"{_pct(learned['vs_reference'])}")
            if extra:
                lines.append("Learned policy " + "; ".join(extra) + ".")
        lines.append("")
    return "\n".join(lines)


def _plots(results: Sequence[Mapping[str, Any]], out: Path) -> list[Path]:
    from ride_env_agents.plots import plot_bars, plot_bump, plot_spectra

    paths = []
    for res in results:
        paths.append(plot_bars(res, out / f"bars_{safe_filename(res['task'])}.png"))
        paths.append(plot_spectra(res, out / f"spectra_{safe_filename(res['task'])}.png"))
        paths.append(plot_bump(res, out / f"bump_{safe_filename(res['task'])}.png", BUMP))
    return paths


def available_cpus() -> int:
    """CPUs this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not on Linux
        return os.cpu_count() or 1


@contextlib.contextmanager
def _single_threaded_blas() -> Any:
    """One BLAS/OpenMP thread in processes started inside (the variables are inherited)."""
    keys = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
    old = {k: os.environ.get(k) for k in keys}
    os.environ.update({k: "1" for k in keys})
    try:
        yield
    finally:
        for k, v in old.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


#: Size limits of a benchmark run (checked before any work): 1,000 held-out episodes per
#: task is 33 times the default 30 (every road x load x speed 33 times; the run time grows
#: linearly, ~1 min per task per 30 episodes on one core), and held-out sets up to 1,000
#: (the seeds of each set are HELD_OUT_SET_STRIDE apart).
MAX_EPISODES = 1000
MAX_HELD_OUT_SET = 1000


def check_tuned_file(path: str | Path, option: str = "tuned_path") -> None:
    """Refuse a tuned-parameter file that is not one (``ValueError``, naming ``option``):
    without a ``tasks:`` mapping of task names every classical law would run untuned and
    still be called tuned."""
    from ride_env.config import read_yaml_file

    data = read_yaml_file(path, option)
    tasks = data.get("tasks") if isinstance(data, dict) else None
    if not isinstance(tasks, dict) or not tasks:
        have = sorted(map(str, data))[:8] if isinstance(data, dict) else type(data).__name__
        raise ValueError(f"{option} {str(path)!r}: not a tuned-parameter file (it needs a "
                         f"'tasks:' mapping of task names, as configs/baselines/tuned.yaml "
                         f"has; it has {have})")
    for name, entry in tasks.items():
        if name not in TASKS:
            raise ValueError(f"{option} {str(path)!r}: tasks.{name} is not a task; allowed: "
                             f"{', '.join(TASKS)}")
        if not isinstance(entry, dict) or not isinstance(entry.get("controllers", {}), dict):
            raise ValueError(f"{option} {str(path)!r}: tasks.{name} must be a mapping with "
                             "a 'controllers:' mapping of families")


def benchmark(tasks: Sequence[str] = tuple(TASKS), *, episodes: int = 30,
              out_dir: str | Path = "results/benchmark", tuned_path: str | Path | None = None,
              policies: Mapping[str, Path] | None = None, plots: bool = True,
              fresh: bool = False, task_changes: Mapping[str, Any] | None = None,
              held_out_set: int = 1, command: str = "", progress: bool = True,
              imitation: Mapping[str, Path] | None = None, jobs: int | None = None,
              information: str = "full_state", vehicles: str = "nominal",
              extra_specs: Mapping[str, Sequence[ControllerSpec]] | None = None,
              address: str | None = None,
              rl: Mapping[str, Sequence[Mapping[str, Any]]] | None = None) -> dict[str, Any]:
    """Run the benchmark in one cell (``information`` × ``vehicles``, module docstring)
    and write ``benchmark.json``, ``benchmark.md`` and the plots.

    ``jobs``: tasks evaluated in parallel processes (default: the CPUs this process may
    use; 1: in this process). The numbers do not depend on it. ``address``: evaluate the
    tasks on the Dask cluster whose scheduler is at ``address`` instead (the engine of
    ``ride-env oracle-data``; its workers need ride_env installed and must see
    ``out_dir``, where the rollout cache lives); ``jobs`` is then ignored. ``extra_specs``:
    task -> further controllers (in this process only: specs hold functions). ``rl``: the
    leaderboard rows of :func:`rl_runs` (rows of kind ``rl``, module docstring).
    """
    cell_specs([], information, vehicles)  # checks the cell
    from tqdm import tqdm

    bad = [t for t in tasks if t not in TASKS]
    if bad:
        raise ValueError(f"unknown task {bad[0]!r}; allowed: {', '.join(TASKS)}")
    if int(episodes) < 2:
        raise ValueError(f"episodes must be >= 2 (for confidence intervals), got {episodes!r}")
    if int(episodes) > MAX_EPISODES:
        raise ValueError(f"episodes {episodes!r} is not allowed; at most {MAX_EPISODES} per "
                         "task (ride_env_agents.benchmark.MAX_EPISODES)")
    out = Path(out_dir)
    if tuned_path is not None:
        check_tuned_file(tuned_path)
    tuned = load_tuned(tuned_path)
    policies = shipped_policies() if policies is None else policies
    imitation = imitation_policies() if imitation is None else imitation
    n_jobs = available_cpus() if jobs is None else int(jobs)
    if n_jobs < 1:
        raise ValueError(f"jobs must be >= 1, got {jobs!r}")
    n_jobs = min(n_jobs, len(tasks))
    kw = {"episodes": int(episodes), "tuned": tuned, "policies": policies,
          "cache": out / "cache", "fresh": fresh, "task_changes": task_changes,
          "held_out_set": held_out_set, "imitation": imitation,
          "information": information, "vehicles": vehicles, "rl": dict(rl or {})}
    if extra_specs:
        if address is not None:
            raise ValueError("extra_specs run in this process only: not with an address")
        n_jobs = 1
    t0 = time.perf_counter()
    bar = tqdm(total=len(tasks), desc="benchmark", unit="task", disable=not progress)
    engine = "processes" if n_jobs > 1 else "in-process"
    if address is not None:
        from distributed import Client, as_completed

        engine = f"dask {address}"
        with Client(address) as client:
            futures = {client.submit(run_task, name, **kw, pure=False): i
                       for i, name in enumerate(tasks)}
            done_d: dict[int, dict[str, Any]] = {}
            for fut in as_completed(list(futures)):
                i = futures[fut]
                done_d[i] = fut.result()
                bar.set_postfix_str(f"{tasks[i]} done")
                bar.update(1)
        results = [done_d[i] for i in range(len(tasks))]
        n_jobs = len(tasks)
    elif n_jobs == 1:
        results = []
        for name in tasks:
            results.append(run_task(name, **kw,
                                    extra_specs=tuple((extra_specs or {}).get(name, ())),
                                    progress=lambda m: bar.set_postfix_str(m[:60])))
            bar.update(1)
    else:
        # tasks in parallel processes (spawned: no state shared but the rollout cache
        # files, which are per task), one BLAS thread each; results in the tasks' order
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor, as_completed

        ctx = multiprocessing.get_context("spawn")
        with _single_threaded_blas(), ProcessPoolExecutor(n_jobs, mp_context=ctx) as pool:
            futures = {pool.submit(run_task, name, **kw): i for i, name in enumerate(tasks)}
            done: dict[int, dict[str, Any]] = {}
            for fut in as_completed(futures):
                i = futures[fut]
                done[i] = fut.result()
                bar.set_postfix_str(f"{tasks[i]} done")
                bar.update(1)
        results = [done[i] for i in range(len(tasks))]
    bar.close()
    meta = {"command": command or "ride-env benchmark", "episodes": int(episodes),
            "held_out_set": int(held_out_set),
            "cell": {"information": information, "vehicles": vehicles},
            "wall_clock_s": round(time.perf_counter() - t0, 1), "jobs": n_jobs,
            "engine": engine,
            "tuned_parameters": str(tuned_path or "configs/baselines/tuned.yaml"),
            "policies": {k: str(v) for k, v in policies.items()},
            "imitation_policies": {k: str(v) for k, v in imitation.items()},
            **({"rl_runs": dict(rl)} if rl else {})}
    doc = {"meta": meta, "tasks": results}
    atomic_write_json(out / "benchmark.json", doc)
    atomic_write_text(out / "benchmark.md", markdown_report(results, meta))
    if plots:
        meta["plots"] = [str(p.name) for p in _plots(results, out)]
        atomic_write_json(out / "benchmark.json", doc)
    return doc


def _cost_rows(cells: Mapping[tuple[str, str], Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Per task and controller family: the cost of information and of model error."""
    out: list[dict[str, Any]] = []
    tasks = sorted({r["task"] for doc in cells.values() for r in doc["tasks"]})
    for task in tasks:
        res = {cell: next((r for r in doc["tasks"] if r["task"] == task), None)
               for cell, doc in cells.items()}
        fams: dict[str, dict[tuple[str, str], Mapping[str, Any]]] = {}
        for cell, r in res.items():
            if r is None:
                continue
            for row in r["rows"]:
                if row["kind"] in ("oracle", "reference"):
                    continue
                fams.setdefault(row.get("family") or row["label"], {})[cell] = row
            best = r.get("best_classical")
            brow = next((x for x in r["rows"] if x["label"] == best), None)
            if brow is not None:
                fams.setdefault("best classical", {})[cell] = brow
        tgt = next(r for r in res.values() if r is not None)["target_metric"]
        for fam, by_cell in fams.items():
            entry: dict[str, Any] = {"task": task, "family": fam,
                                     "labels": {f"{i}-{v}": row["label"]
                                                for (i, v), row in by_cell.items()},
                                     "vs_passive": {f"{i}-{v}": row["vs_passive"]
                                                    for (i, v), row in by_cell.items()},
                                     "cost_of_information": {}, "cost_of_model_error": {}}
            for veh in VEHICLES:
                a, b = by_cell.get(("full_state", veh)), by_cell.get(("sensors", veh))
                if a is not None and b is not None:  # same vehicles and roads: paired
                    entry["cost_of_information"][veh] = paired_change(
                        b["per_episode"][tgt], a["per_episode"][tgt])
            for info in INFORMATION:
                a, b = by_cell.get((info, "nominal")), by_cell.get((info, "fleet"))
                if a is not None and b is not None:
                    entry["cost_of_model_error"][info] = {
                        "points": b["vs_passive"]["mean"] - a["vs_passive"]["mean"],
                        "ci": float(np.hypot(b["vs_passive"]["ci"], a["vs_passive"]["ci"]))}
            out.append(entry)
    return out


def cells_report(costs: Sequence[Mapping[str, Any]], cells: Sequence[tuple[str, str]]) -> str:
    """``cells.md``: per task and family, the change versus passive in every cell, the cost
    of information and the cost of model error."""
    names = [f"{i}-{v}" for i, v in cells]
    lines = ["# Benchmark cells: information × vehicles", "",
             "Change of the task's target metric versus passive of the same vehicles, per "
             "cell (paired by episode, 95 % t interval). Cost of information: the paired "
             "change of the same family from the full-state cell to the sensors cell on the "
             "same vehicles and roads. Cost of model error: its change versus passive on "
             "the held-out fleet minus that on the nominal vehicle (percentage points; "
             "interval from the two intervals in quadrature).", ""]
    for task in sorted({c["task"] for c in costs}):
        lines += [f"## {task}", "",
                  "| family | " + " | ".join(names)
                  + " | cost of information (nominal / fleet) | cost of model error "
                  "(full state / sensors) |",
                  "|---|" + "---|" * len(names) + "---|---|"]
        for c in (c for c in costs if c["task"] == task):
            ci = c["cost_of_information"]
            me = c["cost_of_model_error"]
            cells_txt = [_pct(c["vs_passive"].get(n)) for n in names]
            info_txt = " / ".join(_pct(ci.get(v)) for v in VEHICLES)
            me_txt = " / ".join(
                "–" if me.get(i) is None else
                f"{100 * me[i]['points']:+.1f} ± {100 * me[i]['ci']:.1f} pts"
                for i in INFORMATION)
            lines.append(f"| {c['family']} | " + " | ".join(cells_txt)
                         + f" | {info_txt} | {me_txt} |")
        lines.append("")
    return "\n".join(lines)


def benchmark_cells(tasks: Sequence[str], informations: Sequence[str] = INFORMATION,
                    vehicle_sets: Sequence[str] = VEHICLES, *,
                    out_dir: str | Path = "results/benchmark_cells", **kw: Any
                    ) -> dict[str, Any]:
    """Every cell of ``informations`` × ``vehicle_sets`` (:func:`benchmark` each, into
    ``<out>/<information>-<vehicles>/``), then ``<out>/cells.json`` and ``cells.md`` with
    the cost of information and of model error per task and controller family."""
    out = Path(out_dir)
    cells: dict[tuple[str, str], dict[str, Any]] = {}
    for info in informations:
        for veh in vehicle_sets:
            cells[(info, veh)] = benchmark(tasks, out_dir=out / f"{info}-{veh}",
                                           information=info, vehicles=veh, **kw)
    costs = _cost_rows(cells)
    doc = {"cells": [{"information": i, "vehicles": v,
                      "benchmark": f"{i}-{v}/benchmark.json",
                      "verdicts": {r["task"]: {"learned": r["verdict"],
                                               "classical": r["classical_verdict"]}
                                   for r in d["tasks"]}}
                     for (i, v), d in cells.items()],
           "costs": costs}
    atomic_write_json(out / "cells.json", doc)
    atomic_write_text(out / "cells.md", cells_report(costs, list(cells)))
    return doc
