"""The stepping engine of :class:`~ride_env.sim.Simulator`: immutable plans, explicit state.

One physics step (``dt_s``) of one trajectory, from state ``x_i`` (30), damper coefficient
``c_i`` and command ``c_cmd`` (see ``docs/SIMULATOR.md`` and :mod:`ride_env.sim.simulator`):

* passive prediction ``x~ = Φ x_i + B0 u_i + B1 u_{i+1}``;
* lag: ``c̄ = c_cmd + (c_i − c_cmd) β``, ``c_{i+1} = c_cmd + (c_i − c_cmd) α``,
  ``δ = (c̄ − c_nom)/dt``;
* implicit semi-active force: ``r = G x~ − Δ_i``, ``(I + diag(δ) S) f_i = −δ ⊙ r``,
  ``x_{i+1} = x~ + Γ_f f_i``, ``Δ_{i+1} = G x~ + S f_i`` (``S = G Γ_f``);
* outputs at the sample ``y = Ox x_{i+1} + Ou u_{i+1} + Ov (u_{i+2} − u_i)/(2 dt) + Of h_i``
  with the sample's semi-active force ``h_i = −(c_{i+1} − c_nom) ⊙ Gv x_{i+1}``;
* the ISO 2631-1 weighting cascades (direct-form-II-transposed second-order sections, the
  arithmetic of ``scipy.signal.sosfilt``) on the weighted signals, and their running sums
  of squares.

**Lifted blocks.** Everything but the force solve is linear, so a block of ``m`` steps is
three parts, with every matrix built once per configuration group and block length
(:class:`BlockPlan`):

1. ``[x_0, U] @ M1`` gives, for every step, the deflection change without the block's
   forces ``D_i = G(x^p_{i+1} − x^p_i)``, the passive deflection rates ``Vp_{i+1}`` and
   ``Δ_0`` (``U`` the road samples ``u_0 .. u_{m+1}``, ``x^p`` the force-free response);
2. the force recursion, per member (the only nonlinear part; compiled with numba, or
   vectorised numpy): ``r_i = D_i + Σ_{j<i} E_{i−j} f_j`` with ``E_l = G Φ^{l−1}(Φ − I) Γ_f``,
   the solve for ``f_i``, ``Δ_{i+1} = Δ_i + r_i + S f_i``,
   ``vel_{i+1} = Vp_{i+1} + Σ_{j≤i} Gv Φ^{i−j} Γ_f f_j`` and ``h_i``;
3. ``[x_0, U, F, H] @ M3`` gives ``x_m``, the weighted signals' inputs at every sample and
   the recorded outputs (at every sample, or at the last one only); then the ISO cascades
   filter the block's inputs sample by sample from their states (``sosfilt`` with ``zi``,
   or its compiled twin). The cascades are not lifted: Wd's sections have poles close to
   z = 1 at 1 kHz, and a state-space form of them loses six digits over a few seconds
   where the direct form keeps sosfilt's accuracy.

Per member and block this is two dense products (BLAS) per configuration group instead of
``m`` rounds of small ones; the arithmetic is the step above reassociated, so results agree
with the step-by-step recursion to round-off (``tests/test_engine.py`` checks it against an
independent step-by-step implementation, for every backend and path).

**Backends.** ``"numpy"``: products by BLAS, the recursion vectorised over members in
numpy, the cascades by ``scipy.signal.sosfilt``. ``"numba"`` (:mod:`numba`, optional at
run time): the whole block in one compiled call; batches of at most
:data:`FUSED_MAX_BATCH` members (single environments) member by member, larger ones each
group's members in chunks of :data:`CHUNK_MEMBERS` (members last inside a chunk: the
inputs gathered, part 1 by BLAS, the recursion, part 3 by BLAS without the rows of ``H``,
whose only effect ``Of h_i`` is added in the loop, the cascades across the chunk's
members, the results scattered), on periodic grid roads reading the road itself
(:class:`GridRoad`). ``"auto"``: numba when importable.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray
from scipy import signal

from ride_env.model import N_AXLES

__all__ = ["BACKENDS", "BlockPlan", "BlockResult", "EngineState", "GridRoad", "GroupMatrices",
           "advance", "build_plan", "compiled_helpers", "resolve_backend", "resolve_threads"]

FloatArray = NDArray[np.float64]
N_STATES = 30

#: Engine backends: ``auto`` (numba when importable, else numpy), ``numpy``, ``numba``.
BACKENDS = ("auto", "numpy", "numba")
Backend = Literal["auto", "numpy", "numba"]

#: largest batch the numba backend advances member by member in one compiled call (the
#: per-call overhead of the products dominates below it)
FUSED_MAX_BATCH = 16
#: members per chunk of the numba backend's larger batches (a chunk's inputs, forces and
#: outputs stay in the core's cache between the stages of a block)
CHUNK_MEMBERS = 48

_numba_module: Any = None  # the compiled helpers once loaded, False when unavailable


def compiled_helpers() -> Any:
    """The compiled parts (:mod:`ride_env.sim._engine_numba`), or None without numba
    (imported once)."""
    global _numba_module
    if _numba_module is None:
        try:
            from ride_env.sim import _engine_numba

            _numba_module = _engine_numba
        except ImportError:  # pragma: no cover - numba not installed
            _numba_module = False
    return _numba_module or None


def resolve_threads(threads: int, backend: str) -> int:
    """``threads`` checked: a whole number from 1 to the numba threads available
    (``numba.config.NUMBA_NUM_THREADS``, the cores unless the ``NUMBA_NUM_THREADS``
    environment variable says otherwise), more than 1 only with the numba backend."""
    if isinstance(threads, bool) or not isinstance(threads, int | np.integer):
        raise ValueError(f"threads must be a whole number >= 1, got {threads!r}")
    threads = int(threads)
    if threads < 1:
        raise ValueError(f"threads must be >= 1, got {threads}")
    if threads == 1:
        return 1
    if backend != "numba":
        raise ValueError(f"threads={threads} needs the numba backend (got backend "
                         f"{backend!r}); the numpy backend runs on the calling thread")
    import numba

    n_max = int(numba.config.NUMBA_NUM_THREADS)
    if threads > n_max:
        raise ValueError(f"threads={threads} is more than the {n_max} numba threads of this "
                         f"machine (NUMBA_NUM_THREADS); allowed: 1 to {n_max}")
    return threads


def numba_threads(threads: int) -> None:
    """Let numba's parallel kernels called from this thread use ``threads`` threads."""
    import numba

    if numba.get_num_threads() != threads:
        numba.set_num_threads(threads)


def resolve_backend(backend: str) -> str:
    """``"numpy"`` or ``"numba"`` for a requested backend (``"auto"`` picks numba when
    importable); ValueError for an unknown name, ImportError for numba without numba."""
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {', '.join(BACKENDS)}, got {backend!r}")
    if backend == "numpy":
        return "numpy"
    if compiled_helpers() is None:
        if backend == "numba":
            raise ImportError("backend='numba' needs the numba package (pip install numba); "
                              "use backend='numpy' or 'auto'")
        return "numpy"  # pragma: no cover - numba is a dependency
    return "numba"


@dataclass(frozen=True, eq=False)
class GroupMatrices:
    """The discrete model of every configuration group, stacked on axis 0 (G groups).

    Attributes:
        dt_s: physics step (s).
        phi, b0, b1: (G, 30, 30), (G, 30, 5), (G, 30, 5) exact step matrices.
        gamma_f: (G, 30, nd) force input of the semi-active dampers (per N).
        gx, gv: (G, nd, 30) each damper's deflection (m) and deflection rate (m/s) rows.
        cnom: (G, nd) passive coefficients of the controlled elements (N s/m).
        alpha, beta: (nd,) lag factors over one step (new value, step mean).
        c_min, c_max: (nd,) the dampers' coefficient ranges (N s/m).
        ox, ou, ov, of: (G, ny, ·) model outputs ``y = Ox x + Ou u + Ov u̇ + Of h``.
        iso_sos: second-order sections of each weighted signal's filter.
        iso_src: row of ``ox`` filtered by each weighted signal.
        sos_padded: (n_iso, max sections, 6) the cascades, shorter ones padded with
            identity sections (``[1, 0, 0, 1, 0, 0]``: output = input exactly, state stays
            zero); derived.
    """

    dt_s: float
    phi: FloatArray
    b0: FloatArray
    b1: FloatArray
    gamma_f: FloatArray
    gx: FloatArray
    gv: FloatArray
    cnom: FloatArray
    alpha: FloatArray
    beta: FloatArray
    c_min: FloatArray
    c_max: FloatArray
    ox: FloatArray
    ou: FloatArray
    ov: FloatArray
    of: FloatArray
    iso_sos: tuple[FloatArray, ...]
    iso_src: tuple[int, ...]
    sos_padded: FloatArray = field(init=False, repr=False)

    @property
    def n_groups(self) -> int:
        return int(self.phi.shape[0])

    @property
    def n_dampers(self) -> int:
        return int(self.gx.shape[1])

    @property
    def iso_sections(self) -> tuple[int, ...]:
        """Second-order sections of each weighted signal's cascade."""
        return tuple(int(s.shape[0]) for s in self.iso_sos)

    def __post_init__(self) -> None:
        n_max = max(self.iso_sections, default=0)
        pad = np.zeros((len(self.iso_sos), n_max, 6))
        pad[:, :, 0] = pad[:, :, 3] = 1.0
        for q, sos in enumerate(self.iso_sos):
            pad[q, :sos.shape[0]] = sos
        object.__setattr__(self, "sos_padded", pad)


@dataclass(frozen=True, eq=False)
class BlockPlan:
    """The lifted maps of an ``m``-step block (see the module docstring), per group.

    Attributes:
        m: physics steps per block.
        out_rows: rows of :attr:`GroupMatrices.ox` recorded by part 3.
        per_sample: the recorded outputs at every sample (else at the block's last one).
        M1: (G, 30 + 5(m+2), nd + 2 m nd): ``[Δ_0 | D_0..D_{m−1} | Vp_1..Vp_m]``.
        E: (G, m, nd, nd): ``E[l]`` for l ≥ 1 (``E[0]`` unused, zero).
        KV: (G, m, nd, nd): ``Gv Φ^l Γ_f``.
        S: (G, nd, nd): ``G Γ_f``.
        M1T: ``M1`` transposed (G, nd + 2 m nd, 30 + 5(m+2)), contiguous.
        dominant: ``I + diag(δ) S`` is diagonally dominant by a wide margin (every row's
            off-diagonal and diagonal deviation sum below 1/4) for every coefficient in
            the dampers' ranges, so the compiled recursion may solve without pivoting.
        M3: (G, 30 + 5(m+2) + 2 m nd, 30 + n_iso m + n_out n_s):
            ``[x_0, U, F, H] → [x_m, S, Y]`` (S the weighted signals' inputs, n_s = m or 1).
        M3T: (G, 30 + n_iso m + n_out n_s, 30 + 5(m+2) + m nd): the rows ``[x_0, U, F]``
            of ``M3`` transposed, contiguous (the rows of ``H`` only carry ``Of h_i`` to
            the outputs of sample i: the compiled chunks add them with ``ofw``, ``ofy``).
        ofw: (G, n_iso, nd) the rows of ``Of`` of the weighted signals' inputs.
        ofy: (G, n_out, nd) the rows of ``Of`` of the recorded outputs.
    """

    m: int
    out_rows: tuple[int, ...]
    per_sample: bool
    M1: FloatArray
    E: FloatArray
    KV: FloatArray
    S: FloatArray
    M3: FloatArray
    M1T: FloatArray
    M3T: FloatArray
    ofw: FloatArray
    ofy: FloatArray
    dominant: bool = True

    @property
    def n_samples_out(self) -> int:
        return self.m if self.per_sample else 1


def build_plan(gm: GroupMatrices, m: int, out_rows: tuple[int, ...] = (),
               per_sample: bool = True) -> BlockPlan:
    """The :class:`BlockPlan` of ``m``-step blocks recording the model outputs ``out_rows``
    (rows of ``gm.ox``) at every sample (``per_sample``) or at the block's last sample."""
    m = int(m)
    if m < 1:
        raise ValueError(f"a block needs at least one step, got m={m}")
    G, nd = gm.n_groups, gm.n_dampers
    n_iso = len(gm.iso_sos)
    nu = N_AXLES * (m + 2)
    # rows of the input vector V = [x0 | U | F | H]; columns of part 3 [x_m | S | Y]
    r_u, r_f = N_STATES, N_STATES + nu
    r_h = r_f + m * nd
    n_rows = r_h + m * nd
    n_s = m if per_sample else 1
    n_out = len(out_rows)
    c_w = N_STATES
    c_y = c_w + n_iso * m
    n_cols = c_y + n_out * n_s
    dt = gm.dt_s
    M1 = np.zeros((G, N_STATES + nu, nd + 2 * m * nd))
    E = np.zeros((G, m, nd, nd))
    KV = np.zeros((G, m, nd, nd))
    S = np.zeros((G, nd, nd))
    M3 = np.zeros((G, n_rows, n_cols))
    rows = list(out_rows)
    for g in range(G):
        phi, b0, b1, gf = gm.phi[g], gm.b0[g], gm.b1[g], gm.gamma_f[g]
        gx, gv = gm.gx[g], gm.gv[g]
        ox, ou, ov, of = gm.ox[g], gm.ou[g], gm.ov[g], gm.of[g]
        # K_l = G Φ^l Γ_f and Gv Φ^l Γ_f
        P = gf.copy()
        K = np.zeros((m + 1, nd, nd))
        for k in range(m + 1):
            K[k] = gx @ P
            if k < m:
                KV[g, k] = gv @ P
            P = phi @ P
        S[g] = K[0]
        for k in range(1, m):
            E[g, k] = K[k] - K[k - 1]
        # the state as a linear map of V: X (n_rows, 30) with x_i = V @ X
        X = np.zeros((n_rows, N_STATES))
        X[:N_STATES] = np.eye(N_STATES)
        Xp_prev = X[:N_STATES + nu].copy()  # passive part (rows x0 and U only)
        M1[g, :, :nd] = Xp_prev @ gx.T
        for i in range(m):
            # x_{i+1} = Φ x_i + B0 u_i + B1 u_{i+1} + Γ_f f_i
            Xn = X @ phi.T
            Xn[r_u + N_AXLES * i:r_u + N_AXLES * (i + 1)] += b0.T
            Xn[r_u + N_AXLES * (i + 1):r_u + N_AXLES * (i + 2)] += b1.T
            Xn[r_f + nd * i:r_f + nd * (i + 1)] += gf.T
            X = Xn
            Xp = X[:N_STATES + nu]
            M1[g, :, nd + nd * i:nd + nd * (i + 1)] = (Xp - Xp_prev) @ gx.T
            M1[g, :, nd + m * nd + nd * i:nd + m * nd + nd * (i + 1)] = Xp @ gv.T
            Xp_prev = Xp.copy()
            # outputs at sample i + 1: Ox x + Ou u_{i+1} + Ov (u_{i+2} − u_i)/(2 dt) + Of h_i
            Y = X @ ox.T
            Y[r_u + N_AXLES * (i + 1):r_u + N_AXLES * (i + 2)] += ou.T
            Y[r_u + N_AXLES * (i + 2):r_u + N_AXLES * (i + 3)] += ov.T * (0.5 / dt)
            Y[r_u + N_AXLES * i:r_u + N_AXLES * (i + 1)] -= ov.T * (0.5 / dt)
            Y[r_h + nd * i:r_h + nd * (i + 1)] += of.T
            for q, src in enumerate(gm.iso_src):
                M3[g, :, c_w + q * m + i] = Y[:, src]
            if per_sample:
                for o, row in enumerate(rows):
                    M3[g, :, c_y + o * m + i] = Y[:, row]
            elif i == m - 1:
                for o, row in enumerate(rows):
                    M3[g, :, c_y + o] = Y[:, row]
        M3[g, :, :N_STATES] = X
    # |δ| <= max |c − c_nom| / dt over the range; rows of |diag(δ) S| summed
    dl_max = np.maximum(np.abs(gm.c_max - gm.cnom), np.abs(gm.c_min - gm.cnom)) / dt
    dominant = bool(np.all((dl_max[:, :, None] * np.abs(S)).sum(axis=2) < 0.25)) if nd else True
    # without the rows of H: they are zero but for Of h_i at sample i (checked here)
    M3T = np.ascontiguousarray(np.swapaxes(M3[:, :r_h], 1, 2))
    ofw = np.ascontiguousarray(gm.of[:, list(gm.iso_src)].reshape(G, n_iso, nd))
    ofy = np.ascontiguousarray(gm.of[:, rows].reshape(G, n_out, nd))
    check = np.zeros_like(M3[:, r_h:])
    for i in range(m):
        h = slice(nd * i, nd * (i + 1))
        for q in range(n_iso):
            check[:, h, c_w + q * m + i] = ofw[:, q].reshape(G, nd)
        if per_sample or i == m - 1:
            for o in range(n_out):
                check[:, h, c_y + o * n_s + (i if per_sample else 0)] = ofy[:, o]
    assert np.array_equal(check, M3[:, r_h:])
    return BlockPlan(m=m, out_rows=tuple(rows), per_sample=bool(per_sample), dominant=dominant,
                     M1=M1, M1T=np.ascontiguousarray(np.swapaxes(M1, 1, 2)), E=E,
                     KV=KV, S=S, M3=M3, M3T=M3T, ofw=ofw, ofy=ofy)


@dataclass(eq=False)
class EngineState:
    """The explicit state of a batch of ``n`` trajectories (every array owned, C-ordered).

    Attributes:
        x: (n, 30) state ``[X, Ẋ]``.
        z: (n_iso, max sections, n, 2) ISO filter states, per weighted signal in
            ``sosfilt``'s ``zi`` layout (padding sections stay zero).
        c: (n, nd) actual (lagged) damper coefficients (N s/m).
        cmd: (n, nd) command held (N s/m).
        k: (n,) physics step index (time ``k·dt``).
        sum_sq: (n, n_iso) running sums of the squared weighted samples ((m/s²)²).
        count: (n,) samples in the running sums.
        group: (n,) configuration group of each member.
    """

    x: FloatArray
    z: FloatArray
    c: FloatArray
    cmd: FloatArray
    k: NDArray[np.int64]
    sum_sq: FloatArray
    count: NDArray[np.int64]
    group: NDArray[np.intp]
    _runs: list[tuple[NDArray[np.intp] | slice, int]] | None = field(default=None, repr=False)
    _order: tuple[NDArray[np.intp], NDArray[np.intp]] | None = field(default=None,
                                                                      repr=False)

    @classmethod
    def zeros(cls, n: int, nd: int, n_iso: int, n_sections: int) -> EngineState:
        return cls(x=np.zeros((n, N_STATES)), z=np.zeros((n_iso, n_sections, n, 2)),
                   c=np.zeros((n, nd)),
                   cmd=np.zeros((n, nd)), k=np.zeros(n, dtype=np.int64),
                   sum_sq=np.zeros((n, n_iso)), count=np.zeros(n, dtype=np.int64),
                   group=np.zeros(n, dtype=np.intp))

    def set_groups(self, group: NDArray[np.intp]) -> None:
        """Assign each member its configuration group."""
        self.group = np.asarray(group, dtype=np.intp).copy()
        self._runs = None
        self._order = None

    def group_order(self) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
        """(order, starts): the members sorted by group (stable), group g's members being
        ``order[starts[g]:starts[g + 1]]`` (groups 0 .. max present)."""
        if self._order is None:
            g = self.group
            n_g = int(g.max()) + 1 if g.size else 0
            order = np.argsort(g, kind="stable").astype(np.intp)
            starts = np.searchsorted(g[order], np.arange(n_g + 1)).astype(np.intp)
            self._order = (order, starts)
        return self._order

    def group_members(self) -> list[tuple[NDArray[np.intp] | slice, int]]:
        """(members, group) pairs: a slice for one group, index arrays otherwise."""
        if self._runs is None:
            g = self.group
            present = np.unique(g)
            if present.size == 1:
                self._runs = [(slice(None), int(present[0]))]
            else:
                self._runs = [(np.flatnonzero(g == v), int(v)) for v in present]
        return self._runs


@dataclass(frozen=True, eq=False)
class GridRoad:
    """Periodic grid profiles that the numba backend reads itself, chunk by chunk (the
    heights of a chunk's members are interpolated right before they are used), in place
    of the heights ``U``; the arithmetic of
    :func:`ride_env.sim._engine_numba.road_heights` (= :meth:`RoadInput.heights_at`).

    Attributes:
        arrays: ``(z_m, x_first_m, dx_m, n_x_member, periodic, x_start_m, speed_m_s,
            axle_distance_m, dt_s)`` of a :class:`~ride_env.sim.RoadInput` whose members
            are all periodic, and the physics step.
    """

    arrays: tuple[Any, ...]

    def heights(self, k: NDArray[np.int64], n_steps: int) -> FloatArray:
        """(n, n_steps, 5) heights at steps ``k + j`` (the other paths)."""
        nb = compiled_helpers()
        z = self.arrays[0]
        out = np.empty((z.shape[0], n_steps, N_AXLES))
        status = nb.road_heights(*self.arrays[:8], k, n_steps, self.arrays[8], out)
        assert status < 0  # periodic profiles cover every position
        return out


#: the road arguments of the compiled chunks when they are given the heights
_NO_ROAD = (np.zeros((1, 1)), np.zeros(1), np.ones(1), np.ones(1, dtype=np.int64),
            np.ones(1, dtype=np.bool_), np.zeros(1), np.zeros(1), np.zeros((1, N_AXLES)), 1.0)


@dataclass(eq=False, slots=True)
class BlockResult:
    """What one block produced (arrays owned by the caller; sample ``i`` is step ``i+1``).

    Attributes:
        w: (n, n_iso, m) ISO-weighted samples (m/s²).
        y: (n, n_out, m or 1) recorded model outputs (each in its unit).
        stroke: (n, nd, m) damper deflections Δ (m).
        stroke_rate: (n, nd, m) damper deflection rates (m/s).
        c: (n, nd, m) actual damper coefficients at the samples (N s/m).
        u: (n, m + 2, 5) road heights read, steps ``k .. k + m + 1`` (m).
    """

    w: FloatArray
    y: FloatArray
    stroke: FloatArray
    stroke_rate: FloatArray
    c: FloatArray
    u: FloatArray


def _recursion_numpy(P1T: FloatArray, E: FloatArray, KV: FloatArray, S: FloatArray,
                     cnom: FloatArray, alpha: FloatArray, beta: FloatArray, inv_dt: float,
                     cT: FloatArray, cmdT: FloatArray, m: int) -> tuple[FloatArray, ...]:
    """Part 2 for the members of one group, members last, vectorised over them in numpy
    (the compiled twin is :func:`ride_env.sim._engine_numba.recursion`, same arguments).

    P1T (nd + 2 m nd, n) ``[Δ_0 | D | Vp]`` rows; E, KV (m, nd, nd), S (nd, nd) and cnom
    (nd,) the group's matrices; alpha, beta (nd,); cT (nd, n) the coefficients, updated in
    place; cmdT (mc, nd, n), step i uses ``cmdT[min(i, mc − 1)]``. Returns F, H, Δ, vel
    and c at the samples, each (m, nd, n).
    """
    nd, n = cT.shape
    mc = cmdT.shape[0]
    F, H, Dl, Vl, Cl = (np.empty((m, nd, n)) for _ in range(5))
    delta = P1T[:nd].copy()
    eye = np.eye(nd)
    cn = cnom[:, None]
    for i in range(m):
        cc = cmdT[min(i, mc - 1)]
        r = P1T[nd + i * nd:nd + (i + 1) * nd].copy()
        for j in range(i):
            r += E[i - j] @ F[j]
        diff = cT - cc
        c_bar = cc + diff * beta[:, None]
        cT[...] = cc + diff * alpha[:, None]
        dl = (c_bar - cn) * inv_dt
        if nd == 1:
            f = -dl * r / (1.0 + dl * S[0, 0])
        else:
            A = eye[None] + dl.T[:, :, None] * S[None]
            f = np.linalg.solve(A, (-dl * r).T[:, :, None])[:, :, 0].T
        F[i] = f
        delta = delta + r + S @ f
        Dl[i] = delta
        vel = P1T[nd + (m + i) * nd:nd + (m + i + 1) * nd].copy()
        for j in range(i + 1):
            vel += KV[i - j] @ F[j]
        Vl[i] = vel
        Cl[i] = cT
        H[i] = -(cT - cn) * vel
    return F, H, Dl, Vl, Cl


def advance(plan: BlockPlan, gm: GroupMatrices, state: EngineState,
            U: FloatArray | GridRoad, cmd: FloatArray | None,
            backend: str = "numpy", threads: int = 1) -> BlockResult:
    """Advance every member of ``state`` by one block of ``plan.m`` steps, in place.

    Args:
        plan, gm: the block plan and the group matrices it was built from.
        state: the batch state, updated (x, z, c, cmd, k, sum_sq, count).
        U: (n, 5 (m + 2)) road heights (m) at steps ``k .. k + m + 1`` (member-major),
            or a :class:`GridRoad` to read them from (numba backend only).
        cmd: (m, n, nd) per-step commands (N s/m), or None to hold ``state.cmd``.
        backend: ``"numpy"`` or ``"numba"`` (see :func:`resolve_backend`).
        threads: numba threads over which the chunks of a batch larger than
            :data:`FUSED_MAX_BATCH` are spread (numba backend; 1: the calling thread only).
            The results do not depend on it (each chunk's arithmetic is the same).
    """
    m, nd = plan.m, gm.n_dampers
    n = state.x.shape[0]
    n_iso = len(gm.iso_sos)
    nu = N_AXLES * (m + 2)
    n_in = N_STATES + nu
    held = cmd is None
    cmds = state.cmd[None] if held else cmd
    nb = compiled_helpers() if backend == "numba" else None
    if isinstance(U, GridRoad) and (nb is None or n <= FUSED_MAX_BATCH or not plan.dominant):
        U = U.heights(state.k, m + 2).reshape(n, -1)  # only the chunks read the grid
    if nb is not None and n <= FUSED_MAX_BATCH and plan.dominant:
        # small batches: the whole block in one compiled call
        w, y, Dl, Vl, Cl = nb.advance_members(
            plan.M1, plan.E, plan.KV, plan.S, gm.cnom, gm.alpha, gm.beta, 1.0 / gm.dt_s,
            plan.M3, state.group, state.x, state.c, np.ascontiguousarray(cmds), U,
            gm.sos_padded, state.z, state.sum_sq, m, n_iso, len(plan.out_rows),
            plan.n_samples_out, state.k, state.count)
        if nd and not held:
            state.cmd[...] = cmd[-1]
        return BlockResult(w=w, y=y, stroke=Dl, stroke_rate=Vl, c=Cl,
                           u=U.reshape(n, m + 2, N_AXLES))
    if nb is not None and plan.dominant:
        # larger batches: every group in chunks of members, in one compiled call
        order, starts = state.group_order()
        fused = isinstance(U, GridRoad)
        U3 = np.empty((n, m + 2, N_AXLES)) if fused else U.reshape(n, m + 2, N_AXLES)
        if threads > 1:
            numba_threads(threads)
        kernel = nb.advance_chunks_threaded if threads > 1 else nb.advance_chunks
        w, y, Dl, Vl, Cl = kernel(
            plan.M1T, plan.E, plan.KV, plan.S, gm.cnom, gm.alpha, gm.beta, 1.0 / gm.dt_s,
            plan.M3T, plan.ofw, plan.ofy, order, starts, state.x, state.c,
            np.ascontiguousarray(cmds), U3, gm.sos_padded, state.z, state.sum_sq, m, n_iso,
            len(plan.out_rows), plan.n_samples_out, CHUNK_MEMBERS, fused,
            U.arrays if fused else _NO_ROAD, state.k)
        if n_iso:
            state.count += m
        state.k += m
        if nd and not held:
            state.cmd[...] = cmd[-1]
        return BlockResult(w=w, y=y, stroke=Dl, stroke_rate=Vl, c=Cl, u=U3)
    recursion = _recursion_numpy
    inv_dt = 1.0 / gm.dt_s
    n_out = len(plan.out_rows)
    Dl, Vl, Cl = (np.empty((n, nd, m)) for _ in range(3))
    src = np.empty((n, n_iso, m))
    y = np.empty((n, n_out, plan.n_samples_out))
    o = n_in + m * nd
    for idx, g in state.group_members():
        # the members of one configuration (all of them: a slice, no copies)
        V = np.empty((state.x[idx].shape[0], plan.M3.shape[1]))
        V[:, :N_STATES] = state.x[idx]
        V[:, N_STATES:n_in] = U[idx]
        if nd:
            # part 1 members last: (nd + 2 m nd, n_g) = M1ᵀ Vᵀ
            P1T = plan.M1T[g] @ V[:, :n_in].T
            cT = np.ascontiguousarray(state.c[idx].T)
            cmdT = np.ascontiguousarray(np.swapaxes(cmds[:, idx], 1, 2))
            F, H, D3, V3, C3 = recursion(P1T, plan.E[g], plan.KV[g], plan.S[g], gm.cnom[g],
                                         gm.alpha, gm.beta, inv_dt, cT, cmdT, m)
            state.c[idx] = cT.T
            V[:, n_in:o] = F.reshape(m * nd, -1).T
            V[:, o:] = H.reshape(m * nd, -1).T
            Dl[idx] = D3.transpose(2, 1, 0)
            Vl[idx] = V3.transpose(2, 1, 0)
            Cl[idx] = C3.transpose(2, 1, 0)
        # part 3
        out = V @ plan.M3[g]
        state.x[idx] = out[:, :N_STATES]
        src[idx] = out[:, N_STATES:N_STATES + n_iso * m].reshape(-1, n_iso, m)
        y[idx] = out[:, N_STATES + n_iso * m:].reshape(out.shape[0], n_out, plan.n_samples_out)
    if n_iso:
        if nb is not None:
            w = nb.cascades(src, gm.sos_padded, state.z, state.sum_sq)
        else:
            w = np.empty_like(src)
            for q, sos in enumerate(gm.iso_sos):
                ns = sos.shape[0]
                w[:, q], zf = signal.sosfilt(sos, src[:, q], axis=-1, zi=state.z[q, :ns])
                state.z[q, :ns] = zf
            state.sum_sq += np.einsum("bqi,bqi->bq", w, w)
        state.count += m
    else:
        w = src
    state.k += m
    if nd and not held:
        state.cmd[...] = cmd[-1]
    return BlockResult(w=w, y=y, stroke=Dl, stroke_rate=Vl, c=Cl,
                       u=U.reshape(n, m + 2, N_AXLES))
