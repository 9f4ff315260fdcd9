"""The oracle-imitation policy class (:mod:`ride_env_agents.imitation`), in a module of its own.

``ride_env_agents.policies`` builds shipped policies from their files and
``ride_env_agents.imitation`` trains them; both need the class, and neither may import the
other at load time. The class derives from SB3's ``ActorCriticPolicy`` and is defined on
first use, so importing this module imports neither torch nor SB3.
"""

from __future__ import annotations

from typing import Any

__all__ = ["force_policy_class"]

_FORCE_POLICY: type | None = None


def force_policy_class() -> type:
    """The force-feedback actor-critic policy (an SB3 ``ActorCriticPolicy``; defined on
    first use so that importing this module does not import torch).

    The actor's network outputs a desired damper force f̂ (in units of the buffer
    ``force_scale``, N) and the command is the coefficient that makes it,
    ``c = f̂ / Δ̇`` clipped to [c_min, c_max] (``Δ̇ = rate_w·x + rate_b`` from the
    normalised observation x, kept away from 0 by ``rate_eps``), as an action in
    [−1, 1]: the structure of the clipped (ISO) LQRs, ``c = c_nom − v/Δ̇``, with the
    linear desired force replaced by a network. In residual mode the network's force is
    weighted by the buffer ``alpha`` (a scalar, or one value per damper, so that a damper
    whose stroke is the binding limit can keep more of its base law). The buffers are set by
    :func:`fit_policy` and saved with the weights.
    """
    global _FORCE_POLICY
    if _FORCE_POLICY is None:
        _FORCE_POLICY = _make_force_policy()
        # pickled models of training runs name it ride_env_agents.imitation.ForcePolicy
        _FORCE_POLICY.__module__ = "ride_env_agents.imitation"
        _FORCE_POLICY.__qualname__ = "ForcePolicy"
    return _FORCE_POLICY


def _make_force_policy() -> type:
    import torch as th
    from stable_baselines3.common.policies import ActorCriticPolicy

    class ForcePolicy(ActorCriticPolicy):
        """See :func:`force_policy_class`."""

        def __init__(self, *args: Any, **kwargs: Any) -> None:
            super().__init__(*args, **kwargs)
            n_act = int(self.action_space.shape[0])
            d = int(self.observation_space.shape[0])
            self.register_buffer("rate_w", th.zeros(n_act, d))
            self.register_buffer("rate_b", th.zeros(n_act))
            self.register_buffer("rate_eps", th.full((n_act,), 1e-3))
            self.register_buffer("c_min", th.zeros(n_act))
            self.register_buffer("c_max", th.ones(n_act))
            self.register_buffer("force_scale", th.ones(n_act))
            self.register_buffer("stroke_w", th.zeros(n_act, d))
            self.register_buffer("stroke_b", th.zeros(n_act))
            self.register_buffer("stroke_limit", th.ones(n_act))
            #: end-stop guard: from safety[0] to safety[1] × the usable stroke, moving
            #: outward, the command is ramped to c_max (default: off)
            self.register_buffer("safety", th.tensor([1e9, 2e9]))
            #: residual mode (residual_scale > 0): the observation ends with the base
            #: law's action a_b = base_w·x + base_b; the desired force is the base's
            #: force c(a_b)·Δ̇ plus alpha × the network's, and the output is the
            #: residual (a − a_b)/residual_scale that ride_env_agents.residual adds back
            self.register_buffer("base_w", th.zeros(n_act, d))
            self.register_buffer("base_b", th.zeros(n_act))
            self.register_buffer("alpha", th.tensor(1.0))  # or one per damper
            self.register_buffer("residual_scale", th.tensor(0.0))
            #: 1: in residual mode the command is c_b + alpha·f_net/Δ̇ (the base's
            #: coefficient c_b exactly, plus the network's force over the guarded rate),
            #: so that alpha = 0 is the base law exactly even where |Δ̇| < rate_eps (noisy
            #: measured rates cross zero often); 0 (files saved before it existed): the
            #: total force over the guarded rate, as those policies were evaluated. The
            #: two agree wherever |Δ̇| >= rate_eps.
            self.register_buffer("base_exact", th.tensor(1.0))
            self._obs: Any = None

        def _save_to_state_dict(self, destination: Any, prefix: str, keep_vars: bool) -> None:
            super()._save_to_state_dict(destination, prefix, keep_vars)
            if float(self.base_exact) == 0.0:  # an older policy: its files stay the same
                destination.pop(prefix + "base_exact", None)

        def _load_from_state_dict(self, state_dict: Any, prefix: str, *args: Any,
                                  **kwargs: Any) -> None:
            # alpha is a scalar or one per damper (the share of the network's force
            # chosen per damper): take the stored shape
            if prefix + "alpha" in state_dict and prefix + "base_exact" not in state_dict:
                state_dict[prefix + "base_exact"] = th.tensor(0.0)  # an older file
            a = state_dict.get(prefix + "alpha")
            if a is not None and tuple(a.shape) != tuple(self.alpha.shape):
                if tuple(a.shape) not in ((), (int(self.action_space.shape[0]),)):
                    raise RuntimeError(f"alpha of shape {tuple(a.shape)}: must be a scalar "
                                       f"or one per damper")
                self.alpha = th.zeros_like(a)
            super()._load_from_state_dict(state_dict, prefix, *args, **kwargs)

        def extract_features(self, obs: Any, features_extractor: Any = None) -> Any:
            self._obs = obs
            return super().extract_features(obs, features_extractor)

        def get_distribution(self, obs: Any) -> Any:
            self._obs = obs  # the base class bypasses extract_features here
            return super().get_distribution(obs)

        def rate(self, obs: Any) -> Any:
            """Stroke rate Δ̇ (m/s) per damper from normalised observations."""
            return obs @ self.rate_w.T + self.rate_b

        def _guarded(self, rate: Any) -> Any:
            return th.where(rate.abs() < self.rate_eps,
                            th.where(rate < 0, -self.rate_eps, self.rate_eps), rate)

        def command(self, force: Any, rate: Any, c_base: Any = None) -> Any:
            """Actions in [−1, 1] of desired forces (units of force_scale) at Δ̇ (m/s);
            with ``c_base``, of the coefficient c_base plus ``force`` over Δ̇."""
            c = force * self.force_scale / self._guarded(rate)
            if c_base is not None:
                c = c_base + c
            a = 2.0 * (c - self.c_min) / (self.c_max - self.c_min) - 1.0
            return a.clamp(-1.0, 1.0)

        def guard(self, a: Any, obs: Any, rate: Any) -> Any:
            """The end-stop guard (buffer ``safety``) on actions ``a``."""
            stroke = obs @ self.stroke_w.T + self.stroke_b  # m
            u = stroke.abs() / self.stroke_limit
            ramp = ((u - self.safety[0]) / (self.safety[1] - self.safety[0])).clamp(0.0, 1.0)
            return th.where(stroke * rate > 0, a + ramp * (1.0 - a), a)

        def base_force(self, obs: Any, rate: Any) -> tuple[Any, Any]:
            """(base action, its force in units of force_scale); zeros without residual."""
            if float(self.residual_scale) <= 0.0:
                return th.zeros_like(rate), th.zeros_like(rate)
            a_b = obs @ self.base_w.T + self.base_b
            c_b = self.c_min + 0.5 * (a_b + 1.0) * (self.c_max - self.c_min)
            return a_b, c_b * rate / self.force_scale

        def action_of_force(self, obs: Any, f_net: Any) -> Any:
            """The policy's output (the action, or in residual mode the residual) for
            normalised observations ``obs`` and the network's force ``f_net`` (units of
            force_scale, alpha applied)."""
            rate = self.rate(obs)
            a_b, f_b = self.base_force(obs, rate)
            if float(self.residual_scale) > 0.0 and float(self.base_exact) > 0.0:
                c_b = self.c_min + 0.5 * (a_b + 1.0) * (self.c_max - self.c_min)
                a = self.command(f_net, rate, c_b)
            else:
                a = self.command(f_b + f_net, rate)
            mean = self.guard(a, obs, rate)
            if float(self.residual_scale) > 0.0:
                mean = (mean - a_b) / self.residual_scale
            return mean

        def _get_action_dist_from_latent(self, latent_pi: Any) -> Any:
            mean = self.action_of_force(self._obs, self.alpha * self.action_net(latent_pi))
            return self.action_dist.proba_distribution(mean, self.log_std)

    return ForcePolicy
