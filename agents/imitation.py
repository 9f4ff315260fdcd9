"""Imitation of the clairvoyant oracle (behaviour cloning, BC).

The oracle (:mod:`ride_env_agents.oracle`) optimises every damper command of an episode with the
whole road known. It is not a controller, but on **training** roads its commands are
targets a causal (or preview) policy can be taught to reproduce from what it observes:

1. :func:`imitation_scenarios`: training episodes (seeds below the validation seeds);
   ``scripts/oracle_training_data.py`` runs :func:`ride_env_agents.oracle.compute_oracle` on them.
2. :func:`record_observations`: the oracle's commands are replayed through the
   environment (:func:`ride_env_agents.evaluation.rollout`, the real simulator, sensor noise off),
   logging the observation the policy would see before each command (and, for a
   residual policy, the base law's action on that observation).
3. :func:`build_model` + :func:`fit_policy`: an SB3 PPO ``MlpPolicy`` whose deterministic
   action is regressed on the oracle's command (torch, one thread), the observations
   normalised by a frozen ``VecNormalize`` whose statistics are the data's.
4. :func:`save_policy`: a policy directory of the shipped, pickle-free format
   (:mod:`ride_env_agents.policies`: ``policy.json``, ``policy.safetensors``,
   ``vecnormalize.json``, with ``train_config.yaml`` and ``meta.json``), evaluated with
   :func:`ride_env_agents.policies.policy_spec` like any learned policy.

Loss. A semi-active command sets a damping coefficient c, and the damper force is
c·Δ̇: where the stroke rate Δ̇ is small the command hardly matters, and laws that are
good (the oracle's, the clipped LQRs' c = c_nom − f_des/Δ̇) jump between the coefficient
range's ends as Δ̇ changes sign. So each sample's error is weighted by the force it
makes, ``w = mean(Δ̇²)`` over the physics samples the command is held (normalised to a
mean of 1 per damper; :attr:`ImitationData.weights`): the loss is the mean squared
error of the damper force, not of the command.

The deployed command is ``a = clip(b + s·clip(π(o), −1, 1), −1, 1)`` (``b`` the base
law's action and ``s`` the residual scale; ``b = 0``, ``s = 1`` without residual). On the
unclipped ``â = b + s·π(o)`` the loss per damper is ``(â − a*)²`` against the oracle's
``a*``, except that an ``â`` beyond a saturated target (``a* = ±1`` and ``â`` further
out) costs nothing (the clip gives the same command), times the sample's
force weight, plus ``(|π| − 1)₊²`` (the policy's clip), averaged over samples and dampers.
"""

from __future__ import annotations

import copy
import dataclasses
import json
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ride_env.envs.core import VALIDATION_SEED_BASE, RideBatch
from ride_env.envs.tasks import RideTask, make_task
from ride_env_agents.evaluation import ControllerSpec, Rollout, rollout
from ride_env_agents.force_policy import force_policy_class
from ride_env_agents.oracle import ReplayController

__all__ = ["FitHistory", "ImitationData", "build_model", "fit_policy", "force_policy_class",
           "imitation_scenarios", "load_oracle_chunks", "rate_map", "record_observations",
           "save_policy", "set_policy_alpha"]

FloatArray = NDArray[np.float64]
Scenarios = Sequence[tuple[int, Mapping[str, Any]]]

#: |target| at least this counts as a saturated command (the L-BFGS-B bounds are ±1)
_SATURATED = 1.0 - 1e-6


def imitation_scenarios(n: int, task: RideTask | str, seed_base: int = 20_000
                        ) -> list[tuple[int, dict[str, Any]]]:
    """``n`` training episodes (seeds ``seed_base + i``, below the validation seeds):
    roads × loads cycled as in :func:`ride_env.envs.evaluation_scenarios`, speeds (m/s)
    drawn uniformly over the task's speed range (so no held-out speed is favoured)."""
    task = make_task(task) if isinstance(task, str) else task
    if seed_base < 0 or seed_base + n > VALIDATION_SEED_BASE:
        raise ValueError(f"training seeds must lie in [0, {VALIDATION_SEED_BASE}), got "
                         f"{seed_base} + {n}")
    lo, hi = task.speed_range_m_s
    speeds = np.random.default_rng(seed_base).uniform(lo, hi, int(n))
    out = []
    for i in range(int(n)):
        road = task.roads[i % len(task.roads)]
        load = task.loads[(i // len(task.roads)) % len(task.loads)]
        out.append((seed_base + i, {"road": road, "trailer_load": load,
                                    "speed_m_s": round(float(speeds[i]), 6)}))
    return out


def load_oracle_chunks(paths: Sequence[str | Path]
                       ) -> tuple[NDArray[np.float32], list[tuple[int, dict[str, Any]]]]:
    """Concatenate chunk files of ``scripts/oracle_training_data.py``: the actions
    (n_episodes, n_steps, n_act) and the scenarios, in file order. Refuses any seed at or
    above the validation seeds (no validation or held-out road may enter training)."""
    acts: list[NDArray[np.float32]] = []
    scen: list[tuple[int, dict[str, Any]]] = []
    for p in paths:
        with np.load(p, allow_pickle=False) as z:
            seeds = [int(s) for s in z["seeds"]]
            opts = json.loads(str(z["options"]))
            acts.append(np.asarray(z["actions"], dtype=np.float32))
        if max(seeds) >= VALIDATION_SEED_BASE:
            raise ValueError(f"{p}: seed {max(seeds)} is not a training seed "
                             f"(< {VALIDATION_SEED_BASE})")
        scen.extend(zip(seeds, opts, strict=True))
    if not acts:
        raise ValueError("no oracle chunk files given")
    return np.concatenate(acts, axis=0), scen


@dataclasses.dataclass
class ImitationData:
    """Observations along replayed command sequences and the commands.

    Attributes:
        obs: (n_episodes, n_steps, obs_dim) float32, the observation before each command
            (with the base action appended for a residual policy, after the base's
            severity estimate if the residual observes it).
        actions: (n_episodes, n_steps, n_act) float32, the commands (targets).
        base: (n_episodes, n_steps, n_act) float32 base-law actions, or None.
        weights: (n_episodes, n_steps, n_act) float32 force weights (module docstring):
            mean of Δ̇² over the command's physics samples, divided by its mean per damper.
        rollout: the replay's :class:`~ride_env_agents.evaluation.Rollout` (per-episode metrics).
    """

    obs: NDArray[np.float32]
    actions: NDArray[np.float32]
    base: NDArray[np.float32] | None
    weights: NDArray[np.float32]
    rollout: Rollout


class _ObservationLogger:
    """Replays fixed actions and logs the observations (and a base law's actions)."""

    def __init__(self, actions: ArrayLike, residual: Any, obs_log: list[FloatArray],
                 base_log: list[FloatArray]) -> None:
        self.replay = ReplayController(actions)
        self.residual = residual
        self.obs_log, self.base_log = obs_log, base_log

    def __call__(self, obs: ArrayLike, config_index: ArrayLike | None = None) -> FloatArray:
        o = np.asarray(obs, dtype=np.float32)
        if self.residual is not None:
            b = self.residual.base_action(o, config_index)
            self.base_log.append(b)
            o = self.residual.augment(o, b)  # [o, (severity,) a_base]
        self.obs_log.append(o.copy())
        return self.replay(obs, config_index)

    def reset(self, mask: ArrayLike | None = None) -> None:
        self.replay.reset(mask)
        if self.residual is not None:
            self.residual.reset(mask)


def record_observations(task: RideTask | str, actions: ArrayLike, scenarios: Scenarios, *,
                        full_state: bool = True, observation_version: int = 1,
                        residual: Mapping[str, Any] | None = None) -> ImitationData:
    """Replay ``actions`` (n_episodes, n_steps, n_act) on ``scenarios`` through the
    environment of ``task`` and log what a policy observes.

    Args:
        task: the policy's task (e.g. ``AllDampersPreview``: the same physics as the
            ``AllDampers`` oracle, with the preview observation).
        full_state, observation_version: the observation (as the env's).
        residual: ``{family, params, scale}`` of a residual policy
            (:mod:`ride_env_agents.residual`):
            the base action on each observation is logged and appended to it.
    """
    obs_log: list[FloatArray] = []
    base_log: list[FloatArray] = []
    a = np.asarray(actions, dtype=np.float32)

    def build(core: RideBatch) -> _ObservationLogger:
        res = None
        if residual:
            from ride_env_agents.residual import ResidualAction

            res = ResidualAction(core, residual)
        return _ObservationLogger(a, res, obs_log, base_log)

    spec = ControllerSpec("replay", build, full_state=full_state, kind="reference",
                          observation_version=observation_version)
    task = make_task(task) if isinstance(task, str) else task
    elements = [d.element for d in task.dampers]
    r = rollout(task, spec, scenarios, record=[f"{e}_stroke_rate" for e in elements])
    rate = np.stack([r.recordings[f"{e}_stroke_rate"] for e in elements], axis=2)
    n, n_samples, n_act = rate.shape
    w = (rate.reshape(n, n_samples // task.steps_per_action, task.steps_per_action, n_act)
         ** 2).mean(axis=2)
    w = (w / np.maximum(w.mean(axis=(0, 1), keepdims=True), 1e-12)).astype(np.float32)
    obs = np.stack(obs_log, axis=1).astype(np.float32)  # augmented by the residual
    base = np.stack(base_log, axis=1).astype(np.float32) if residual else None
    return ImitationData(obs, a[:, :obs.shape[1]], base, w, r)


def rate_map(task: RideTask | str, stroke: bool = False) -> FloatArray:
    """(n_act, obs_dim) matrix G with Δ̇ = G·o (m/s): each damper's stroke rate from the
    task's version-1 observation ``o``, un-scaled; ``stroke``: the map of the stroke Δ (m)
    instead.

    Full state (``task.full_state``): from the velocity (displacement) entries, the damper
    geometry averaged over the trailer loads, which the observation does not report.
    Sensors (``full_state=False``): the measured ``<element>_stroke_rate``
    (``<element>_stroke``) entry itself times its scale (noise included: what the truck's
    controller divides by, as the LQGs do)."""
    from ride_env.model import N_DOF
    from ride_env_agents.iso_lqr import ClippedISOLQR

    task = make_task(task) if isinstance(task, str) else task
    if not task.full_state:
        if task.observation_version < 1:
            raise ValueError(f"rate_map reads the version-1 observation; task {task.name!r} "
                             f"has observation_version={task.observation_version}")
        core = RideBatch(make_task(task, vehicles=()), 1)
        names = [r.name for r in core.obs_table]
        G = np.zeros((core.n_act, core.obs_dim))
        for j, d in enumerate(task.dampers):
            i = names.index(f"{d.element}_stroke" if stroke else f"{d.element}_stroke_rate")
            G[j, i] = core.obs_table[i].scale
        return G
    core = RideBatch(make_task(task, full_state=True, observation_version=1, vehicles=()), 1)
    law = ClippedISOLQR(core)
    g = law._g.mean(axis=0)  # (m, 15)
    G = np.zeros((core.n_act, core.obs_dim))
    part = slice(0, N_DOF) if stroke else slice(N_DOF, 2 * N_DOF)
    G[:, law._sel[part]] = g * law._scale[part]
    return G


def __getattr__(name: str) -> Any:  # pickled models name ride_env_agents.imitation.ForcePolicy
    if name == "ForcePolicy":
        return force_policy_class()
    raise AttributeError(name)


def build_model(config: Any, force: bool = False) -> tuple[Any, Any]:
    """An untrained SB3 model and a ``VecNormalize`` of a
    :class:`~ride_env_agents.train.TrainConfig` (its env, env_kwargs, residual, normalize,
    policy_kwargs and hyperparams), on a one-member env (the model needs the spaces).
    ``force``: the :func:`force_policy_class` policy instead of ``config.policy``."""
    import torch
    from stable_baselines3.common.vec_env import VecNormalize

    from ride_env.envs.sb3 import RideSB3VecEnv
    from ride_env_agents.train import _algo_class, _sb3_kwargs, _wrap

    torch.set_num_threads(1)
    task = config.make_task()
    venv = _wrap(RideSB3VecEnv(1, task, seed=config.seed), config)
    n = config.normalize
    vn = VecNormalize(venv, norm_obs=n.norm_obs, norm_reward=n.norm_reward,
                      clip_obs=n.clip_obs, gamma=n.gamma)
    hp, pk, device = _sb3_kwargs(config, len(task.dampers))
    policy = force_policy_class() if force else config.policy
    model = _algo_class(config.algo)(policy, vn, policy_kwargs=pk, seed=config.seed,
                                     verbose=0, device=device, **hp)
    return model, vn


@dataclasses.dataclass
class FitHistory:
    """Per-epoch mean training and held-back loss (the module docstring's loss), wall
    clock (s) and the epoch of the lowest held-back loss (whose weights are kept)."""

    train_loss: list[float]
    val_loss: list[float]
    wall_s: float
    best_epoch: int


def _loss(pred: Any, target: Any, base: Any, weight: Any, _sw: Any, _ow: Any,
          scale: float) -> Any:
    import torch

    a_hat = base + scale * pred
    err = a_hat - target
    free = ((target >= _SATURATED) & (a_hat > target)) | ((target <= -_SATURATED)
                                                           & (a_hat < target))
    err = torch.where(free, torch.zeros_like(err), err)
    over = torch.relu(pred.abs() - 1.0)
    return (weight * err * err + over * over).mean()


def _force_loss(pred: Any, target: Any, side: Any, weight: Any, sw: Any, ow: Any,
                _scale: float) -> Any:
    """Force-space loss: (f̂ − f*)² with f̂ = ``weight`` (a residual base's force) +
    ``pred``, one-sided (only f̂ short of f* on ``side``) where the target coefficient
    is saturated (``side`` = ±1; 0: interior), times the sample weights ``sw``, and
    times 1 + |ow| where f̂ is softer than f* (err·ow < 0; ``ow`` = k·sign(Δ̇) near an end
    stop while the stroke moves outward, else 0: :func:`fit_policy`'s end_stop_weight)."""
    import torch

    err = pred + weight - target  # weight: the residual base's force (0 without)
    short = torch.relu(-side * err)
    soft = 1.0 + torch.where(err * ow < 0, ow.abs(), torch.zeros_like(ow))
    return (sw * soft * torch.where(side == 0, err * err, short * short)).mean()


def fit_policy(model: Any, vecnormalize: Any, obs: ArrayLike, target: ArrayLike, *,
               base: ArrayLike | None = None, weights: ArrayLike | None = None,
               scale: float = 1.0, epochs: int = 30,
               batch_size: int = 1024, learning_rate: float = 1e-3,
               holdout_episodes: int = 0, seed: int = 0,
               task: RideTask | str | None = None, stroke_weight: float = 0.0,
               end_stop_weight: float = 0.0, end_stop_from: float = 0.7,
               log: Callable[[str], None] | None = None) -> FitHistory:
    """Regress the deterministic action of ``model``'s policy on ``target``.

    Args:
        obs: (n_episodes, n_steps, obs_dim) observations (as the policy receives them,
            before normalisation); their mean and variance become ``vecnormalize``'s
            frozen statistics.
        target: (n_episodes, n_steps, n_act) commands in [−1, 1].
        base, scale: a residual policy's base actions (same shape as ``target``) and
            scale (the module docstring's loss); None: no residual.
        epochs, batch_size, learning_rate: Adam on the actor (shared feature extractor,
            actor MLP and action head); the learning rate decays linearly to a tenth.
        holdout_episodes: the last episodes held back for the loss whose best epoch is
            kept (0: the last epoch is kept).
        task: the task (needed by a :func:`force_policy_class` policy: its stroke-rate
            map and damper ranges). Such a policy is fitted in force space: its output f̂
            on the force c*·Δ̇ of the target's coefficient c* (units of ``force_scale``,
            each damper's RMS target force, so that every damper counts alike),
            one-sided where the target is saturated; ``weights`` are not used; with
            ``base``, the network learns the force beyond the base action's.
        stroke_weight: force policies only: sample weight 1 + k·(|Δ|/limit)² per damper
            (Δ its stroke), so that the oracle's behaviour near the end stops counts more.
        end_stop_weight, end_stop_from: force policies only: a one-sided weight near the
            end stops: where |Δ| is beyond ``end_stop_from`` × the usable stroke and moving
            outward (Δ·Δ̇ > 0), a force softer than the oracle's (less dissipation, more
            stroke) costs 1 + ``end_stop_weight`` times as much as a stiffer one, so that
            the clone's errors there spend no stroke.
    """
    import torch

    torch.set_num_threads(1)
    torch.manual_seed(seed)
    o = np.asarray(obs, dtype=np.float32)
    t = np.asarray(target, dtype=np.float32)
    if o.ndim != 3 or t.shape[:2] != o.shape[:2]:
        raise ValueError(f"obs (n, steps, d) and target (n, steps, n_act) must agree, got "
                         f"{o.shape} and {t.shape}")
    b = np.zeros_like(t) if base is None else np.asarray(base, dtype=np.float32)
    w = np.ones_like(t) if weights is None else np.asarray(weights, dtype=np.float32)
    n_ep = o.shape[0]
    n_tr = n_ep - int(holdout_episodes)
    if n_tr < 1:
        raise ValueError(f"holdout_episodes={holdout_episodes} leaves no training episode")
    flat = o[:n_tr].reshape(-1, o.shape[2]).astype(np.float64)
    rms = vecnormalize.obs_rms
    rms.mean = flat.mean(axis=0)
    rms.var = flat.var(axis=0)
    rms.count = float(flat.shape[0])
    vecnormalize.training = False


    sw = np.ones_like(t)  # sample weights of the force loss
    ow = np.zeros_like(t)  # one-sided end-stop weights (signed by the stroke rate)
    pol = model.policy
    force = isinstance(pol, force_policy_class())
    loss_fn = _loss
    if force:
        if task is None:
            raise ValueError("a force policy needs the task")
        task = make_task(task) if isinstance(task, str) else task
        G = np.zeros((t.shape[2], o.shape[2]))
        G_env = rate_map(task)
        G[:, :G_env.shape[1]] = G_env
        rate = o.astype(np.float64) @ G.T  # (n_ep, steps, n_act), m/s
        c_min = np.array([d.c_min_N_s_per_m for d in task.dampers])
        c_max = np.array([d.c_max_N_s_per_m for d in task.dampers])
        c_star = c_min + 0.5 * (t.astype(np.float64) + 1.0) * (c_max - c_min)
        f_scale = np.sqrt(((c_star * rate)[:n_tr] ** 2).mean(axis=(0, 1)))  # RMS force (N)
        sigma = np.sqrt(rms.var + vecnormalize.epsilon)
        with torch.no_grad():
            pol.rate_w.copy_(torch.as_tensor(G * sigma[None, :]))
            pol.rate_b.copy_(torch.as_tensor(G @ rms.mean))
            pol.c_min.copy_(torch.as_tensor(c_min))
            pol.c_max.copy_(torch.as_tensor(c_max))
            pol.force_scale.copy_(torch.as_tensor(f_scale))
            S = np.zeros_like(G)
            S[:, :G_env.shape[1]] = rate_map(task, stroke=True)
            pol.stroke_w.copy_(torch.as_tensor(S * sigma[None, :]))
            pol.stroke_b.copy_(torch.as_tensor(S @ rms.mean))
            pol.stroke_limit.copy_(torch.as_tensor([d.stroke_limit_m for d in task.dampers]))
            if base is not None:  # the base action: the observation's last n_act entries
                n_a, d_o = t.shape[2], o.shape[2]
                Bw = np.zeros((n_a, d_o))
                Bw[np.arange(n_a), d_o - n_a + np.arange(n_a)] = sigma[d_o - n_a:]
                pol.base_w.copy_(torch.as_tensor(Bw))
                pol.base_b.copy_(torch.as_tensor(rms.mean[d_o - n_a:]))
                pol.residual_scale.fill_(float(scale))
        f_star = c_star * rate / f_scale
        if base is not None:
            c_b = c_min + 0.5 * (b.astype(np.float64) + 1.0) * (c_max - c_min)
            w = (c_b * rate / f_scale).astype(np.float32)  # the base force, added to f̂
        else:
            w = np.zeros_like(t)
        if stroke_weight > 0.0:
            lim = np.array([d.stroke_limit_m for d in task.dampers])
            u = np.abs(o.astype(np.float64) @ S.T) / lim
            sw = (1.0 + stroke_weight * u * u).astype(np.float32)
        sgn = np.sign(rate)
        if end_stop_weight > 0.0:
            lim = np.array([d.stroke_limit_m for d in task.dampers])
            stroke = o.astype(np.float64) @ S.T  # m
            out_ = (np.abs(stroke) > end_stop_from * lim) & (stroke * rate > 0)
            ow = (float(end_stop_weight) * out_ * sgn).astype(np.float32)
        side = np.where(t >= _SATURATED, sgn, np.where(t <= -_SATURATED, -sgn, 0.0))
        t = f_star.astype(np.float32)  # the targets become forces
        b = side.astype(np.float32)    # ... and "base" the saturation side
        loss_fn = _force_loss

    def tensors(sl: slice) -> tuple[Any, ...]:
        x = vecnormalize.normalize_obs(o[sl].reshape(-1, o.shape[2])).astype(np.float32)
        return (torch.as_tensor(x), *(torch.as_tensor(v[sl].reshape(-1, t.shape[2]))
                                      for v in (t, b, w, sw, ow)))

    x_tr, y_tr, b_tr, w_tr, sw_tr, ow_tr = tensors(slice(0, n_tr))
    val = tensors(slice(n_tr, n_ep)) if holdout_episodes else None
    pol.set_training_mode(True)

    def actor(x: Any) -> Any:
        feats = pol.extract_features(x, pol.pi_features_extractor)
        return pol.action_net(pol.mlp_extractor.forward_actor(feats))

    params = (list(pol.pi_features_extractor.parameters())
              + list(pol.mlp_extractor.policy_net.parameters())
              + list(pol.action_net.parameters()))
    opt = torch.optim.Adam(params, lr=learning_rate)
    sched = torch.optim.lr_scheduler.LambdaLR(
        opt, lambda e: 1.0 - 0.9 * e / max(int(epochs) - 1, 1))
    gen = torch.Generator().manual_seed(seed)
    hist_tr: list[float] = []
    hist_val: list[float] = []
    best = (float("inf"), -1, None)
    t0 = time.perf_counter()
    for ep in range(int(epochs)):
        perm = torch.randperm(x_tr.shape[0], generator=gen)
        tot = 0.0
        for i in range(0, x_tr.shape[0], int(batch_size)):
            idx = perm[i:i + int(batch_size)]
            loss = loss_fn(actor(x_tr[idx]), y_tr[idx], b_tr[idx], w_tr[idx], sw_tr[idx],
                           ow_tr[idx], scale)
            opt.zero_grad()
            loss.backward()
            opt.step()
            tot += float(loss.detach()) * idx.numel()
        sched.step()
        hist_tr.append(tot / x_tr.shape[0])
        if val is not None:
            with torch.no_grad():
                hist_val.append(float(loss_fn(actor(val[0]), *val[1:], scale)))
        score = hist_val[-1] if val is not None else -ep
        if score < best[0]:
            best = (score, ep, copy.deepcopy(pol.state_dict()))
        if log is not None:
            log(f"epoch {ep + 1}/{epochs}: train loss {hist_tr[-1]:.5f}"
                + (f", held-back {hist_val[-1]:.5f}" if val is not None else ""))
    if best[2] is not None:
        pol.load_state_dict(best[2])
    pol.set_training_mode(False)
    return FitHistory(hist_tr, hist_val, time.perf_counter() - t0, best[1])


def save_policy(out_dir: str | Path, model: Any, vecnormalize: Any, config: Any,
                meta: Mapping[str, Any] | None = None) -> Path:
    """Write a policy directory (``policy.json``, ``policy.safetensors``,
    ``vecnormalize.json``: :mod:`ride_env_agents.policies`' format, nothing pickled; with
    ``train_config.yaml`` and ``meta.json``) that :func:`ride_env_agents.policies.policy_spec`
    loads. Call it again after changing the policy (e.g. its ``alpha``)."""
    from ride_env._io import atomic_write_json, atomic_write_text
    from ride_env_agents.policies import save_policy_files

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    save_policy_files(out, model.policy, vecnormalize, algo=config.algo,
                      env_kwargs=config.env_kwargs, residual=config.residual)
    atomic_write_text(out / "train_config.yaml", config.to_yaml())
    if meta is not None or not (out / "meta.json").exists():
        atomic_write_json(out / "meta.json", dict(meta or {}))
    return out


def set_policy_alpha(policy_dir: str | Path, alpha: float | Sequence[float]) -> None:
    """Replace the ``alpha`` of a saved force policy (``policy.safetensors``; a scalar or
    one value per damper: the share of the network's force added to the residual base's),
    written atomically; refits nothing."""
    import torch
    from safetensors.torch import load_file, save_file

    wf = Path(policy_dir) / "policy.safetensors"
    state = load_file(wf, device="cpu")
    if "alpha" not in state:
        raise ValueError(f"{wf}: no 'alpha' tensor (not a force policy)")
    a = torch.as_tensor(alpha, dtype=state["alpha"].dtype)
    n_act = state["c_min"].shape[0]
    if a.ndim > 1 or (a.ndim == 1 and a.shape[0] != n_act) or not torch.isfinite(a).all():
        raise ValueError(f"alpha={alpha!r}: a finite number or {n_act} of them (one per "
                         f"damper)")
    state["alpha"] = a
    tmp = wf.with_name(wf.name + ".tmp")
    save_file(state, str(tmp))
    tmp.replace(wf)
