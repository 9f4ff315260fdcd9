"""frames.n_modes: higher bending modes of each frame (issue 13, the thesis's
recommendation 2), checked against the free-free / pinned-free Euler-Bernoulli closed
forms and the exact time-domain discretisation."""

from __future__ import annotations

import numpy as np
import pytest

from ride_env import build_model, frequency_response, load_config, ride_metrics
from ride_env.beam import beam_mode, beta_l
from ride_env.config import ConfigError
from ride_env.model import N_DOF
from ride_env.sim import Simulator
from ride_env.sim.discretize import discretize, output_matrices

# Roots of cos βl cosh βl = 1 and tan βl = tanh βl (Blevins, Formulas for Natural
# Frequency and Mode Shape, table 8-1: 4.73004074, 7.85320462, 10.9956078, 14.1371655;
# 3.92660231, 7.06858275, 10.2101761, 13.3517688)
FREE_FREE = (4.73004074, 7.85320462, 10.9956078, 14.1371655)
PINNED_FREE = (3.92660231, 7.06858275, 10.2101761, 13.3517688)


@pytest.mark.parametrize("k", [1, 2, 3, 4])
def test_roots_match_the_closed_form_tables(k):
    assert beta_l("free_free", k) == pytest.approx(FREE_FREE[k - 1], abs=1e-7)
    assert beta_l("pinned_free", k) == pytest.approx(PINNED_FREE[k - 1], abs=1e-7)
    assert beta_l("free_pinned", k) == beta_l("pinned_free", k)
    # asymptotes (2k + 1)π/2 and (4k + 1)π/4
    assert beta_l("free_free", k) == pytest.approx((2 * k + 1) * np.pi / 2, rel=0.02)
    assert beta_l("pinned_free", k) == pytest.approx((4 * k + 1) * np.pi / 4, rel=0.01)


def test_bad_mode_numbers():
    with pytest.raises(ValueError, match="mode"):
        beta_l("free_free", 0)
    with pytest.raises(ConfigError, match=r"frames\.n_modes.*allowed: 1, 2, 3, 4"):
        load_config("nominal").replace({"frames.n_modes": 5})


@pytest.mark.parametrize("support", ["free_free", "pinned_free"])
def test_mode_shapes_boundary_conditions_and_orthogonality(support):
    span = 12.8
    modes = [beam_mode(support, span, span, k) for k in (1, 2, 3, 4)]
    h = 1e-4
    for m in modes:
        s = m.beta_l / span
        # free end at x = l: X'' = X''' = 0 (scaled by β so the check is dimensionless)
        c = m.curvature(np.array([span - 2 * h, span - h, span]))
        assert abs(c[-1]) / s**2 < 1e-7 * np.max(np.abs(m.shape(np.linspace(0, span, 50))))
        assert abs((c[-1] - c[-2]) / h) / s**3 < 1e-3
        if support == "pinned_free":
            assert abs(float(m.shape(0.0))) < 1e-12  # pinned: X(0) = 0, X''(0) = 0
            assert abs(float(m.curvature(0.0))) / s**2 < 1e-9
        else:
            assert abs(float(m.curvature(0.0))) / s**2 < 1e-9
        # Euler-Bernoulli: X'''' = β⁴ X, so ∫X''² = β⁴ ∫X² for free/pinned ends
        assert m.integral(lambda x, m=m: m.curvature(x) ** 2) == pytest.approx(
            s**4 * m.integral(lambda x, m=m: m.shape(x) ** 2), rel=1e-8)
    # orthogonality of distinct modes (same span), and of free-free modes to the rigid ones
    for i, a in enumerate(modes):
        for b in modes[i + 1:]:
            scale = np.sqrt(a.integral(lambda x, a=a: a.shape(x) ** 2)
                            * b.integral(lambda x, b=b: b.shape(x) ** 2))
            assert abs(a.cross(b)) / scale < 1e-9
        if support == "free_free":
            norm = np.sqrt(span * a.integral(lambda x, a=a: a.shape(x) ** 2))
            assert abs(a.integral(a.shape)) / norm < 1e-9
            assert abs(a.integral(lambda x, a=a: x * a.shape(x))) / (span * norm) < 1e-9


def test_one_mode_is_the_thesis_model_bit_for_bit(nominal):
    a = build_model(nominal)
    b = build_model(nominal.replace({"frames.n_modes": 1}))
    for k in ("M", "C", "K", "Ar", "Br"):
        assert np.array_equal(getattr(a, k), getattr(b, k))
    assert a.n_dof == N_DOF and a.n_modes == 1


def test_bare_frame_frequencies_follow_the_closed_form(nominal):
    """A free-free trailer frame alone (rigid body + 3 bending modes, the mass and modal
    blocks of the model): its bending frequencies are f_b (βₖl/β₁l)², i.e. those of a
    uniform free-free beam with EI = (2π f_b)² ρA l⁴/(β₁l)⁴."""
    cfg = nominal.replace({"frames.n_modes": 3, "options.fifth_wheel": "suspension"})
    m = build_model(cfg)
    names = m.coordinate_names
    idx = [names.index(n) for n in ("ztlr", "thtlr", "qtlr", "qtlr2", "qtlr3")]
    M = m.M[0][np.ix_(idx, idx)]
    K = np.zeros_like(M)
    K[2:, 2:] = m.K[0][np.ix_(idx[2:], idx[2:])]
    # remove the element (spring) contributions from the modal block: the bare frame only
    for el in m.elements.values():
        g = el.g[0][idx[2:]]
        K[2:, 2:] -= el.k_N_per_m[0] * np.outer(g, g)
    lam = np.sort(np.real(np.linalg.eigvals(np.linalg.solve(M, K))))
    f = np.sqrt(np.clip(lam, 0, None)) / (2 * np.pi)
    fb = cfg.frames.trailer_beaming_hz.value
    expect = [fb * (beta_l("free_free", k) / beta_l("free_free", 1)) ** 2 for k in (1, 2, 3)]
    assert f[:2] == pytest.approx([0, 0], abs=1e-6)
    assert f[2:] == pytest.approx(expect, rel=1e-8)
    assert expect[1] == pytest.approx(fb * 2.7565, rel=1e-4)  # (7.8532/4.7300)²


def test_frequency_response_matches_the_exact_time_discretisation(nominal):
    """n_modes = 2: a sinusoidal road simulated with the exact discretisation has the
    amplitude and phase of the frequency response (driver and trailer accelerations)."""
    cfg = nominal.replace({"frames.n_modes": 2}).with_values({"frames.frame_damping_ratio": 0.05})
    model = build_model(cfg)
    f0, dt, t_end = 9.0, 1.0 / 2000.0, 12.0
    outs = ["driver_vertical_acc", "trailer_vertical_acc", "qtlr2_acc"]
    H = frequency_response(model, outs, np.array([f0])).H[0, :, 0]
    d = discretize(model, dt)
    ox, ou, ov, _ = output_matrices(model, outs)
    t = np.arange(0.0, t_end, dt)
    delay = model.axle_delay_s[0]
    w = 2 * np.pi * f0
    u = np.sin(w * (t[:, None] - delay[None, :]))  # (n_t, 5), 1 m amplitude
    du = w * np.cos(w * (t[:, None] - delay[None, :]))
    x = np.zeros(2 * model.n_dof)
    y = np.zeros((t.size, len(outs)))
    for i in range(t.size - 1):
        y[i] = ox[0] @ x + ou[0] @ u[i] + ov[0] @ du[i]
        x = d.phi[0] @ x + d.b0[0] @ u[i] + d.b1[0] @ u[i + 1]
    keep = t[:-1] > t_end - 3.0
    basis = np.stack([np.sin(w * t[:-1][keep]), np.cos(w * t[:-1][keep])], axis=1)
    coef, *_ = np.linalg.lstsq(basis, y[:-1][keep], rcond=None)
    h_time = coef[0] + 1j * coef[1]  # y = Im(H e^{iwt}) = Re H sin wt + Im H cos wt
    assert np.abs(h_time) == pytest.approx(np.abs(H), rel=2e-3)
    assert np.angle(h_time) == pytest.approx(np.angle(H), abs=5e-3)


def test_higher_modes_raise_clear_errors_where_unsupported(nominal):
    m2 = build_model(nominal.replace({"frames.n_modes": 2}))
    assert m2.n_dof == 17 and m2.coordinate_names[-2:] == ("qt2", "qtlr2")
    with pytest.raises(ValueError, match=r"frames\.n_modes"):
        Simulator(m2)
    with pytest.raises(ValueError, match=r"same frames\.n_modes"):
        build_model([nominal, nominal.replace({"frames.n_modes": 2})])
    r = ride_metrics(nominal.replace({"frames.n_modes": 2}))
    assert np.all(np.isfinite(r.driver_a_v))
