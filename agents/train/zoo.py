"""The rl-zoo3 export of the training configs (``configs/rl_zoo3/<algo>.yml``; part of
:mod:`ride_env_agents.train`).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from ride_env.config import config_dir
from ride_env.envs.tasks import TASKS
from ride_env_agents.train.checks import ACTIVATIONS, ALGOS, _choice
from ride_env_agents.train.config import TrainConfig, _dump_yaml, _plain, load_train_config


def _py(v: Any) -> str:
    if isinstance(v, Mapping):
        return "dict(" + ", ".join(f"{k}={_py(x)}" for k, x in v.items()) + ")"
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_py(x) for x in v) + "]"
    return repr(v)


def _zoo_entry(cfg: TrainConfig) -> dict[str, Any]:
    # ``residual`` and ``constraint`` have no rl-zoo3 form (they wrap the training env):
    # skipped, the entry trains the plain, unconstrained policy
    hp = dict(cfg.hyperparams)
    hp.pop("device", None)
    n = cfg.normalize
    d: dict[str, Any] = {
        "n_envs": cfg.n_envs, "n_timesteps": cfg.timesteps, "policy": cfg.policy,
        "normalize": repr({"norm_obs": n.norm_obs, "norm_reward": n.norm_reward,
                           "clip_obs": n.clip_obs, "gamma": n.gamma}),
        "env_kwargs": _plain(cfg.env_kwargs),
    }
    std = hp.pop("action_noise_std", None)
    if std is not None:
        d["noise_type"] = "normal"
        d["noise_std"] = std
    d.update(hp)
    if cfg.policy_kwargs:
        parts = []
        for k, v in cfg.policy_kwargs.items():
            parts.append(f"{k}=nn.{ACTIVATIONS[v]}" if k == "activation_fn" else f"{k}={_py(v)}")
        d["policy_kwargs"] = "dict(" + ", ".join(parts) + ")"
    return d


def rl_zoo3_hyperparams(algo: str, configs: Iterable[str | Path] | None = None
                        ) -> dict[str, dict[str, Any]]:
    """rl-zoo3 hyperparameters of ``algo``, keyed by env id, from the training configs
    (default: every ``configs/train/*.yaml``, in task order)."""
    _choice(*ALGOS)(algo, "algo")
    paths = list(configs) if configs is not None else sorted(
        (config_dir() / "train").glob("*.yaml"))
    cfgs = [load_train_config(p, algo=algo) for p in paths]
    order = list(TASKS)
    cfgs.sort(key=lambda c: order.index(c.env))
    return {c.env_id: _zoo_entry(c) for c in cfgs}


def rl_zoo3_yaml(algo: str, configs: Iterable[str | Path] | None = None) -> str:
    """The text of ``configs/rl_zoo3/<algo>.yml`` (generated; see
    ``scripts/export_rl_zoo3.py``)."""
    head = (f"# rl-zoo3 hyperparameters ({algo}) of the ride_env tasks. GENERATED from "
            "configs/train/*.yaml by\n# scripts/export_rl_zoo3.py: edit those files, then "
            "re-run the script (a test checks\n# that this file is in sync). Usage:\n"
            f"#   python -m rl_zoo3.train --algo {algo} --env ride_env/SeatDamper-v0 "
            f"--gym-packages ride_env \\\n#       --conf-file configs/rl_zoo3/{algo}.yml\n"
            "# A 'residual' setting of configs/train (a correction on top of a classical\n"
            "# controller, agents/residual.py) has no rl-zoo3 form: these entries train the\n"
            "# plain policy with the same hyperparameters. A 'constraint' setting (the\n"
            "# Lagrangian stroke constraint, agents/constrained.py) has none either: these\n"
            "# entries train without it.\n")
    body = _dump_yaml(rl_zoo3_hyperparams(algo, configs))
    return head + body
