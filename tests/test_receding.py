"""The receding-horizon LQG (``ride_env_agents.receding``): its condensed programme against
the Riccati gain, its box-QP solver against scipy, horizon 1 against the clipped fleet
LQG, and the law on fleet vehicles against passive."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import optimize

from ride_env.envs.core import RideBatch
from ride_env.envs.tasks import make_task
from ride_env_agents.evaluation import cell_scenarios, cell_task, rollout, vehicle_passive_spec
from ride_env_agents.iso_lqr import iso_lqr_design
from ride_env_agents.receding import RecedingLQGISO, condensed_qp, solve_box_qp
from ride_env_agents.tuning import make_spec


@pytest.fixture(scope="module")
def seat_problem():
    core = RideBatch(make_task("SeatDamper", observation_version=1), 1)
    d = core.task.dampers[0]
    problems: list = []
    K = iso_lqr_design(core.model, ("seat",), np.array([d.c_max_N_s_per_m]),
                       np.array([d.stroke_limit_m]), dt_s=core.dt_s,
                       n_sub=core.task.steps_per_action, rho=0.01, q_stroke=0.05,
                       problems=problems)
    return problems[0], K[0]


@pytest.mark.parametrize("horizon", [1, 6])
def test_unconstrained_plan_starts_with_the_lqr_force(seat_problem, horizon):
    """With the Riccati solution as terminal cost, the unconstrained minimiser's first
    force is the LQR's −K s at any horizon (Bellman), and the returned physical gain is
    the scaled one rescaled."""
    p, K_phys = seat_problem
    qp = condensed_qp(p, horizon)
    rng = np.random.default_rng(1)
    for _ in range(3):
        s = rng.standard_normal(p["A"].shape[0])
        v = -np.linalg.solve(qp["H"], qp["F"] @ s)
        np.testing.assert_allclose(v[:1], -p["K"] @ s, rtol=1e-6,
                                   atol=1e-9 * np.abs(p["K"] @ s).max())
    np.testing.assert_allclose(K_phys, p["K"] * p["f_ref"][:, None] / p["T"][None, :])
    # the condensed cost equals the cost summed along the simulated plan, up to the part
    # that does not depend on the forces: compare differences between two plans
    s0 = rng.standard_normal(p["A"].shape[0])
    V1, V2 = rng.standard_normal(horizon), rng.standard_normal(horizon)

    def condensed(V):
        return V @ qp["H"] @ V + 2 * V @ qp["F"] @ s0

    along = _cost_along(p, s0, V1, horizon) - _cost_along(p, s0, V2, horizon)
    np.testing.assert_allclose(condensed(V1) - condensed(V2), along, rtol=1e-7,
                               atol=1e-9 * abs(_cost_along(p, s0, V1, horizon)))


def _cost_along(p, s0, V, horizon):
    x, J = s0, 0.0
    for k in range(horizon):
        vk = V[k:k + 1]
        J += x @ p["Q"] @ x + 2 * x @ p["N"] @ vk + vk @ p["R"] @ vk
        x = p["A"] @ x + p["B"] @ vk
    return J + x @ p["P"] @ x


def test_box_qp_matches_scipy_lsq_linear():
    """FISTA against scipy's bounded least squares on the same programme
    (½ vᵀHv + gᵀv = ½|Lᵀv + L⁻¹g|² + const with H = L Lᵀ)."""
    rng = np.random.default_rng(2)
    n, d = 5, 8
    M = rng.standard_normal((n, d, d))
    H = np.einsum("nij,nkj->nik", M, M) + 0.1 * np.eye(d)
    g = 3.0 * rng.standard_normal((n, d))
    lo = -rng.uniform(0.0, 1.0, (n, d))
    hi = rng.uniform(0.0, 1.0, (n, d))
    step = 1.0 / np.linalg.eigvalsh(H).max(axis=1)
    v = solve_box_qp(H, g, lo, hi, np.zeros((n, d)), step, 3000)
    for i in range(n):
        L = np.linalg.cholesky(H[i])
        ref = optimize.lsq_linear(L.T, -np.linalg.solve(L, g[i]), bounds=(lo[i], hi[i]),
                                  tol=1e-12).x
        np.testing.assert_allclose(v[i], ref, atol=1e-5)
        assert np.any((v[i] <= lo[i] + 1e-9) | (v[i] >= hi[i] - 1e-9))  # a bound is active


def test_horizon_one_is_the_clipped_fleet_lqg():
    """With one step planned, the box constraint is the clip of the LQG's force: the same
    a_wz and stroke as ``fleet_lqg_iso`` with the same parameters, episode by episode."""
    task = cell_task("SeatDamper", "sensors", "fleet", split="train")
    task = make_task(task, episode_s=4.0)
    scen = cell_scenarios(3, task, roads="validation")
    p = {"rho": 0.001, "q_stroke": [0.05], "q_stroke_gain": 0.1, "usage_gain": 2500.0}
    a = rollout(task, make_spec("fleet_lqg_iso", p), scen).metrics
    b = rollout(task, make_spec("receding_lqg_iso", {**p, "horizon_steps": 1}), scen).metrics
    np.testing.assert_allclose(b["a_wz_m_s2"], a["a_wz_m_s2"], rtol=1e-6)
    np.testing.assert_allclose(b["seat_exceedance"], a["seat_exceedance"], atol=1e-12)


def test_receding_law_beats_passive_on_fleet_vehicles():
    """Planned over 8 steps on training-fleet vehicles from the sensors: below each
    vehicle's passive a_wz, every coefficient inside the damper's range."""
    task = make_task(cell_task("SeatDamper", "sensors", "fleet", split="train"),
                     episode_s=6.0)
    scen = cell_scenarios(4, task, roads="validation")
    ref = rollout(task, vehicle_passive_spec(), scen).metrics["a_wz_m_s2"]
    spec = make_spec("receding_lqg_iso", {"rho": 0.001, "q_stroke": [0.025],
                                          "usage_gain": 3200.0, "horizon_steps": 8})
    m = rollout(task, spec, scen).metrics
    assert np.all(m["a_wz_m_s2"] < 0.9 * ref)


def test_bad_horizon_is_refused():
    core = RideBatch(make_task("SeatDamper", observation_version=1, full_state=False), 1)
    for key, bad in (("horizon_steps", 0), ("iterations", 2.5), ("passes", True)):
        with pytest.raises(ValueError, match=key):
            RecedingLQGISO(core, **{key: bad})
