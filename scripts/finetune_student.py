"""Fine-tune a shipped student or clone from the reward (PPO with a KL anchor to it).

    python scripts/finetune_student.py --task AllDampers \\
        --policy agents/policies/sensors/AllDampers --out runs/ft_AllDampers \\
        --timesteps 1500000 --n-envs 32 --n-steps 256 --learning-rate 1e-4 \\
        --exploration-std 0.05 --bc-coef 0.02

trains on the training fleet (``--vehicles fleet``; ``nominal``: the nominal vehicle) with the
policy's own observation (``--information sensors``: the datasheet noise) and keeps the
best policy on the selection cell (validation roads × the validation fleet) within the
selection's stroke limit, in the pickle-free format in ``--out`` (with ``finetune.json``:
the selection history). ``--resume`` continues an interrupted run from its checkpoint.
Evaluate the result on held-out roads and vehicles with ``scripts/evaluate_students.py``.
:mod:`ride_env_agents.finetune` documents the method.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys

from ride_env.envs.tasks import TASKS
from ride_env_agents.finetune import FinetuneConfig, finetune


def _floats(text: str) -> float | tuple[float, ...]:
    """``0.05`` or ``0.01,0.05,0.05,0.05`` (one per damper)."""
    try:
        v = tuple(float(x) for x in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: a number or comma-separated numbers") \
            from None
    return v[0] if len(v) == 1 else v


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--task", required=True, choices=list(TASKS))
    ap.add_argument("--policy", required=True, help="the policy directory to start from")
    ap.add_argument("--out", required=True, help="output folder")
    ap.add_argument("--information", default="sensors", choices=("sensors", "full_state"))
    ap.add_argument("--vehicles", default="fleet", choices=("fleet", "nominal"))
    ap.add_argument("--resume", action="store_true")
    for f in dataclasses.fields(FinetuneConfig):
        kind = (_floats if f.name == "exploration_std" else float
                if f.name == "stroke_penalty_weight" else type(f.default))
        ap.add_argument("--" + f.name.replace("_", "-"), type=kind, default=f.default,
                        help=f"default {f.default}"
                        + (" (or one per damper: 0.01,0.05,...)" if kind is _floats else ""))
    args = ap.parse_args(argv)
    cfg = FinetuneConfig(**{f.name: getattr(args, f.name)
                            for f in dataclasses.fields(FinetuneConfig)})
    try:
        res = finetune(args.policy, args.out, cfg, task_name=args.task,
                       information=args.information, vehicles=args.vehicles,
                       resume=args.resume)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    b = res["best"]
    print(f"kept the policy of step {b['steps']}: {res['target_metric']} {b['mean']:.4f} "
          f"({100 * b['vs_start']['mean']:+.2f} ± {100 * b['vs_start']['ci']:.2f} % vs the "
          f"start), beyond stroke {100 * b['max_exceedance']:.2f} %; files in {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
