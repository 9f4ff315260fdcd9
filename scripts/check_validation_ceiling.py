"""Check the validation ceilings (``agents/oracle/validation/``) against the classical rows.

For each task: load the ceiling of the first ``--episodes`` validation episodes with
:func:`ride_env_agents.oracle.ceiling_reference` (it replays the cached actions through
:func:`ride_env_agents.evaluation.rollout` and refuses a replay that differs from the stored
metrics), replay it once more to read its stroke exceedance, and roll out passive and every
tuned classical family (:func:`ride_env_agents.tuning.controller_specs`) on the same
episodes. Prints per row the mean target metric (m/s²), the mean exceedance per damper
(fraction of samples beyond the usable stroke), whether it keeps the stroke rule
(``STROKE_EXCEEDANCE_LIMIT``, every damper's mean), the normalised score and in how many
episodes the row is below the ceiling (should be none). Exit status 1 when the ceiling is
missing, breaks the stroke rule, or is not below every row's mean.

Example::

    python scripts/check_validation_ceiling.py --tasks SeatDamper AllDampers
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from ride_env.envs import validation_scenarios
from ride_env.envs.tasks import TASKS, make_task
from ride_env_agents.evaluation import (
    STROKE_EXCEEDANCE_LIMIT,
    normalised_score,
    rollout,
    within_stroke_limits,
)
from ride_env_agents.oracle import (
    ceiling_reference,
    find_oracle,
    replay_spec,
    validation_cache_dir,
)
from ride_env_agents.tuning import controller_specs


def _damper_exceedance(metrics: dict[str, np.ndarray], elements: tuple[str, ...]) -> str:
    return ", ".join(f"{e} {float(np.mean(metrics[f'{e}_exceedance'])):.5f}" for e in elements)


def check_task(name: str, episodes: int, cache_dir: str | None) -> bool:
    """Print the table of one task; True when its ceiling passes every check."""
    task = make_task(name)
    scen = validation_scenarios(episodes, task)
    d = validation_cache_dir() if cache_dir is None else cache_dir
    t0 = time.perf_counter()
    ref = ceiling_reference(task, scen, d)
    if ref is None:
        print(f"{name}: no validation ceiling in {d} for these {episodes} episodes")
        return False
    found = find_oracle(task, scen, d)
    assert found is not None
    r_or = rollout(task, replay_spec(found[0]), scen)
    m = task.target_metric
    oracle, passive = ref["oracle"], ref["passive"]
    ok_stroke = within_stroke_limits(r_or.metrics, r_or.elements)
    worst_ep = float(np.max(r_or.metrics["exceedance"]))
    print(f"{name} ({m}, {len(scen)} validation episodes, seeds {scen[0][0]}-{scen[-1][0]}; "
          f"cache {ref['cache']}):")
    print(f"  {'row':<22} {'mean':>8} {'/passive':>8} {'score':>7} {'below':>6}  "
          f"stroke rule  mean exceedance per damper")
    print(f"  {'oracle (clairvoyant)':<22} {oracle.mean():8.4f} "
          f"{np.mean(oracle / passive):8.3f} {100.0:7.1f} {'':>6}  "
          f"{'ok' if ok_stroke else 'BROKEN':<11}  "
          f"{_damper_exceedance(r_or.metrics, r_or.elements)} (max per episode {worst_ep:.5f})")
    good = ok_stroke
    best: tuple[float, str] | None = None
    for spec in controller_specs(name):
        r = rollout(task, spec, scen)
        x = np.asarray(r.metrics[m], dtype=float)
        s = normalised_score(x, passive, oracle)
        below = int(np.sum(x < oracle))
        keeps = within_stroke_limits(r.metrics, r.elements)
        print(f"  {spec.label:<22} {x.mean():8.4f} {np.mean(x / passive):8.3f} "
              f"{(s['mean'] if s else float('nan')):7.1f} {below:6d}  "
              f"{'ok' if keeps else 'broken':<11}  {_damper_exceedance(r.metrics, r.elements)}")
        if spec.label == "passive":
            np.testing.assert_allclose(x, passive, rtol=1e-9)  # the stored passive replay
        elif keeps and (best is None or x.mean() < best[0]):
            best = (float(x.mean()), spec.label)
        if x.mean() <= oracle.mean():
            good = False
    if best is not None:
        print(f"  best classical within the stroke rule: {best[1]} {best[0]:.4f} "
              f"(oracle {oracle.mean():.4f}, passive {passive.mean():.4f})")
    print(f"  {'ok' if good else 'FAILED'}; wall clock {time.perf_counter() - t0:.0f} s "
          f"(limit {STROKE_EXCEEDANCE_LIMIT})")
    return good


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tasks", nargs="+", default=["SeatDamper", "AllDampers"],
                    choices=list(TASKS))
    ap.add_argument("--episodes", type=int, default=30,
                    help="validation episodes (training evaluates on 30: eval.episodes)")
    ap.add_argument("--cache-dir", default=None,
                    help="default agents/oracle/validation")
    args = ap.parse_args(argv)
    results = [check_task(t, args.episodes, args.cache_dir) for t in args.tasks]
    return 0 if all(results) else 1


if __name__ == "__main__":
    sys.exit(main())
