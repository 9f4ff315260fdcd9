"""Convert a (trusted) policy folder of SB3 pickles to the pickle-free policy format.

    python scripts/convert_policy.py agents/policies/SeatDamper [--delete-pickles]
    python scripts/convert_policy.py results/train/SeatDamper_ppo_seed0

Reads ``model.zip`` (SB3's zip, whose ``data`` entry is cloudpickle), ``vecnormalize.pkl``
(pickle) and ``train_config.yaml`` of a folder, writes ``policy.json``,
``policy.safetensors`` and ``vecnormalize.json`` (:mod:`ride_env_agents.policies`) next to them,
and checks that the converted policy is the original one:

* the deterministic actions of both on ``--n-obs`` observations (drawn around the
  normalisation mean, ±3 σ, base actions of a residual policy included) must agree to
  ``--atol`` (they are bit-identical in practice); a recurrent policy (RecurrentPPO) gets
  them as a sequence of :data:`SEQUENCE_STEPS` steps of a batch, its LSTM states carried;
* the per-episode metrics of both on a short rollout (``--episodes`` validation episodes
  of ``--episode-s`` s on the folder's task) must agree to ``--atol``.

**Trusted files only**: this unpickles the input, which can run arbitrary code. Convert
only your own training runs. ``--delete-pickles`` removes ``model.zip`` and
``vecnormalize.pkl`` once the check passed (do not use it on a run you want to
``--resume``).

The algorithms: PPO, SAC, TD3 (Stable-Baselines3), TQC and RecurrentPPO (sb3-contrib), by
the folder's ``train_config.yaml`` ``algo``.
"""

from __future__ import annotations

import argparse
import pickle
import sys
from pathlib import Path
from typing import Any

import numpy as np
import yaml

PICKLES = ("model.zip", "vecnormalize.pkl")
#: steps of the action check of a recurrent policy (``--n-obs`` split into this many)
SEQUENCE_STEPS = 10


class PickledPolicy:
    """A pickle-based policy folder, loaded as the old ``ride_env_agents.policies`` did
    (trusted files only)."""

    def __init__(self, path: str | Path) -> None:
        import torch

        import ride_env_agents.imitation  # noqa: F401  (pickled ForcePolicy models name it)
        from ride_env_agents.train.checks import ALL_ALGOS
        from ride_env_agents.train.sb3 import _algo_class

        torch.set_num_threads(1)
        self.path = Path(path)
        self.config: dict[str, Any] = yaml.safe_load((self.path / "train_config.yaml")
                                                     .read_text()) or {}
        with open(self.path / "vecnormalize.pkl", "rb") as fh:
            self.vecnormalize: Any = pickle.load(fh)  # trusted files only
        self.obs_dim = int(np.shape(self.vecnormalize.obs_rms.mean)[0])
        self.algo = str(self.config.get("algo", "ppo")).lower()
        self.env_kwargs: dict[str, Any] = dict(self.config.get("env_kwargs") or {})
        self.residual = self.config.get("residual")
        if self.algo not in ALL_ALGOS:
            raise ValueError(f"{self.path / 'train_config.yaml'}: algo {self.algo!r} is not "
                             f"allowed; allowed: {', '.join(ALL_ALGOS)}")
        self.model = _algo_class(self.algo).load(self.path / "model.zip", device="cpu")


def sample_observations(vecnormalize: Any, n: int, seed: int = 0) -> np.ndarray:
    """``n`` raw observations around the normalisation mean (±3 σ, uniform)."""
    rng = np.random.default_rng(seed)
    mu = np.asarray(vecnormalize.obs_rms.mean, np.float64)
    sd = np.sqrt(np.asarray(vecnormalize.obs_rms.var, np.float64))
    return (mu + sd * rng.uniform(-3.0, 3.0, (n, mu.size))).astype(np.float32)


def check(old: PickledPolicy, new_dir: Path, task: str, n_obs: int = 500,
          episodes: int = 2, episode_s: float = 2.0) -> dict[str, Any]:
    """Compare the pickled and the converted policy (module docstring); the numbers."""
    from ride_env.envs import make_task, validation_scenarios
    from ride_env_agents.evaluation import rollout
    from ride_env_agents.policies import ModelPolicy, files_spec, load_policy, policy_spec

    new = load_policy(new_dir)
    x = sample_observations(old.vecnormalize, n_obs)
    old.vecnormalize.training = False
    # the one action path (normalise, predict, clip); a recurrent policy over a sequence
    pol_old = ModelPolicy(old.model, old.vecnormalize)
    pol_new = ModelPolicy(new.model, new.vecnormalize)
    steps = SEQUENCE_STEPS if pol_old.recurrent and n_obs >= SEQUENCE_STEPS else 1
    seq = x[: n_obs - n_obs % steps].reshape(steps, -1, x.shape[1])
    pol_old.reset()
    pol_new.reset()
    a_old = np.concatenate([pol_old(o) for o in seq])
    a_new = np.concatenate([pol_new(o) for o in seq])
    t = make_task(task, episode_s=episode_s)
    scen = validation_scenarios(episodes, t)
    m_old = rollout(t, files_spec(old, old.path), scen).metrics
    m_new = rollout(t, policy_spec(new_dir), scen).metrics
    return {"n_obs": n_obs, "actions_identical": bool(np.array_equal(a_old, a_new)),
            "actions_max_abs_diff": float(np.max(np.abs(a_old - a_new))),
            "episodes": episodes, "episode_s": episode_s, "metrics": len(m_old),
            "metrics_identical": all(np.array_equal(m_old[k], m_new[k]) for k in m_old),
            "metrics_max_abs_diff": max(float(np.max(np.abs(np.asarray(m_old[k], float)
                                                            - np.asarray(m_new[k], float))))
                                        for k in m_old)}


def convert(path: str | Path, dest: str | Path | None = None) -> tuple[Path, PickledPolicy]:
    """Write the pickle-free files of the pickled policy folder ``path`` into ``dest``
    (default: ``path``); trusted files only."""
    from ride_env_agents.policies import save_policy_files

    old = PickledPolicy(path)
    out = Path(dest) if dest is not None else old.path
    save_policy_files(out, old.model.policy, old.vecnormalize, algo=old.algo,
                      env_kwargs=old.env_kwargs, residual=old.residual)
    return out, old


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("dirs", nargs="+", type=Path, help="policy folders (model.zip, "
                   "vecnormalize.pkl, train_config.yaml) that you trust")
    p.add_argument("--task", default=None, help="task of the rollout check (default: the "
                   "folder's name if it is a task, else train_config.yaml's env)")
    p.add_argument("--n-obs", type=int, default=500)
    p.add_argument("--episodes", type=int, default=2)
    p.add_argument("--episode-s", type=float, default=2.0)
    p.add_argument("--atol", type=float, default=1e-6)
    p.add_argument("--delete-pickles", action="store_true",
                   help="remove model.zip and vecnormalize.pkl after a passed check")
    args = p.parse_args(argv)
    from ride_env.envs.tasks import TASKS

    bad = 0
    for d in args.dirs:
        out, old = convert(d)
        task = args.task or (d.name if d.name in TASKS else str(old.config["env"]))
        r = check(old, out, task, args.n_obs, args.episodes, args.episode_s)
        ok = r["actions_max_abs_diff"] <= args.atol and r["metrics_max_abs_diff"] <= args.atol
        print(f"{d} ({task}): {r['n_obs']} observations, actions identical "
              f"{r['actions_identical']} (max |Δ| {r['actions_max_abs_diff']:.3g}); "
              f"{r['episodes']} episodes of {r['episode_s']:g} s, {r['metrics']} metrics "
              f"identical {r['metrics_identical']} (max |Δ| {r['metrics_max_abs_diff']:.3g})"
              f" -> {'OK' if ok else 'MISMATCH'}", flush=True)
        if not ok:
            bad += 1
        elif args.delete_pickles:
            for f in PICKLES:
                (d / f).unlink(missing_ok=True)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
