"""Batching: a batch equals its members run one by one; step() equals simulate(); resets."""

from __future__ import annotations

import json

import numpy as np
import pytest

from ride_env import build_model, load_config
from ride_env.sim import SemiActiveDamper, Simulator, random_road

OUTS = ("driver_vertical_acc", "trailer_vertical_acc", "fifth_wheel_stroke", "wheel_force4",
        "seat_damper_force", "seat_damper_c", "road_height3", "driver_vertical_acc_wk")


@pytest.fixture(scope="module")
def cfgs():
    nom = load_config("nominal")
    return [nom, nom.replace({"options.trailer_load": "unloaded"}), nom]


@pytest.fixture(scope="module")
def batch(cfgs):
    model = build_model(cfgs)  # loaded, unloaded, loaded: three runs of configurations
    road = random_road(model, ["smooth_highway", "iso_c", "iso_b"], 12.0, 1e-3,
                       np.random.default_rng(11), speed_m_s=[26.8, 20.0, 15.0])
    return model, road


def _close(a: np.ndarray, b: np.ndarray, outputs, rel: float = 1e-7) -> None:
    """Per-output max error relative to the output's range, at round-off level. Outputs that
    see the rigid (1e12 N/m) penalty springs amplify round-off: the trailer acceleration
    holds 1e12/m terms that cancel (~1e-8), and the rigid fifth wheel's stroke (~1e-9 m) is
    a difference of frame positions ~1e-3 m (~1e-6)."""
    scale = np.abs(b).max(axis=-1)
    err = np.abs(a - b).max(axis=-1) / scale
    for o, e in zip(outputs, err, strict=True):
        assert e < (1e-6 if o == "fifth_wheel_stroke" else rel), (o, e)


def _damper(model):
    return SemiActiveDamper.around("seat", float(model.elements["seat"].c_N_s_per_m[0]))


def _cmd(n_steps: int, n: int) -> np.ndarray:
    rng = np.random.default_rng(5)
    return rng.uniform(400.0, 4000.0, (n, n_steps, 1))


@pytest.mark.parametrize("backend", ["numpy", "numba"])
def test_batch_equals_members_run_alone(batch, backend):
    model, road = batch
    n_steps = 1500
    cmd = _cmd(n_steps, 3)
    sim = Simulator(model, 1e-3, dampers=[_damper(model)], outputs=OUTS, backend=backend)
    sim.reset(road)
    r = sim.simulate(n_steps * 1e-3, command=cmd)
    assert r.y.shape == (3, len(OUTS), n_steps)
    for i in range(3):
        one = Simulator(model.select(i), 1e-3, dampers=[_damper(model)], outputs=OUTS)
        one.reset(road.select(i))
        ri = one.simulate(n_steps * 1e-3, command=cmd[i : i + 1])
        _close(r.y[i], ri.y[0], OUTS)
        for k, v in ri.weighted_rms.items():
            assert r.weighted_rms[k][i] == pytest.approx(v[0], rel=1e-7)
    # members really differ (roads, speeds, loads)
    assert not np.allclose(r.y[0], r.y[2])


def test_large_batch_per_step_path_equals_the_block_path(cfgs):
    """A large batch (one configuration) gives each member's own run."""
    model = build_model(cfgs[0])
    road = random_road(model, "iso_c", 10.0, 1e-3, np.random.default_rng(3), n_batch=64)
    big = Simulator(model, 1e-3, outputs=OUTS[:4])
    big.reset(road)
    r = big.simulate(0.5)
    for i in (0, 63):
        one = Simulator(model, 1e-3, outputs=OUTS[:4])
        one.reset(road.select(i))
        ri = one.simulate(0.5)
        _close(r.y[i], ri.y[0], OUTS[:4])


def test_step_equals_simulate_and_masked_reset(batch):
    model, road = batch
    a = Simulator(model, 1e-3, outputs=OUTS[:4])
    a.reset(road)
    whole = a.simulate(0.6)
    b = Simulator(model, 1e-3, outputs=OUTS[:4])
    b.reset(road)
    parts = [b.step(n_steps=20) for _ in range(30)]
    y = np.concatenate([p.y for p in parts], axis=-1)
    for i in range(3):
        _close(y[i], whole.y[i], OUTS[:4])
    assert np.allclose(b.time_s, 0.6)
    assert parts[-1].t0_s == pytest.approx(0.58)
    # reset member 1 only, on a new road: member 0 goes on undisturbed, member 1 starts over
    new = random_road(model.select(1), "iso_d", 5.0, 1e-3, np.random.default_rng(99))
    b.reset(new, mask=[False, True, False])
    np.testing.assert_allclose(b.time_s, [0.6, 0.0, 0.6])
    cont = b.simulate(0.2)
    a_more = a.simulate(0.2)
    _close(cont.y[0], a_more.y[0], OUTS[:4])
    fresh = Simulator(model.select(1), 1e-3, outputs=OUTS[:4])
    fresh.reset(new)
    _close(cont.y[1], fresh.simulate(0.2).y[0], OUTS[:4])
    # a longer road than the table holds takes the rebuilding path; the caller's road is
    # never written into
    before = road.axle_z_m.copy()
    longer = random_road(model.select(2), "iso_a", 30.0, 1e-3, np.random.default_rng(5))
    b.reset(longer, mask=[False, False, True])
    fresh2 = Simulator(model.select(2), 1e-3, outputs=OUTS[:4])
    fresh2.reset(longer)
    _close(b.simulate(0.1).y[2], fresh2.simulate(0.1).y[0], OUTS[:4])
    assert np.array_equal(road.axle_z_m, before)


def test_time_response_is_labelled(batch):
    model, road = batch
    sim = Simulator(model, 1e-3, dampers=[_damper(model)], outputs=OUTS)
    sim.reset(road, x0="quasi_static")
    r = sim.simulate(0.1, warmup_s=0.05)
    assert r.outputs == OUTS
    assert r.unit("wheel_force4") == "N" and r.unit("seat_damper_c") == "N s/m"
    assert r.unit("fifth_wheel_stroke") == "m" and r.unit("driver_vertical_acc") == "m/s^2"
    assert r["road_height3"].shape == (3, 100)
    np.testing.assert_allclose(r.t_s, np.arange(1, 101) * 1e-3)
    np.testing.assert_allclose(r.t0_s, 0.05)
    with pytest.raises(KeyError, match="not recorded"):
        r["seat_stroke"]
    d = r.to_dict(1)
    json.dumps(d, allow_nan=False)
    assert set(d["weighted_rms_m_s2"]) == {"driver_a_wz", "driver_a_wx", "driver_a_v",
                                           "trailer_a_wz"}
    with pytest.raises(ValueError, match="unknown output 'wheel_force6'"):
        Simulator(model, outputs=("wheel_force6",))
    with pytest.raises(ValueError, match="1 or the same number"):
        sim.reset(road.select(0))
    with pytest.raises(RuntimeError, match="reset"):
        Simulator(model).step()


def test_config_index_assigns_and_reassigns_configurations():
    """A trajectory can run any member of the model batch, and change it at a masked reset."""
    from ride_env import build_model, load_config
    from ride_env.sim import SemiActiveDamper, Simulator, random_road

    cfg = load_config("nominal")
    unl = cfg.replace({"options.trailer_load": "unloaded"})
    both = build_model([cfg, unl])
    only_unl = build_model(unl)
    road = random_road(only_unl, "smooth_highway", duration_s=3.0, dt_s=1e-3,
                       rng=np.random.default_rng(3), n_batch=3)
    dampers = [SemiActiveDamper.around("seat", 1140.0)]
    a = Simulator(both, dampers=dampers)
    a.reset(road, config_index=[1, 1, 1])
    ref = Simulator(only_unl, dampers=dampers)
    ref.reset(road)
    def close(y, y_ref):  # per output, relative to its range (different BLAS paths; the
        scale = np.abs(y_ref).max(axis=-1, keepdims=True)  # rigid springs amplify round-off)
        assert np.all(np.abs(y - y_ref) <= 1e-7 * scale)

    close(a.simulate(1.0).y, ref.simulate(1.0).y)
    # switch member 1 to the loaded trailer: it then matches a loaded-only simulator
    a.reset(road, config_index=[1, 1, 1])
    a.reset(road.select([1]), mask=[False, True, False], config_index=[0])
    loaded = Simulator(build_model(cfg), dampers=dampers)
    loaded.reset(road.select([1]))
    close(a.simulate(1.0).y[1], loaded.simulate(1.0).y[0])
    with pytest.raises(ValueError, match=r"config_index must lie in \[0, 1\]"):
        a.reset(road, config_index=[0, 2, 0])


def test_warm_start_handover_continues_the_motion_exactly():
    """A warm-up run handed over (state, filter state, advanced road) continues exactly."""
    from ride_env import build_model, load_config
    from ride_env.sim import RoadInput, Simulator, random_road

    model = build_model(load_config("nominal"))
    roads = [random_road(model, "iso_c", duration_s=5.0, dt_s=1e-3,
                         rng=np.random.default_rng(s), speed_m_s=v)
             for s, v in ((1, 20.0), (2, 25.0))]
    road = RoadInput.stack(roads)
    assert road.n_batch == 2 and np.array_equal(road.speed_m_s, [20.0, 25.0])
    outs = ("driver_vertical_acc", "driver_vertical_acc_wk", "fifth_wheel_stroke")
    ref = Simulator(model, outputs=outs)
    ref.reset(road)
    whole = ref.simulate(5.0)
    warm = Simulator(model, outputs=outs)
    warm.reset(road)
    warm.simulate(3.0)
    main = Simulator(model, outputs=outs)
    main.reset(road.advanced(3000, 1e-3), x0=warm.state, filter_state=warm.filter_state)
    rest = main.simulate(2.0)
    scale = np.abs(whole.y).max(axis=-1, keepdims=True)
    assert np.all(np.abs(rest.y - whole.y[:, :, 3000:]) <= 1e-9 * scale)
