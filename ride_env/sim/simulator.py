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

Small batches sharing one configuration (e.g. a single Gymnasium environment) are advanced
by a compiled kernel (:mod:`ride_env.sim._kernel`, numba) doing the same arithmetic in one
call per block; larger or mixed-configuration batches, and machines without numba, use the
numpy path (the two agree to round-off, ``tests/test_sim_kernel.py``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg.blas import dgemm as _dgemm

from ride_env import iso2631
from ride_env.metrics import RIDE_OUTPUTS
from ride_env.model import N_AXLES, N_DOF, VehicleModel
from ride_env.sim.dampers import SemiActiveDamper
from ride_env.sim.discretize import (
    N_STATES,
    DiscreteModel,
    discretize,
    output_matrices,
    unique_members,
)
from ride_env.sim.road_input import RoadInput, RoadReader

__all__ = ["DEFAULT_OUTPUTS", "ISO_OUTPUTS", "Simulator", "TimeResponse"]

FloatArray = NDArray[np.float64]

#: Outputs recorded by default (those of the frequency-domain ride analysis).
DEFAULT_OUTPUTS: tuple[str, ...] = RIDE_OUTPUTS

#: ISO 2631-1 weighted signals: name -> (source output, weighting).
ISO_OUTPUTS: dict[str, tuple[str, str]] = {
    "driver_vertical_acc_wk": ("driver_vertical_acc", "Wk"),
    "driver_longitudinal_acc_wd": ("driver_longitudinal_acc", "Wd"),
    "trailer_vertical_acc_wk": ("trailer_vertical_acc", "Wk"),
}

_MAX_RUNS = 8
_PER_STEP_BATCH = 64
_ISO_TOLERANCE = 0.01
#: largest batch stepped by the compiled kernel (:mod:`ride_env.sim._kernel`); larger
#: batches are BLAS-bound and keep the numpy path
_KERNEL_MAX_BATCH = 16
_REC_CODES = {"model": 0, "iso": 1, "road": 2, "force": 3, "c": 4}
_kernel_module: Any = None  # the compiled-kernel module once loaded, False if unavailable


def _load_kernel() -> Any:
    """The :mod:`ride_env.sim._kernel` module (numba), or None when numba is unavailable."""
    global _kernel_module
    if _kernel_module is None:
        try:
            from ride_env.sim import _kernel

            _kernel_module = _kernel
        except ImportError:  # pragma: no cover - numba not installed
            _kernel_module = False
    return _kernel_module or None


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


def _accumulate_numpy(phi_f: FloatArray, x: FloatArray, out: FloatArray) -> None:
    out += x @ phi_f.T


def _accumulate_blas(phi_f: FloatArray, x: FloatArray, out: FloatArray) -> None:
    # out (n, 30) C-order is out.T (30, n) column-major: out.T <- Φ x.T + out.T, in place
    _dgemm(1.0, phi_f, x.T, 1.0, out.T, overwrite_c=1)


def _select_accumulate() -> Any:
    """``out += x Φᵀ`` in one BLAS call (dgemm, beta = 1) when it works in place."""
    try:
        rng = np.random.default_rng(0)
        phi = np.asfortranarray(rng.standard_normal((N_STATES, N_STATES)))
        x = rng.standard_normal((3, N_STATES))
        out = rng.standard_normal((3, N_STATES))
        want = out + x @ phi.T
        _accumulate_blas(phi, x, out)
        if np.allclose(out, want, rtol=1e-12, atol=1e-12):
            return _accumulate_blas
    except Exception:  # pragma: no cover - scipy without a usable dgemm
        pass
    return _accumulate_numpy  # pragma: no cover


_accumulate = _select_accumulate()


class _ShortBlockFilter:
    """A WeightingFilter's cascade applied to short blocks with precomputed matrices.

    The cascade of direct-form-II-transposed sections is linear in (state, input) with the
    state exactly ``WeightingFilter.state`` (sosfilt's ``zi``): z_{k+1} = A z_k + B x_k,
    w_k = C z_k + D x_k. For a block of m <= ``max_block`` samples,
    ``w = x Tᵀ + z0 Oᵀ`` and ``z_m = z0 (A^m)ᵀ + x Rᵀ`` (four small products instead of
    ``sosfilt``'s per-call overhead); longer blocks use ``WeightingFilter.filter``. Same
    filter, same state; results agree with sosfilt to ~1e-11 relative (round-off).
    """

    max_block = 64

    def __init__(self, sos: FloatArray) -> None:
        ns = sos.shape[0]
        A, B, c, d = iso2631.sos_state_space(sos)
        self.n_sections = ns
        self.A, self.B, self.C, self.D = A, B, c, d
        self._cache: dict[int, tuple[FloatArray, ...]] = {}

    def _matrices(self, m: int) -> tuple[FloatArray, ...]:
        if m not in self._cache:
            n = self.A.shape[0]
            O = np.empty((m, n))
            T = np.zeros((m, m))
            R = np.empty((n, m))
            Ak = np.eye(n)
            h = [self.D]
            for j in range(m):
                O[j] = self.C @ Ak
                Ak = self.A @ Ak
            v = self.B.copy()
            for _ in range(1, m):
                h.append(float(self.C @ v))
                v = self.A @ v
            for j in range(m):
                T[j, : j + 1] = np.array(h[: j + 1])[::-1]
            v = self.B.copy()
            for i in range(m - 1, -1, -1):
                R[:, i] = v
                v = self.A @ v
            self._cache[m] = (np.ascontiguousarray(T.T), np.ascontiguousarray(O.T),
                              np.ascontiguousarray(Ak.T), np.ascontiguousarray(R.T))
        return self._cache[m]

    def filter(self, filt: iso2631.WeightingFilter, x: FloatArray) -> FloatArray:
        """Filter x (n_batch, m) from, and update, ``filt``'s state."""
        m = x.shape[1]
        if m > self.max_block:
            return filt.filter(x)
        Tt, Ot, Amt, Rt = self._matrices(m)
        z = filt.state  # (n_sections, n_batch, 2)
        z0 = np.ascontiguousarray(np.transpose(z, (1, 0, 2))).reshape(x.shape[0], -1)
        w = x @ Tt + z0 @ Ot
        zm = z0 @ Amt + x @ Rt
        filt.state = np.transpose(zm.reshape(x.shape[0], self.n_sections, 2), (1, 0, 2))
        return w


def _runs(groups: NDArray[np.intp]) -> list[tuple[int, int, int]]:
    """Contiguous runs (start, stop, group) of equal entries."""
    edges = np.flatnonzero(np.diff(groups)) + 1
    starts = np.concatenate([[0], edges])
    stops = np.concatenate([edges, [groups.size]])
    return [(int(s), int(e), int(groups[s])) for s, e in zip(starts, stops, strict=True)]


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
        chunk_steps: steps per internal block (memory ~ chunk × n_batch × 30 × 8 B);
            default ``clip(65536 // n_batch, 16, 4096)``. Results do not depend on it
            (beyond round-off).

    Call :meth:`reset` with a :class:`RoadInput` before :meth:`step` or :meth:`simulate`.
    """

    def __init__(self, model: VehicleModel, dt_s: float = 1e-3, *,
                 dampers: Sequence[SemiActiveDamper] = (),
                 outputs: Sequence[str] = DEFAULT_OUTPUTS, iso_filters: bool = True,
                 command_out_of_range: Literal["raise", "clip"] = "raise",
                 chunk_steps: int | None = None, _use_kernel: bool | None = None) -> None:
        # _use_kernel (private, for tests): None = compiled kernel for small shared batches
        # when numba is importable; False = always numpy; True = kernel whenever shared
        self._use_kernel = _use_kernel
        if _use_kernel and _load_kernel() is None:
            raise ImportError("_use_kernel=True needs numba")
        dt = float(dt_s)
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"dt_s must be finite and > 0 s, got {dt_s!r}")
        if command_out_of_range not in ("raise", "clip"):
            raise ValueError(f"command_out_of_range must be 'raise' or 'clip', got "
                             f"{command_out_of_range!r}")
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
        if self.chunk_steps is not None and self.chunk_steps < 1:
            raise ValueError(f"chunk_steps must be >= 1, got {chunk_steps!r}")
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
        dm = self.discrete
        self._PT = np.ascontiguousarray(np.swapaxes(dm.phi, 1, 2))
        self._PF = [np.asfortranarray(p) for p in dm.phi]  # Φ for BLAS (column-major)
        self._B0T = np.ascontiguousarray(np.swapaxes(dm.b0, 1, 2))
        self._B1T = np.ascontiguousarray(np.swapaxes(dm.b1, 1, 2))
        self._cnom_g = cnom
        self._K_g, self._Br_g = umodel.K, umodel.Br
        gx = np.zeros((umodel.n_batch, nd, N_STATES))
        gx[:, :, :N_DOF] = g
        gv = np.zeros((umodel.n_batch, nd, N_STATES))
        gv[:, :, N_DOF:] = g
        self._GxT = np.ascontiguousarray(np.swapaxes(gx, 1, 2))
        self._GvT = np.ascontiguousarray(np.swapaxes(gv, 1, 2))
        self._GfT = np.ascontiguousarray(np.swapaxes(dm.gamma_f, 1, 2))
        S = gx @ dm.gamma_f  # (n_g, nd, nd): deflection change per unit force held one step
        self._S = S
        self._ST = np.ascontiguousarray(np.swapaxes(S, 1, 2))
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
        self._OxT = np.ascontiguousarray(np.swapaxes(ox, 1, 2))
        self._OuT = np.ascontiguousarray(np.swapaxes(ou, 1, 2))
        self._OvT = np.ascontiguousarray(np.swapaxes(ov, 1, 2))
        self._OfT = np.ascontiguousarray(np.swapaxes(of, 1, 2))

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
        self._n_groups = int(self._PT.shape[0])
        runs = _runs(groups)
        self._run_list = runs if len(runs) <= _MAX_RUNS else None
        # one configuration for every trajectory (any one): the fast shared-matrix paths
        self._shared = bool(np.all(groups == groups[0]))
        self._g0 = int(groups[0])
        self._cnom = self._cnom_g[groups]
        self._S_member = self._S[groups] if len(self.dampers) else self._S
        self._kernel = None
        n = groups.size
        if self._shared and self._use_kernel is not False and (
                self._use_kernel or n <= _KERNEL_MAX_BATCH):
            kern = _load_kernel()
            if kern is not None:
                self._kernel = kern.advance_block
                g0 = self._g0
                self._kmats = (self._PT[g0], self._B0T[g0], self._B1T[g0], self._GxT[g0],
                               self._GvT[g0], self._GfT[g0], np.ascontiguousarray(self._S[g0]),
                               np.ascontiguousarray(self._cnom), self._alpha.astype(float),
                               self._beta.astype(float), 1.0 / self.dt_s)
                self._kout = (self._OxT[g0], self._OuT[g0], self._OvT[g0], self._OfT[g0])
                self._kplan = (np.array([_REC_CODES[k] for k, _ in self._record_plan],
                                        dtype=np.int64),
                               np.array([i for _, i in self._record_plan], dtype=np.int64))
                self._kdummy = (np.zeros((1, 6)), np.zeros((1, n, 2)), np.zeros(n),
                                np.zeros(n, dtype=np.int64))
                self._kiso_src = np.array(list(self._iso_src.values()), dtype=np.int64)

    def _bind_batch(self, n: int, groups: NDArray[np.intp] | None = None) -> None:
        if groups is None:
            if self.model.n_batch not in (1, n):
                raise ValueError(f"the model has {self.model.n_batch} members; the road must "
                                 f"have 1 or the same number of members (or pass "
                                 f"config_index), got {n}")
            groups = (np.zeros(n, dtype=np.intp) if self.model.n_batch == 1
                      else self._model_groups.astype(np.intp))
        self._n_batch = n
        self._set_groups(groups)
        self._chunk = self.chunk_steps or int(np.clip(2**16 // n, 16, 4096))
        # per-step road products for large batches (keeps the working set in cache);
        # road terms of a whole block in one product for small ones
        self._per_step = n >= _PER_STEP_BATCH
        nd = len(self.dampers)
        self._x = np.zeros((n, N_STATES))
        self._k = np.zeros(n, dtype=np.int64)
        self._c = np.zeros((n, nd))
        self._cmd = np.zeros((n, nd))
        self.clip_count = np.zeros((n, nd), dtype=np.int64)
        if self.iso_filters:
            fs = 1.0 / self.dt_s
            self._filters = {k: iso2631.WeightingFilter(w, fs, n)
                             for k, (_, w) in ISO_OUTPUTS.items()}
            self._blocks = {k: _ShortBlockFilter(f.sos) for k, f in self._filters.items()}
            self._rms = {k: iso2631.RunningRMS(n) for k in ISO_OUTPUTS}
            self._ksos = tuple(np.ascontiguousarray(f.sos, dtype=float)
                               for f in self._filters.values())
        self._kone = np.ones(n, dtype=np.int64)

    def _apply(self, x: FloatArray, mats: FloatArray) -> FloatArray:
        """x (..., n_batch, k) times each member's matrix mats[group] (k, j)."""
        if self._shared:
            if x.ndim > 2 and x.flags.c_contiguous:
                return (x.reshape(-1, x.shape[-1]) @ mats[self._g0]).reshape(*x.shape[:-1], -1)
            return x @ mats[self._g0]
        if self._run_list is not None:
            out = np.empty((*x.shape[:-1], mats.shape[-1]))
            for s, e, g in self._run_list:
                np.matmul(x[..., s:e, :], mats[g], out=out[..., s:e, :])
            return out
        return np.matmul(x[..., None, :], mats[self._member_group])[..., 0, :]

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
            self._reader = RoadReader(road, self.dt_s, self._chunk + 2)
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
                self._reader = RoadReader(self._road, self.dt_s, self._chunk + 2)
        n_sel = int(sel.sum())
        idx = np.flatnonzero(sel)
        self._k[sel] = 0
        nd = len(self.dampers)
        if nd:
            self.clip_count[sel] = 0
            if c0 is None:
                c_init = np.clip(self._cnom[sel], self._cmin, self._cmax)
            else:
                c_init = np.broadcast_to(np.asarray(c0, dtype=float), (n_sel, nd)).copy()
                c_init = self._check_command(c_init[None], member_index=idx)[0]
            self._c[sel] = c_init
            self._cmd[sel] = c_init
        if isinstance(x0, str):
            if x0 == "zero":
                self._x[sel] = 0.0
            elif x0 == "quasi_static":
                u0 = self._reader.heights(self._k, 1)[idx, 0, :]  # (n_sel, 5)
                g = self._member_group[idx]
                rhs = (self._Br_g[g] @ u0[:, :, None])[..., 0]
                self._x[idx, :N_DOF] = np.linalg.solve(self._K_g[g], rhs[..., None])[..., 0]
                self._x[idx, N_DOF:] = 0.0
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
            self._x[sel] = xa
        if self.iso_filters:
            for f in self._filters.values():
                f.reset(sel)
            for r in self._rms.values():
                r.reset(sel)
            if filter_state is not None:
                for key, f in self._filters.items():
                    if key not in filter_state:
                        raise ValueError(f"filter_state needs the key {key!r}; has "
                                         f"{sorted(filter_state)}")
                    st = f.state
                    given = np.asarray(filter_state[key], dtype=float)
                    if given.shape != (st.shape[0], n_sel, st.shape[2]):
                        raise ValueError(f"filter_state[{key!r}] must have shape "
                                         f"{(st.shape[0], n_sel, st.shape[2])}, got "
                                         f"{given.shape}")
                    st[:, sel] = given
                    f.state = st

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
        return self._x.copy()

    @property
    def time_s(self) -> FloatArray:
        """(n_batch,) simulation time of each member (s)."""
        return self._k * self.dt_s

    @property
    def damper_c(self) -> FloatArray:
        """(n_batch, n_dampers) actual (lagged) damper coefficients (N s/m)."""
        return self._c.copy()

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
        return {k: f.state.copy() for k, f in self._filters.items()} if self.iso_filters else {}

    def weighted_rms(self) -> dict[str, FloatArray]:
        """ISO 2631-1 weighted RMS (m/s²) since the last reset of the accumulators.

        Keys: ``driver_a_wz`` (Wk, driver vertical), ``driver_a_wx`` (Wd, driver
        longitudinal), ``driver_a_v`` (√(a_wx² + a_wz²)), ``trailer_a_wz`` (Wk, trailer).
        """
        if not self.iso_filters:
            return {}
        rz, rx, rt = (self._rms[k] for k in ISO_OUTPUTS)
        # RunningRMS.value and iso2631.combined(wx, wz), inlined (same arithmetic)
        wz = np.sqrt(rz.sum_sq / np.maximum(rz.count, 1))
        wx = np.sqrt(rx.sum_sq / np.maximum(rx.count, 1))
        return {"driver_a_wz": wz, "driver_a_wx": wx,
                "driver_a_v": np.sqrt(wx * wx + wz * wz),
                "trailer_a_wz": np.sqrt(rt.sum_sq / np.maximum(rt.count, 1))}

    def reset_rms(self) -> None:
        """Restart the running weighted RMS accumulators (the filters keep their state)."""
        if self.iso_filters:
            for r in self._rms.values():
                r.reset()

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
            self._cmd = held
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

    def step_samples(self, command: ArrayLike | None = None, n_steps: int = 1, *,
                     validated: bool = False) -> FloatArray:
        """:meth:`step` returning only the samples ``y`` (n_batch, n_outputs, n_steps).

        The lean path of environment steps: no :class:`TimeResponse`, no copies of the
        running RMS or clip counts (read :meth:`weighted_rms` when needed). With
        ``validated=True`` the caller guarantees ``command`` is a fresh float array of shape
        (n_batch, n_dampers) inside every damper's range (the environments clip it), and
        the checks are skipped.
        """
        self._require_reset()
        if validated:
            self._cmd = command  # type: ignore[assignment]
        else:
            self._commands(command, n_steps, per_step_ok=False)
        if self._kernel is None or not 1 <= n_steps <= self._chunk:
            return self.step(None, n_steps).y
        y = np.empty((self._n_batch, len(self._out_names), n_steps))
        self._advance_kernel(n_steps, None, y, 0)
        return y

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
            m = min(self._chunk, n_steps - done)
            c = None if cmd is None else cmd[done:done + m]
            if self._kernel is not None:
                self._advance_kernel(m, c, y_all, done)
            else:
                self._advance(m, c, y_all[:, :, done:done + m] if record and n_out else None)
            done += m
        t = np.arange(1, y_all.shape[-1] + 1) * self.dt_s
        return TimeResponse(t_s=t, t0_s=t0, y=y_all, outputs=tuple(self._out_names),
                            units=tuple(self._units), dt_s=self.dt_s,
                            weighted_rms=self.weighted_rms(), clip_count=self.clip_count.copy())

    def _advance_kernel(self, m: int, cmd: FloatArray | None, y_all: FloatArray,
                        off: int) -> None:
        """:meth:`_advance` by the compiled kernel (shared configuration, small batch);
        records samples ``off .. off + m - 1`` of ``y_all`` (when it has any)."""
        rd = self._reader
        if rd.exact and m + 2 <= rd.max_steps:
            uflat, k0, period = rd._flat, self._k, rd.road.axle_n_t
        else:
            nb = self._n_batch
            uflat = rd.heights(self._k, m + 2).reshape(nb, (m + 2) * N_AXLES)
            k0 = period = self._kone
        if self.iso_filters:
            filters = tuple(self._filters.values())
            for f in filters:
                if not f._z.flags.c_contiguous:
                    f._z = np.ascontiguousarray(f._z)
            rms = tuple(self._rms.values())
            sos, zs = self._ksos, tuple(f._z for f in filters)
            ssq, cnt = tuple(r.sum_sq for r in rms), tuple(r.count for r in rms)
            iso_src = self._kiso_src
        else:
            d = self._kdummy
            sos, zs, ssq, cnt = (d[0],) * 3, (d[1],) * 3, (d[2],) * 3, (d[3],) * 3
            iso_src = self._kiso_src
        self._kernel(self._x, uflat, k0, period, m, *self._kmats, self._c,
                     self._cmd[None] if cmd is None else cmd, *self._kout,
                     self.iso_filters or (y_all.shape[1] > 0 and y_all.shape[2] > 0),
                     sos, zs, ssq, cnt, iso_src, *self._kplan, y_all, off)
        self._k = self._k + m
        if cmd is not None:
            self._cmd = np.array(cmd[-1], copy=True)

    def _advance(self, m: int, cmd: FloatArray | None, sink: FloatArray | None) -> None:
        """Advance m steps; write the recorded outputs into sink (n_batch, n_out, m)."""
        self._require_reset()
        nb = self._n_batch
        U_mm = self._reader.heights(self._k, m + 2)  # [b, j] = u_{k+j}, (nb, m+2, 5)
        nd = len(self.dampers)
        want_y = sink is not None or self.iso_filters
        shared = self._shared
        per_step = self._per_step and shared
        # time-major history for the block-road-term path; member-major samples for outputs
        H = np.empty((m + 1, nb, N_STATES)) if (want_y or not per_step) else None
        if per_step:
            # member-major rows: [u_{k+i}, u_{k+i+1}] are 10 adjacent numbers per member
            Uf = U_mm.reshape(nb, (m + 2) * N_AXLES)
            B01T = np.concatenate([self._B0T[self._g0], self._B1T[self._g0]], axis=0)
        else:
            assert H is not None
            U = np.ascontiguousarray(U_mm.transpose(1, 0, 2))
            H[1:] = self._apply(U[0:m], self._B0T)
            H[1:] += self._apply(U[1:m + 1], self._B1T)
        x = self._x.copy()
        if H is not None:
            H[0] = x
        xb = np.empty((nb, N_STATES))
        PF = self._PF[self._g0]
        C_hist = np.empty((m, nb, nd)) if nd else None
        sa = _SemiActiveStep(self, shared) if nd else None
        if sa is not None:
            sa.start(x)
        for i in range(m):
            # passive prediction x~_{i+1} = Φ x_i + B0 u_i + B1 u_{i+1}
            if per_step:
                np.matmul(Uf[:, N_AXLES * i:N_AXLES * (i + 2)], B01T, out=xb)
                _accumulate(PF, x, xb)  # xb += x Φᵀ
                x, xb = xb, x
                if H is not None:
                    H[i + 1] = x
            else:
                assert H is not None
                if shared:
                    _accumulate(PF, H[i], H[i + 1])
                else:
                    H[i + 1] += self._apply(H[i], self._PT)
                x = H[i + 1]
            if sa is not None:
                assert C_hist is not None
                sa.correct(x, None if cmd is None else cmd[i])  # in place
                C_hist[i] = sa.c_act
        self._x = np.array(x, copy=True)
        self._k = self._k + m
        if sa is not None:
            self._c = np.array(sa.c_act, copy=True)
            if cmd is not None:
                self._cmd = np.array(cmd[-1], copy=True)
        if want_y:
            assert H is not None
            U = np.ascontiguousarray(U_mm.transpose(1, 0, 2))
            self._outputs(H[1:], U, C_hist, m, sink)

    def _outputs(self, X: FloatArray, U: FloatArray, C: FloatArray | None, m: int,
                 sink: FloatArray | None) -> None:
        """Outputs at m samples, time-major: X (m, n_b, 30) at steps k+1 .. k+m, U (m+2, n_b, 5)
        road samples at steps k .. k+m+1, C (m, n_b, n_d) damper coefficients. Runs the ISO
        filters and fills ``sink`` (n_b, n_out, m)."""
        dt = self.dt_s
        nd = len(self.dampers)
        Y = None
        if self._model_out:
            ud = (U[2:m + 2] - U[0:m]) * (0.5 / dt)
            Y = self._apply(X, self._OxT)
            Y += self._apply(U[1:m + 1], self._OuT)
            Y += self._apply(ud, self._OvT)
        vel = None
        if nd:
            assert C is not None
            vel = self._apply(X, self._GvT)  # (m, nb, nd) deflection rates
            if Y is not None:
                Y += self._apply(-(C - self._cnom) * vel, self._OfT)
        W: list[FloatArray] = []
        if self.iso_filters:
            assert Y is not None
            for key, i_src in self._iso_src.items():
                w = self._blocks[key].filter(self._filters[key],
                                             np.ascontiguousarray(Y[:, :, i_src].T))
                self._rms[key].update(w)
                W.append(w)
        if sink is None:
            return
        for col, (kind, i) in enumerate(self._record_plan):
            if kind == "model":
                assert Y is not None
                sink[:, col, :] = Y[:, :, i].T
            elif kind == "iso":
                sink[:, col, :] = W[i]
            elif kind == "road":
                sink[:, col, :] = U[1:m + 1, :, i].T
            elif kind == "force":
                assert C is not None and vel is not None
                sink[:, col, :] = (C[:, :, i] * vel[:, :, i]).T
            else:  # "c"
                assert C is not None
                sink[:, col, :] = C[:, :, i].T


class _SemiActiveStep:
    """The implicit semi-active force of one step (see the module docstring).

    After the passive prediction x~ of a step: r = G x~ − Δ_k (deflection change without the
    force), c̄ the lagged coefficient's step mean, δ = (c̄ − c_nom)/dt, and
    f = −δ ⊙ (r + S f), i.e. (I + diag(δ) S) f = −δ ⊙ r with S = G Γ_f; then
    x_{k+1} = x~ + Γ_f f and Δ_{k+1} = G x~ + S f.
    """

    def __init__(self, sim: Simulator, shared: bool) -> None:
        self.sim = sim
        self.shared = shared
        self.nd = len(sim.dampers)
        self.inv_dt = 1.0 / sim.dt_s
        self.alpha, self.beta = sim._alpha, sim._beta
        self.cnom = sim._cnom
        self.c_act = np.array(sim._c, copy=True)
        self.held = sim._cmd
        if shared:
            g0 = sim._g0
            self.GxT, self.GfT, self.ST = sim._GxT[g0], sim._GfT[g0], sim._ST[g0]
            self.S = sim._S[g0]
        else:
            self.GxT, self.GfT, self.ST = sim._GxT, sim._GfT, sim._ST
            self.S = sim._S_member
        self.s11 = ((self.S[0, 0] if self.S.ndim == 2 else self.S[:, :1, 0])
                    if self.nd == 1 else 0.0)
        self.eye = np.eye(self.nd)

    def mm(self, x: FloatArray, M: FloatArray) -> FloatArray:
        return x @ M if self.shared else self.sim._apply(x, M)

    def start(self, x: FloatArray) -> None:
        self.d_cur = self.mm(x, self.GxT)

    def correct(self, x: FloatArray, cmd: FloatArray | None) -> None:
        q = self.mm(x, self.GxT)
        r = q - self.d_cur
        cc = self.held if cmd is None else cmd
        diff = self.c_act - cc
        c_bar = cc + diff * self.beta
        self.c_act = cc + diff * self.alpha
        dl = (c_bar - self.cnom) * self.inv_dt
        if self.nd == 1:
            f = -dl * r / (1.0 + dl * self.s11)
        else:
            f = np.linalg.solve(self.eye + dl[:, :, None] * self.S, (-dl * r)[..., None])[..., 0]
        x += self.mm(f, self.GfT)
        self.d_cur = q + self.mm(f, self.ST)
