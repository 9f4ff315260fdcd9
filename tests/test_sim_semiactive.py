"""Semi-active dampers: passive equivalence, accuracy, passivity, lag and command limits.

Oracles: the passive simulator (bit-identical at c = c_nom), the passive model rebuilt with
another damping coefficient (constant c), the closed-form lag response, and the mechanical
energy ½ẊᵀMẊ + ½XᵀKX, which must never increase on a level road.
"""

from __future__ import annotations

import numpy as np
import pytest

from ride_env import build_model, load_config
from ride_env.model import COORDINATES
from ride_env.sim import RoadInput, SemiActiveDamper, Simulator, random_road

OUTS = ("driver_vertical_acc", "seat_stroke", "wheel_force2", "cab_rear_stroke",
        "trailer_vertical_acc")


@pytest.fixture(scope="module")
def cfg():
    return load_config("nominal")


@pytest.fixture(scope="module")
def model(cfg):
    return build_model(cfg)


@pytest.fixture(scope="module")
def road(model):
    return random_road(model, "iso_c", 10.0, 1e-3, np.random.default_rng(7))


def _c(model, el):
    return float(model.elements[el].c_N_s_per_m[0])


def test_passive_command_equals_the_passive_simulation(model, road):
    """c(t) held at the passive values: identical to the passive run (relative 1e-9; in fact
    bit-identical, the extra force is exactly zero)."""
    dampers = [SemiActiveDamper.around(el, _c(model, el), tau_s=0.02)
               for el in ("seat", "cab_rear", "axle2", "axle4")]
    passive = Simulator(model, 1e-3, outputs=OUTS)
    passive.reset(road)
    ref = passive.simulate(5.0)
    sim = Simulator(model, 1e-3, dampers=dampers, outputs=OUTS)
    sim.reset(road)
    c_nom = sim.passive_c
    got = sim.simulate(5.0, command=c_nom)
    scale = np.abs(ref.y).max(axis=-1, keepdims=True)
    assert np.max(np.abs(got.y - ref.y) / scale) <= 1e-9
    for k, v in ref.weighted_rms.items():
        assert got.weighted_rms[k][0] == pytest.approx(v[0], rel=1e-9)
    # and step() with a held command is the same physics
    sim.reset(road)
    parts = [sim.step(c_nom[0], n_steps=50).y for _ in range(100)]
    np.testing.assert_allclose(np.concatenate(parts, axis=-1), got.y, rtol=1e-9,
                               atol=1e-12 * np.abs(got.y).max())


@pytest.mark.parametrize(("element", "key", "factor"), [
    ("seat", "suspension.seat_c_N_s_per_m", 3.0),
    ("cab_rear", "cab_mounts.rear_only_rear_c_N_s_per_m", 0.3),
    ("axle2", "suspension.axle2_c_N_s_per_m", 2.0),
])
def test_constant_coefficient_matches_the_rebuilt_model(cfg, model, road, element, key,
                                                        factor):
    """A constant c != c_nom equals the passive model with that c, with an error of second
    order in dt (the force is the exact step mean of −(c − c_nom)Δ̇ up to O(dt³)).

    The trailer acceleration sees the 15 kHz penalty mode of the rigid fifth wheel, which
    the force held over a step excites slightly: it is only checked for accuracy (its error
    reaches a floor of 1e-4 … 1.3e-3, depending on the vehicle's geometry — 1.25e-3 for the
    round-2 nominal vehicle's axle 2 — until dt << 1/ω_penalty)."""
    c = factor * _c(model, element)
    other = build_model(cfg.replace({key: c}))
    errs = []
    for dt in (1e-3, 5e-4):
        ref = Simulator(other, dt, outputs=OUTS)
        ref.reset(road)
        r0 = ref.simulate(4.0)
        sim = Simulator(model, dt, outputs=OUTS,
                        dampers=[SemiActiveDamper(element, 0.0, 10.0 * c)])
        sim.reset(road)
        r1 = sim.simulate(4.0, command=[c])
        errs.append(np.abs(r1.y - r0.y).max(axis=-1)[0] / np.abs(r0.y).max(axis=-1)[0])
    smooth = [i for i, o in enumerate(OUTS) if o != "trailer_vertical_acc"]
    assert np.all(errs[0][smooth] < 1e-3)
    assert np.all(errs[0] < 3e-3)  # the trailer's penalty-mode floor (docstring)
    ratio = errs[0][smooth] / errs[1][smooth]
    assert np.all((ratio > 3.0) & (ratio < 5.0)), ratio  # second order


def test_discrete_damper_is_passive_with_any_commands(model):
    """Level road, random commands in [0, 5 c_nom] at every step (some below the passive
    value): the mechanical energy never increases, stiff penalty modes included."""
    dt, n = 1e-3, 1500
    els = ("seat", "cab_rear", "axle2", "axle5")
    dampers = [SemiActiveDamper(el, 0.0, 5.0 * _c(model, el), tau_s=t)
               for el, t in zip(els, (0.0, 0.005, 0.0, 0.02), strict=True)]
    outs = ([f"{c.name}_disp" for c in COORDINATES] + [f"{c.name}_vel" for c in COORDINATES]
            + [f"{el}_damper_force" for el in els] + [f"{el}_stroke_rate" for el in els])
    road = RoadInput.from_axle_series(np.zeros((n + 10, 5)), dt, model.speed_m_s,
                                      model.axle_distance_m)
    sim = Simulator(model, dt, dampers=dampers, outputs=outs)
    rng = np.random.default_rng(0)
    x0 = np.zeros(30)
    x0[15:] = rng.standard_normal(15) * 0.05
    sim.reset(road, x0=x0)
    cmd = rng.uniform(0.0, 1.0, (1, n, len(els))) * sim.c_max_N_s_per_m
    r = sim.simulate(n * dt, command=cmd)
    X, V = r.y[0, :15], r.y[0, 15:30]
    M, K = model.M[0], model.K[0]
    E = 0.5 * np.einsum("it,ij,jt->t", V, M, V) + 0.5 * np.einsum("it,ij,jt->t", X, K, X)
    E = np.concatenate([[0.5 * x0[15:] @ M @ x0[15:]], E])
    assert np.all(np.diff(E) <= 1e-12 * E[0])
    assert E[-1] < 0.5 * E[0]
    # the reported force c·Δ̇ never pushes: power F·Δ̇ = c Δ̇² >= 0
    F, rate = r.y[0, 30:34], r.y[0, 34:38]
    assert np.all(F * rate >= 0.0)


def test_lag_is_first_order_and_exact(model, road):
    tau = 0.05
    d = SemiActiveDamper("seat", 200.0, 4000.0, tau_s=tau)
    sim = Simulator(model, 1e-3, dampers=[d], outputs=("seat_damper_c",))
    sim.reset(road, c0=[200.0])
    r = sim.simulate(0.3, command=[4000.0])
    want = 4000.0 + (200.0 - 4000.0) * np.exp(-r.t_s / tau)
    np.testing.assert_allclose(r["seat_damper_c"][0], want, rtol=1e-12)
    # no lag: the coefficient follows the command within the step
    sim0 = Simulator(model, 1e-3, dampers=[SemiActiveDamper("seat", 200.0, 4000.0)],
                     outputs=("seat_damper_c",))
    sim0.reset(road, c0=[200.0])
    assert np.all(sim0.simulate(0.01, command=[4000.0])["seat_damper_c"] == 4000.0)


def test_out_of_range_commands_raise_or_clip_as_documented(model, road):
    d = SemiActiveDamper("seat", 200.0, 4000.0)
    sim = Simulator(model, 1e-3, dampers=[d], outputs=("seat_damper_c",))
    sim.reset(road)
    with pytest.raises(ValueError, match=r"'seat' command 5000.0 N s/m is outside its range "
                                         r"\[200.0, 4000.0\]"):
        sim.step([5000.0])
    with pytest.raises(ValueError, match="not a finite number"):
        sim.step([np.nan])
    per_step = np.full((1, 10, 1), 1000.0)
    per_step[0, 4, 0] = -1.0
    with pytest.raises(ValueError, match="step 4"):
        sim.simulate(0.01, command=per_step)
    clip = Simulator(model, 1e-3, dampers=[d], outputs=("seat_damper_c",),
                     command_out_of_range="clip")
    clip.reset(road)
    r = clip.simulate(0.01, command=per_step)
    assert r.clip_count[0, 0] == 1 and clip.clip_count[0, 0] == 1
    assert r["seat_damper_c"][0, 4] == 200.0  # clipped to c_min, not extrapolated
    r = clip.step([9000.0], n_steps=3)
    assert np.all(r["seat_damper_c"] == 4000.0) and r.clip_count[0, 0] == 2
    with pytest.raises(ValueError, match="not a finite number"):
        clip.step([np.inf])
    with pytest.raises(ValueError, match="shape"):
        clip.step([1000.0, 1000.0])


def test_damper_specification_is_validated(model, road):
    with pytest.raises(ValueError, match="c_min_N_s_per_m must be finite and >= 0"):
        SemiActiveDamper("seat", -1.0, 10.0)
    with pytest.raises(ValueError, match=">= c_min"):
        SemiActiveDamper("seat", 10.0, 5.0)
    with pytest.raises(ValueError, match="Did you mean 'cab_rear'"):
        SemiActiveDamper("cab_raer", 0.0, 5.0)
    with pytest.raises(ValueError, match="cannot carry"):
        SemiActiveDamper("tire1", 0.0, 5.0)
    with pytest.raises(ValueError, match="at most one"):
        Simulator(model, dampers=[SemiActiveDamper("seat", 0, 1), SemiActiveDamper("seat", 0, 2)])
    passive = Simulator(model, outputs=())
    passive.reset(road)
    with pytest.raises(ValueError, match="no semi-active dampers"):
        passive.step([1000.0])
