"""The rl-zoo3 export of the training configs (``configs/rl_zoo3/<zoo algo>.yml``; part of
:mod:`ride_env_agents.train`).

One file per algorithm, named by rl-zoo3's algorithm name (:data:`ZOO_ALGOS`: ``ppo``,
``sac``, ``td3``, ``tqc`` and ``ppo_lstm`` for RecurrentPPO, rl-zoo3's ``--algo`` and the
name of its own ``hyperparams/<algo>.yml``), keyed by env id. The SB3 algorithms have an
entry for every task; the sb3-contrib ones for the tasks whose training config has their
section (SeatDamper and AllDampers).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from ride_env.config import config_dir, read_yaml_file
from ride_env.envs.tasks import TASKS
from ride_env_agents.train.checks import ACTIVATIONS, ALL_ALGOS, CONTRIB_ALGOS, _choice
from ride_env_agents.train.config import TrainConfig, _dump_yaml, _plain, load_train_config

#: rl-zoo3's name of each algorithm (its ``--algo``; RecurrentPPO is ``ppo_lstm`` there).
ZOO_ALGOS = {"ppo": "ppo", "sac": "sac", "td3": "td3", "tqc": "tqc",
             "recurrent_ppo": "ppo_lstm"}


def zoo_file(algo: str) -> str:
    """The rl-zoo3 hyperparameter file's name of ``algo`` (``ppo_lstm.yml`` for
    ``recurrent_ppo``)."""
    _choice(*ALL_ALGOS)(algo, "algo")
    return f"{ZOO_ALGOS[algo]}.yml"


def _has_section(path: str | Path, algo: str) -> bool:
    raw = read_yaml_file(Path(path))
    algos = raw.get("algos") if isinstance(raw, Mapping) else None
    return not isinstance(algos, Mapping) or algo in algos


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
    (default: every ``configs/train/*.yaml``, in task order; for an sb3-contrib algorithm
    the files that have its section)."""
    _choice(*ALL_ALGOS)(algo, "algo")
    paths = list(configs) if configs is not None else sorted(
        (config_dir() / "train").glob("*.yaml"))
    if algo in CONTRIB_ALGOS:
        paths = [p for p in paths if _has_section(p, algo)]
    cfgs = [load_train_config(p, algo=algo) for p in paths]
    order = list(TASKS)
    cfgs.sort(key=lambda c: order.index(c.env))
    return {c.env_id: _zoo_entry(c) for c in cfgs}


def rl_zoo3_yaml(algo: str, configs: Iterable[str | Path] | None = None) -> str:
    """The text of ``configs/rl_zoo3/<zoo algo>.yml`` (:func:`zoo_file`; generated, see
    ``scripts/export_rl_zoo3.py``)."""
    zoo = ZOO_ALGOS[_choice(*ALL_ALGOS)(algo, "algo")]
    contrib = (f"# {algo} is sb3-contrib's (in the train extra: pip install 'ride_env[train]'"
               f"); rl-zoo3\n# calls it '{zoo}'. Only the tasks with an algos.{algo} section "
               "in configs/train are here.\n" if algo in CONTRIB_ALGOS else "")
    head = (f"# rl-zoo3 hyperparameters ({algo}) of the ride_env tasks. GENERATED from "
            "configs/train/*.yaml by\n# scripts/export_rl_zoo3.py: edit those files, then "
            "re-run the script (a test checks\n# that this file is in sync). Usage:\n"
            f"#   python -m rl_zoo3.train --algo {zoo} --env ride_env/SeatDamper-v0 "
            f"--gym-packages ride_env \\\n#       --conf-file configs/rl_zoo3/{zoo}.yml\n"
            + contrib +
            "# A 'residual' setting of configs/train (a correction on top of a classical\n"
            "# controller, agents/residual.py) has no rl-zoo3 form: these entries train the\n"
            "# plain policy with the same hyperparameters. A 'constraint' setting (the\n"
            "# Lagrangian stroke constraint, agents/constrained.py) has none either: these\n"
            "# entries train without it.\n")
    body = _dump_yaml(rl_zoo3_hyperparams(algo, configs))
    return head + body
