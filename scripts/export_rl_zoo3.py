"""Write the rl-zoo3 hyperparameter files ``configs/rl_zoo3/{ppo,sac,td3,tqc,ppo_lstm}.yml``.

They are generated from ``configs/train/*.yaml`` by :func:`ride_env_agents.train.rl_zoo3_yaml`
(one per algorithm, named by rl-zoo3's algorithm name: ``ppo_lstm`` is RecurrentPPO;
sb3-contrib's TQC and RecurrentPPO for the tasks whose config has their section);
run ``python scripts/export_rl_zoo3.py`` after changing a training config. ``--check``
writes nothing and exits 1 if a file is out of date (the tests check the same).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # agents/ is a top-level package of the repository

from ride_env._io import atomic_write_text  # noqa: E402
from ride_env_agents.train import ALL_ALGOS, rl_zoo3_yaml  # noqa: E402
from ride_env_agents.train.zoo import zoo_file  # noqa: E402

OUT = ROOT / "configs" / "rl_zoo3"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true",
                        help="exit 1 if a file differs from what would be written")
    args = parser.parse_args(argv)
    stale = []
    for algo in ALL_ALGOS:
        path = OUT / zoo_file(algo)
        text = rl_zoo3_yaml(algo)
        current = path.read_text(encoding="utf-8") if path.is_file() else None
        if current == text:
            continue
        stale.append(path)
        if not args.check:
            atomic_write_text(path, text)
            print(f"wrote {path.relative_to(ROOT)}")
    if args.check and stale:
        print("out of date (run python scripts/export_rl_zoo3.py): "
              + ", ".join(str(p.relative_to(ROOT)) for p in stale), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
