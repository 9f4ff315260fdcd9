"""The stepping engine (every backend and path) against an independent step-by-step run.

The reference below advances each trajectory alone, one physics step at a time, with the
equations of ``docs/SIMULATOR.md`` written out directly: the exact discrete matrices
(:func:`ride_env.sim.discretize`), the implicit semi-active force solved per step, the
outputs from :func:`ride_env.sim.output_matrices` and the ISO filters run sample by sample by
:meth:`ride_env.iso2631.WeightingFilter.step` (not the lifted state space of the engine).
"""

from __future__ import annotations

import numpy as np
import pytest

import ride_env
from ride_env import iso2631
from ride_env.model import N_DOF
from ride_env.sim import (
    RoadReader,
    SemiActiveDamper,
    Simulator,
    discretize,
    engine,
    output_matrices,
    random_road,
)
from ride_env.sim.engine import BACKENDS, resolve_backend

DT = 1e-3
MODEL_OUTS = ["driver_vertical_acc", "driver_longitudinal_acc", "zc_acc", "tire2_stroke",
              "fifth_wheel_stroke", "wheel_force3"]
ISO = {"driver_vertical_acc_wk": ("driver_vertical_acc", "Wk"),
       "driver_longitudinal_acc_wd": ("driver_longitudinal_acc", "Wd"),
       "trailer_vertical_acc_wk": ("trailer_vertical_acc", "Wk")}
DAMPERS = {
    0: [],
    1: [SemiActiveDamper("seat", 200.0, 4000.0, 0.015)],
    4: [SemiActiveDamper("seat", 200.0, 4000.0, 0.015),
        SemiActiveDamper("cab_front", 1500.0, 20000.0, 0.02),
        SemiActiveDamper("cab_rear", 1500.0, 20000.0, 0.02),
        SemiActiveDamper("fifth_wheel", 2000.0, 40000.0, 0.0)],  # one without lag
}


@pytest.fixture(scope="module")
def model():
    cfg = ride_env.load_config("nominal", overrides={"options.fifth_wheel": "suspension",
                                                     "options.cab_suspension": "full"})
    return ride_env.build_model([cfg, cfg.replace({"options.trailer_load": "unloaded"})])


class Reference:
    """One trajectory, stepped alone (see the module docstring)."""

    def __init__(self, model, member: int, dampers, outputs: list[str]) -> None:
        one = model.select([member])
        nd = len(dampers)
        g = np.zeros((1, nd, N_DOF))
        for j, d in enumerate(dampers):
            g[0, j] = one.elements[d.element].g[0]
        self.cnom = np.array([one.elements[d.element].c_N_s_per_m[0] for d in dampers])
        dm = discretize(one, DT, g if nd else None)
        self.phi, self.b0, self.b1 = dm.phi[0], dm.b0[0], dm.b1[0]
        self.gf = dm.gamma_f[0] if nd else np.zeros((30, 0))
        self.G = np.zeros((nd, 30))
        self.G[:, :N_DOF] = g[0]
        self.Gv = np.zeros((nd, 30))
        self.Gv[:, N_DOF:] = g[0]
        self.names = [n for n in outputs if n not in ISO and "_damper_" not in n]
        srcs = [s for s, _ in ISO.values()]
        ox, ou, ov, of = output_matrices(one, self.names + srcs, g if nd else None)
        self.ox, self.ou, self.ov, self.of = ox[0], ou[0], ov[0], of[0]
        self.filters = {k: iso2631.WeightingFilter(w, 1.0 / DT, 1) for k, (_, w) in ISO.items()}
        self.sum_sq = {k: 0.0 for k in ISO}
        self.count = 0
        tau = np.array([d.tau_s for d in dampers])
        self.alpha = np.array([np.exp(-DT / t) if t > 0 else 0.0 for t in tau])
        self.beta = np.array([(1 - np.exp(-DT / t)) / (DT / t) if t > 0 else 0.0 for t in tau])
        self.nd = nd

    def start(self, x0, c0, u_series) -> None:
        self.x = np.array(x0, dtype=float)
        self.c = np.array(c0, dtype=float)
        self.u = u_series  # (n_t, 5) heights at every step
        self.k = 0

    def step(self, cmd) -> dict[str, float]:
        k = self.k
        u0, u1, u2 = self.u[k], self.u[k + 1], self.u[k + 2]
        x_pred = self.phi @ self.x + self.b0 @ u0 + self.b1 @ u1
        f = np.zeros(self.nd)
        if self.nd:
            diff = self.c - cmd
            c_bar = cmd + diff * self.beta
            self.c = cmd + diff * self.alpha
            dl = (c_bar - self.cnom) / DT
            r = self.G @ x_pred - self.G @ self.x
            S = self.G @ self.gf
            f = np.linalg.solve(np.eye(self.nd) + dl[:, None] * S, -dl * r)
        self.x = x_pred + self.gf @ f
        vel = self.Gv @ self.x
        h = -(self.c - self.cnom) * vel
        y = self.ox @ self.x + self.ou @ u1 + self.ov @ ((u2 - u0) / (2 * DT)) + self.of @ h
        out = dict(zip(self.names, y[:len(self.names)], strict=True))
        for q, key in enumerate(ISO):
            w = float(self.filters[key].step(np.array([y[len(self.names) + q]]))[0])
            self.sum_sq[key] += w * w
            out[key] = w
        self.count += 1
        for j in range(self.nd):
            out[f"damper_c{j}"] = self.c[j]
            out[f"damper_force{j}"] = self.c[j] * vel[j]
        self.k += 1
        return out


def _run_pair(model, nd: int, backend: str, groups, per_step: bool, blocks, chunk=None):
    dampers = DAMPERS[nd]
    outputs = [*MODEL_OUTS, *ISO]
    for d in dampers:
        outputs += [f"{d.element}_damper_c", f"{d.element}_damper_force"]
    n = len(groups)
    road = random_road(model.select([0]), "iso_c", 3.0, DT, np.random.default_rng(4),
                       speed_m_s=22.0, n_batch=n)
    sim = Simulator(model, DT, dampers=dampers, outputs=outputs, backend=backend,
                    chunk_steps=chunk)
    ci = np.asarray(groups)
    sim.reset(road, x0="quasi_static", config_index=ci)
    refs = []
    n_total = sum(blocks) + 3
    # the heights the simulator reads (exact axle series), (n, n_t, 5)
    u_all = RoadReader(road, DT, n_total).heights(np.zeros(n, dtype=np.int64), n_total)
    for b in range(n):
        ref = Reference(model, int(ci[b]), dampers, outputs)
        ref.start(sim.state[b], sim.damper_c[b], u_all[b])
        refs.append(ref)
    rng = np.random.default_rng(9)
    lo, hi = sim.c_min_N_s_per_m, sim.c_max_N_s_per_m
    got, want = [], []
    for m in blocks:
        if per_step and nd:
            cmd = rng.uniform(lo, hi, size=(n, m, nd))
            r = sim.simulate(m * DT, cmd)
            cmds = [cmd[:, i] for i in range(m)]
        else:
            c = rng.uniform(lo, hi, size=(n, nd)) if nd else None
            r = sim.step(c, n_steps=m)
            held = sim.damper_c if c is None else c
            cmds = [held] * m
        got.append(r.y)
        ys = np.empty_like(r.y)
        for i in range(m):
            for b, ref in enumerate(refs):
                o = ref.step(cmds[i][b] if nd else np.zeros(0))
                for col, name in enumerate(outputs):
                    key = name
                    for j, d in enumerate(dampers):
                        if name == f"{d.element}_damper_c":
                            key = f"damper_c{j}"
                        elif name == f"{d.element}_damper_force":
                            key = f"damper_force{j}"
                    ys[b, col, i] = o[key]
        want.append(ys)
    return sim, refs, np.concatenate(got, -1), np.concatenate(want, -1), outputs


def _assert_close(got, want, names, rel=1e-9):
    span = want.max(axis=(0, 2)) - want.min(axis=(0, 2))
    err = np.abs(got - want).max(axis=(0, 2))
    bad = {n: e / s for n, e, s in zip(names, err, np.where(span > 0, span, 1.0), strict=True)
           if e > rel * max(s, 1e-300)}
    assert not bad, bad


# numpy; numba in chunks of each group's members (BLAS products, compiled recursion and
# cascades; chunks of 64, or of 1 and 2 members: several chunks per group, a partial last
# one); numba member by member in one call (small batches)
PATHS = [("numpy", None, None), ("numba", 0, None), ("numba", 0, 1), ("numba", 0, 2),
         ("numba", 64, None)]


@pytest.mark.parametrize(("backend", "fused_max", "chunk"), PATHS)
@pytest.mark.parametrize("nd", [0, 1, 4])
@pytest.mark.parametrize(("groups", "per_step"), [((0,), False), ((1, 0, 1), True),
                                                  ((0, 0, 1, 1), False)])
def test_engine_equals_the_step_by_step_reference(model, backend, fused_max, chunk, nd,
                                                  groups, per_step, monkeypatch):
    if fused_max is not None:
        monkeypatch.setattr(engine, "FUSED_MAX_BATCH", fused_max)
    if chunk is not None:
        monkeypatch.setattr(engine, "CHUNK_MEMBERS", chunk)
    blocks = (10, 1, 7, 33, 10, 10) if not per_step else (10, 23, 5)
    sim, refs, got, want, names = _run_pair(model, nd, backend, groups, per_step, blocks,
                                            chunk=16 if per_step else None)
    _assert_close(got, want, names)
    for b, ref in enumerate(refs):
        np.testing.assert_allclose(sim.state[b], ref.x, rtol=0, atol=1e-10 * np.abs(ref.x).max())
        if nd:
            np.testing.assert_allclose(sim.damper_c[b], ref.c, rtol=1e-12)
        for key, f in ref.filters.items():
            z = f.state[:, 0]
            np.testing.assert_allclose(sim.filter_state[key][:, b], z, rtol=0,
                                       atol=1e-9 * np.abs(z).max())
        rms = sim.weighted_rms()
        wz = np.sqrt(ref.sum_sq["driver_vertical_acc_wk"] / ref.count)
        wx = np.sqrt(ref.sum_sq["driver_longitudinal_acc_wd"] / ref.count)
        assert rms["driver_a_wz"][b] == pytest.approx(wz, rel=1e-9)
        assert rms["driver_a_v"][b] == pytest.approx(np.hypot(wz, wx), rel=1e-9)


@pytest.mark.parametrize(("backend", "fused_max", "chunk"), PATHS)
def test_advance_last_sample_equals_the_recorded_block(model, backend, fused_max, chunk,
                                                       monkeypatch):
    """The environments' lean path (outputs at the last sample only) and the recording
    path give the same numbers; strokes and rates come from the force recursion."""
    if fused_max is not None:
        monkeypatch.setattr(engine, "FUSED_MAX_BATCH", fused_max)
    if chunk is not None:
        monkeypatch.setattr(engine, "CHUNK_MEMBERS", chunk)
    dampers = DAMPERS[4]
    outs = ["driver_vertical_acc", "seat_stroke", "fifth_wheel_stroke_rate", "zt_acc"]
    road = random_road(model.select([0]), "iso_d", 2.0, DT, np.random.default_rng(1),
                       n_batch=3)
    a, b, d = (Simulator(model, DT, dampers=dampers, outputs=outs, backend=backend)
               for _ in range(3))
    for s in (a, b, d):
        s.reset(road, config_index=[1, 0, 1])
    rng = np.random.default_rng(3)
    for _ in range(5):
        c = rng.uniform(a.c_min_N_s_per_m, a.c_max_N_s_per_m, size=(3, 4))
        full = a.step(c, n_steps=10)
        lean = b.advance(c, 10, per_sample=False)
        bare = d.advance(c, 10, per_sample=False, outputs=False)  # no model outputs
        assert b.model_output_names == tuple(outs)
        np.testing.assert_allclose(lean.y[:, :, 0], full.y[:, :, -1], rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(lean.stroke[:, 0], full["seat_stroke"], rtol=1e-9,
                                   atol=1e-15)
        np.testing.assert_allclose(lean.stroke_rate[:, 3], full["fifth_wheel_stroke_rate"],
                                   rtol=1e-9, atol=1e-15)
        assert bare.y.shape == (3, 0, 1)
        for key in ("w", "stroke", "stroke_rate", "c", "u"):
            np.testing.assert_allclose(getattr(bare, key), getattr(lean, key), rtol=1e-12,
                                       atol=1e-15)
    np.testing.assert_allclose(a.state, b.state, rtol=0, atol=1e-13)
    np.testing.assert_allclose(d.state, b.state, rtol=0, atol=1e-13)


def test_backend_names():
    assert BACKENDS == ("auto", "numpy", "numba")
    assert resolve_backend("numpy") == "numpy"
    assert resolve_backend("auto") in ("numpy", "numba")
    with pytest.raises(ValueError, match="backend must be one of auto, numpy, numba"):
        resolve_backend("cuda")
    with pytest.raises(ValueError, match="chunk_steps must be in"):
        Simulator(ride_env.build_model(ride_env.load_config("nominal")), chunk_steps=100)


def test_the_compiled_solve_needs_a_dominant_system(model):
    """Without pivoting the compiled recursion needs I + diag(δ) S diagonally dominant;
    the plans of the package's dampers are, a damper range far beyond them is not (and
    then the engine solves with pivoting)."""
    sim = Simulator(model, DT, dampers=DAMPERS[4])
    assert sim.plan(10).dominant
    huge = [SemiActiveDamper("seat", 0.0, 5e7, 0.015)]
    sim2 = Simulator(model, DT, dampers=huge, outputs=["seat_stroke"], backend="numba")
    assert not sim2.plan(10).dominant
    ref = Simulator(model, DT, dampers=huge, outputs=["seat_stroke"], backend="numpy")
    road = random_road(model.select([0]), "iso_c", 1.0, DT, np.random.default_rng(0), n_batch=2)
    for s in (sim2, ref):
        s.reset(road, config_index=[0, 1])
    for c in (1e3, 4e7, 2e5):
        a, b = sim2.step([c], n_steps=10), ref.step([c], n_steps=10)
        np.testing.assert_allclose(a.y, b.y, rtol=1e-9, atol=1e-15)


@pytest.mark.parametrize(("chunk", "x_start_m"), [(3, 0.0), (64, 0.0), (64, 18.5)])
def test_chunks_reading_the_grid_road_themselves(model, chunk, x_start_m, monkeypatch):
    """A batch larger than the small-batch path on periodic grid roads: the compiled chunks
    interpolate the road themselves (:class:`~ride_env.sim.engine.GridRoad`); the same
    numbers as the numpy backend, whose heights come from :meth:`RoadInput.heights`.
    Starting at 0 the rear axles read before the grid's start (the wrapping reads);
    starting at 18.5 m no block wraps (the direct reads)."""
    if resolve_backend("auto") != "numba":
        pytest.skip("numba not installed")
    monkeypatch.setattr(engine, "CHUNK_MEMBERS", chunk)
    n = engine.FUSED_MAX_BATCH + 5
    rng = np.random.default_rng(11)
    road = random_road(model.select([0]), "iso_c", 1.5, DT, rng, n_batch=n,
                       speed_m_s=rng.uniform(10.0, 28.0, n), exact_delays=False,
                       x_start_m=x_start_m)
    s = road.positions_m(np.zeros(n, np.int64), 42, DT) / road.dx_m[:, None]
    direct = (s >= 0).all() and (np.floor(s) + 1 < road.n_x_member[:, None]).all()
    assert direct == (x_start_m > 0)
    groups = rng.integers(0, 2, n)
    outs = ["driver_vertical_acc", "seat_stroke", "road_height3"]
    sims = [Simulator(model, DT, dampers=DAMPERS[4], outputs=outs, backend=b)
            for b in ("numba", "numpy")]
    for s in sims:
        s.reset(road, config_index=groups)
        assert not s._reader.exact
    for _ in range(4):
        c = rng.uniform(sims[0].c_min_N_s_per_m, sims[0].c_max_N_s_per_m, size=(n, 4))
        got, want = (s.advance(c, 10, per_sample=False) for s in sims)
        np.testing.assert_array_equal(got.u, want.u)  # the road read bit for bit
        for key in ("w", "y", "stroke", "stroke_rate", "c"):
            a, b = getattr(got, key), getattr(want, key)
            np.testing.assert_allclose(a, b, rtol=0, atol=1e-9 * np.abs(b).max())
    np.testing.assert_allclose(sims[0].state, sims[1].state, rtol=0,
                               atol=1e-9 * np.abs(sims[1].state).max())


def test_threads_give_the_same_numbers_bit_for_bit(model, monkeypatch):
    """The chunks spread over two numba threads (``threads=2``): the same numbers, bit for
    bit, as on the calling thread, for mixed groups on a grid road (several chunks per
    group, so both threads have work); and the checks of the option."""
    if resolve_backend("auto") != "numba":
        pytest.skip("numba not installed")
    import numba

    monkeypatch.setattr(engine, "CHUNK_MEMBERS", 5)
    n = engine.FUSED_MAX_BATCH + 9
    rng = np.random.default_rng(5)
    road = random_road(model.select([0]), "iso_c", 1.5, DT, rng, n_batch=n,
                       speed_m_s=rng.uniform(10.0, 28.0, n), exact_delays=False)
    groups = rng.integers(0, 2, n)
    n_thr = min(2, int(numba.config.NUMBA_NUM_THREADS))
    sims = [Simulator(model, DT, dampers=DAMPERS[4], backend="numba", threads=t)
            for t in (1, n_thr)]
    for s in sims:
        s.reset(road, config_index=groups)
    for _ in range(4):
        c = rng.uniform(sims[0].c_min_N_s_per_m, sims[0].c_max_N_s_per_m, size=(n, 4))
        got, want = (s.advance(c, 10) for s in sims[::-1])
        for key in ("w", "y", "stroke", "stroke_rate", "c", "u"):
            np.testing.assert_array_equal(getattr(got, key), getattr(want, key), err_msg=key)
    np.testing.assert_array_equal(sims[0].state, sims[1].state)
    for bad, msg in ((0, "threads must be >= 1"), (1.5, "whole number"), (True, "whole number"),
                     (10_000, "allowed: 1 to")):
        with pytest.raises(ValueError, match=msg):
            Simulator(model, DT, backend="numba", threads=bad)
    with pytest.raises(ValueError, match="needs the numba backend"):
        Simulator(model, DT, backend="numpy", threads=2)
