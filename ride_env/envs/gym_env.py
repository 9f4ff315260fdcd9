"""Gymnasium adapters over :class:`ride_env.envs.core.RideBatch` (thin: no physics here)."""

from __future__ import annotations

from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.error import ResetNeeded
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv

from ride_env._io import short_repr
from ride_env.envs.core import MAX_ENVS, OBS_BOUND, RideBatch
from ride_env.envs.tasks import RideTask, check_registered_task, make_task

__all__ = ["RideEnv", "RideVectorEnv"]

_MANUAL = """
    ## Description

    The 15-DOF vertical ride model of a cab-over tractor semi-trailer (Spivey 2007; seat,
    cab heave and pitch, engine, flexible tractor and trailer frames, five axles) driving
    on a random road. The agent sets the coefficients of semi-active dampers — the seat
    damper, the front and rear cab-mount dampers, the fifth-wheel damper, depending on the
    task — to minimise the driver's ISO 2631-1 frequency-weighted acceleration.

    | id | controlled dampers | vehicle |
    |---|---|---|
    | `ride_env/SeatDamper-v0` | seat | nominal (rear cab suspension) |
    | `ride_env/CabDampers-v0` | cab_front, cab_rear | nominal with full cab suspension |
    | `ride_env/FifthWheelDamper-v0` | fifth_wheel | fifth-wheel suspension, full cab |
    | `ride_env/AllDampers-v0` | seat, cab_front, cab_rear, fifth_wheel | as FifthWheelDamper |
    | `ride_env/SeatDamperPreview-v0` | seat, with a road preview sensor | as SeatDamper |
    | `ride_env/AllDampersPreview-v0` | all four, with a road preview sensor | as AllDampers |

    The first four ids also exist as ``-v1`` (Markov observations, see the observation
    tables and the version history; same dynamics and reward). The preview tasks have the
    version-1 observations and a **road preview sensor**: the road height at 0.01, 0.02, …,
    0.5 s ahead of axle 1 at the current speed (``preview_s``, ``preview_step_s``;
    ``preview_noise_m`` adds Gaussian noise in metres), as camera or lidar preview
    systems measure it.

    Physics: exact discretisation at 1 kHz (``physics_hz``), actions held over each
    control step at 100 Hz (``control_hz``), each damper following its command with a
    first-order lag; damper forces are c·Δ̇ and never push (see ``docs/SIMULATOR.md``).

    ## Action Space

    ``Box(-1, 1, (n_dampers,), float32)``, one entry per controlled damper, mapped linearly
    inside the env to its coefficient range: c = c_min + (a + 1)/2 · (c_max − c_min).

    | damper | c_min (N s/m) | c_max (N s/m) | lag τ (s) | usable stroke (m) |
    |---|---|---|---|---|
    | seat | 200 | 4,000 | 0.015 | ±0.05 |
    | cab_front, cab_rear | 1,500 | 20,000 | 0.020 | ±0.03 |
    | fifth_wheel | 2,000 | 40,000 | 0.020 | ±0.04 |

    (Sources in ``ride_env/envs/tasks.py``.) Actions outside [−1, 1] are clipped (and
    ``info["action_clipped"]`` is True); a NaN or infinite action raises ``ValueError``.
    ``env.unwrapped.passive_action()`` is the action that reproduces the passive vehicle.

    ## Observation Space

    ``Box(-1000, 1000, (obs_dim,), float32)``; each entry is a physical value divided by
    its scale (values beyond ±1000 are clipped):

    | entries | meaning | unit | scale |
    |---|---|---|---|
    | 0 | seat (driver) vertical acceleration | m/s² | 1 |
    | 1 | cab CG vertical acceleration | m/s² | 1 |
    | 2 | cab longitudinal acceleration at the driver (h1·θ̈c) | m/s² | 1 |
    | 3 | tractor frame vertical acceleration | m/s² | 1 |
    | per damper | relative displacement across it (from static, + compression) | m | 0.02 |
    | per damper | relative velocity across it | m/s | 0.2 |
    | v1 only: 5 | vertical acceleration of axles 1–5 | m/s² | 10 |
    | v1 only: 5 | suspension deflection at axles 1–5 (from static, + compression) | m | 0.02 |
    | preview only | road height 0.01 … 0.5 s ahead of axle 1 | m | 0.01 |
    | next | forward speed | m/s | 30 |
    | last n_dampers | previous action | 1 | 1 |

    (Every damper's stroke comes first, then every damper's stroke rate.) ``sensor_noise=σ``
    adds Gaussian noise of standard deviation σ (scaled units) to the sensor entries.
    ``noise_model="datasheet"`` gives each sensor channel its documented noise instead
    (``ride_env.envs.sensors``: MEMS accelerometers 200 µg/√Hz over 100 Hz, 0.0196 m/s²;
    axle accelerometers 0.0392 m/s²; deflection sensors 0.5 mm; stroke rates 0.0229 m/s,
    differentiated from the deflection), times ``sensor_noise`` as a factor (1: typical
    hardware); ``sensor_latency_steps=1`` delivers the sensor entries one control step
    late. The noise is drawn from the env's ``np_random`` (the episode's seed).

    ``full_state=True`` replaces the sensors by the model state, for LQR-type controllers
    and debugging:

    | entries | meaning | unit | scale |
    |---|---|---|---|
    | 15 | the coordinates X (``zs zc thc ze zt tht qt ztlr thtlr qtlr z1 … z5``) | m, rad | 0.01 |
    | 15 | their rates Ẋ | m/s, rad/s | 0.1 |
    | v1 only: 5 | road height under axles 1–5 | m | 0.01 |
    | v1 only: 5 | its rate (backward difference over the last physics step) | m/s | 0.1 |
    | v1 only: 2 per section | driver's causal Wk, then Wd, filter states (1) | m/s² | 1 |
    | preview only | road height 0.01 … 0.5 s ahead of axle 1 | m | 0.01 |
    | next | forward speed | m/s | 30 |
    | last n_dampers | previous action | 1 | 1 |

    (1) section by section, in the layout of scipy's ``sosfilt`` ``zi``. With version 1
    the full-state observation is the whole state the reward depends on
    (vehicle, road under the axles, ISO filters; the damper lags aside), so the problem is
    Markov in it. ``env.unwrapped.observation_table`` lists every entry.

    ## Vehicles: the nominal one or a fleet

    The ids drive the task's nominal vehicle (``benchmark_v1``). ``vehicles=`` makes each
    episode drive a vehicle of a **fleet** (``ride_env.fleet``; documented in
    ``docs/FLEET.md``): ``gym.make("ride_env/SeatDamper-v1", vehicles="fleet_train")``
    (64 training vehicles), ``"fleet_validation"`` (30) or ``"fleet_held_out"`` (30, the
    benchmark's; never train or tune on it), or a tuple of vehicles (each a mapping of
    dotted config keys to values, e.g. from ``ride_env.fleet.draw_fleet``). The vehicles
    differ in payload (loaded trailer mass, CG, pitch inertia), wear (springs and dampers
    ×U(0.85, 1.15), tires ×U(0.9, 1.1)), fifth-wheel station and every documented
    parameter range; each passes the static checks. The vehicle is drawn at reset after
    the road, speed and load (``reset(options={"vehicle": i})`` names one, and then nothing
    is drawn) and reported in the reset and step ``info`` as ``vehicle``. The
    simulation holds every vehicle with both loads (``env.unwrapped.core.config_index`` =
    2·vehicle + load); a batch runs members on different vehicles in one simulation.

    ## Rewards

    Per control step, from the causal ISO 2631-1 filters (Wk vertical, Wd longitudinal) at
    the physics rate, averaged over the step's physics samples:

        r = −(w_x a_wx² + w_z a_wz²) / a_ref² − w_s · Σ_dampers (max(|Δ| − Δ_p, 0) / Δ_p)²

    with a_ref = 0.45 m/s² (the thesis's nominal driver a_v), w_s = 10
    (``stroke_penalty_weight``), Δ_p = ``stroke_penalty_start`` × Δ_max (default 1: the
    usable stroke) and
    ``reward_weights`` (w_z, w_x) = (1, 1). The episode's mean comfort term is then
    −a_v²/a_ref², so a_v = a_ref·√(−mean comfort reward); ``reward_weights=(1, 0)``
    rewards the vertical axis only (the only one a seat damper changes).
    ``info`` holds ``reward_comfort``, ``reward_stroke``, the running ISO metrics of the
    episode (``a_wz_m_s2``, ``a_wx_m_s2``, ``a_v_m_s2``, ``trailer_a_wz_m_s2``), the actual
    damper coefficients, the strokes, ``stroke_over_limit`` (a stroke beyond Δ_p in the
    step) and ``action_clipped``, and the
    episode's ``road``, ``speed_m_s`` and ``trailer_load``.

    ## Cost (the stroke rule as a constraint)

    The benchmark's stroke rule (every damper beyond its usable stroke Δ_max in at most
    0.5 % of an episode's physics samples) is a constraint, and ``info`` carries it as a
    cost signal in Safety-Gymnasium's convention: ``info["cost"]`` is, for the damper worst
    off in the step, the fraction of the step's physics samples with |Δ| > Δ_max (0 … 1;
    measured against the usable stroke, whatever ``stroke_penalty_start`` is), and
    ``info["cost_per_damper"]`` the fraction of each damper. An episode keeps the rule when
    every damper's mean ``cost_per_damper`` is at most ``ride_env.envs.STROKE_COST_LIMIT``
    (0.005); the mean of ``info["cost"]`` bounds the worst damper's from above, so a
    constrained learner that keeps E[mean cost] ≤ 0.005 (an episode cost of 10 over the
    2,000 steps) keeps the rule. The cost is not part of the reward.

    ## Starting State

    Stationary motion, not rest: each episode is preceded by a passive warm-up of
    ``warmup_s`` = 5 s on its road (state, ISO filter states and road position handed
    over exactly). At reset the road class (``smooth_highway``, ``iso_b``, ``iso_c``), the
    speed (uniform 15–30 m/s) and the trailer load (loaded, unloaded) are drawn from
    ``self.np_random``; ``reset(options={"road": ..., "speed_m_s": ..., "trailer_load":
    ...})`` fixes any of them. Seeds ≥ 1,000,000 are reserved for evaluation:
    ``ride_env.envs.evaluation_scenarios(n)`` gives a fixed held-out set of
    ``(seed, options)``.

    ## Episode End

    Never terminated; truncated after ``episode_s`` = 20 s (2,000 control steps). The ids
    are registered with ``max_episode_steps`` = the task's control steps per episode (2,000
    at the defaults), so ``spec.max_episode_steps`` is set and ``gym.make``'s ``TimeLimit``
    truncates at the same step as the env itself; an episode ends at the earlier of the two
    (pass ``max_episode_steps`` to ``gym.make`` along with a changed ``episode_s``).
    ``RideVectorEnv(max_episode_steps=N)`` shortens its episodes to N steps likewise.
    ``step`` or ``render`` before the first ``reset`` raise ``gymnasium.error.ResetNeeded``.

    ## Arguments

    Every field of :class:`ride_env.envs.RideTask` may be passed to ``gym.make``:
    ``episode_s``, ``warmup_s``, ``control_hz``, ``physics_hz``, ``roads``,
    ``speed_range_m_s``, ``loads``, ``reward_reference_m_s2``, ``reward_weights``,
    ``stroke_penalty_weight``, ``stroke_penalty_start``, ``sensor_noise``, ``noise_model``,
    ``sensor_latency_steps``, ``vehicles``, ``full_state``,
    ``observation_version``, ``preview_s``, ``preview_step_s``, ``preview_noise_m``,
    ``dampers``, ``config``, ``overrides``, ``exact_road``, ``events``, ``target_metric``;
    and ``render_mode="rgb_array"`` (a side view of the truck with exaggerated motion and
    the live signals).

    ## Version History

    * v1: Markov observations (``observation_version=1``): the full state also carries
      the road under each axle and the driver's ISO filter states; the sensors also the
      axle accelerations and suspension deflections. Dynamics and reward as v0.
    * Options added to both versions (defaults unchanged, so the ids keep their meaning):
      ``vehicles`` (a fleet), ``noise_model`` and ``sensor_latency_steps`` (issue 21).
    * v0: initial version. (Fixed since: with several dampers the observation table and
      the scales of the sensor observation's stroke and stroke-rate entries were
      interleaved while the vector holds all strokes, then all rates; full-state
      observations and single-damper tasks were unaffected.)
"""


class RideEnv(gym.Env[np.ndarray, np.ndarray]):
    __doc__ = "Semi-active damping of a tractor semi-trailer's ride (one environment).\n" + _MANUAL

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": 25}

    def __init__(self, task: str | RideTask = "SeatDamper", render_mode: str | None = None,
                 *, backend: str = "auto", registered_task: str | None = None,
                 **kwargs: Any) -> None:
        check_registered_task(task, registered_task)
        self.task = make_task(task, **kwargs)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r} is not allowed; allowed: "
                             f"{', '.join(self.metadata['render_modes'])} or None")
        self.render_mode = render_mode
        # one frame per control step: a recorded video plays in real time
        self.metadata = {**type(self).metadata, "render_fps": self.task.control_hz}
        self._renderer: Any = None
        self.core = RideBatch(self.task, 1, backend=backend)
        n = self.core.n_act
        self.action_space = spaces.Box(-1.0, 1.0, (n,), np.float32)
        self.observation_space = spaces.Box(-OBS_BOUND, OBS_BOUND, (self.core.obs_dim,),
                                            np.float32)
        self.observation_table = self.core.obs_table
        self._history: list[dict[str, Any]] = []
        self._rng_list: list[np.random.Generator] | None = None  # set by reset()

    def passive_action(self) -> np.ndarray:
        """The action commanding the passive damper coefficients of the current episode."""
        s = self.core.scenario[0]
        return self.core.passive_action(s.get("trailer_load", "loaded"), s.get("vehicle", 0))

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self._rng_list = [self.np_random]
        obs = self.core.reset([0], self._rng_list, [options])[0]
        self._history = []
        return obs, dict(self.core.scenario_of(0))

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self._rng_list is None:
            raise ResetNeeded("RideEnv.step() was called before reset(); call "
                              "env.reset(seed=...) first")
        obs, rew, trunc, info = self.core.step(action, self._rng_list)
        # per-member arrays -> this env's entry, as plain Python numbers where scalar
        out: dict[str, Any] = {k: (v.item() if v.ndim == 1 else v[0]) for k, v in info.items()}
        out.update(self.core.scenario[0])
        if self.render_mode is not None:
            self._history.append({"t": out["episode_time_s"], "a_wz": out["a_wz_m_s2"],
                                  "c": np.array(info["damper_c_N_s_per_m"][0])})
            self._history = self._history[-self.task.episode_steps:]
        return obs[0].copy(), float(rew[0]), False, bool(trunc[0]), out

    def render(self) -> np.ndarray | None:
        if self.render_mode != "rgb_array":
            return None
        if self._rng_list is None:
            raise ResetNeeded("RideEnv.render() was called before reset(); call "
                              "env.reset(seed=...) first")
        if self._renderer is None:
            from ride_env.plots.render import SideViewRenderer

            self._renderer = SideViewRenderer(self.core, 0)
        return self._renderer.frame(self._history)


class RideVectorEnv(VectorEnv):
    __doc__ = ("Native batched version of :class:`RideEnv` (Gymnasium ``VectorEnv``): one "
               "batched simulation of ``num_envs`` environments, its own time limit "
               "(truncation after ``episode_s``), next-step autoreset by default; "
               "``autoreset_mode=AutoresetMode.SAME_STEP`` (ended members reset in the same "
               "step, their last observation and info in ``info['final_obs']`` and "
               "``info['final_info']``, as Gymnasium's ``SyncVectorEnv``) and ``DISABLED`` "
               "(reset ended members with ``reset(options={'reset_mask': mask})``) are "
               "also available. ``threads=N`` spreads the simulation of a batch of more "
               "than 16 envs over N numba threads (the same numbers).\n" + _MANUAL)

    metadata: ClassVar[dict[str, Any]] = {"render_modes": [],
                                          "autoreset_mode": AutoresetMode.NEXT_STEP}

    #: Gymnasium's autoreset convention of this env (also in ``metadata``), as an attribute
    #: for clients that read it there (torchrl).
    autoreset_mode: AutoresetMode = AutoresetMode.NEXT_STEP

    def __init__(self, num_envs: int = 1, task: str | RideTask = "SeatDamper",
                 render_mode: str | None = None, *, backend: str = "auto", threads: int = 1,
                 max_episode_steps: int | None = None,
                 autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
                 registered_task: str | None = None, **kwargs: Any) -> None:
        check_registered_task(task, registered_task)
        if render_mode is not None:
            raise ValueError("RideVectorEnv does not render; render a single RideEnv")
        try:
            mode = AutoresetMode(autoreset_mode)
        except ValueError:
            raise ValueError(f"autoreset_mode must be one of "
                             f"{', '.join(m.value for m in AutoresetMode)} (an AutoresetMode), "
                             f"got {autoreset_mode!r}") from None
        if isinstance(num_envs, bool) or not isinstance(num_envs, int | np.integer) \
                or not 1 <= num_envs <= MAX_ENVS:
            raise ValueError(f"num_envs must be >= 1 and <= {MAX_ENVS:,} (a whole number; "
                             f"ride_env.envs.core.MAX_ENVS), got {num_envs!r}")
        self.task = make_task(task, **kwargs)
        if max_episode_steps is not None:
            # gym.make_vec passes the registered max_episode_steps; as TimeLimit around a
            # single env, the earlier of it and the task's own episode end wins
            if isinstance(max_episode_steps, bool) or not isinstance(
                    max_episode_steps, int | np.integer) or max_episode_steps < 1:
                raise ValueError(f"max_episode_steps must be a whole number >= 1, got "
                                 f"{max_episode_steps!r}")
            if max_episode_steps < self.task.episode_steps:
                self.task = make_task(self.task,
                                      episode_s=int(max_episode_steps) / self.task.control_hz)
        self.autoreset_mode = mode
        self.metadata = {**self.metadata, "autoreset_mode": mode}
        self.num_envs = int(num_envs)
        self.core = RideBatch(self.task, self.num_envs, backend=backend, threads=threads)
        n = self.core.n_act
        self.single_action_space = spaces.Box(-1.0, 1.0, (n,), np.float32)
        self.single_observation_space = spaces.Box(-OBS_BOUND, OBS_BOUND,
                                                   (self.core.obs_dim,), np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (self.num_envs, n), np.float32)
        self.observation_space = spaces.Box(-OBS_BOUND, OBS_BOUND,
                                            (self.num_envs, self.core.obs_dim), np.float32)
        self.render_mode = None
        self._rngs = [seeding.np_random()[0] for _ in range(self.num_envs)]
        self._autoreset = np.zeros(self.num_envs, dtype=bool)
        self._needs_reset = True

    def reset(self, *, seed: int | list[int | None] | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        if seed is None:
            seeds: list[int | None] = [None] * self.num_envs
        elif isinstance(seed, int):
            seeds = [seed + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"need {self.num_envs} seeds, got {len(seeds)}")
        for i, s in enumerate(seeds):  # as SyncVectorEnv: env i is reset with seed + i
            if s is not None:
                self._rngs[i] = seeding.np_random(s)[0]
        if seeds[0] is not None:
            self._np_random, self._np_random_seed = seeding.np_random(seeds[0])
        members = list(range(self.num_envs))
        if options and "reset_mask" in options:
            mask = np.asarray(options["reset_mask"])
            if mask.shape != (self.num_envs,) or mask.dtype != bool:
                raise ValueError(f"reset option reset_mask must be {self.num_envs} booleans "
                                 f"(one per environment), got {short_repr(options['reset_mask'])}")
            members = [int(i) for i in np.flatnonzero(mask)]
            options = {k: v for k, v in options.items() if k != "reset_mask"}
        obs = self.core.reset(members, [self._rngs[i] for i in members],
                              [options] * len(members))
        self._autoreset[members] = False
        self._needs_reset = False
        full = self.core.observations
        full[members] = obs
        info: dict[str, Any] = {}
        for i in members:
            info = self._add_info(info, self.core.scenario_of(i), i)
        return full, info

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray,
                                          dict[str, Any]]:
        if self._needs_reset:
            raise ResetNeeded("RideVectorEnv.step() was called before reset(); call "
                              "envs.reset(seed=...) first")
        n_act = self.core.n_act
        try:
            a = np.array(actions, dtype=np.float64)
        except (TypeError, ValueError, OverflowError):
            a = None
        if a is None or a.size != self.num_envs * n_act:
            raise ValueError(f"actions must be numbers of shape ({self.num_envs}, {n_act}), got "
                             + (f"shape {a.shape}" if a is not None else short_repr(actions)))
        a = a.reshape(self.num_envs, n_act)
        resetting = np.flatnonzero(self._autoreset)
        if resetting.size and self.autoreset_mode is AutoresetMode.DISABLED:
            raise ResetNeeded(f"members {resetting.tolist()} have ended and autoreset_mode is "
                              f"DISABLED: reset them with envs.reset(options={{'reset_mask': "
                              f"mask}}) before the next step")
        if resetting.size:  # next-step autoreset: these members' actions are ignored
            a[resetting] = 0.0
        obs, rew, trunc, info = self.core.step(a, self._rngs, active=~self._autoreset)
        rew = rew.astype(np.float64)
        term = np.zeros(self.num_envs, dtype=bool)
        infos: dict[str, Any] = {}
        for i in range(self.num_envs):
            if self._autoreset[i]:
                continue
            d = {k: v[i] for k, v in info.items()}
            d.update(self.core.scenario_of(i))
            if trunc[i] and self.autoreset_mode is AutoresetMode.SAME_STEP:
                infos = self._add_info(infos, {"final_obs": obs[i].copy(), "final_info": d}, i)
                continue  # its info is the reset's, added below
            infos = self._add_info(infos, d, i)
        if self.autoreset_mode is AutoresetMode.SAME_STEP:
            ended = np.flatnonzero(trunc)
            if ended.size:
                o = self.core.reset(list(ended), [self._rngs[i] for i in ended],
                                    [None] * ended.size)
                obs[ended] = o
                for i in ended:
                    infos = self._add_info(infos, self.core.scenario_of(int(i)), int(i))
            return obs, rew, term, trunc, infos
        if resetting.size:
            o = self.core.reset(list(resetting), [self._rngs[i] for i in resetting],
                                [None] * resetting.size)
            obs[resetting] = o
            rew[resetting] = 0.0
            trunc[resetting] = False
            for i in resetting:
                infos = self._add_info(infos, self.core.scenario_of(int(i)), int(i))
        self._autoreset = trunc.copy()
        return obs, rew, term, trunc, infos
