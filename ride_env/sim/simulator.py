"""Batched time-domain simulator of the 15-DOF model: exact steps, semi-active dampers, ISO RMS.

One :class:`Simulator` advances a batch of trajectories with one state array ``x`` of shape
``(n_batch, 30)`` (``x = [X, Ẋ]``: the 15 coordinates of :data:`ride_env.model.COORDINATES`
as deviations from static equilibrium, then their rates); a single trajectory is a batch
of one. The members may differ in road, speed (both in the :class:`RoadInput`), damper
commands and configuration (a model batch with one member per trajectory, e.g. loaded
and unloaded trailers).

Physics step (``dt_s``, default 1 ms), see ``docs/SIMULATOR.md``:

* passive part exact for a piecewise-linear road (:mod:`ride_env.sim.discretize`):
  ``x_{k+1} = Φ x_k + B0 u_k + B1 u_{k+1}``, one ``(n_batch, 30) @ (30, 30)`` product per
  step (BLAS ``dgemm`` accumulating onto the road term); the road terms of a block of
  steps come from one product beforehand (batches below 64) or from one
  ``(n_batch, 10) @ (10, 30)`` product per step (larger batches, to stay in cache);
* semi-active dampers: the passive model keeps each controlled element's nominal
  coefficient ``c_nom``; the difference ``c − c_nom`` acts as a force held over the step,
  ``f_k = −(c̄_k − c_nom)(Δ_{k+1} − Δ_k)/dt`` (``c̄_k`` the lagged coefficient averaged over
  the step, Δ the element's deflection), solved implicitly (an ``n_d × n_d`` system per
  member). The force's work over the step is ``−(c̄ − c_nom)(Δ_{k+1} − Δ_k)²/dt``, so the
  discrete damper dissipates energy for every ``c̄ >= 0`` (Cauchy–Schwarz against the
  nominal damper's exact dissipation), the stiff penalty modes included; with
  ``c = c_nom`` the force is exactly zero and the run is bit-identical to the passive one.
  Local error O(dt³) (the force is the exact step mean of ``−(c̄ − c_nom) Δ̇`` for constant c).
* damper lag ``τ ċ = c_cmd − c`` with the command held over each step, exact:
  ``c_{k+1} = c_cmd + (c_k − c_cmd) e^{−dt/τ}``.

Outputs are sampled after every step (``t = dt, 2 dt, ...`` from the call's start):
``y = C_x X + C_v Ẋ + C_a Ẍ + D_u u + D_v u̇`` with ``Ẍ`` from the equations of motion at
the sample (semi-active force ``−(c − c_nom) Δ̇`` at the sample's coefficient) and, at
sample k, ``u̇`` the central difference ``(u_{k+1} − u_{k−1}) / (2 dt)`` of the road samples
(the mean of the piecewise-linear road's left and right slopes, second-order accurate for
the underlying smooth road; only wheel forces, axle accelerations and tire stroke rates see
u̇ directly — the driver and trailer accelerations do not).

ISO 2631-1 weighting: :class:`ride_env.iso2631.WeightingFilter` (Wk, Wd) at the physics
rate on driver vertical, driver longitudinal and trailer vertical acceleration, with
:class:`ride_env.iso2631.RunningRMS` accumulators (``weighted_rms()``); their discrete
response is within 1 % of the analog weighting over 0.1–50 Hz for ``dt_s <= 1/420 s``
(checked at construction).

The stepping itself is :mod:`ride_env.sim.engine`: an immutable plan per configuration
group and block length (the lifted maps of a block of steps), the explicit state (x, filter
states, damper coefficients, running sums) and the ``numpy`` / ``numba`` backends, for any
batch size and mixed configurations (``tests/test_engine.py`` proves them equal to an
independent step-by-step implementation).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ride_env import iso2631
from ride_env.metrics import A_WX, A_WZ, RIDE_OUTPUTS, TRAILER_A_WZ, iso_metrics
from ride_env.model import N_AXLES, N_DOF, VehicleModel
from ride_env.sim import engine
from ride_env.sim.dampers import SemiActiveDamper
from ride_env.sim.discretize import (
    N_STATES,
    DiscreteModel,
    discretize,
    output_matrices,
    unique_members,
)
from ride_env.sim.engine import (
    Backend,
    BlockPlan,
    BlockResult,
    EngineState,
    GridRoad,
    GroupMatrices,
    advance,
    build_plan,
    resolve_backend,
    resolve_threads,
)
from ride_env.sim.road_input import RoadInput, RoadReader

__all__ = ["DEFAULT_OUTPUTS", "ISO_OUTPUTS", "Simulator", "TimeResponse"]

FloatArray = NDArray[np.float64]

#: Outputs recorded by default (those of the frequency-domain ride analysis).
DEFAULT_OUTPUTS: tuple[str, ...] = RIDE_OUTPUTS

#: ISO 2631-1 weighted signals: name -> (source output, weighting), in the order of the
#: running sums (the driver's Wk vertical, Wd longitudinal, the trailer's Wk vertical; from
#: :mod:`ride_env.metrics`).
ISO_OUTPUTS: dict[str, tuple[str, str]] = {
    f"{m.source}_{m.weighting.lower()}": (m.source, m.weighting)  # type: ignore[union-attr]
    for m in (A_WZ, A_WX, TRAILER_A_WZ)}

#: default physics steps per engine block (one lifted block, see ride_env.sim.engine)
DEFAULT_BLOCK_STEPS = 10
#: longest block the engine builds a plan for
MAX_BLOCK_STEPS = 64
_ISO_TOLERANCE = 0.01


@dataclass(frozen=True)
class TimeResponse:
    """Labelled time histories of a batch of trajectories.

    Attributes:
        t_s: (n_t,) time of each sample since the start of the call (s): dt, 2 dt, ...
        t0_s: (n_batch,) each member's simulation time at the start of the call (s).
        y: (n_batch, n_outputs, n_t) samples, each output in its unit.
        outputs: output names (rows of ``y``).
        units: unit of each output.
        dt_s: physics step (s).
        weighted_rms: ISO 2631-1 weighted RMS (m/s²) accumulated over the record
            (``driver_a_wz``, ``driver_a_wx``, ``driver_a_v``, ``trailer_a_wz``), each
            (n_batch,); empty without ISO filters.
        clip_count: (n_batch, n_dampers) number of clipped damper-command samples so far.
    """

    t_s: FloatArray
    t0_s: FloatArray
    y: FloatArray
    outputs: tuple[str, ...]
    units: tuple[str, ...]
    dt_s: float
    weighted_rms: dict[str, FloatArray] = field(default_factory=dict)
    clip_count: NDArray[np.int64] = field(default_factory=lambda: np.zeros((0, 0), np.int64))

    def __getitem__(self, name: str) -> FloatArray:
        """Samples of one output, (n_batch, n_t)."""
        try:
            return self.y[:, self.outputs.index(name)]
        except ValueError:
            raise KeyError(f"output {name!r} not recorded; recorded: "
                           f"{', '.join(self.outputs)}") from None

    @property
    def n_batch(self) -> int:
        """Number of trajectories."""
        return int(self.y.shape[0])

    def unit(self, name: str) -> str:
        """Unit of one output."""
        return self.units[self.outputs.index(name)]

    def rms(self, name: str) -> FloatArray:
        """RMS over the record of one output (its unit), (n_batch,)."""
        v = self[name]
        return np.sqrt(np.mean(v * v, axis=-1))

    def to_dict(self, index: int = 0) -> dict[str, Any]:
        """JSON-ready summary of one member: RMS of every output and the ISO values."""
        return {
            "dt_s": self.dt_s,
            "duration_s": float(self.t_s[-1]) if self.t_s.size else 0.0,
            "rms": {n: {"value": float(self.rms(n)[index]), "unit": u}
                    for n, u in zip(self.outputs, self.units, strict=True)},
            "weighted_rms_m_s2": {k: float(v[index]) for k, v in self.weighted_rms.items()},
            "clip_count": [int(c) for c in self.clip_count[index]] if self.clip_count.size
            else [],
        }


class Simulator:
    """Batched exact-step simulator of the vehicle on a road, with semi-active dampers.

    Args:
        model: vehicle model, a batch of one (shared by every trajectory) or one member per
            trajectory.
        dt_s: physics step (s), default 1 ms.
        dampers: semi-active dampers (at most one per element); empty: passive vehicle.
        outputs: names to record: any of ``model.outputs()`` (e.g.
            ``driver_vertical_acc``, ``fifth_wheel_stroke``, ``wheel_force3``), the ISO
            weighted signals of :data:`ISO_OUTPUTS`, ``road_height1`` .. ``road_height5``
            (m) and, per semi-active damper, ``<element>_damper_force`` (N, ``c·Δ̇``,
            positive resisting compression) and ``<element>_damper_c`` (N s/m).
        iso_filters: run the ISO 2631-1 weighting filters and running RMS.
        command_out_of_range: ``"raise"`` (ValueError) or ``"clip"`` (clip and count in
            :attr:`clip_count`) for damper commands outside ``[c_min, c_max]``; NaN raises.
        chunk_steps: physics steps per engine block (at most 64; default 10). Results do
            not depend on it beyond round-off.
        backend: ``"auto"`` (numba when importable), ``"numpy"`` or ``"numba"``: how the
            engine's force recursion runs (:mod:`ride_env.sim.engine`); the results agree
            to round-off.
        threads: numba threads over which a batch of more than 16 trajectories is
            advanced (its chunks of members spread over them; numba backend only). The
            results are the same bit for bit for any number; 1 (default): the calling
            thread only. More than one thread uses numba's threading layer (OpenMP here):
            in a process that forks after it has run, the child must not use it.

    Call :meth:`reset` with a :class:`RoadInput` before :meth:`step` or :meth:`simulate`.
    """

    def __init__(self, model: VehicleModel, dt_s: float = 1e-3, *,
                 dampers: Sequence[SemiActiveDamper] = (),
                 outputs: Sequence[str] = DEFAULT_OUTPUTS, iso_filters: bool = True,
                 command_out_of_range: Literal["raise", "clip"] = "raise",
                 chunk_steps: int | None = None, backend: Backend = "auto",
                 threads: int = 1) -> None:
        self.backend = resolve_backend(backend)
        self.threads = resolve_threads(threads, self.backend)
        dt = float(dt_s)
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"dt_s must be finite and > 0 s, got {dt_s!r}")
        if command_out_of_range not in ("raise", "clip"):
            raise ValueError(f"command_out_of_range must be 'raise' or 'clip', got "
                             f"{command_out_of_range!r}")
        if model.n_dof != N_DOF:
            raise ValueError(
                f"the time-domain simulator supports the thesis's 15-DOF model only "
                f"(frames.n_modes = 1); this model has frames.n_modes = {model.n_modes} "
                f"({model.n_dof} coordinates). Use the frequency domain (ride_env.ride_metrics, "
                "frequency_response) or ride_env.sim.discretize for higher frame modes")
        self.model = model
        self.dt_s = dt
        self.dampers: tuple[SemiActiveDamper, ...] = tuple(dampers)
        for d in self.dampers:
            if not isinstance(d, SemiActiveDamper):
                raise ValueError(f"dampers must be SemiActiveDamper, got {d!r}")
        els = [d.element for d in self.dampers]
        if len(set(els)) != len(els):
            raise ValueError(f"at most one semi-active damper per element, got {els}")
        self.command_out_of_range = command_out_of_range
        self.iso_filters = bool(iso_filters)
        self.chunk_steps = None if chunk_steps is None else int(chunk_steps)
        if self.chunk_steps is not None and not 1 <= self.chunk_steps <= MAX_BLOCK_STEPS:
            raise ValueError(f"chunk_steps must be in [1, {MAX_BLOCK_STEPS}], got "
                             f"{chunk_steps!r}")
        if self.iso_filters:
            fs = 1.0 / dt
            for w in ("Wk", "Wd"):
                err = iso2631.discrete_weighting_error(w, fs) if fs > 100.0 else math.inf
                if err > _ISO_TOLERANCE:
                    raise ValueError(
                        f"dt_s = {dt} s is too coarse for the ISO 2631-1 {w} filter: its "
                        f"discrete response is {100 * err:.2f} % off the analog weighting "
                        "over 0.1-50 Hz (limit 1 %); use dt_s <= 1/420 s or iso_filters=False")

        # distinct configurations and their exact discretisation
        first, inverse = unique_members(model)
        self._model_groups = inverse  # model member -> group
        umodel = model.select(first)
        nd = len(self.dampers)
        g = np.zeros((umodel.n_batch, nd, N_DOF))
        cnom = np.zeros((umodel.n_batch, nd))
        for j, d in enumerate(self.dampers):
            el = umodel.elements[d.element]
            g[:, j] = el.g
            cnom[:, j] = el.c_N_s_per_m
        self.discrete: DiscreteModel = discretize(umodel, dt, g if nd else None)
        self._cnom_g = cnom
        self._K_g, self._Br_g = umodel.K, umodel.Br
        self._cmin = np.array([d.c_min_N_s_per_m for d in self.dampers])
        self._cmax = np.array([d.c_max_N_s_per_m for d in self.dampers])
        tau = np.array([d.tau_s for d in self.dampers])
        with np.errstate(divide="ignore", over="ignore"):
            r = np.where(tau > 0.0, dt / np.where(tau > 0.0, tau, 1.0), np.inf)
            self._alpha = np.where(tau > 0.0, np.exp(-r), 0.0)
            self._beta = np.where(tau > 0.0, -np.expm1(-r) / r, 0.0)
        self._setup_outputs(umodel, [str(o) for o in outputs], g)
        self._n_batch = 0
        self._road: RoadInput | None = None
        self._plans: dict[tuple[int, bool], BlockPlan] = {}
        self._state = EngineState.zeros(0, nd, len(self._gm.iso_sos),
                                        max(self._gm.iso_sections, default=0))

    # ------------------------------------------------------------------ outputs
    def _setup_outputs(self, umodel: VehicleModel, names: list[str], g: FloatArray) -> None:
        damper_names = {}
        for j, d in enumerate(self.dampers):
            damper_names[f"{d.element}_damper_force"] = ("force", j, "N")
            damper_names[f"{d.element}_damper_c"] = ("c", j, "N s/m")
        road_names = {f"road_height{n}": n - 1 for n in range(1, N_AXLES + 1)}
        table = {o.name: o for o in umodel.outputs()}
        allowed = [*table, *ISO_OUTPUTS, *road_names, *damper_names]
        for n in names:
            if n not in allowed:
                import difflib

                hint = difflib.get_close_matches(n, allowed, n=1)
                raise ValueError(f"unknown output {n!r}" + (f"; did you mean {hint[0]!r}?"
                                                            if hint else "")
                                 + f" Allowed: model outputs ({', '.join(list(table)[:6])}, "
                                 f"...; see VehicleModel.outputs()), {', '.join(ISO_OUTPUTS)}, "
                                 f"road_height1..5" + (f", {', '.join(damper_names)}"
                                                       if damper_names else ""))
        if len(set(names)) != len(names):
            raise ValueError(f"duplicate output names in {names}")
        model_out = [n for n in names if n in table]
        if self.iso_filters:
            for src, _ in ISO_OUTPUTS.values():
                if src not in model_out:
                    model_out.append(src)
        elif any(n in ISO_OUTPUTS for n in names):
            raise ValueError("ISO weighted outputs need iso_filters=True")
        self._out_names = names
        self._model_out = model_out
        self._iso_src = ({k: model_out.index(src) for k, (src, _) in ISO_OUTPUTS.items()}
                         if self.iso_filters else {})
        self._units = []
        self._record_plan: list[tuple[str, int]] = []
        for n in names:
            if n in table:
                self._record_plan.append(("model", model_out.index(n)))
                self._units.append(table[n].unit)
            elif n in ISO_OUTPUTS:
                self._record_plan.append(("iso", list(ISO_OUTPUTS).index(n)))
                self._units.append("m/s^2")
            elif n in road_names:
                self._record_plan.append(("road", road_names[n]))
                self._units.append("m")
            else:
                kind, j, unit = damper_names[n]
                self._record_plan.append((kind, j))
                self._units.append(unit)
        # y = Ox x + Ou u + Ov u̇ + Of f   (Ẍ substituted from the equations of motion)
        ox, ou, ov, of = output_matrices(umodel, model_out, g)
        dm = self.discrete
        nd = len(self.dampers)
        gx = np.zeros((umodel.n_batch, nd, N_STATES))
        gx[:, :, :N_DOF] = g
        gv = np.zeros((umodel.n_batch, nd, N_STATES))
        gv[:, :, N_DOF:] = g
        fs = 1.0 / self.dt_s
        iso_sos = (tuple(np.ascontiguousarray(iso2631.discrete_weighting_sos(w, fs))
                         for _, w in ISO_OUTPUTS.values()) if self.iso_filters else ())
        self._gm = GroupMatrices(
            dt_s=self.dt_s, phi=dm.phi, b0=dm.b0, b1=dm.b1, gamma_f=dm.gamma_f, gx=gx, gv=gv,
            cnom=self._cnom_g, alpha=self._alpha.astype(float), beta=self._beta.astype(float),
            c_min=self._cmin.astype(float), c_max=self._cmax.astype(float),
            ox=ox, ou=ou, ov=ov, of=of, iso_sos=iso_sos,
            iso_src=tuple(self._iso_src.values()))
        self._rec_rows = tuple(i for kind, i in self._record_plan if kind == "model")
        #: model-output row -> its row in the engine's recorded outputs
        self._rec_pos = {row: p for p, row in enumerate(self._rec_rows)}
        #: weighted signal -> (index in the engine state, number of sections)
        self._z_index = ({k: (q, int(iso_sos[q].shape[0])) for q, k in enumerate(ISO_OUTPUTS)}
                         if self.iso_filters else {})

    @property
    def output_names(self) -> tuple[str, ...]:
        """Names of the recorded outputs."""
        return tuple(self._out_names)

    @property
    def output_units(self) -> tuple[str, ...]:
        """Units of the recorded outputs."""
        return tuple(self._units)

    # ------------------------------------------------------------------ batch plumbing
    def _config_groups(self, config_index: ArrayLike, n: int) -> NDArray[np.intp]:
        """Discretisation groups of trajectories given their model-member indices."""
        ci = np.asarray(config_index)
        if ci.shape != (n,) or not np.issubdtype(ci.dtype, np.integer):
            raise ValueError(f"config_index must be {n} integers (indices into the model "
                             f"batch), got {ci!r}")
        if np.any((ci < 0) | (ci >= self.model.n_batch)):
            raise ValueError(f"config_index must lie in [0, {self.model.n_batch - 1}] (the "
                             f"model has {self.model.n_batch} members), got {ci.tolist()}")
        return self._model_groups[ci].astype(np.intp)

    def _set_groups(self, groups: NDArray[np.intp]) -> None:
        """Assign each trajectory its configuration group (discrete matrices)."""
        self._member_group = groups
        self._state.set_groups(groups)
        self._cnom = self._cnom_g[groups]

    def _bind_batch(self, n: int, groups: NDArray[np.intp] | None = None) -> None:
        if groups is None:
            if self.model.n_batch not in (1, n):
                raise ValueError(f"the model has {self.model.n_batch} members; the road must "
                                 f"have 1 or the same number of members (or pass "
                                 f"config_index), got {n}")
            groups = (np.zeros(n, dtype=np.intp) if self.model.n_batch == 1
                      else self._model_groups.astype(np.intp))
        self._n_batch = n
        self._state = EngineState.zeros(n, len(self.dampers), len(self._gm.iso_sos),
                                        max(self._gm.iso_sections, default=0))
        self._set_groups(groups)
        self._block = self.chunk_steps or DEFAULT_BLOCK_STEPS
        self.clip_count = np.zeros((n, len(self.dampers)), dtype=np.int64)

    def plan(self, m: int, per_sample: bool = True, outputs: bool = True) -> BlockPlan:
        """The engine's plan of ``m``-step blocks recording this simulator's model outputs
        at every sample (``per_sample``) or at the block's last sample, or none of them
        (``outputs=False``) (cached)."""
        key = (int(m), bool(per_sample), bool(outputs))
        if key not in self._plans:
            if not 1 <= key[0] <= MAX_BLOCK_STEPS:
                raise ValueError(f"a block has 1 to {MAX_BLOCK_STEPS} steps, got {m!r}")
            self._plans[key] = build_plan(self._gm, key[0], self._rec_rows if outputs else (),
                                          key[1])
        return self._plans[key]

    # ------------------------------------------------------------------ reset
    def reset(self, road: RoadInput, *, x0: ArrayLike | Literal["zero", "quasi_static"] = "zero",
              c0: ArrayLike | None = None, mask: ArrayLike | None = None,
              config_index: ArrayLike | None = None,
              filter_state: dict[str, ArrayLike] | None = None) -> None:
        """Start (all or some) trajectories on a road at t = 0.

        Args:
            road: road input with one member per trajectory (all of them, or one per True
                entry of ``mask``).
            x0: initial state: ``"zero"`` (static equilibrium on a level road),
                ``"quasi_static"`` (static deflection under the road heights at t = 0,
                zero rates) or an array (30,) / (n, 30).
            c0: initial damper coefficients (N s/m), (n_dampers,) or (n, n_dampers);
                default: each damper's passive value clipped to its range. Also the
                command held until the first one is given.
            mask: (n_batch,) bool: reset only these members (their road, state, time, damper,
                filters, RMS and clip counts); the others continue.
            config_index: which member of the model batch each (reset) trajectory runs,
                (n,) integers; default: the model's own member order (or its only member).
                Lets a vector environment change a trajectory's configuration (e.g. the
                trailer load) at its reset.
            filter_state: ISO weighting filter states of the reset members (as returned by
                :attr:`filter_state` of another simulator, members in order); default: zero.
                With ``x0`` from a warm-up run this continues a stationary motion.
        """
        if not isinstance(road, RoadInput):
            raise ValueError(f"road must be a RoadInput, got {type(road).__name__}")
        if mask is None:
            self._bind_batch(road.n_batch, None if config_index is None
                             else self._config_groups(config_index, road.n_batch))
            self._road = road
            self._road_owned = False
            self._reader = RoadReader(road, self.dt_s, MAX_BLOCK_STEPS + 2)
            sel = np.ones(road.n_batch, dtype=bool)
        else:
            if self._road is None:
                raise ValueError("reset(mask=...) needs a previous full reset(road)")
            sel = np.asarray(mask, dtype=bool)
            if sel.shape != (self._n_batch,):
                raise ValueError(f"mask must have shape ({self._n_batch},), got {sel.shape}")
            if not self._road_owned:  # never write into the caller's arrays
                self._road = self._road.copy()
                self._reader.road = self._road
                self._road_owned = True
            if config_index is not None:
                groups = self._member_group.copy()
                groups[sel] = self._config_groups(config_index, int(sel.sum()))
                self._set_groups(groups)
            if self._road.assign_members(sel, road):
                self._reader.refresh_members(sel)
            else:
                self._road = self._road.replace_members(sel, road)
                self._reader = RoadReader(self._road, self.dt_s, MAX_BLOCK_STEPS + 2)
        n_sel = int(sel.sum())
        idx = np.flatnonzero(sel)
        st = self._state
        st.k[sel] = 0
        nd = len(self.dampers)
        if nd:
            self.clip_count[sel] = 0
            if c0 is None:
                c_init = np.clip(self._cnom[sel], self._cmin, self._cmax)
            else:
                c_init = np.broadcast_to(np.asarray(c0, dtype=float), (n_sel, nd)).copy()
                c_init = self._check_command(c_init[None], member_index=idx)[0]
            st.c[sel] = c_init
            st.cmd[sel] = c_init
        if isinstance(x0, str):
            if x0 == "zero":
                st.x[sel] = 0.0
            elif x0 == "quasi_static":
                u0 = self._reader.heights(st.k, 1)[idx, 0, :]  # (n_sel, 5)
                g = self._member_group[idx]
                rhs = (self._Br_g[g] @ u0[:, :, None])[..., 0]
                st.x[idx, :N_DOF] = np.linalg.solve(self._K_g[g], rhs[..., None])[..., 0]
                st.x[idx, N_DOF:] = 0.0
            else:
                raise ValueError(f"x0 must be 'zero', 'quasi_static' or an array, got {x0!r}")
        else:
            xa = np.asarray(x0, dtype=float)
            try:
                xa = np.broadcast_to(xa, (n_sel, N_STATES))
            except ValueError:
                raise ValueError(f"x0 must have shape ({N_STATES},) or ({n_sel}, {N_STATES}), "
                                 f"got {xa.shape}") from None
            if not np.all(np.isfinite(xa)):
                raise ValueError("x0 must be finite")
            st.x[sel] = xa
        if self.iso_filters:
            st.z[:, :, sel] = 0.0
            st.sum_sq[sel] = 0.0
            st.count[sel] = 0
            if filter_state is not None:
                for key, (q, n_sec) in self._z_index.items():
                    if key not in filter_state:
                        raise ValueError(f"filter_state needs the key {key!r}; has "
                                         f"{sorted(filter_state)}")
                    given = np.asarray(filter_state[key], dtype=float)
                    if given.shape != (n_sec, n_sel, 2):
                        raise ValueError(f"filter_state[{key!r}] must have shape "
                                         f"{(n_sec, n_sel, 2)}, got {given.shape}")
                    if not np.all(np.isfinite(given)):
                        raise ValueError(f"filter_state[{key!r}] must be finite")
                    st.z[q, :n_sec, idx] = np.transpose(given, (1, 0, 2))

    def release_road(self) -> None:
        """Drop the road (and its reading tables) until the next full :meth:`reset`: for a
        simulator used only now and then (the environments' warm-up), so that it neither
        holds memory nor duplicates the road in pickles."""
        self._road = None
        self._reader = None  # type: ignore[assignment]

    def __getstate__(self) -> dict[str, Any]:
        state = dict(self.__dict__)
        state["_plans"] = {}  # derived from the group matrices: rebuilt on use
        return state

    # ------------------------------------------------------------------ state access
    def _require_reset(self) -> RoadInput:
        if self._road is None:
            raise RuntimeError("call reset(road) before stepping the simulator")
        return self._road

    @property
    def n_batch(self) -> int:
        """Number of trajectories (after :meth:`reset`)."""
        return self._n_batch

    @property
    def road(self) -> RoadInput:
        """The current road input."""
        return self._require_reset()

    @property
    def state(self) -> FloatArray:
        """Copy of the state ``x = [X, Ẋ]``, (n_batch, 30) (m, rad, m/s, rad/s)."""
        return self._state.x.copy()

    @property
    def time_s(self) -> FloatArray:
        """(n_batch,) simulation time of each member (s)."""
        return self._state.k * self.dt_s

    @property
    def damper_c(self) -> FloatArray:
        """(n_batch, n_dampers) actual (lagged) damper coefficients (N s/m)."""
        return self._state.c.copy()

    @property
    def engine_state(self) -> EngineState:
        """The engine's state itself (not a copy), for consumers fused with the engine
        (the environments' compiled bookkeeping); read it, never write it."""
        return self._state

    @property
    def command_N_s_per_m(self) -> FloatArray:
        """(n_batch, n_dampers) the damper command held (N s/m)."""
        return self._state.cmd.copy()

    @property
    def c_min_N_s_per_m(self) -> FloatArray:
        """(n_dampers,) lowest coefficient of each semi-active damper (N s/m)."""
        return self._cmin.copy()

    @property
    def c_max_N_s_per_m(self) -> FloatArray:
        """(n_dampers,) highest coefficient of each semi-active damper (N s/m)."""
        return self._cmax.copy()

    @property
    def passive_c(self) -> FloatArray:
        """(n_batch, n_dampers) passive coefficients of the controlled elements (N s/m)."""
        return self._cnom.copy()

    @property
    def filter_state(self) -> dict[str, FloatArray]:
        """Copies of the ISO weighting filter states, (n_sections, n_batch, 2) per signal."""
        z = self._state.z
        return {k: z[q, :ns].copy() for k, (q, ns) in self._z_index.items()}

    def weighted_rms(self) -> dict[str, FloatArray]:
        """ISO 2631-1 weighted RMS (m/s²) since the last reset of the accumulators.

        Keys: ``driver_a_wz`` (Wk, driver vertical), ``driver_a_wx`` (Wd, driver
        longitudinal), ``driver_a_v`` (√(a_wx² + a_wz²)), ``trailer_a_wz`` (Wk, trailer).
        """
        if not self.iso_filters:
            return {}
        st = self._state
        c = st.count
        return iso_metrics(st.sum_sq[:, 0], c, st.sum_sq[:, 1], c, st.sum_sq[:, 2], c,
                           names="sim_key")

    def reset_rms(self) -> None:
        """Restart the running weighted RMS accumulators (the filters keep their state)."""
        if self.iso_filters:
            self._state.sum_sq[...] = 0.0
            self._state.count[...] = 0

    # ------------------------------------------------------------------ commands
    def _check_command(self, c: FloatArray, member_index: NDArray[np.intp] | None = None
                       ) -> FloatArray:
        """Validate commands (n_t, n, n_d) (N s/m): NaN raises; out of range per policy."""
        if not np.all(np.isfinite(c)):
            bad = np.argwhere(~np.isfinite(c))[0]
            raise ValueError(f"damper {self.dampers[bad[-1]].element!r}: command "
                             f"{float(c[tuple(bad)])!r} is not a finite number (N s/m)")
        lo, hi = self._cmin, self._cmax
        out = (c < lo) | (c > hi)
        if not np.any(out):
            return c
        if self.command_out_of_range == "raise":
            t, b, j = (int(v) for v in np.argwhere(out)[0])
            d = self.dampers[j]
            member = int(member_index[b]) if member_index is not None else b
            raise ValueError(
                f"damper {d.element!r} command {float(c[t, b, j])!r} N s/m is outside its range "
                f"[{d.c_min_N_s_per_m}, {d.c_max_N_s_per_m}] N s/m (batch member {member}, "
                f"step {t} of the call); pass command_out_of_range='clip' to clip and count")
        counts = out.sum(axis=0)
        if member_index is None:
            self.clip_count += counts
        else:
            self.clip_count[member_index] += counts
        return np.clip(c, lo, hi)

    def _commands(self, command: ArrayLike | None, n_steps: int, per_step_ok: bool
                  ) -> FloatArray | None:
        """Commands as (n_steps, n_batch, n_d) (or None when held at the current one)."""
        nd = len(self.dampers)
        if command is None:
            return None
        if nd == 0:
            raise ValueError("this simulator has no semi-active dampers; command must be None")
        c = np.asarray(command, dtype=float)
        n = self._n_batch
        if c.shape in ((nd,), (n, nd)):
            held = np.empty((n, nd))
            held[...] = c
            lo, hi = self._cmin, self._cmax
            if not ((held >= lo) & (held <= hi)).all():  # NaN or out of range
                held = self._check_command(held[None])[0].copy()
            self._state.cmd[...] = held
            return None
        if per_step_ok and c.shape == (n, n_steps, nd):
            return self._check_command(np.ascontiguousarray(np.swapaxes(c, 0, 1)))
        shapes = f"({nd},), ({n}, {nd})" + (f" or ({n}, {n_steps}, {nd})" if per_step_ok else "")
        raise ValueError(f"command must have shape {shapes} (N s/m), got {c.shape}")

    # ------------------------------------------------------------------ stepping
    def step(self, command: ArrayLike | None = None, n_steps: int = 1) -> TimeResponse:
        """Advance ``n_steps`` physics steps with the damper command held.

        Args:
            command: damper coefficients (N s/m), (n_dampers,) or (n_batch, n_dampers);
                None keeps the previous command.
            n_steps: physics steps (>= 1), e.g. physics rate / control rate.

        Returns:
            The ``n_steps`` samples as a :class:`TimeResponse` (``y[..., -1]`` is the
            latest).
        """
        self._require_reset()
        n_steps = int(n_steps)
        if n_steps < 1:
            raise ValueError(f"n_steps must be >= 1, got {n_steps}")
        self._commands(command, n_steps, per_step_ok=False)
        return self._run(n_steps, None, record=True)

    def advance(self, command: ArrayLike | None = None, n_steps: int = 1, *,
                per_sample: bool = True, validated: bool = False,
                outputs: bool = True) -> BlockResult:
        """Advance ``n_steps`` (<= 64) physics steps as one engine block: the lean path of
        environment steps (no :class:`TimeResponse`, no copies of the running sums).

        Args:
            command: damper coefficients (N s/m), (n_dampers,) or (n_batch, n_dampers)
                held; None keeps the previous one.
            n_steps: physics steps of the block.
            per_sample: the recorded model outputs at every sample; False: at the last
                sample only (:attr:`BlockResult.y` then has one sample).
            validated: the caller guarantees ``command`` is a float array (n_batch,
                n_dampers) inside every damper's range (the environments clip it), and
                the checks are skipped.
            outputs: False: no model outputs (:attr:`BlockResult.y` has no rows; the
                weighted signals, strokes, rates and coefficients are there as always).

        Returns:
            The block's :class:`~ride_env.sim.engine.BlockResult`; ``y`` rows are
            :attr:`model_output_names`.
        """
        self._require_reset()
        n_steps = int(n_steps)
        if validated:
            self._state.cmd[...] = command
        else:
            self._commands(command, n_steps, per_step_ok=False)
        return self._block_step(self.plan(n_steps, per_sample, outputs), None)

    @property
    def model_output_names(self) -> tuple[str, ...]:
        """The model outputs in :attr:`BlockResult.y` of :meth:`advance`, in row order."""
        return tuple(self._model_out[i] for i in self._rec_rows)

    def _block_step(self, plan: BlockPlan, cmd: FloatArray | None) -> BlockResult:
        st = self._state
        rd = self._reader
        road = rd.road
        if (self.backend == "numba" and not rd.exact and self._n_batch > engine.FUSED_MAX_BATCH
                and plan.m + 2 <= rd.max_steps and road.periodic.all()):
            # the compiled chunks read the periodic grid themselves, chunk by chunk
            grid = GridRoad((road.z_m, road.x_first_m, road.dx_m, road.n_x_member,
                             road.periodic, road.x_start_m, road.speed_m_s,
                             road.axle_distance_m, rd.dt_s))
            return advance(plan, self._gm, st, grid, cmd, self.backend, self.threads)
        U = rd.heights(st.k, plan.m + 2).reshape(self._n_batch, -1)
        return advance(plan, self._gm, st, U, cmd, self.backend, self.threads)

    def simulate(self, duration_s: float, command: ArrayLike | None = None, *,
                 warmup_s: float = 0.0, record: bool = True) -> TimeResponse:
        """Simulate ``duration_s`` seconds (after an optional warm-up) in blocks.

        Args:
            duration_s: recorded duration (s); ``round(duration_s / dt_s)`` steps.
            command: damper coefficients (N s/m): (n_dampers,) or (n_batch, n_dampers) held,
                or (n_batch, n_steps, n_dampers) one per step; None keeps the current one.
            warmup_s: time simulated first and not recorded (the road is read on, the ISO
                filters run, then the RMS accumulators restart); a held ``command`` applies
                during the warm-up too, per-step commands start after it (the warm-up holds
                the previous command).
            record: return the samples (False: only advance and accumulate the RMS).
        """
        self._require_reset()
        n = round(float(duration_s) / self.dt_s)
        n_warm = round(float(warmup_s) / self.dt_s)
        if n < 1 or n_warm < 0:
            raise ValueError(f"need duration_s >= dt_s and warmup_s >= 0, got {duration_s!r}, "
                             f"{warmup_s!r}")
        cmd = self._commands(command, n, per_step_ok=True)
        if n_warm:
            self._run(n_warm, None, record=False)
            self.reset_rms()
        return self._run(n, cmd, record=record)

    def _run(self, n_steps: int, cmd: FloatArray | None, record: bool) -> TimeResponse:
        t0 = self.time_s
        n_out = len(self._out_names)
        y_all = np.empty((self._n_batch, n_out, n_steps if record else 0))
        done = 0
        while done < n_steps:
            m = min(self._block, n_steps - done)
            res = self._block_step(self.plan(m, record), None if cmd is None
                                   else cmd[done:done + m])
            if record and n_out:
                sink = y_all[:, :, done:done + m]
                for col, (kind, i) in enumerate(self._record_plan):
                    if kind == "model":
                        sink[:, col] = res.y[:, self._rec_pos[i]]
                    elif kind == "iso":
                        sink[:, col] = res.w[:, i]
                    elif kind == "road":
                        sink[:, col] = res.u[:, 1:m + 1, i]
                    elif kind == "force":
                        sink[:, col] = res.c[:, i] * res.stroke_rate[:, i]
                    else:  # "c"
                        sink[:, col] = res.c[:, i]
            done += m
        t = np.arange(1, y_all.shape[-1] + 1) * self.dt_s
        return TimeResponse(t_s=t, t0_s=t0, y=y_all, outputs=tuple(self._out_names),
                            units=tuple(self._units), dt_s=self.dt_s,
                            weighted_rms=self.weighted_rms(), clip_count=self.clip_count.copy())
