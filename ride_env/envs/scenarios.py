"""The seed ranges of training, validation and the held-out roads, and the episode lists.

An episode is a ``(seed, options)`` pair: ``RideEnv.reset(seed=seed, options=options)``
(or a :class:`~ride_env.envs.RideBatch` member reset with ``numpy.random.default_rng(seed)``)
draws the road profile from the seed; the options fix the road class, the trailer load
and the speed. The seed ranges are disjoint, so no road is both trained on and evaluated:

* **training**: ``[0, VALIDATION_SEED_BASE)``; the training envs (``seed .. seed + n_envs −
  1`` of a training config, and the reseeds of a resumed run) and
  :func:`training_scenarios` (from ``TRAINING_SEED_BASE``);
* **validation**: ``[VALIDATION_SEED_BASE, EVAL_SEED_BASE)``; evaluation during training,
  model selection and the tuning of the classical controllers
  (:func:`validation_scenarios`);
* **held-out**: ``EVAL_SEED_BASE`` and above; the benchmark only
  (:func:`evaluation_scenarios`; set k from ``EVAL_SEED_BASE + (k − 1)·HELD_OUT_SET_STRIDE``).

The training, validation and held-out episodes all use the task's roads (the benchmark
tasks: ``smooth_highway``, ``iso_b``, ``iso_c``) and speeds inside its speed range (15–30
m/s); :func:`ood_scenarios` gives **out-of-distribution** episodes, a benchmark-only check
of generalisation: other surfaces and speeds outside the range (:data:`OOD_CONDITIONS`), on
held-out seeds of their own (from :data:`OOD_SEED_BASE`, halfway between held-out sets 1
and 2).

:func:`seed_split` names the split of a seed. Everything here is exported from
:mod:`ride_env.envs` (and the constants and the two held-out/validation functions still
from :mod:`ride_env.envs.core`, where they used to live).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ride_env.envs.tasks import TASKS, RideTask

__all__ = [
    "EVAL_SEED_BASE",
    "HELD_OUT_SET_STRIDE",
    "OOD_CONDITIONS",
    "OOD_SEED_BASE",
    "TRAINING_SEED_BASE",
    "VALIDATION_SEED_BASE",
    "evaluation_scenarios",
    "ood_scenarios",
    "seed_split",
    "training_scenarios",
    "validation_scenarios",
]

#: Seeds at and above this value are reserved for the held-out evaluation roads of the
#: benchmark (never train, tune or select models on them).
EVAL_SEED_BASE = 1_000_000
#: Seeds in [VALIDATION_SEED_BASE, EVAL_SEED_BASE) are validation roads (evaluation during
#: training, model selection, tuning); training seeds lie below it.
VALIDATION_SEED_BASE = 500_000
#: Seeds of :func:`training_scenarios` start here (inside the training range, away from the
#: small seeds the training configs give their envs).
TRAINING_SEED_BASE = 10_000
#: Seed offset of each further held-out set (set k starts at EVAL_SEED_BASE + (k−1)·this).
HELD_OUT_SET_STRIDE = 100_000
#: Speeds of held-out set k: lo + (i + frac((k−1)·this))·(hi − lo)/5, i < 5 (0.382: none of
#: them coincides with set 1's lo + i·(hi − lo)/4 or with another set's for small k).
_SPEED_SHIFT = 0.382
#: Seeds of :func:`ood_scenarios` start here: in the held-out range, halfway between held-out
#: sets 1 and 2 (set k uses ``EVAL_SEED_BASE + (k − 1)·HELD_OUT_SET_STRIDE + i``, i < n; both
#: stay apart while n <= HELD_OUT_SET_STRIDE // 2, which :func:`ood_scenarios` enforces).
OOD_SEED_BASE = EVAL_SEED_BASE + HELD_OUT_SET_STRIDE // 2
#: The (road, speed in m/s) of the out-of-distribution episodes: every speed outside the
#: benchmark tasks' 15–30 m/s (by 2.5 m/s at least), every pair unseen in training, tuning and
#: selection. ``iso_a`` (milder than any training road) at all five speeds; Wong's
#: ``highway_with_gravel`` (rougher than ``iso_c``: its PSD lies between ISO classes C and
#: D) and ``iso_c`` slowly, as rough roads are driven; ``smooth_highway`` and ``iso_b`` fast.
#: Rough roads fast are left out on purpose: the passive vehicles already exceed the seat
#: stroke there (SeatDamper, ``fleet_held_out``: up to 19 % of the samples of an episode on
#: ``highway_with_gravel`` at 15–35 m/s, 3.6–4.5 % on ``iso_c`` at 35 m/s), a test of the
#: stroke limit rather than of control.
OOD_CONDITIONS: tuple[tuple[str, float], ...] = (
    ("iso_a", 7.5), ("iso_a", 10.0), ("iso_a", 12.5), ("iso_a", 32.5), ("iso_a", 35.0),
    ("highway_with_gravel", 7.5), ("highway_with_gravel", 10.0),
    ("highway_with_gravel", 12.5),
    ("iso_c", 7.5), ("iso_c", 10.0), ("iso_c", 12.5),
    ("smooth_highway", 32.5), ("smooth_highway", 35.0),
    ("iso_b", 32.5), ("iso_b", 35.0),
)


def seed_split(seed: int) -> str:
    """``"training"``, ``"validation"`` or ``"held_out"``: the range a seed lies in."""
    if seed < 0:
        raise ValueError(f"seeds are >= 0, got {seed!r}")
    if seed < VALIDATION_SEED_BASE:
        return "training"
    return "validation" if seed < EVAL_SEED_BASE else "held_out"


def _scenarios(n: int, task: RideTask | None, seed_base: int, speed_shift: float = 0.0
               ) -> list[tuple[int, dict[str, Any]]]:
    task = task or TASKS["SeatDamper"]
    lo, hi = task.speed_range_m_s
    speeds = (np.linspace(lo, hi, 5) if speed_shift == 0.0 else
              np.round(lo + (np.arange(5) + speed_shift) * (hi - lo) / 5.0, 6))
    out = []
    for i in range(int(n)):
        road = task.roads[i % len(task.roads)]
        load = task.loads[(i // len(task.roads)) % len(task.loads)]
        speed = float(speeds[(i // (len(task.roads) * len(task.loads))) % len(speeds)])
        out.append((seed_base + i, {"road": road, "trailer_load": load, "speed_m_s": speed}))
    return out


def evaluation_scenarios(n: int, task: RideTask | None = None, held_out_set: int = 1
                         ) -> list[tuple[int, dict[str, Any]]]:
    """A fixed, held-out set of ``n`` evaluation episodes: ``(seed, options)`` pairs.

    Seeds are ``EVAL_SEED_BASE + i`` (never used in training, tuning or model selection);
    the options cycle through the task's roads × loads and through five speeds spread
    over its speed range, its ends included (30 episodes cover every combination once).

    ``held_out_set=2, 3, …`` gives further held-out sets with other seeds
    (``EVAL_SEED_BASE + (k − 1)·HELD_OUT_SET_STRIDE + i``) and other speeds (five speeds
    inside the range, shifted from set 1's: 16.15, 19.15, … m/s for set 2 of 15–30 m/s),
    to check that a conclusion does not depend on the particular roads.
    """
    k = int(held_out_set)
    if k != held_out_set or k < 1:
        raise ValueError(f"held_out_set must be a whole number >= 1, got {held_out_set!r}")
    if k == 1:
        return _scenarios(n, task, EVAL_SEED_BASE)
    shift = ((k - 1) * _SPEED_SHIFT) % 1.0
    return _scenarios(n, task, EVAL_SEED_BASE + (k - 1) * HELD_OUT_SET_STRIDE, shift)


def validation_scenarios(n: int, task: RideTask | None = None, offset: int = 0
                         ) -> list[tuple[int, dict[str, Any]]]:
    """Validation episodes for evaluation during training, model selection and the tuning
    of the classical controllers: as :func:`evaluation_scenarios` with seeds
    ``VALIDATION_SEED_BASE + offset + i``, disjoint from the training and the held-out
    seeds (``offset`` > 0: other validation roads, e.g. to re-evaluate a tuned controller
    on roads it was not tuned on; the same road × load × speed cycle).

    Raises:
        ValueError: the seeds would leave the validation range.
    """
    if offset < 0 or VALIDATION_SEED_BASE + offset + n > EVAL_SEED_BASE:
        raise ValueError(f"validation seeds must stay in [{VALIDATION_SEED_BASE}, "
                         f"{EVAL_SEED_BASE}), got offset {offset} and {n} episodes")
    return _scenarios(n, task, VALIDATION_SEED_BASE + offset)


def ood_scenarios(n: int, task: RideTask | None = None
                  ) -> list[tuple[int, dict[str, Any]]]:
    """``n`` out-of-distribution evaluation episodes: seeds ``OOD_SEED_BASE + i``; episode i
    on the (road, speed) ``OOD_CONDITIONS[i mod 15]`` and the task's load
    ``loads[(i // 15) mod n_loads]`` (30 episodes: every condition with each load once).

    The speeds lie outside the task's speed range (``RideBatch.reset`` accepts any speed
    of the vehicle configs, 0.1–100 m/s); the task itself, and so every controller designed
    from it, is left as it is.

    Raises:
        ValueError: ``n`` above ``HELD_OUT_SET_STRIDE // 2`` (the seeds would reach held-out
            set 2's), or a speed of :data:`OOD_CONDITIONS` inside the task's speed range.
    """
    task = task or TASKS["SeatDamper"]
    if not 0 <= int(n) <= HELD_OUT_SET_STRIDE // 2 or int(n) != n:
        raise ValueError(f"ood_scenarios takes 0 to {HELD_OUT_SET_STRIDE // 2} episodes, "
                         f"got {n!r}")
    lo, hi = task.speed_range_m_s
    inside = [c for c in OOD_CONDITIONS if lo <= c[1] <= hi]
    if inside:
        raise ValueError(f"task {task.name}'s speed range {lo:g}–{hi:g} m/s holds the "
                         f"out-of-distribution speed of {inside[0]}")
    nc = len(OOD_CONDITIONS)
    out = []
    for i in range(int(n)):
        road, speed = OOD_CONDITIONS[i % nc]
        load = task.loads[(i // nc) % len(task.loads)]
        out.append((OOD_SEED_BASE + i, {"road": road, "trailer_load": load,
                                        "speed_m_s": float(speed)}))
    return out


def training_scenarios(n: int, task: RideTask | None = None,
                       seed_base: int = TRAINING_SEED_BASE
                       ) -> list[tuple[int, dict[str, Any]]]:
    """``n`` episodes on training seeds (``seed_base + i``), cycling roads × loads × speeds
    like :func:`evaluation_scenarios`.

    Raises:
        ValueError: the seeds would reach the validation range.
    """
    if seed_base < 0 or seed_base + n > VALIDATION_SEED_BASE:
        raise ValueError(f"training seeds must stay below {VALIDATION_SEED_BASE}, got "
                         f"{seed_base} + {n}")
    return _scenarios(n, task, seed_base)
