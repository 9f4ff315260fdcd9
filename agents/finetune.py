"""Fine-tuning a learned policy from the reward: PPO anchored to the policy it starts from.

A student or clone of the oracle (:mod:`ride_env_agents.imitation`) is a deterministic
policy that imitates a teacher. Fine-tuning improves it with the environment's reward
alone (issue 23, item 4; issue 21's sensor students): PPO (Schulman et al. 2017) from the
policy's own weights, with a Gaussian exploration of fixed width σ around its action and a
behaviour-cloning anchor that keeps it near the policy it started from wherever the reward
says nothing,

    L = L_PPO + c_bc · KL(π_θ(·|o) ‖ π_0(·|o)) = L_PPO + c_bc · Σ_j (μ_θ,j(o) − μ_0,j(o))² / (2σ_j²)

(π_0 the frozen starting policy, both Gaussians of the same fixed width σ; averaged over
the minibatch's observations, the states the fine-tuned policy visits: the anchor holds
where it goes, not where the teacher went). The teacher is not consulted again: the
improvement comes from the reward.

- **Force space.** The students' and clones' force policy
  (:func:`ride_env_agents.force_policy.force_policy_class`) turns its network's desired
  force f into the command c = f/Δ̇ clipped to the damper's range, with Δ̇ a measured
  stroke rate that crosses zero. A Gaussian on that command is ill-conditioned: its mean
  does not move where the command saturates and moves without bound where Δ̇ is small,
  so PPO's probability ratios explode (measured on the AllDampers student with the
  exploration on the command, learning rate 3e-4: an approximate KL of 2–6 per update and
  half of the samples clipped; the critic's explained variance stayed near 0) and an
  anchor on the command does not bring a perturbed student back under Adam.
  Such a policy is therefore trained in **force space**
  (:func:`force_space_policy_class`): the Gaussian is over the network's force α·f_net
  (units of ``force_scale``), and an env wrapper (:func:`force_action_wrapper`) makes the
  command from the sampled force with the policy's own arithmetic
  (:meth:`action_of_force`), so the noise-free force is the policy's own action exactly.
  σ is then in units of ``force_scale``. For an SB3 ``MlpPolicy`` the Gaussian is the
  policy's own.
- **Critic warm-up.** A cloned policy has no value function. For the first
  ``critic_warmup_rollouts`` rollouts only the critic is trained (the loss is the value
  loss alone), so that the first policy updates use advantages of a fitted critic.
- **Fixed exploration.** ``log_std`` is set to ``log(σ)`` and not trained: an entropy that
  grows spends stroke that the deterministic policy does not (issue 23's PPO residuals),
  and a fixed σ keeps the KL anchor's scale fixed.
- **Selection.** Every ``eval_every_rollouts`` rollouts the deterministic policy is rolled
  out on a selection cell (by default validation roads × the ``fleet_validation``
  vehicles with the datasheet sensor noise, the cell the students were chosen on: never
  the held-out roads or vehicles); the policy kept is the best target metric among those
  within ``exceedance_limit`` (the starting policy is the first candidate, so fine-tuning
  never returns a policy worse on that cell than the one it started from).
- **Observations and residual.** The env is the policy's own (its ``env_kwargs`` and
  residual base, :class:`ride_env_agents.residual.ResidualVecEnv`) with the policy's frozen
  observation normalisation; rewards are scaled by a running VecNormalize (``norm_obs``
  off), as in training.
- **Checkpoints.** Every selection writes ``checkpoint/`` (the policy's weights as
  safetensors, Adam's state as tensors read back with ``torch.load(weights_only=True)``,
  the counters and the reward normaliser's statistics in ``state.json``: nothing a
  resume reads can run code; written atomically, ``state.json`` last) and the
  best policy in the pickle-free format (:mod:`ride_env_agents.policies`), so an
  interrupted run resumes where its last checkpoint stood and loses at most one selection
  interval.

:func:`finetune` runs it; ``scripts/finetune_student.py`` is the command line.
"""

from __future__ import annotations

import copy
import dataclasses
import json
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ride_env._io import atomic_write_bytes, atomic_write_json, short_repr
from ride_env_agents.force_policy import force_policy_class

__all__ = ["FinetuneConfig", "anchored_ppo_class", "build_model", "deployable", "finetune",
           "fix_exploration", "force_action_wrapper", "force_space_policy_class",
           "training_env"]


@dataclass(frozen=True)
class FinetuneConfig:
    """Settings of :func:`finetune` (every field checked by :meth:`check`).

    Attributes:
        timesteps: env steps of training (after the warm-up, which counts too).
        n_envs: parallel environments (one batch).
        n_steps: steps per env per rollout (a rollout is ``n_envs × n_steps`` steps).
        batch_size: PPO minibatch size.
        n_epochs: PPO epochs per rollout.
        learning_rate: Adam step size of actor and critic.
        gamma: discount per control step; gae_lambda: GAE's λ.
        clip_range: PPO's ratio clip.
        exploration_std: σ of the Gaussian exploration in the policy's action units (for a
            residual policy: residual units, ``a = a_base + scale·residual``): one value,
            or one per damper (a damper whose stroke binds can be explored less).
        bc_coef: c_bc of the KL anchor (0: plain PPO from the policy's weights).
        critic_warmup_rollouts: rollouts that train only the critic.
        eval_every_rollouts: rollouts between two selections.
        eval_episodes: episodes of the selection cell.
        exceedance_limit: the selection's stroke limit (max over dampers of the fraction
            of time beyond the usable stroke; the benchmark's rule is 0.005).
        eval_split: the fleet split of the selection cell (``validation``); the training
            vehicles are the ``train`` split.
        seed: seed of the training envs (members get ``seed + i``) and of torch.
        stroke_penalty_weight: the env's stroke penalty weight during fine-tuning (None:
            the policy's ``env_kwargs``; 0 leaves the stroke to the constraint).
        constraint_limit: > 0: the stroke rule as a Lagrangian constraint of the training
            reward (:mod:`ride_env_agents.constrained`: r − λ·s·c, with c the step's
            fraction of samples beyond the usable stroke, λ by dual ascent after every
            rollout towards a mean cost of ``constraint_limit``); 0: off (the env's own
            stroke penalty only).
        lambda_init, lambda_lr, cost_scale: λ's start, its dual-ascent rate and s (reward
            units per unit of exceedance fraction).
    """

    # the defaults: the settings of runs A6 and B3 (docs/BENCHMARKS.md, "fine-tuning
    # students and clones from the reward")
    timesteps: int = 1_000_000
    n_envs: int = 32
    n_steps: int = 256
    batch_size: int = 2048
    n_epochs: int = 10
    learning_rate: float = 1e-4
    gamma: float = 0.98
    gae_lambda: float = 0.95
    clip_range: float = 0.2
    exploration_std: float | tuple[float, ...] = 0.05
    bc_coef: float = 0.05
    critic_warmup_rollouts: int = 4
    eval_every_rollouts: int = 8
    eval_episodes: int = 30
    exceedance_limit: float = 0.004
    eval_split: str = "validation"
    seed: int = 0
    stroke_penalty_weight: float | None = None
    constraint_limit: float = 0.0
    lambda_init: float = 0.0
    lambda_lr: float = 0.05
    cost_scale: float = 100.0

    def check(self) -> FinetuneConfig:
        """Return self, or raise ``ValueError`` naming the bad field and what is allowed."""
        ints = {"timesteps": 1, "n_envs": 1, "n_steps": 2, "batch_size": 2, "n_epochs": 1,
                "critic_warmup_rollouts": 0, "eval_every_rollouts": 1, "eval_episodes": 2,
                "seed": 0}
        for k, lo in ints.items():
            v = getattr(self, k)
            if isinstance(v, bool) or not isinstance(v, int) or v < lo:
                raise ValueError(f"finetune.{k}={short_repr(v)} is not allowed; must be an "
                                 f"integer >= {lo}")
        floats = {"learning_rate": (0.0, 1.0), "gamma": (0.0, 1.0), "gae_lambda": (0.0, 1.0),
                  "clip_range": (0.0, 1.0),
                  "exceedance_limit": (0.0, 1.0)}
        for k, (lo, hi) in floats.items():
            v = getattr(self, k)
            if isinstance(v, bool) or not isinstance(v, int | float) or not lo < v <= hi:
                raise ValueError(f"finetune.{k}={short_repr(v)} is not allowed; must be in "
                                 f"({lo}, {hi}]")
        stds = np.atleast_1d(np.asarray(self.exploration_std, dtype=object))
        if stds.ndim != 1 or not all(
                not isinstance(v, bool) and isinstance(v, int | float) and 0.0 < v <= 1.0
                for v in stds):
            raise ValueError(f"finetune.exploration_std={short_repr(self.exploration_std)} is "
                             f"not allowed; must be a number in (0, 1] or one per damper")
        for k in ("constraint_limit", "lambda_init", "lambda_lr", "cost_scale",
                  "stroke_penalty_weight"):
            v = getattr(self, k)
            if k == "stroke_penalty_weight" and v is None:
                continue
            if isinstance(v, bool) or not isinstance(v, int | float) or not (
                    np.isfinite(v) and v >= 0):
                raise ValueError(f"finetune.{k}={short_repr(v)} is not allowed; must be a "
                                 f"number >= 0")
        if self.constraint_limit >= 1.0:
            raise ValueError(f"finetune.constraint_limit={short_repr(self.constraint_limit)} "
                             f"is not allowed; must be in [0, 1) (0: off)")
        if (isinstance(self.bc_coef, bool) or not isinstance(self.bc_coef, int | float)
                or not np.isfinite(self.bc_coef) or self.bc_coef < 0):
            raise ValueError(f"finetune.bc_coef={short_repr(self.bc_coef)} is not allowed; "
                             f"must be a number >= 0")
        if self.batch_size > self.n_envs * self.n_steps:
            raise ValueError(f"finetune.batch_size={self.batch_size} is larger than a rollout "
                             f"(n_envs × n_steps = {self.n_envs * self.n_steps})")
        if self.eval_split not in ("train", "validation"):
            raise ValueError(f"finetune.eval_split={short_repr(self.eval_split)} is not "
                             f"allowed; allowed: train, validation (the held-out vehicles "
                             f"stay held out)")
        return self


_ANCHORED: type | None = None
_FORCE_SPACE: type | None = None
#: the policy constructor's parameters passed on (PPO sets the others itself)
_POLICY_KWARGS = ("net_arch", "activation_fn", "ortho_init", "normalize_images",
                  "features_extractor_class", "features_extractor_kwargs")


def anchored_ppo_class() -> type:
    """SB3's ``PPO`` with the KL anchor and the critic warm-up (module docstring); defined
    on first use (imports torch and SB3)."""
    global _ANCHORED
    if _ANCHORED is None:
        _ANCHORED = _make_anchored()
    return _ANCHORED


def _make_anchored() -> type:
    import torch as th
    from stable_baselines3 import PPO
    from stable_baselines3.common.utils import explained_variance
    from torch.nn import functional as F

    class AnchoredPPO(PPO):
        """PPO whose loss adds ``bc_coef`` × KL(π_θ ‖ π_0) and whose first
        ``critic_warmup_rollouts`` updates train the critic only."""

        def __init__(self, *args: Any, bc_coef: float = 0.0, critic_warmup_rollouts: int = 0,
                     **kwargs: Any) -> None:
            super().__init__(*args, **kwargs)
            self.bc_coef = float(bc_coef)
            self.critic_warmup_rollouts = int(critic_warmup_rollouts)
            self.rollouts_trained = 0
            self.reference: Any = None

        def set_reference(self, policy: Any) -> None:
            """Freeze a copy of ``policy`` as π_0 (call after loading the start weights)."""
            ref = copy.deepcopy(policy)
            ref.set_training_mode(False)
            for p in ref.parameters():
                p.requires_grad_(False)
            self.reference = ref

        def anchor(self, obs: Any) -> Any:
            """The anchor on observations ``obs`` (n, obs_dim), with its gradient:
            KL(π_θ ‖ π_0) = Σ_j (μ_θ,j − μ_0,j)² / (2σ_j²) of the two Gaussians (one width
            σ), averaged over ``obs``."""
            var = th.exp(2.0 * self.policy.log_std.detach())
            y = self.policy.get_distribution(obs).distribution.mean
            with th.no_grad():
                y0 = self.reference.get_distribution(obs).distribution.mean
            return ((y - y0) ** 2 / (2.0 * var)).sum(dim=1).mean()

        def train(self) -> None:
            # SB3 2.x's PPO.train, plus the anchor and the warm-up (marked "anchor"); no
            # target_kl early stop and no value clipping (FinetuneConfig sets neither)
            self.policy.set_training_mode(True)
            self._update_learning_rate(self.policy.optimizer)
            clip_range = self.clip_range(self._current_progress_remaining)  # type: ignore[operator]
            warm = self.rollouts_trained < self.critic_warmup_rollouts  # anchor
            pg_losses, value_losses, bc_losses, clip_fractions = [], [], [], []
            approx_kl_divs: list[float] = []
            for _ in range(self.n_epochs):
                for data in self.rollout_buffer.get(self.batch_size):
                    values, log_prob, _entropy = self.policy.evaluate_actions(
                        data.observations, data.actions)
                    values = values.flatten()
                    value_loss = F.mse_loss(data.returns, values)
                    value_losses.append(value_loss.item())
                    if warm:  # anchor: the critic alone
                        loss = self.vf_coef * value_loss
                    else:
                        adv = data.advantages
                        if self.normalize_advantage and len(adv) > 1:
                            adv = (adv - adv.mean()) / (adv.std() + 1e-8)
                        ratio = th.exp(log_prob - data.old_log_prob)
                        policy_loss = -th.min(adv * ratio, adv * th.clamp(
                            ratio, 1 - clip_range, 1 + clip_range)).mean()
                        pg_losses.append(policy_loss.item())
                        clip_fractions.append(
                            th.mean((th.abs(ratio - 1) > clip_range).float()).item())
                        loss = policy_loss + self.vf_coef * value_loss
                        if self.bc_coef > 0 and self.reference is not None:  # anchor
                            bc = self.anchor(data.observations)
                            bc_losses.append(bc.item())
                            loss = loss + self.bc_coef * bc
                        with th.no_grad():
                            log_ratio = log_prob - data.old_log_prob
                            approx_kl_divs.append(
                                float(th.mean((th.exp(log_ratio) - 1) - log_ratio)))
                    self.policy.optimizer.zero_grad()
                    loss.backward()
                    th.nn.utils.clip_grad_norm_(self.policy.parameters(), self.max_grad_norm)
                    self.policy.optimizer.step()
                self._n_updates += 1
            self.rollouts_trained += 1
            ev = explained_variance(self.rollout_buffer.values.flatten(),
                                    self.rollout_buffer.returns.flatten())
            self.logger.record("train/value_loss", np.mean(value_losses))
            self.logger.record("train/explained_variance", ev)
            self.logger.record("train/critic_warmup", int(warm))
            if pg_losses:
                self.logger.record("train/policy_gradient_loss", np.mean(pg_losses))
                self.logger.record("train/clip_fraction", np.mean(clip_fractions))
                self.logger.record("train/approx_kl", np.mean(approx_kl_divs))
            if bc_losses:
                self.logger.record("train/bc_kl", np.mean(bc_losses))
            self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
            # written now (SB3 writes an update's scalars only at the next rollout's dump,
            # so the last update of a run would be lost)
            self.logger.dump(self.num_timesteps)

    return AnchoredPPO


def build_model(files: Any, venv: Any, config: FinetuneConfig) -> Any:
    """An :func:`anchored_ppo_class` model on ``venv`` whose actor (weights and buffers) is
    the loaded policy ``files``' (:class:`ride_env_agents.policies.PolicyFiles`), with a fresh
    critic, ``log_std`` fixed at log(``exploration_std``) and π_0 = the policy."""
    from ride_env_agents.policies import _decode_kwargs

    cfg = config.check()
    cls = files.policy_class
    kwargs = {k: v for k, v in _decode_kwargs(cls, files.meta["policy_kwargs"],
                                              str(files.path)).items()
              if k in _POLICY_KWARGS}
    if cls is force_policy_class():
        cls = force_space_policy_class()
    kwargs["log_std_init"] = float(np.log(np.mean(cfg.exploration_std)))
    model = anchored_ppo_class()(
        cls, venv, policy_kwargs=kwargs, learning_rate=cfg.learning_rate,
        n_steps=cfg.n_steps, batch_size=cfg.batch_size, n_epochs=cfg.n_epochs,
        gamma=cfg.gamma, gae_lambda=cfg.gae_lambda, clip_range=cfg.clip_range, ent_coef=0.0,
        seed=cfg.seed, device="cpu", verbose=0, bc_coef=cfg.bc_coef,
        critic_warmup_rollouts=cfg.critic_warmup_rollouts)
    own = model.policy.state_dict()
    # the start's actor (weights and buffers); the critic's layers stay fresh
    own.update({k: v for k, v in files.model.state_dict().items()
                if not (k.startswith("mlp_extractor.value_net") or k.startswith("value_net")
                        or k == "log_std")})
    model.policy.load_state_dict(own)
    model.set_reference(model.policy)
    fix_exploration(model, cfg.exploration_std)
    return model


def force_space_policy_class() -> type:
    """The students' force policy (:func:`ride_env_agents.force_policy.force_policy_class`)
    for training from the reward: its Gaussian is over the network's desired force
    (α·``action_net``, units of ``force_scale``), and the env's wrapper
    (:func:`force_action_wrapper`) turns the sampled force into the command with the
    policy's own arithmetic. Same weights and buffers as the force policy (a state dict
    loads into either); defined on first use."""
    global _FORCE_SPACE
    if _FORCE_SPACE is None:
        base = force_policy_class()

        class ForceSpacePolicy(base):  # type: ignore[misc, valid-type]
            def _get_action_dist_from_latent(self, latent_pi: Any) -> Any:
                return self.action_dist.proba_distribution(
                    self.alpha * self.action_net(latent_pi), self.log_std)

        ForceSpacePolicy.__qualname__ = "ForceSpacePolicy"
        _FORCE_SPACE = ForceSpacePolicy
    return _FORCE_SPACE


def force_action_wrapper(venv: Any, policy: Any) -> Any:
    """``venv`` (normalised observations, actions of ``policy``'s kind) whose actions are the
    network's desired forces instead: each step's force f becomes
    ``policy.action_of_force(x, f)`` on the last normalised observation x (the force
    policy's deterministic path with the network's force replaced by f, so f = the
    network's own force gives the policy's action exactly). Its action space is
    unbounded (Box ±1e6)."""
    import torch as th
    from gymnasium import spaces
    from stable_baselines3.common.vec_env import VecEnvWrapper

    n_act = int(venv.action_space.shape[0])
    space = spaces.Box(-1e6, 1e6, (n_act,), np.float32)

    class _ForceAction(VecEnvWrapper):
        def __init__(self) -> None:
            super().__init__(venv, action_space=space)
            self._x: Any = None

        def reset(self) -> Any:
            self._x = self.venv.reset()
            return self._x

        def step_async(self, actions: np.ndarray) -> None:
            if self._x is None:
                raise RuntimeError("reset the environment before stepping it")
            with th.no_grad():
                a = policy.action_of_force(th.as_tensor(np.asarray(self._x, np.float32)),
                                           th.as_tensor(np.asarray(actions, np.float32)))
            self.venv.step_async(a.numpy().astype(np.float32))

        def step_wait(self) -> tuple[Any, ...]:
            obs, rew, done, infos = self.venv.step_wait()
            self._x = obs
            return obs, rew, done, infos

    return _ForceAction()


def training_env(files: Any, task: Any, n_envs: int, seed: int,
                 constraint: Any = None, env_changes: Mapping[str, Any] | None = None) -> Any:
    """The training env of a policy's files (before the reward normaliser): the task's
    batched SB3 env with the policy's ``env_kwargs``, its residual base
    (:func:`ride_env_agents.residual.ResidualVecEnv`), the stroke cost of ``constraint``
    (:func:`ride_env_agents.constrained.StrokeCostVecEnv`, if given), the policy's frozen
    observation normalisation and, for a force policy, :func:`force_action_wrapper`;
    ``env_changes`` override ``env_kwargs`` entries (training-only fields: the reward)."""
    from ride_env.envs.sb3 import make_sb3_env
    from ride_env_agents.residual import ResidualVecEnv

    venv = make_sb3_env(task, n_envs, seed=seed, **{**files.env_kwargs, **(env_changes or {})})
    if files.residual:
        venv = ResidualVecEnv(venv, files.residual)
    if constraint is not None:
        from ride_env_agents.constrained import StrokeCostVecEnv

        venv = StrokeCostVecEnv(venv, constraint)
    venv = _frozen_obs_wrapper(venv, files.vecnormalize)
    if files.policy_class is force_policy_class():
        venv = force_action_wrapper(venv, files.model)
    return venv


def deployable(policy: Any, files: Any) -> Any:
    """The trained ``policy`` as the policy class of ``files`` (a force-space policy back as
    the force policy: same state dict), in evaluation mode."""
    if type(policy) is files.policy_class:
        return policy
    out = copy.deepcopy(files.model)
    out.load_state_dict(policy.state_dict())
    out.set_training_mode(False)
    return out


def fix_exploration(model: Any, std: float | tuple[float, ...]) -> None:
    """Set the policy's ``log_std`` (and π_0's: the anchor compares two Gaussians of one
    width) to log(``std``) (one value, or one per action) and stop training it."""
    import torch as th

    log_std = model.policy.log_std
    try:
        s = np.array(np.broadcast_to(np.log(np.asarray(std, dtype=np.float64)),
                                     tuple(log_std.shape)))
    except ValueError:
        raise ValueError(f"exploration_std={short_repr(std)}: one value or "
                         f"{log_std.shape[0]} (one per action)") from None
    with th.no_grad():
        log_std.copy_(th.as_tensor(s, dtype=log_std.dtype))
        if model.reference is not None:
            model.reference.log_std.copy_(th.as_tensor(s, dtype=log_std.dtype))
    model.policy.log_std.requires_grad_(False)


def _save_checkpoint(model: Any, ckpt: Path) -> dict[str, Any]:
    """Write the trained policy (``policy.safetensors``) and Adam's state
    (``optimizer.pt``, tensors and numbers only) into ``ckpt``; returns the counters and the
    reward normaliser's statistics for ``state.json``. Nothing here is a pickle of code."""
    import io

    import torch as th
    from safetensors.torch import save

    atomic_write_bytes(ckpt / "policy.safetensors", save(
        {k: v.detach().contiguous().clone() for k, v in model.policy.state_dict().items()}))
    buf = io.BytesIO()
    th.save(model.policy.optimizer.state_dict(), buf)
    atomic_write_bytes(ckpt / "optimizer.pt", buf.getvalue())
    r = model.get_vec_normalize_env().ret_rms
    return {"steps": int(model.num_timesteps), "n_updates": int(model._n_updates),
            "rollouts_trained": int(model.rollouts_trained),
            "ret_rms": {"mean": float(r.mean), "var": float(r.var), "count": float(r.count)}}


def _load_checkpoint(model: Any, ckpt: Path, state: Mapping[str, Any]) -> None:
    """Restore :func:`_save_checkpoint`'s files into a model built by :func:`build_model`
    (``torch.load(weights_only=True)``: tensors and plain values only)."""
    import torch as th
    from safetensors.torch import load_file

    model.policy.load_state_dict(load_file(ckpt / "policy.safetensors", device="cpu"))
    model.policy.optimizer.load_state_dict(
        th.load(ckpt / "optimizer.pt", map_location="cpu", weights_only=True))
    model.num_timesteps = int(state["steps"])
    model._n_updates = int(state["n_updates"])
    model.rollouts_trained = int(state["rollouts_trained"])
    r = model.get_vec_normalize_env().ret_rms
    r.mean, r.var, r.count = (np.float64(state["ret_rms"][k]) for k in ("mean", "var", "count"))


def _frozen_obs_wrapper(venv: Any, frozen: Any) -> Any:
    """``venv`` with observations (and terminal observations) normalised by the policy's
    frozen statistics (:class:`ride_env_agents.policies.FrozenNormalize`)."""
    from stable_baselines3.common.vec_env import VecEnvWrapper

    class _Frozen(VecEnvWrapper):
        def reset(self) -> Any:
            return frozen.normalize_obs(self.venv.reset())

        def step_async(self, actions: np.ndarray) -> None:
            self.venv.step_async(actions)

        def step_wait(self) -> tuple[Any, ...]:
            obs, rew, done, infos = self.venv.step_wait()
            for i in np.flatnonzero(done):
                t = infos[i].get("terminal_observation")
                if t is not None:
                    infos[i]["terminal_observation"] = frozen.normalize_obs(
                        np.asarray(t, dtype=np.float32)[None])[0]
            return frozen.normalize_obs(obs), rew, done, infos

    return _Frozen(venv)


def _spec_of(policy: Any, files: Any, label: str) -> Any:
    """A controller spec of the in-memory ``policy`` with the files' normalisation, residual
    and env_kwargs (evaluated like a loaded policy directory)."""
    from types import SimpleNamespace

    from ride_env_agents.policies import files_spec

    ns = SimpleNamespace(model=policy, vecnormalize=files.vecnormalize,
                         residual=files.residual, env_kwargs=files.env_kwargs, algo="ppo",
                         obs_dim=files.obs_dim, path=label)
    return files_spec(ns, label, label)


def finetune(policy_dir: str | Path, out_dir: str | Path, config: FinetuneConfig, *,
             task_name: str, information: str = "sensors", vehicles: str = "fleet",
             task_overrides: Mapping[str, Any] | None = None, resume: bool = False,
             progress: bool = True,
             log: Callable[[str], None] | None = print) -> dict[str, Any]:
    """Fine-tune the force policy in ``policy_dir`` (module docstring) into ``out_dir``.

    Args:
        policy_dir: a pickle-free policy directory (``ForcePolicy`` or an SB3
            ``MlpPolicy`` of PPO) whose ``env_kwargs`` and residual make its env.
        out_dir: the output folder: ``policy.json`` etc. (the kept policy),
            ``finetune.json`` (the selection history, the config, the start's and the
            kept policy's rows), ``logs/progress.csv`` (SB3's training scalars per
            rollout; a resumed run's in ``logs/resumed_at_<steps>/``), ``checkpoint/``.
        config: :class:`FinetuneConfig`.
        task_name: the task (``SeatDamper``, ``AllDampers``, ...).
        information, vehicles: the training and selection cells' information
            (``sensors``: the datasheet noise) and vehicles (``fleet``: training on the
            ``fleet_train`` vehicles, selection on ``config.eval_split``; ``nominal``).
        task_overrides: task fields changed in both cells (e.g. ``episode_s`` for a
            short test).
        resume: continue from ``out_dir/checkpoint`` (the run's own files).

    Returns the content of ``finetune.json``.
    """
    import torch as th
    from stable_baselines3.common.vec_env import VecNormalize

    from ride_env.envs.tasks import make_task
    from ride_env_agents.evaluation import cell_scenarios, cell_task, evaluate_rows, paired_change
    from ride_env_agents.policies import load_policy, save_policy_files

    cfg = config.check()
    say = log or (lambda s: None)
    files = load_policy(policy_dir)
    if files.algo != "ppo":
        raise ValueError(f"{policy_dir}: algo {files.algo!r}; fine-tuning takes a PPO policy "
                         f"(ForcePolicy or MlpPolicy)")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    ckpt = out / "checkpoint"
    if resume and not (ckpt / "state.json").is_file():
        raise ValueError(f"resume: {ckpt / 'state.json'} does not exist (no checkpoint to "
                         f"resume from); run without --resume")
    if not resume and (ckpt / "state.json").is_file():
        raise ValueError(f"{out} holds a checkpoint of an earlier run; pass resume=True "
                         f"(--resume) or choose a new folder")
    th.manual_seed(cfg.seed)
    env_kwargs = dict(files.env_kwargs)
    train_task = cell_task(task_name, information, vehicles, split="train")
    sel_task = cell_task(task_name, information, vehicles, split=cfg.eval_split)
    if task_overrides:
        train_task = make_task(train_task, **task_overrides)
        sel_task = make_task(sel_task, **task_overrides)
    constraint = None
    if cfg.constraint_limit > 0:
        from ride_env_agents.constrained import ConstraintConfig, StrokeConstraint

        constraint = StrokeConstraint(ConstraintConfig(
            exceedance_limit=cfg.constraint_limit, lambda_init=cfg.lambda_init,
            lambda_lr=cfg.lambda_lr, lambda_max=max(10.0, cfg.lambda_init),
            cost_scale=cfg.cost_scale))
    env_changes = ({} if cfg.stroke_penalty_weight is None
                   else {"stroke_penalty_weight": float(cfg.stroke_penalty_weight)})
    venv = training_env(files, train_task, cfg.n_envs, cfg.seed, constraint, env_changes)
    gamma = cfg.gamma
    vn = VecNormalize(venv, norm_obs=False, norm_reward=True, gamma=gamma)
    model = build_model(files, vn, cfg)  # π_0 = the start, also when resuming
    history: list[dict[str, Any]] = []
    best: dict[str, Any] | None = None
    if resume:
        state = json.loads((ckpt / "state.json").read_text())
        _load_checkpoint(model, ckpt, state)
        history, best = state["history"], state["best"]
        if constraint is not None and state.get("constraint"):
            constraint.load_state(state["constraint"])
    fix_exploration(model, cfg.exploration_std)
    from stable_baselines3.common.logger import configure

    # SB3's training scalars (value loss, explained variance, anchor, clip fraction, λ)
    # (a resumed run logs into a folder of its own: the csv writer truncates its file)
    logs = out / "logs" / (f"resumed_at_{model.num_timesteps}" if resume else "")
    model.set_logger(configure(str(logs), ["csv"]))

    scen = cell_scenarios(cfg.eval_episodes, sel_task, roads="validation")
    m = sel_task.target_metric
    start_rows, start_vals = evaluate_rows(sel_task, [("start", _spec_of(
        files.model, files, "start"))], scen)
    start_row = start_rows["start"]

    def select(steps: int) -> dict[str, Any]:
        rows, vals = evaluate_rows(sel_task, [("now", _spec_of(
            deployable(model.policy, files), files, "now"))], scen)
        r = rows["now"]
        ch = paired_change(vals["now"], start_vals["start"])
        return {"steps": int(steps), "mean": r["mean"], "max_exceedance": r["max_exceedance"],
                "vs_start": ch, "per_episode": r["per_episode"]}

    def save_best(entry: Mapping[str, Any]) -> None:
        save_policy_files(out, deployable(model.policy, files), files.vecnormalize,
                          algo="ppo", env_kwargs=env_kwargs, residual=files.residual)

    if best is None:  # the start is the first candidate
        best = {"steps": 0, "mean": start_row["mean"],
                "max_exceedance": start_row["max_exceedance"],
                "vs_start": {"mean": 0.0, "ci": 0.0, "n": len(scen)}}
        if start_row["max_exceedance"] > cfg.exceedance_limit:
            best["mean"] = float("inf")  # any candidate within the limit ranks first
        save_policy_files(out, files.model, files.vecnormalize, algo="ppo",
                          env_kwargs=env_kwargs, residual=files.residual)
    rollout_steps = cfg.n_envs * cfg.n_steps
    interval = cfg.eval_every_rollouts * rollout_steps
    t0 = time.perf_counter() - (history[-1]["wall_clock_s"] if history else 0.0)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=cfg.timesteps, initial=model.num_timesteps, unit="step",
                   desc="fine-tune", dynamic_ncols=True)

    def write_result() -> dict[str, Any]:
        res = {"policy_dir": str(policy_dir), "task": task_name, "information": information,
               "vehicles": vehicles, "config": dataclasses.asdict(cfg),
               "target_metric": m, "start": {k: start_row[k] for k in
                                             ("mean", "ci", "max_exceedance", "exceedance")},
               "best": best, "history": history, "timesteps": int(model.num_timesteps),
               "wall_clock_s": time.perf_counter() - t0}
        atomic_write_json(out / "finetune.json", res)
        return res

    while model.num_timesteps < cfg.timesteps:
        callback = None
        if constraint is not None:
            from ride_env_agents.constrained import lagrange_callback

            callback = lagrange_callback(constraint)
        model.learn(interval, reset_num_timesteps=False, progress_bar=False,
                    callback=callback)
        entry = select(model.num_timesteps)
        entry["wall_clock_s"] = time.perf_counter() - t0
        entry["rollouts_trained"] = model.rollouts_trained
        if constraint is not None:
            entry["lambda"] = constraint.value
        history.append(entry)
        better = (entry["max_exceedance"] <= cfg.exceedance_limit
                  and entry["mean"] < best["mean"])
        if better:
            best = {k: entry[k] for k in ("steps", "mean", "max_exceedance", "vs_start")}
            save_best(entry)
        say(f"{entry['steps']} steps: {m} {entry['mean']:.4f} "
            f"({100 * entry['vs_start']['mean']:+.2f} ± {100 * entry['vs_start']['ci']:.2f} % "
            f"vs the start), beyond stroke {100 * entry['max_exceedance']:.2f} %"
            + (f", λ {constraint.value:.3f}" if constraint is not None else "")
            + (" *" if better else ""))
        ckpt.mkdir(exist_ok=True)
        (ckpt / "state.json").unlink(missing_ok=True)  # incomplete until written again
        atomic_write_json(ckpt / "state.json", {
            **_save_checkpoint(model, ckpt), "history": history, "best": best,
            "constraint": constraint.state() if constraint is not None else None})
        write_result()
        if bar is not None:
            bar.n = min(cfg.timesteps, model.num_timesteps)
            bar.refresh()
    if bar is not None:
        bar.close()
    return write_result()
