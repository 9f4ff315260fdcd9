"""Road input of the simulator: seeds, band, exact per-axle series, wrap, limits, events."""

from __future__ import annotations

import numpy as np
import pytest

from ride_env import build_model, load_config
from ride_env.road import RoadProfile, bump, flat_profile, road_psd, user_psd
from ride_env.sim import RoadInput, RoadReader, Simulator, random_road


@pytest.fixture(scope="module")
def model():
    return build_model(load_config("nominal"))


def test_same_seed_same_road_bit_for_bit(model):
    a = random_road(model, "iso_c", 12.0, 1e-3, np.random.default_rng(42))
    b = random_road(model, "iso_c", 12.0, 1e-3, np.random.default_rng(42))
    c = random_road(model, "iso_c", 12.0, 1e-3, np.random.default_rng(43))
    assert np.array_equal(a.z_m, b.z_m) and np.array_equal(a.axle_z_m, b.axle_z_m)
    assert not np.allclose(a.z_m, c.z_m)
    outs = ("driver_vertical_acc", "wheel_force1")
    ys = []
    for road in (a, b):
        sim = Simulator(model, 1e-3, outputs=outs)
        sim.reset(road)
        ys.append(sim.simulate(2.0).y)
    assert np.array_equal(ys[0], ys[1])


def test_band_period_and_variance(model):
    """Power only in [f_lo/V, f_hi/V]; period = the record; band variance exact."""
    V = float(model.speed_m_s[0])
    road = random_road(model, "smooth_highway", 20.0, 1e-3, np.random.default_rng(0))
    assert road.period_m[0] == pytest.approx(V * 20.0)
    lo, hi = road.band_hz[0]
    assert lo == pytest.approx(0.1, rel=1e-9) and hi == pytest.approx(50.0, rel=1e-9)
    f_lines = np.arange(1, road.harmonics.shape[1] + 1) / 20.0  # Hz: k V / L
    power = 0.5 * np.abs(road.harmonics[0]) ** 2
    outside = (f_lines < 0.1 - 0.05) | (f_lines > 50.0 + 0.05)
    assert np.all(power[outside] < 1e-20 * power.max())  # zero to FFT round-off
    want = road_psd("smooth_highway").temporal_variance_m2(0.1, 50.0, V)
    assert np.var(road.axle_z_m[0, :, 0]) == pytest.approx(want, rel=1e-9)
    assert np.var(road.z_m[0]) == pytest.approx(want, rel=1e-9)


def test_exact_axle_series_equal_the_harmonic_sum(model):
    """Axle n at step k reads the road's trigonometric sum at x_start + V k dt − d_n."""
    dt = 1e-3
    road = random_road(model, "iso_b", 10.0, dt, np.random.default_rng(1), x_start_m=3.7)
    L, V = road.period_m[0], road.speed_m_s[0]
    h = np.arange(1, road.harmonics.shape[1] + 1)
    k = np.array([0, 1, 777, 9999])
    for a in range(5):
        x = 3.7 + V * k * dt - road.axle_distance_m[0, a]
        want = np.real(np.exp(2j * np.pi * np.outer(x, h) / L) @ road.harmonics[0])
        np.testing.assert_allclose(road.axle_z_m[0, k, a], want, rtol=0, atol=1e-12)
    # grid interpolation of the same profile agrees to the interpolation error
    grid = RoadInput.from_profile(RoadProfile(road.z_m.shape[1] and
                                              road.dx_m[0] * np.arange(road.z_m.shape[1]),
                                              road.z_m[0]), V, road.axle_distance_m,
                                  x_start_m=3.7, periodic=True)
    kk = np.zeros(1, np.int64)
    exact = RoadReader(road, dt, 600).heights(kk, 500)
    interp = RoadReader(grid, dt, 600).heights(kk, 500)
    assert not RoadReader(grid, dt, 600).exact
    rms = np.sqrt(np.mean(exact**2))
    assert np.sqrt(np.mean((exact - interp) ** 2)) < 0.01 * rms


def test_periodic_wrap_and_block_reads_agree(model):
    """Reading past the period wraps; a long block equals many short ones."""
    dt = 1e-3
    road = random_road(model, "iso_c", 10.0, dt, np.random.default_rng(2), n_batch=2)
    n_t = int(road.axle_n_t[0])
    rd = RoadReader(road, dt, 4000)
    k = np.array([n_t - 5, 3 * n_t - 2])
    block = rd.heights(k, 20)
    np.testing.assert_array_equal(block[0], road.axle_z_m[0, np.mod(np.arange(n_t - 5,
                                                                              n_t + 15), n_t)])
    np.testing.assert_array_equal(block[1], road.axle_z_m[1, np.mod(np.arange(3 * n_t - 2,
                                                                              3 * n_t + 18),
                                                                    n_t)])


def test_finite_profile_is_never_extrapolated(model):
    prof = flat_profile(30.0, 0.01)
    road = RoadInput.from_profile(prof, 20.0, model.axle_distance_m)
    sim = Simulator(model, 1e-3, outputs=("driver_vertical_acc",))
    sim.reset(road)
    sim.simulate(0.5)
    with pytest.raises(ValueError, match=r"axle 1 reads x = .* outside its finite profile"):
        sim.simulate(2.0)


def test_events_are_read_exactly_under_every_axle(model):
    """A bump on a (zero-roughness) road: each axle meets it at its own delay."""
    dt = 1e-3
    V = float(model.speed_m_s[0])
    ev = bump(40.0, 0.5, 0.02)
    road = random_road(model, user_psd(1e-20, 2.0), 10.0, dt, np.random.default_rng(0),
                       events=[ev])
    peak_steps = np.argmax(road.axle_z_m[0], axis=0)
    t_peak = (40.25 + road.axle_distance_m[0]) / V
    np.testing.assert_allclose(peak_steps * dt, t_peak, atol=dt)
    assert road.axle_z_m[0].max() == pytest.approx(0.02, rel=1e-3)


def test_road_input_validation(model):
    with pytest.raises(TypeError, match="Generator"):
        random_road(model, "iso_c", 10.0, 1e-3, 42)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="unknown road"):
        random_road(model, "iso_z", 10.0, 1e-3, np.random.default_rng(0))
    with pytest.raises(ValueError, match="Nyquist"):
        random_road(model, "iso_c", 10.0, 0.02, np.random.default_rng(0))
    x = np.array([0.0, 1.0, 3.0])
    with pytest.raises(ValueError, match="uniform grid"):
        RoadInput.from_profile(RoadProfile(x, np.zeros(3)), 20.0, model.axle_distance_m)


@pytest.mark.parametrize("periodic", [True, False])
def test_compiled_grid_reading_equals_heights_at_bit_for_bit(model, periodic):
    """The compiled interpolation (vectorised positions, prefetching members ahead) reads
    exactly what :meth:`RoadInput.heights` computes in numpy, for a batch larger than the
    prefetch distance with different speeds, start positions and grids."""
    from ride_env.sim.engine import compiled_helpers

    kern = compiled_helpers()
    if kern is None:
        pytest.skip("numba not installed")
    dt = 1e-3
    rng = np.random.default_rng(5)
    roads = [random_road(model, "iso_c", 2.0, dt, rng, speed_m_s=v, exact_delays=False)
             for v in (11.0, 17.5, 23.3, 8.1, 30.0, 14.2, 19.9)]
    if not periodic:
        roads = [RoadInput.from_profile(RoadProfile(r.dx_m[0] * np.arange(r.z_m.shape[1]),
                                                    r.z_m[0]), float(r.speed_m_s[0]),
                                        model.axle_distance_m, x_start_m=20.0 + 3 * i,
                                        periodic=False) for i, r in enumerate(roads)]
    road = RoadInput.stack(roads)
    n = road.n_batch
    assert n > kern.ROAD_PREFETCH_AHEAD
    for k0 in (np.zeros(n, np.int64), np.arange(n, dtype=np.int64) * 137 + 1500):
        out = np.empty((n, 12, 5))
        assert kern.road_heights(road.z_m, road.x_first_m, road.dx_m, road.n_x_member,
                                 road.periodic, road.x_start_m, road.speed_m_s,
                                 road.axle_distance_m, k0, 12, dt, out) == -1
        want = np.moveaxis(road.heights(k0, 12, dt), 0, 1)
        np.testing.assert_array_equal(out, want)


def test_compiled_grid_reading_of_blocks_near_the_wrap_bit_for_bit(model):
    """Periodic members whose block reads no wrap (the direct reads), wraps on the front
    axle only (past the period's end), on the rear axles only (before the grid's start)
    or on every axle, mixed with finite members in one batch: the compiled reading equals
    :meth:`RoadInput.heights` bit for bit, for block lengths that are not multiples of
    anything in particular."""
    from ride_env.sim.engine import compiled_helpers

    kern = compiled_helpers()
    if kern is None:
        pytest.skip("numba not installed")
    dt = 1e-3
    rng = np.random.default_rng(8)
    grids = [random_road(model, "iso_c", 3.0, dt, rng, speed_m_s=v, exact_delays=False)
             for v in (12.0, 21.7, 27.9, 16.3)]
    d = model.axle_distance_m[0]  # (5,): the rear axle 18 m behind the first
    period = [float(r.dx_m[0]) * r.z_m.shape[1] for r in grids]
    # x_start of axle 1 (front) per member, k0 = 0: [direct, front wraps, rear wrap, all],
    # then the front axle's first position in the last segment (its next point is the
    # first: a wrap) and in the one before (direct), the rear axle's just before the start
    dx0, dx1 = float(grids[0].dx_m[0]), float(grids[1].dx_m[0])
    starts = [0.5 * period[0], period[1] - 0.05, 0.3 * d[-1], -1.0,
              period[0] - 0.5 * dx0, period[0] - 1.5 * dx0, d[-1] - 0.5 * dx1]
    members = [RoadInput.from_profile(RoadProfile(r.dx_m[0] * np.arange(r.z_m.shape[1]),
                                                  r.z_m[0]), float(r.speed_m_s[0]), d,
                                      x_start_m=x0, periodic=True)
               for r, x0 in zip(grids + grids[:2] + grids[1:2], starts, strict=True)]
    # a finite member inside its profile (positions read with the clamp on the last point)
    r = grids[0]
    members.append(RoadInput.from_profile(RoadProfile(r.dx_m[0] * np.arange(r.z_m.shape[1]),
                                                      r.z_m[0]), 13.0, d, x_start_m=25.0))
    road = RoadInput.stack(members + members[::-1])  # more members than the prefetch ahead
    n = road.n_batch
    k0 = np.zeros(n, np.int64)
    for n_steps in (1, 7, 12, 23):
        pos = road.positions_m(k0, n_steps, dt)
        s = (pos - road.x_first_m[:, None]) / road.dx_m[:, None]
        wraps = (s < 0) | (np.floor(s) + 1 >= road.n_x_member[:, None])  # (n_steps, n, 5)
        per_axle = wraps.any(axis=0)[:4]
        if n_steps >= 7:  # the four periodic cases are there
            assert not per_axle[0].any() and per_axle[3].all()
            assert per_axle[1, 0] and not per_axle[1, 1:].any()
            assert per_axle[2, -1] and not per_axle[2, 0]
        out = np.empty((n, n_steps, 5))
        assert kern.road_heights(road.z_m, road.x_first_m, road.dx_m, road.n_x_member,
                                 road.periodic, road.x_start_m, road.speed_m_s,
                                 road.axle_distance_m, k0, n_steps, dt, out) == -1
        np.testing.assert_array_equal(out, np.moveaxis(road.heights(k0, n_steps, dt), 0, 1))
