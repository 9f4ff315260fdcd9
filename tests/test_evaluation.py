"""Evaluation protocol (agents/evaluation.py), clipped LQR (agents/lqr.py), tuning
(agents/tuning.py) and the residual wrapper (agents/residual.py), each against an
independent computation: recorded samples, scipy's t interval, python-control's lqr, a
brute-force grid, hand-computed actions."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from ride_env.envs import RideEnv, make_task
from ride_env.envs.scenarios import (
    EVAL_SEED_BASE,
    VALIDATION_SEED_BASE,
    evaluation_scenarios,
    training_scenarios,
    validation_scenarios,
)
from ride_env.model import N_DOF, output_table
from ride_env.road import bump
from ride_env_agents import SkyhookOnOff
from ride_env_agents.evaluation import (
    ControllerSpec,
    normalised_score,
    paired_change,
    rollout,
    summarize,
    within_stroke_limits,
)
from ride_env_agents.lqr import ClippedLQR, lqr_gain
from ride_env_agents.tuning import make_spec, tune_controller

TINY = {"episode_s": 0.5, "warmup_s": 0.5}


@pytest.fixture(scope="module")
def seat_rollout():
    task = make_task("SeatDamper", **TINY)
    scen = validation_scenarios(3, task)
    rec = ("driver_vertical_acc_wk", "seat_stroke", "seat_stroke_rate", "seat_damper_force")
    return task, rollout(task, make_spec("passive"), scen, record=rec)


def test_metrics_against_the_recorded_samples(seat_rollout):
    task, r = seat_rollout
    wk = r.recordings["driver_vertical_acc_wk"]
    n_samples = task.episode_steps * task.steps_per_action
    assert wk.shape == (3, n_samples)
    # the env's running ISO RMS against the recorded weighted signal
    np.testing.assert_allclose(r.metrics["a_wz_m_s2"], np.sqrt((wk**2).mean(axis=1)),
                               rtol=1e-10)
    # VDV >= RMS · T^(1/4) (Hölder), and VDV from the samples
    T = n_samples * r.dt_s
    assert np.all(r.metrics["vdv_z_m_s175"] >= r.metrics["a_wz_m_s2"] * T**0.25)
    np.testing.assert_allclose(r.metrics["vdv_z_m_s175"], ((wk**4).sum(axis=1) * r.dt_s)**0.25,
                               rtol=1e-12)
    d = r.recordings["seat_stroke"]
    np.testing.assert_allclose(r.metrics["seat_stroke_rms_m"], np.sqrt((d**2).mean(axis=1)))
    np.testing.assert_allclose(r.metrics["seat_stroke_peak_m"], np.abs(d).max(axis=1))
    np.testing.assert_allclose(r.metrics["seat_exceedance"], (np.abs(d) > 0.05).mean(axis=1))
    # a passive damper dissipates exactly c·mean(Δ̇²): the nominal seat c = 1,140 N s/m
    rate = r.recordings["seat_stroke_rate"]
    np.testing.assert_allclose(r.metrics["seat_power_W"], 1140.0 * (rate**2).mean(axis=1),
                               rtol=1e-6)  # the force is the exact step mean, rate a sample
    assert np.all(r.metrics["seat_power_W"] > 0)


def test_rollout_is_the_single_env(seat_rollout):
    """The batched rollout of passive equals RideEnv stepped with the passive action."""
    task, r = seat_rollout
    seed, opts = r.scenarios[1]
    env = RideEnv(task)
    env.reset(seed=seed, options=opts)
    a = env.unwrapped.passive_action()
    for _ in range(task.episode_steps):
        _, _, _, _, info = env.step(a)
    assert info["a_wz_m_s2"] == pytest.approx(r.metrics["a_wz_m_s2"][1], rel=1e-9)


def test_observation_kind_does_not_change_the_physics():
    task = make_task("SeatDamper", **TINY)
    scen = validation_scenarios(2, task)
    a = rollout(task, ControllerSpec("p", make_spec("passive").build, full_state=False), scen)
    b = rollout(task, ControllerSpec("p", make_spec("passive").build, full_state=True), scen)
    np.testing.assert_array_equal(a.metrics["a_wz_m_s2"], b.metrics["a_wz_m_s2"])


def test_summaries_and_paired_changes():
    x = np.array([1.0, 2.0, 4.0, 3.0])
    s = summarize({"m": x})["m"]
    lo, hi = stats.t.interval(0.95, 3, loc=x.mean(), scale=stats.sem(x))
    assert s["mean"] == pytest.approx(2.5)
    assert s["ci"] == pytest.approx((hi - lo) / 2)
    ch = paired_change([0.9, 1.8, 3.6], [1.0, 2.0, 4.0])
    assert ch["mean"] == pytest.approx(-0.1) and ch["ci"] == pytest.approx(0.0, abs=1e-12)
    with pytest.raises(ValueError, match="equal-length"):
        paired_change([1.0], [1.0, 2.0])
    with pytest.raises(ValueError, match="confidence"):
        summarize({"m": x}, confidence=1.5)
    assert within_stroke_limits({"seat_exceedance": [0.0, 0.004]}, ["seat"])
    assert not within_stroke_limits({"seat_exceedance": [0.0, 0.02]}, ["seat"])


def test_normalised_score_closed_form():
    p = np.array([0.40, 0.60, 0.50])
    o = np.array([0.20, 0.30, 0.25])
    assert normalised_score(p, p, o)["mean"] == 0.0
    assert normalised_score(o, p, o)["mean"] == pytest.approx(100.0)
    # a controller a quarter, half and three quarters of the way from passive to the oracle
    x = p - np.array([0.25, 0.5, 0.75]) * (p - o)
    s = normalised_score(x, p, o)
    np.testing.assert_allclose(s["per_episode"], [25.0, 50.0, 75.0])
    lo, hi = stats.t.interval(0.95, 2, loc=50.0, scale=stats.sem([25.0, 50.0, 75.0]))
    assert s["mean"] == pytest.approx(50.0) and s["ci"] == pytest.approx((hi - lo) / 2)
    assert s["of_means"] == pytest.approx(100 * (p.mean() - x.mean()) / (p.mean() - o.mean()))
    # worse than passive scores below zero
    assert normalised_score(p * 1.1, p, o)["mean"] < 0
    # an episode where the oracle is not below passive: undefined
    assert normalised_score(x, p, np.array([0.2, 0.6, 0.25])) is None
    with pytest.raises(ValueError, match="equal-length"):
        normalised_score([1.0], p, o)
    with pytest.raises(ValueError, match="finite"):
        normalised_score([np.nan, 1.0, 1.0], p, o)


def test_scenario_sets_are_disjoint():
    task = make_task("SeatDamper")
    ev = {s for s, _ in evaluation_scenarios(30, task)}
    va = {s for s, _ in validation_scenarios(30, task)}
    tr = {s for s, _ in training_scenarios(30, task)}
    assert min(ev) == EVAL_SEED_BASE and min(va) == VALIDATION_SEED_BASE
    assert not (ev & va) and not (ev & tr) and not (va & tr)
    combos = {(o["road"], o["trailer_load"], o["speed_m_s"])
              for _, o in evaluation_scenarios(30, task)}
    assert len(combos) == 30  # every road × load × speed once
    with pytest.raises(ValueError, match="below"):
        training_scenarios(10, task, seed_base=VALIDATION_SEED_BASE - 5)


def test_events_shift_to_the_episode_start():
    """A bump 20 m after the episode start at 20 m/s reaches axle 1 after 1 s: the run with
    the bump equals the run without it until then."""
    scen = [(0, {"road": "smooth_highway", "trailer_load": "loaded", "speed_m_s": 20.0})]
    recs = []
    for events in ((), (bump(20.0, 1.0, 0.03),)):
        task = make_task("SeatDamper", episode_s=2.0, warmup_s=0.5, events=events)
        recs.append(rollout(task, make_spec("passive"), scen,
                            record=("zt_acc",)).recordings["zt_acc"][0])
    diff = np.abs(recs[1] - recs[0])
    t_first = np.argmax(diff > 1e-9) * 1e-3
    assert 0.995 <= t_first <= 1.005
    with pytest.raises(ValueError, match="RoadEvent"):
        make_task("SeatDamper", events=("bump",))


# --------------------------------------------------------------------------- LQR


def test_lqr_gain_equals_python_control():
    control = pytest.importorskip("control")
    env = RideEnv("CabDampers", full_state=True, **TINY)
    core = env.unwrapped.core
    model = core.model.select([0])
    els = ("cab_front", "cab_rear")
    K = lqr_gain(model, els, core.c_max, np.array([0.03, 0.03]), rho=0.1, w_x=1.0,
                 q_stroke=0.1)[0]
    # the same problem assembled independently
    G = np.stack([model.elements[e].g[0] for e in els], axis=1)
    C0 = model.C[0] - sum(model.elements[e].c_N_s_per_m[0] * np.outer(G[:, j], G[:, j])
                          for j, e in enumerate(els))
    Mi = np.linalg.inv(model.M[0])
    A = np.block([[np.zeros((N_DOF, N_DOF)), np.eye(N_DOF)], [-Mi @ model.K[0], -Mi @ C0]])
    B = np.vstack([np.zeros((N_DOF, 2)), -Mi @ G])
    tab = output_table(model)
    Cz = np.array([tab[n].ca[0] @ A[N_DOF:] for n in ("driver_vertical_acc",
                                                       "driver_longitudinal_acc")])
    Dz = np.array([tab[n].ca[0] @ B[N_DOF:] for n in ("driver_vertical_acc",
                                                       "driver_longitudinal_acc")])
    S = np.hstack([G.T / 0.03, np.zeros((2, N_DOF))])
    Q = Cz.T @ Cz + 0.1 * S.T @ S
    R = Dz.T @ Dz + 0.1 * np.diag(1.0 / (core.c_max * 0.1)**2)
    N = Cz.T @ Dz
    K_ref, _, _ = control.lqr(A, B, Q, R, N)
    np.testing.assert_allclose(K, K_ref, rtol=1e-6, atol=1e-9 * np.abs(K_ref).max())


def test_clipped_lqr_hand_computed_action():
    env = RideEnv("SeatDamper", full_state=True, **TINY)
    ctrl = ClippedLQR.for_env(env, rho=1.0, w_x=0.0)
    K = ctrl.gain[0, 0]  # (30,)
    g = np.asarray(env.unwrapped.core.model.elements["seat"].g[0])
    obs = np.zeros((2, env.observation_space.shape[0]), dtype=np.float32)
    x = np.zeros(2 * N_DOF)
    x[N_DOF + 0] = 0.1  # zs rate (m/s)
    x[3] = 0.002  # some displacement
    obs[:, :N_DOF] = x[:N_DOF] / 0.01
    obs[:, N_DOF:2 * N_DOF] = x[N_DOF:] / 0.1
    x32 = np.concatenate([obs[0, :N_DOF] * 0.01, obs[0, N_DOF:2 * N_DOF] * 0.1])
    f = -K @ x32
    d_rate = g @ x32[N_DOF:]
    c_expected = np.clip(f / d_rate, 200.0, 4000.0) if f * d_rate > 0 else 200.0
    c = ctrl.coefficients(obs, np.zeros(2, int))  # before clipping
    assert (c[0, 0] == pytest.approx(f / d_rate, rel=1e-9) if f * d_rate > 0
            else c[0, 0] == 200.0)
    a = ctrl(obs, np.zeros(2, int))
    assert a[0, 0] == pytest.approx(2 * (c_expected - 200) / 3800 - 1, abs=1e-6)
    # reversing the state reverses f and Δ̇: the same coefficient (the law is even)
    np.testing.assert_allclose(ctrl.coefficients(-obs, np.zeros(2, int)), c, rtol=1e-9)


def test_clipped_lqr_beats_passive_and_bad_weights():
    task = make_task("SeatDamper", episode_s=2.0, warmup_s=1.0)
    scen = validation_scenarios(4, task)
    p = rollout(task, make_spec("passive"), scen).metrics["a_wz_m_s2"]
    q = rollout(task, make_spec("clipped_lqr", {"rho": 10.0}), scen).metrics["a_wz_m_s2"]
    assert np.mean(q / p) < 0.85
    env = RideEnv("SeatDamper", full_state=True, **TINY)
    with pytest.raises(ValueError, match="rho"):
        ClippedLQR.for_env(env, rho=0.0)
    with pytest.raises(ValueError, match="w_x"):
        ClippedLQR.for_env(env, w_x=-1.0)
    with pytest.raises(ValueError, match="full_state"):
        ClippedLQR.for_env(RideEnv("SeatDamper", **TINY))


# --------------------------------------------------------------------------- tuning


def test_coordinate_search_finds_the_grid_minimum():
    """For one damper and one parameter, coordinate descent is a brute-force grid search.

    The episodes are long enough for the best constant damping to lie inside the grid (at
    0.5 s it sat at c_min, so a search returning c_min would have passed)."""
    task = make_task("SeatDamper", episode_s=2.0, warmup_s=0.5)
    scen = validation_scenarios(2, task)
    ref = rollout(task, make_spec("passive"), scen).metrics["a_wz_m_s2"]
    res = tune_controller(task, "passive_best", scen, ref, passes=1)
    d = task.dampers[0]  # the search's own grid: 7 coefficients over the damper's range
    grid = np.geomspace(d.c_min_N_s_per_m, d.c_max_N_s_per_m, 7)
    ratios = [np.mean(rollout(task, make_spec("passive_best", {"c_N_s_per_m": [c]}),
                              scen).metrics["a_wz_m_s2"] / ref) for c in grid]
    best = int(np.argmin(ratios))
    assert 0 < best < grid.size - 1  # an interior minimum: the ends cannot pass by chance
    assert res["params"]["c_N_s_per_m"][0] == pytest.approx(grid[best])
    assert res["ratio_to_passive"] == pytest.approx(min(min(ratios), 1.0))


def test_c_off_of_on_off_laws():
    env = RideEnv("SeatDamper", full_state=True, **TINY)
    ctrl = SkyhookOnOff.for_env(env, c_off_N_s_per_m=500.0)
    obs = np.zeros((1, env.observation_space.shape[0]), dtype=np.float32)
    assert ctrl.coefficients(obs)[0, 0] == 500.0  # v = 0: "off"
    with pytest.raises(ValueError, match="c_off_N_s_per_m"):
        SkyhookOnOff.for_env(env, c_off_N_s_per_m=10.0)


# --------------------------------------------------------------------------- residual


def test_zero_residual_reproduces_the_base_controller():
    pytest.importorskip("stable_baselines3")
    from ride_env.envs.sb3 import RideSB3VecEnv
    from ride_env_agents.residual import ResidualVecEnv

    spec = {"family": "clipped_lqr", "params": {"rho": 10.0}, "scale": 1.0}
    venv = ResidualVecEnv(RideSB3VecEnv(2, "SeatDamper", seed=3, full_state=True, **TINY), spec)
    obs = venv.reset()
    assert obs.shape == (2, venv.venv.observation_space.shape[0] + 1)
    task = make_task("SeatDamper", full_state=True, **TINY)
    # member i of the VecEnv is seeded 3 + i; empty options draw the scenario as it does
    ref = rollout(task, make_spec("clipped_lqr", {"rho": 10.0}), [(3, {}), (4, {})])
    for _ in range(task.episode_steps):
        obs, _, done, infos = venv.step(np.zeros((2, 1), dtype=np.float32))
    assert done.all()
    got = np.array([i["a_wz_m_s2"] for i in infos])
    np.testing.assert_allclose(got, ref.metrics["a_wz_m_s2"], rtol=1e-9)
    assert infos[0]["terminal_observation"].shape == obs.shape[1:]
    from ride_env_agents.residual import check_residual

    with pytest.raises(ValueError, match=r"residual\.family"):
        check_residual({"family": "add"})
    with pytest.raises(ValueError, match=r"residual\.scale"):
        check_residual({"family": "clipped_lqr", "scale": 5})


def test_reward_weights_against_the_weighted_samples():
    """comfort = −(w_z Σ a_wz² + w_x Σ a_wx²) / (n_sub a_ref²) over the step's samples."""
    from ride_env.envs import RideBatch

    for weights in ((1.0, 0.0), (0.5, 2.0)):
        core = RideBatch(make_task("SeatDamper", reward_weights=weights, **TINY), 2)
        rngs = [np.random.default_rng(s) for s in (1, 2)]
        core.reset([0, 1], rngs, [None, None])
        _, _, _, info = core.step(np.zeros((2, 1)), rngs)
        y = core.last_samples
        idx = core.sample_index
        wz, wx = y[:, idx["driver_vertical_acc_wk"]], y[:, idx["driver_longitudinal_acc_wd"]]
        expect = -(weights[0] * (wz**2).sum(1) + weights[1] * (wx**2).sum(1)) / (10 * 0.45**2)
        np.testing.assert_allclose(info["reward_comfort"], expect, rtol=1e-12)
    with pytest.raises(ValueError, match="reward_weights"):
        make_task("SeatDamper", reward_weights=(0.0, 0.0))


def test_stroke_penalty_start_against_the_recorded_strokes():
    """penalty = w Σ_samples ((|Δ| / (start·Δmax) − 1)⁺)² / n_sub."""
    from ride_env.envs import RideBatch

    core = RideBatch(make_task("SeatDamper", stroke_penalty_start=0.05,
                               stroke_penalty_weight=7.0, **TINY), 2)
    rngs = [np.random.default_rng(s) for s in (1, 2)]
    core.reset([0, 1], rngs, [{"road": "iso_c"}, {"road": "iso_c"}])
    for _ in range(5):
        _, _, _, info = core.step(np.ones((2, 1)), rngs)
    d = core.last_samples[:, core.sample_index["seat_stroke"]]
    over = np.maximum(np.abs(d) / (0.05 * 0.05) - 1.0, 0.0)
    np.testing.assert_allclose(info["reward_stroke"], -7.0 * (over**2).sum(1) / 10, rtol=1e-12)
    assert np.all(info["reward_stroke"] < 0)
    with pytest.raises(ValueError, match="stroke_penalty_start"):
        make_task("SeatDamper", stroke_penalty_start=1.5)


def test_tune_baselines_script_writes_a_loadable_file(tmp_path):
    import subprocess
    import sys
    from pathlib import Path

    from ride_env_agents.tuning import controller_specs, load_tuned

    root = Path(__file__).parents[1]
    out = tmp_path / "tuned.yaml"
    subprocess.run([sys.executable, str(root / "scripts" / "tune_baselines.py"), "--tasks",
                    "SeatDamper", "--families", "passive_best", "--episodes", "2",
                    "--episode-s", "0.3", "--passes", "1", "--out", str(out)],
                   check=True, cwd=tmp_path, capture_output=True)
    tuned = load_tuned(out)
    entry = tuned["SeatDamper"]
    assert entry["episodes"] == 2 and entry["seeds"] == [VALIDATION_SEED_BASE,
                                                         VALIDATION_SEED_BASE + 1]
    c = entry["controllers"]["passive_best"]["params"]["c_N_s_per_m"][0]
    assert c in [pytest.approx(v) for v in np.geomspace(200.0, 4000.0, 7)] or c == 1140.0
    labels = [s.label for s in controller_specs("SeatDamper", tuned)]
    assert labels[:2] == ["passive", "passive_best"]
    with pytest.raises(ValueError, match="does not exist"):
        load_tuned(tmp_path / "missing.yaml")


def test_evaluate_rows_are_the_rollouts_own_numbers(tmp_path):
    """``evaluate_rows`` (the row loop of the evaluation scripts): each row's numbers are
    those of a separate rollout of the same spec on the same episodes, and the script that
    uses it pairs the changes on them."""
    import json
    import subprocess
    import sys
    from pathlib import Path

    from ride_env_agents.evaluation import evaluate_rows, paired_change

    task = make_task("SeatDamper", episode_s=2.0, warmup_s=0.5)
    scen = [(11, {"road": "iso_c", "speed_m_s": 25.0}), (12, {"road": "iso_b"})]
    specs = [("passive", make_spec("passive")),
             ("soft", make_spec("passive_best", {"c_N_s_per_m": [300.0]}))]
    rows, values = evaluate_rows(task, specs, scen)
    for name, spec in specs:
        r = rollout(task, spec, scen)
        np.testing.assert_array_equal(values[name], r.metrics["a_wz_m_s2"])
        assert rows[name]["mean"] == pytest.approx(float(np.mean(r.metrics["a_wz_m_s2"])))
        assert rows[name]["max_exceedance"] == pytest.approx(
            float(np.mean(r.metrics["seat_exceedance"])))
        assert rows[name]["within_rule"] == (float(np.mean(r.metrics["seat_exceedance"]))
                                             <= 0.005)
    # the script on the shipped sensor student: its changes are paired on its own rows
    root = Path(__file__).resolve().parents[1]
    out = tmp_path / "s.json"
    p = subprocess.run([sys.executable, str(root / "scripts" / "evaluate_students.py"),
                        "--task", "SeatDamper", "--policy",
                        str(root / "agents" / "policies" / "sensors" / "SeatDamper"),
                        "--compare", "fleet_lqg_iso", "--episodes", "2", "--out", str(out)],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr[-2000:]
    got = json.loads(out.read_text())
    rows2 = got["rows"]
    stud = next(k for k in rows2 if k.endswith("SeatDamper"))
    ch = paired_change(rows2[stud]["per_episode"], rows2["fleet_lqg_iso"]["per_episode"])
    assert rows2[stud]["change"]["fleet_lqg_iso"]["mean"] == pytest.approx(ch["mean"])


def test_ood_scenarios_are_unseen_roads_and_speeds():
    """The out-of-distribution set against what training, tuning and selection recorded:
    the teacher-data chunks the students were fitted on (data/), the tuning runs' seeds and
    the held-out runs' episodes (docs/benchmark/issue21), and the seed ranges."""
    import json
    from pathlib import Path

    from ride_env.envs import ood_scenarios
    from ride_env.envs.scenarios import HELD_OUT_SET_STRIDE, OOD_SEED_BASE, seed_split
    from ride_env_agents.evaluation import cell_scenarios, cell_task, vehicle_passive_spec

    root = Path(__file__).resolve().parents[1]
    task = cell_task("SeatDamper", "sensors", "fleet", split="held_out")
    ood = cell_scenarios(30, task, roads="ood")
    assert ood == cell_scenarios(30, task, roads="ood")  # deterministic
    assert [s for s, _ in ood] == list(range(1_050_000, 1_050_030)) and OOD_SEED_BASE == 1_050_000
    assert {seed_split(s) for s, _ in ood} == {"held_out"}
    pairs = {(o["road"], o["speed_m_s"]) for _, o in ood}
    assert len(pairs) == 15 and len({(o["road"], o["speed_m_s"], o["trailer_load"])
                                     for _, o in ood}) == 30
    assert all(not 15.0 <= v <= 30.0 for _, v in pairs)  # the tasks' 15–30 m/s
    assert {o["vehicle"] for _, o in ood} == set(range(30))

    # recorded elsewhere: teacher data (training), tuning seeds (validation), held-out runs
    seen_seeds: set[int] = set()
    seen_pairs: set[tuple[str, float]] = set()
    chunks = sorted((root / "data").glob("oracle_fleet_train*/*.npz"))
    assert len(chunks) >= 60
    for p in chunks:
        with np.load(p, allow_pickle=False) as z:
            seen_seeds |= {int(s) for s in z["seeds"]}
            seen_pairs |= {(o["road"], round(float(o["speed_m_s"]), 6))
                           for o in json.loads(str(z["options"]))}
    bench = root / "docs" / "benchmark" / "issue21"
    for p in sorted(bench.glob("tune_*.json")):
        seen_seeds |= {int(s) for s in json.loads(p.read_text())["seeds"]}
    for p in sorted(bench.glob("students_*_set*.json")):
        d = json.loads(p.read_text())
        seen_seeds |= {int(s) for s in d["seeds"]}
        seen_pairs |= {(o["road"], float(o["speed_m_s"])) for o in d["scenarios"]}
    assert len(seen_seeds) > 600 and len(seen_pairs) > 600
    assert not seen_seeds & {s for s, _ in ood}
    assert not seen_pairs & pairs
    # and the sets generated here, larger than any run so far
    for scen in (training_scenarios(600, task), validation_scenarios(600, task),
                 *(evaluation_scenarios(600, task, k) for k in (1, 2, 3))):
        assert not {s for s, _ in scen} & {s for s, _ in ood}
        assert not {(o["road"], o["speed_m_s"]) for _, o in scen} & pairs
    big = ood_scenarios(HELD_OUT_SET_STRIDE // 2, task)
    assert not {s for s, _ in big} & {s for s, _ in evaluation_scenarios(600, task, 2)}
    with pytest.raises(ValueError, match="episodes"):
        ood_scenarios(HELD_OUT_SET_STRIDE // 2 + 1, task)
    with pytest.raises(ValueError, match="speed range"):
        ood_scenarios(3, make_task(task, speed_range_m_s=(5.0, 40.0)))

    # one short episode through rollout, at 35 m/s (beyond the task's speed range)
    short = make_task(task, episode_s=1.0, warmup_s=0.5)
    fast = [(s, o) for s, o in ood if o["speed_m_s"] == 35.0 and o["road"] == "iso_b"][:1]
    ro = rollout(short, vehicle_passive_spec(), fast)
    assert ro.scenarios[0][1]["speed_m_s"] == 35.0
    assert all(np.all(np.isfinite(v)) for v in ro.metrics.values())
    assert ro.metrics[task.target_metric][0] > 0.0
