"""The fleet (ride_env.fleet), the fleet in the envs, honest design cores and the
benchmark's cells."""

from __future__ import annotations

import json
import re

import gymnasium as gym
import numpy as np
import pytest

from ride_env.config import load_config
from ride_env.envs import RideBatch, make_task
from ride_env.fleet import (
    FLEET_SPLITS,
    TANDEM_SPREAD_M,
    TIRE_WEAR,
    WEAR,
    check_vehicle,
    draw_fleet,
    named_fleet,
)
from ride_env.model import build_model
from ride_env.static import static_analysis

FW = {"options.fifth_wheel": "suspension", "options.cab_suspension": "full"}


@pytest.fixture(scope="module")
def held_out():
    return draw_fleet(6, "held_out")


def test_fleet_is_reproducible_and_splits_are_disjoint(held_out):
    again = draw_fleet(6, "held_out")
    assert again.vehicles == held_out.vehicles and again.seeds == held_out.seeds
    # vehicle i does not depend on the fleet's size
    assert draw_fleet(3, "held_out").vehicles == held_out.vehicles[:3]
    train = draw_fleet(6, "train")
    assert set(train.seeds).isdisjoint(held_out.seeds)
    assert all(s >= FLEET_SPLITS["held_out"] for s in held_out.seeds)
    assert all(s < FLEET_SPLITS["validation"] for s in train.seeds)
    assert not set(train.vehicles) & set(held_out.vehicles)
    # a seed offset shifts the vehicle seeds, the same vehicles
    assert draw_fleet(2, "held_out", seed=4).vehicles == held_out.vehicles[4:6]
    d = held_out.to_dict()
    assert json.loads(json.dumps(d))["n"] == 6 and d["acceptance"] == held_out.acceptance


def test_every_kind_draws_inside_its_documented_range():
    cfg = load_config("benchmark_v1")
    params = cfg.params()
    wear = draw_fleet(8, "train", kinds=("wear",))
    for v in map(dict, wear.vehicles):
        keys = {k for k in v if not k.startswith("tires.")}
        # every suspension / cab-mount spring and damper with a non-zero value, nothing else
        expected = {k for k, p in params.items() if k.split(".")[0] in ("suspension", "cab_mounts")
                    and p.unit in ("N/m", "N s/m") and p.value != 0.0}
        assert keys == expected
        for k in keys:
            assert WEAR[0] <= v[k] / params[k].value <= WEAR[1]
        for g in ("steer", "drive", "trailer"):
            assert TIRE_WEAR[0] <= v[f"tires.{g}_k_scale"] <= TIRE_WEAR[1]
    pay = draw_fleet(8, "train", kinds=("payload",))
    m0 = params["mass.trailer_loaded_kg"].value
    i0 = params["mass.trailer_loaded_pitch_inertia_kg_m2"].value
    for v in map(dict, pay.vehicles):
        lo, hi = params["mass.trailer_loaded_kg"].range
        assert lo <= v["mass.trailer_loaded_kg"] <= hi
        lo, hi = params["geometry.trailer_cg_loaded_m"].range
        assert lo <= v["geometry.trailer_cg_loaded_m"] <= hi
        # the same load distribution: the inertia scales with the mass
        assert v["mass.trailer_loaded_pitch_inertia_kg_m2"] / v["mass.trailer_loaded_kg"] \
            == pytest.approx(i0 / m0)
    fw = draw_fleet(8, "train", kinds=("fifth_wheel",))
    b = [dict(v)["geometry.b_fw_m"] for v in fw.vehicles]
    lo, hi = params["geometry.b_fw_m"].range
    assert all(lo <= x <= hi for x in b) and np.ptp(b) > 0.1 * (hi - lo)
    rng = draw_fleet(8, "train", kinds=("ranges",))
    for v in map(dict, rng.vehicles):
        for k, x in v.items():
            assert params[k].range is not None and k.split(".")[0] != "rollover"
            assert params[k].range[0] <= x <= params[k].range[1], k
        # tandem spreads legal (the stations' ranges alone allow 0.6 m and less)
        for a, c in (("b_a2_m", "b_a3_m"), ("b_a4_m", "b_a5_m")):
            spread = v[f"geometry.{c}"] - v[f"geometry.{a}"]
            assert TANDEM_SPREAD_M[0] <= spread <= TANDEM_SPREAD_M[1]


def test_every_vehicle_passes_the_static_checks(held_out):
    base = load_config("benchmark_v1")
    for i in range(len(held_out)):
        assert check_vehicle(base, held_out.overrides_of(i)) is None
        cfgs = [base.replace({"options.trailer_load": load, **held_out.overrides_of(i)})
                for load in ("loaded", "unloaded")]
        st = static_analysis(build_model(cfgs))  # an independent build: raises if unphysical
        assert np.all(st.axle_load_N > 0)
        np.testing.assert_allclose(st.axle_load_N.sum(axis=1), st.gross_weight_N, rtol=1e-6)
    full = draw_fleet(4, "held_out", overrides=FW)
    assert full.base_overrides == tuple(sorted(FW.items()))
    assert check_vehicle(load_config("benchmark_v1", overrides=FW), full.overrides_of(0)) is None


def test_bad_draws_are_rejected_and_redrawn():
    cfg = load_config("benchmark_v1")
    a2 = cfg.get("geometry.b_a2_m")
    # an ensemble with an illegal tandem spread (0.6 m) and a legal one
    bad = {"geometry.b_a3_m": a2 + 0.6}
    good = {"geometry.b_a3_m": a2 + 1.4}
    assert "tandem spread" in check_vehicle(cfg, bad)
    assert check_vehicle(cfg, {"suspension.axle1_k_N_per_m": 1.0e-3}) is not None
    fleet = draw_fleet(12, "train", kinds=("ranges",), uncertainty=[bad, good])
    assert all(dict(v)["geometry.b_a3_m"] == good["geometry.b_a3_m"] for v in fleet.vehicles)
    assert fleet.rejections and fleet.acceptance < 1.0
    assert fleet.acceptance == pytest.approx(12 / sum(fleet.attempts))
    with pytest.raises(ValueError, match="failed the static checks"):
        draw_fleet(1, "train", kinds=("ranges",), uncertainty=[bad], max_attempts=3)
    with pytest.raises(ValueError, match="split"):
        draw_fleet(2, "test")
    with pytest.raises(ValueError, match="kinds"):
        draw_fleet(2, kinds=("payload", "weather"))


def test_equilibrium_message_names_departures_from_the_tasks_vehicle():
    bad = load_config("benchmark_v1", overrides={"rigid.k_N_per_m": 1.0})
    with pytest.raises(ValueError) as exc:
        static_analysis(build_model(bad))
    msg = str(exc.value)
    assert "furthest from the benchmark_v1 vehicle's" in msg
    # benchmark_v1 and nominal differ in the rear cab spring (58,229 vs 142,451 N/m): the
    # old message, measured from load_config()'s nominal, listed such differences too
    # and only the overridden penalty spring (the rigid fifth wheel and front cab mount);
    # a negative parameter (a station behind the CG) that differs at all used to rank first
    assert "k_cab_rear" not in msg and "geo_" not in msg
    assert msg.endswith("v1 vehicle's: k_cab_front = 1 (benchmark_v1 1.604e+12), "
                        "k_fifth_wheel = 1 (benchmark_v1 1.604e+12)")
    # an explicit reference: the nominal (another vehicle: unrelated parameters show up)
    ref = build_model(load_config("nominal"))
    k_ref = float(ref.elements["cab_front"].k_N_per_m[0])  # the nominal's penalty spring
    with pytest.raises(ValueError, match=r"from the nominal vehicle's: .*k_cab_front = 1 "
                                         + re.escape(f"(nominal {k_ref:.4g})")):
        static_analysis(build_model(bad), reference=ref, reference_name="nominal")


def test_named_fleets_and_the_ranges_metadata():
    f = named_fleet("fleet_held_out", "benchmark_v1", tuple(FW.items()))
    assert len(f) == 30 and f.split == "held_out"
    assert named_fleet("fleet_held_out", "benchmark_v1", FW) is f  # cached
    cm = load_config("benchmark_v1").cab_mounts
    assert cm.full_front_k_N_per_m.range == cm.front_k_N_per_m.range
    assert cm.full_rear_k_N_per_m.range == cm.rear_k_N_per_m.range


# --------------------------------------------------------------------------- envs


def _run(task, options, seed, steps=30):
    core = RideBatch(task, len(options))
    rngs = [np.random.default_rng(seed + i) for i in range(len(options))]
    core.reset(list(range(len(options))), rngs, options)
    for _ in range(steps):
        _, _, _, info = core.step(core.passive_actions(), rngs)
    return core, info


def test_batch_members_run_different_vehicles_as_separate_configs():
    fleet = draw_fleet(3, "held_out")
    task = make_task("SeatDamper", vehicles=fleet, observation_version=1)
    opts = [{"road": "iso_c", "trailer_load": "loaded", "speed_m_s": 25.0, "vehicle": i}
            for i in range(3)]
    core, info = _run(task, opts, 1_000_000)
    np.testing.assert_array_equal(core.vehicle_index, [0, 1, 2])
    np.testing.assert_array_equal(core.config_index, [0, 2, 4])
    for i in range(3):
        # the same vehicle made the plain way: its overrides on the task, no fleet
        plain = make_task("SeatDamper", observation_version=1,
                          overrides=tuple(fleet.vehicles[i]))
        _, ref = _run(plain, [{k: v for k, v in opts[i].items() if k != "vehicle"}],
                      1_000_000 + i)
        for key in ("a_wz_m_s2", "a_wx_m_s2", "trailer_a_wz_m_s2"):
            assert info[key][i] == pytest.approx(ref[key][0], rel=1e-9)
    # the vehicles differ, and so do their passive seat dampers (wear)
    assert len(set(np.round(info["a_wz_m_s2"], 6))) == 3
    assert len(set(core.c_passive[[0, 2, 4], 0])) == 3


def test_fleet_env_options_and_errors():
    assert make_task("SeatDamper", vehicles="fleet_train").vehicles == "fleet_train"
    env = gym.make("ride_env/SeatDamper-v1", vehicles=draw_fleet(6, "train"), episode_s=0.2,
                   max_episode_steps=20)
    _, info = env.reset(seed=3)
    assert 0 <= info["vehicle"] < 6
    _, info = env.reset(seed=3, options={"vehicle": 5})
    assert info["vehicle"] == 5
    _, _, _, _, info = env.step(env.action_space.sample())
    assert info["vehicle"] == 5
    with pytest.raises(ValueError, match=r"vehicle=6 is not allowed"):
        env.reset(seed=3, options={"vehicle": 6})
    plain = gym.make("ride_env/SeatDamper-v1", episode_s=0.2, max_episode_steps=20)
    with pytest.raises(ValueError, match="the task has no fleet"):
        plain.reset(seed=3, options={"vehicle": 0})
    _, info = plain.reset(seed=3)
    assert "vehicle" not in info  # the -v1 ids keep their meaning
    with pytest.raises(ValueError, match="vehicles 'fleet_test' is not allowed"):
        make_task("SeatDamper", vehicles="fleet_test")


# --------------------------------------------------------------------------- honesty


def test_controllers_are_designed_on_the_nominal_vehicle_only():
    from ride_env_agents.evaluation import (
        ControllerSpec,
        cell_scenarios,
        cell_task,
        rollout,
        vehicle_passive_spec,
    )
    from ride_env_agents.tuning import make_spec

    seen = {}

    class Probe:
        def __init__(self, core):
            seen["core"] = core
            self.n_act = core.n_act
            self.calls = []

        def __call__(self, obs, config_index=None):
            self.calls.append(np.asarray(config_index).copy())
            return np.zeros((np.shape(obs)[0], self.n_act))

        def reset(self, mask=None):
            pass

    task = cell_task(make_task("SeatDamper", episode_s=0.1), "full_state", "fleet")
    assert task.vehicles == "fleet_held_out"
    task = make_task(task, vehicles=draw_fleet(4, "held_out"))  # a small fleet: faster
    scen = cell_scenarios(4, task)
    assert [o["vehicle"] for _, o in scen] == [0, 1, 2, 3]
    def build(core):
        seen["p"] = Probe(core)
        return seen["p"]

    spec = ControllerSpec("probe", build, full_state=False)
    rollout(task, spec, scen)
    core = seen["core"]
    nominal = RideBatch(make_task(task, vehicles=()), 1)
    assert core.vehicles == () and core.model.n_batch == 2
    for k, v in nominal.model.params.items():
        np.testing.assert_array_equal(core.model.params[k], v)
    assert not core._bound and core.step_count.sum() == 0  # never reset or stepped
    # called with the trailer-load index only (0 loaded, 1 unloaded), never the vehicle
    assert all(set(np.unique(c)) <= {0, 1} for c in seen["p"].calls)
    with pytest.raises(ValueError, match="only a passive row"):
        ControllerSpec("cheat", Probe, kind="classical", true_vehicle=True)
    # the passive row of a fleet: each vehicle's own dampers; on the nominal vehicle the
    # same numbers as the nominal passive coefficients
    t0 = make_task("SeatDamper", episode_s=0.3)
    s0 = cell_scenarios(3, t0)
    a = rollout(t0, vehicle_passive_spec(), s0).metrics["a_wz_m_s2"]
    b = rollout(t0, make_spec("passive"), s0).metrics["a_wz_m_s2"]
    np.testing.assert_array_equal(a, b)


# --------------------------------------------------------------------------- benchmark


@pytest.fixture
def small_held_out_fleet(monkeypatch):
    """The named held-out fleet cut to its first 3 vehicles (faster to build)."""
    import ride_env.fleet as fleet_mod

    monkeypatch.setitem(fleet_mod.NAMED_FLEETS, "fleet_held_out", ("held_out", 3))
    fleet_mod._named.cache_clear()
    yield
    fleet_mod._named.cache_clear()


def test_sensors_fleet_cell_on_the_command_line(tmp_path, small_held_out_fleet):
    from ride_env.cli import main

    out = tmp_path / "cell"
    rc = main(["benchmark", "--tasks", "SeatDamper", "--information", "sensors",
               "--vehicles", "fleet", "--episodes", "3", "--episode-s", "0.3", "--no-plots",
               "--no-progress", "--jobs", "1", "--imitation-policies", "none",
               "--out", str(out)])
    assert rc == 0
    doc = json.loads((out / "benchmark.json").read_text())
    assert doc["meta"]["cell"] == {"information": "sensors", "vehicles": "fleet"}
    res = doc["tasks"][0]
    assert res["information"] == "sensors" and res["fleet"] == "fleet_held_out"
    labels = [r["label"] for r in res["rows"]]
    from ride_env_agents.policies import SENSOR_LABEL
    from ride_env_agents.tuning import SENSOR_FAMILIES

    # the sensor laws, the sensor student and passive rows only: every other row reads
    # the full state; the verdict is about the student
    assert labels[:2] == ["passive", "passive_best"]
    assert set(labels[2:]) == {*SENSOR_FAMILIES, SENSOR_LABEL}
    assert res["verdict"] is not None
    assert all(not r["full_state"] for r in res["rows"])
    assert any("adaptive_iso_lqr: left out" in n for n in res["notes"])
    assert [o["vehicle"] for o in res["scenarios"]] == [0, 1, 2]
    for r in res["rows"]:
        assert {"kind", "label", "summary", "within_stroke_limits"} <= set(r)
    assert "verdict" in res and res["classical_verdict"]["best_classical"] in labels[1:]
    assert "Cell: information **sensors**, vehicles **fleet**" in (out / "benchmark.md").read_text()


def test_cost_of_information_and_of_model_error_from_the_cells():
    from ride_env_agents.benchmark import _cost_rows, cells_report
    from ride_env_agents.evaluation import paired_change

    rng = np.random.default_rng(0)
    passive = {c: 1.0 + rng.random(5) for c in ("nominal", "fleet")}

    def row(label, kind, values, vehicles, family=None):
        return {"label": label, "kind": kind, "family": family or label,
                "per_episode": {"a_wz_m_s2": values.tolist()},
                "vs_passive": paired_change(values, passive[vehicles])}

    cells = {}
    lqr = {"nominal": 0.6 * passive["nominal"], "fleet": 1.8 * passive["fleet"]}
    lqg = {"nominal": 0.62 * passive["nominal"], "fleet": 0.7 * passive["fleet"]}
    for info in ("full_state", "sensors"):
        for veh in ("nominal", "fleet"):
            rows = [row("passive", "passive", passive[veh], veh)]
            if info == "full_state":
                rows.append(row("iso_lqr", "classical", lqr[veh], veh, family="lqr"))
            else:
                rows.append(row("lqg", "classical", lqg[veh], veh, family="lqr"))
            cells[(info, veh)] = {"tasks": [{"task": "SeatDamper", "target_metric": "a_wz_m_s2",
                                             "best_classical": rows[1]["label"], "rows": rows}]}
    costs = {c["family"]: c for c in _cost_rows(cells)}
    c = costs["lqr"]
    # information: the LQG on sensors against the LQR on the full state, the same episodes
    np.testing.assert_allclose(c["cost_of_information"]["nominal"]["mean"], 0.62 / 0.6 - 1)
    np.testing.assert_allclose(c["cost_of_information"]["fleet"]["mean"], 0.7 / 1.8 - 1)
    # model error: the change versus passive on the fleet minus that on the nominal
    np.testing.assert_allclose(c["cost_of_model_error"]["full_state"]["points"], 0.8 + 0.4)
    np.testing.assert_allclose(c["cost_of_model_error"]["sensors"]["points"], -0.3 + 0.38)
    assert costs["best classical"]["labels"]["sensors-fleet"] == "lqg"
    md = cells_report(list(costs.values()), list(cells))
    assert "| lqr |" in md and "+120.0 ± 0.0 pts" in md
