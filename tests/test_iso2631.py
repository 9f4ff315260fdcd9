"""Tests of ride_env.iso2631 against independent oracles (tables, scipy, hand values)."""

from __future__ import annotations

import csv
import math
from decimal import ROUND_HALF_EVEN, Decimal
from importlib import resources

import numpy as np
import pytest
from scipy import integrate, signal

from ride_env import iso2631 as iso

# Oracle for the analog weighting: ISO 2631-1:1997 Annex A written out directly here
# (independent of the module's section/polynomial code).
ANNEX_A = {
    "Wk": dict(f1=0.4, f2=100.0, f3=12.5, f4=12.5, q4=0.63, f5=2.37, q5=0.91, f6=3.35, q6=0.91),
    "Wd": dict(f1=0.4, f2=100.0, f3=2.0, f4=2.0, q4=0.63),
}


def annex_a(name: str, f: np.ndarray) -> np.ndarray:
    p = ANNEX_A[name]
    s = 2j * np.pi * np.asarray(f, dtype=float)
    w = {k: 2 * np.pi * v for k, v in p.items() if k.startswith("f")}
    q = 1 / math.sqrt(2)
    hh = s**2 / (s**2 + s * w["f1"] / q + w["f1"] ** 2)
    hl = w["f2"] ** 2 / (s**2 + s * w["f2"] / q + w["f2"] ** 2)
    ht = (1 + s / w["f3"]) / (1 + s / (p["q4"] * w["f4"]) + s**2 / w["f4"] ** 2)
    h = hh * hl * ht
    if "f5" in p:
        h = h * (
            (1 + s / (p["q5"] * w["f5"]) + s**2 / w["f5"] ** 2)
            / (1 + s / (p["q6"] * w["f6"]) + s**2 / w["f6"] ** 2)
            * (w["f5"] / w["f6"]) ** 2
        )
    return h


def read_table3() -> list[dict[str, str]]:
    text = resources.files("ride_env.data").joinpath("iso2631_table3.csv").read_text("utf-8")
    lines = text.splitlines()
    assert lines[0].startswith("#") and "ISO 2631-1:1997 Table 3" in lines[0]
    return list(csv.DictReader(ln for ln in lines if not ln.startswith("#")))


def sosfreqz(sos: np.ndarray, f: np.ndarray, fs: float) -> np.ndarray:
    fn = getattr(signal, "freqz_sos", None) or signal.sosfreqz
    return fn(sos, worN=f, fs=fs)[1]


# --------------------------------------------------------------------------- analog


def test_table3_csv_matches_centres_and_loader():
    rows = read_table3()
    assert len(rows) == 31
    fc = np.array([float(r["fc_hz"]) for r in rows])
    np.testing.assert_array_equal(fc, iso.THIRD_OCTAVE_CENTRES_HZ)
    assert fc[0] == 0.1 and fc[-1] == 100.0
    for key, col in (("Wk", "wk"), ("Wd", "wd")):
        np.testing.assert_array_equal(
            iso.table3_factor(key, fc), np.array([float(r[col]) for r in rows]) / 1000
        )
    assert iso.table3_factor("Wk", 1.0) == pytest.approx(0.482)
    assert iso.table3_factor("Wd", 10.0) == pytest.approx(0.202)


# The printed Table 3 departs from Annex A evaluated at the nominal frequency in exactly
# these entries (484.549 printed 484, 768.699 printed 768; an independent public
# transcription of Table 3 prints the same values): there the tolerance is one unit.
TABLE3_KNOWN_OFF_BY_ONE = {("Wk", "1.25"), ("Wk", "16")}


@pytest.mark.parametrize("name,col", [("Wk", "wk"), ("Wd", "wd")])
def test_analog_reproduces_table3_to_printed_rounding(name, col):
    off = set()
    for row in read_table3():
        printed = Decimal(row[col])
        unit = Decimal(1).scaleb(printed.as_tuple().exponent)  # 31.2 -> 0.1, 1054 -> 1
        value = 1000 * abs(complex(iso.weighting_response(name, float(row["fc_hz"]))))
        # round to the printed number of decimals (e.g. 31.2 -> 1, 1054 -> 0, 80.0 -> 1)
        rounded = Decimal(repr(value)).quantize(unit, rounding=ROUND_HALF_EVEN)
        if rounded != printed:
            off.add((name, row["fc_hz"]))
            assert abs(Decimal(repr(value)) - printed) < unit, (name, row["fc_hz"], value)
    assert off == {k for k in TABLE3_KNOWN_OFF_BY_ONE if k[0] == name}


def test_response_matches_annex_a_and_magnitude():
    f = np.geomspace(0.01, 400, 500)
    for name in ("Wk", "Wd"):
        np.testing.assert_allclose(iso.weighting_response(name, f), annex_a(name, f), rtol=1e-12)
        np.testing.assert_allclose(
            iso.weighting_magnitude(name, f), np.abs(annex_a(name, f)), rtol=1e-12
        )
    assert iso.weighting_response("Wk", np.ones((2, 3))).shape == (2, 3)


@pytest.mark.parametrize("name", ["Wk", "Wd"])
def test_tf_and_zpk_evaluated_by_scipy(name):
    f = np.geomspace(0.05, 200, 300)
    num, den = iso.weighting_tf(name)
    _, h = signal.freqs(num, den, worN=2 * np.pi * f)
    np.testing.assert_allclose(h, iso.weighting_response(name, f), rtol=1e-9)
    z, p, k = iso.weighting_zpk(name)
    _, hz = signal.freqs_zpk(z, p, k, worN=2 * np.pi * f)
    np.testing.assert_allclose(hz, iso.weighting_response(name, f), rtol=1e-9)
    assert np.all(p.real < 0)
    # sections multiply to the weighting
    hs = np.ones_like(f, dtype=complex)
    for b, a in iso.weighting_sections(name):
        hs = hs * signal.freqs(b, a, worN=2 * np.pi * f)[1]
    np.testing.assert_allclose(hs, annex_a(name, f), rtol=1e-12)


def test_bad_names_raise():
    with pytest.raises(ValueError, match=r"allowed values: 'Wk', 'Wd'"):
        iso.weighting_response("Wb", 1.0)
    with pytest.raises(ValueError, match="allowed values"):
        iso.discrete_weighting_sos("Wc", 1000.0)
    with pytest.raises(ValueError, match="allowed values"):
        iso.WeightingFilter("W", 1000.0, 2)
    with pytest.raises(ValueError, match=r"not a nominal one-third-octave centre.*allowed"):
        iso.table3_factor("Wk", [1.0, 0.3])
    with pytest.raises(ValueError, match="allowed values"):
        iso.band_edges(1.0, kind="octave")
    with pytest.raises(ValueError, match=r"allowed values: .*8 h.*25 min"):
        iso.fdp_boundary(4.0, 3.0)
    with pytest.raises(ValueError, match=r"allowed values: \('vertical', 'longitudinal'"):
        iso.fdp_boundary(4.0, 8.0, axis="up")
    with pytest.raises(ValueError, match="1 ≤ f ≤ 80"):
        iso.fdp_boundary([0.5, 4.0], 8.0)
    with pytest.raises(ValueError, match="1 ≤ f ≤ 80"):
        iso.fdp_boundary(100.0, 8.0)
    with pytest.raises(ValueError, match="allowed values"):
        iso.comfort_class(0.4, rule="middle")
    assert iso.weighting_magnitude("wk", 1.0) == iso.weighting_magnitude("Wk", 1.0)


# --------------------------------------------------------------------------- bands


def test_band_edges_and_bands():
    lo, hi = iso.band_edges([1.0, 10.0], "thesis")
    np.testing.assert_allclose(lo, [0.89, 8.9], rtol=1e-15)
    np.testing.assert_allclose(hi, [1.12, 11.2], rtol=1e-15)
    lo, hi = iso.band_edges(iso.THIRD_OCTAVE_CENTRES_HZ, "exact")
    np.testing.assert_allclose(lo[1:], hi[:-1], rtol=1e-12)  # contiguous
    np.testing.assert_allclose(np.sqrt(lo * hi), 10 ** (np.arange(-10, 21) / 10), rtol=1e-12)
    np.testing.assert_allclose(hi / lo, 10**0.1, rtol=1e-12)
    lo2, hi2 = iso.band_edges(1.25, "base2")
    assert lo2 == pytest.approx(1.25 / 2 ** (1 / 6)) and hi2 == pytest.approx(1.25 * 2 ** (1 / 6))
    fc, lo, hi = iso.third_octave_bands(0.1, 50.0)
    assert fc.size == 28 and fc[0] == 0.1 and fc[-1] == 50.0
    np.testing.assert_allclose(lo, 0.89 * fc)


def test_band_rms_thesis_flat_psd_exact():
    f = np.linspace(0.05, 60.0, 1201)
    s = 3.7e-3
    fc = iso.THIRD_OCTAVE_CENTRES_HZ[iso.THIRD_OCTAVE_CENTRES_HZ <= 50]
    rms = iso.band_rms_thesis(f, np.full(f.size, s), fc)
    np.testing.assert_allclose(rms**2, s * (1.12 - 0.89) * fc, rtol=1e-13)


def test_band_rms_thesis_three_point_oracle():
    rng = np.random.default_rng(1)
    f = np.linspace(0.0, 60.0, 301)
    psd = rng.uniform(0.1, 1.0, size=(2, f.size))
    fc = np.array([0.5, 4.0, 12.5, 50.0])
    got = iso.band_rms_thesis(f, psd, fc)
    assert got.shape == (2, 4)
    for b in range(2):
        for j, c in enumerate(fc):
            x = np.array([0.89 * c, c, 1.12 * c])
            assert got[b, j] ** 2 == pytest.approx(integrate.trapezoid(np.interp(x, f, psd[b]), x))


def test_band_rms_exact_flat_psd_sums_to_total():
    f = np.linspace(0.05, 60.0, 2001)
    s = 2.5
    fc = iso.THIRD_OCTAVE_CENTRES_HZ[iso.THIRD_OCTAVE_CENTRES_HZ <= 50]
    rms = iso.band_rms_exact(f, np.full(f.size, s), fc)
    lo, hi = iso.band_edges(fc, "exact")
    np.testing.assert_allclose(rms**2, s * (hi - lo), rtol=1e-10)
    assert np.sum(rms**2) == pytest.approx(s * (hi[-1] - lo[0]), rel=1e-12)


def test_band_rms_exact_nonflat_matches_quad_of_linear_interpolant():
    rng = np.random.default_rng(2)
    f = np.sort(rng.uniform(0.5, 20.0, 60))
    f = np.concatenate([[0.5], f, [20.0]])
    psd = rng.uniform(0.0, 2.0, f.size)
    fc = np.array([0.8, 1.0, 1.25, 4.0, 10.0, 16.0])
    got = iso.band_rms_exact(f, np.stack([psd, 2 * psd]), fc, edges="exact")
    lo, hi = iso.band_edges(fc, "exact")
    for j in range(fc.size):
        pts = f[(f > lo[j]) & (f < hi[j])]
        ref, _ = integrate.quad(
            lambda x: np.interp(x, f, psd),
            lo[j],
            hi[j],
            points=pts,
            limit=200,
            epsabs=0,
            epsrel=1e-12,
        )
        assert got[0, j] ** 2 == pytest.approx(ref, rel=1e-9)
        assert got[1, j] ** 2 == pytest.approx(2 * ref, rel=1e-9)
    with pytest.raises(ValueError, match="does not cover"):
        iso.band_rms_exact(f, psd, [20.0])


def test_weighted_rms_thesis_flat_psd():
    f = np.linspace(0.05, 60.0, 1201)
    s = 0.01
    rows = read_table3()
    for name, col in (("Wk", "wk"), ("Wd", "wd")):
        ref = math.sqrt(
            sum(
                (float(r[col]) / 1000) ** 2 * s * 0.23 * float(r["fc_hz"])
                for r in rows
                if float(r["fc_hz"]) <= 50
            )
        )
        got = iso.weighted_rms_thesis(f, np.full((3, f.size), s), name)
        assert got.shape == (3,)
        np.testing.assert_allclose(got, ref, rtol=1e-12)


@pytest.mark.parametrize("name", ["Wk", "Wd"])
def test_weighted_rms_exact_flat_psd_vs_quad(name):
    f = np.linspace(0.05, 60.0, 60001)
    s = 0.3
    ref, _ = integrate.quad(
        lambda x: abs(annex_a(name, x)) ** 2,
        0.1,
        50.0,
        points=[0.4, 2.0, 3.0, 12.5],
        limit=200,
        epsrel=1e-11,
    )
    got = iso.weighted_rms_exact(f, np.full((2, 1, f.size), s), name, 0.1, 50.0)
    assert got.shape == (2, 1)
    np.testing.assert_allclose(got, math.sqrt(s * ref), rtol=1e-6)


# --------------------------------------------------------------------------- comfort, 1974


def test_combined():
    assert float(iso.combined(0.3, 0.4)) == pytest.approx(0.5)
    assert float(iso.combined(1.0, 0.0, kx=1.4)) == pytest.approx(1.4)
    assert float(iso.combined(0.0, 0.0, a_wy=2.0, ky=1.4)) == pytest.approx(2.8)
    np.testing.assert_allclose(iso.combined([3.0, 0.0], [4.0, 1.0]), [5.0, 1.0])


def test_comfort_class():
    assert iso.comfort_class(0.45) == "a little uncomfortable"
    assert iso.comfort_class(0.45, rule="lower") == "a little uncomfortable"
    cases = {
        0.0: "not uncomfortable",
        0.314: "not uncomfortable",
        0.315: "a little uncomfortable",
        0.62: "a little uncomfortable",
        0.63: "fairly uncomfortable",
        0.99: "fairly uncomfortable",
        1.0: "uncomfortable",
        1.59: "uncomfortable",
        1.6: "very uncomfortable",
        2.49: "very uncomfortable",
        2.5: "extremely uncomfortable",
        10.0: "extremely uncomfortable",
    }
    for a, label in cases.items():
        assert iso.comfort_class(a) == label, a
    lower = {
        0.5: "fairly uncomfortable",
        0.8: "uncomfortable",
        1.25: "very uncomfortable",
        2.0: "extremely uncomfortable",
        0.49: "a little uncomfortable",
    }
    for a, label in lower.items():
        assert iso.comfort_class(a, rule="lower") == label, a
    out = iso.comfort_class(np.array([[0.1, 0.45], [1.2, 3.0]]))
    assert out.shape == (2, 2)
    assert out.tolist() == [
        ["not uncomfortable", "a little uncomfortable"],
        ["uncomfortable", "extremely uncomfortable"],
    ]
    with pytest.raises(ValueError):
        iso.comfort_class(-0.1)


def test_fdp_boundary_hand_values():
    v = iso.fdp_boundary([1.0, 2.0, 4.0, 6.3, 8.0, 16.0, 80.0], 8.0, "vertical")
    np.testing.assert_allclose(
        v, [0.63, 0.315 * math.sqrt(2), 0.315, 0.315, 0.315, 0.63, 3.15], rtol=1e-12
    )
    h = iso.fdp_boundary([1.0, 2.0, 4.0, 80.0], 8.0, "longitudinal")
    np.testing.assert_allclose(h, [0.224, 0.224, 0.448, 8.96], rtol=1e-12)
    assert float(iso.fdp_boundary(5.0, 2.5)) == pytest.approx(0.71)
    assert float(iso.fdp_boundary(1.5, 25 / 60, "lateral")) == pytest.approx(1.25)
    assert float(iso.fdp_boundary(4.0, 1 / 60)) == pytest.approx(2.80)
    assert float(iso.reduced_comfort_boundary(4.0, 8.0)) == pytest.approx(0.1)
    assert float(iso.exposure_limit(4.0, 8.0)) == pytest.approx(0.63)
    assert float(iso.reduced_comfort_boundary(1.0, 2.5, "longitudinal")) == pytest.approx(
        0.50 / 3.15
    )


# --------------------------------------------------------------------------- discrete


@pytest.mark.parametrize("fs", [1000.0, 500.0])
@pytest.mark.parametrize("name", ["Wk", "Wd"])
def test_discrete_matches_analog_within_1_percent(name, fs):
    sos = iso.discrete_weighting_sos(name, fs)
    f = np.geomspace(0.1, 50.0, 3000)
    hd = sosfreqz(sos, f, fs)
    err = np.abs(np.abs(hd) / np.abs(annex_a(name, f)) - 1)
    assert err.max() < 0.01
    if fs == 1000.0:
        assert err.max() < 0.002
    # stable and causal sos: a0 == 1, poles inside the unit circle
    assert np.all(sos[:, 3] == 1.0)
    assert np.all(np.abs(signal.sos2zpk(sos)[1]) < 1)


def test_discrete_fs_validation():
    with pytest.raises(ValueError, match="must exceed 100 Hz"):
        iso.discrete_weighting_sos("Wk", 80.0)


def test_sinusoid_steady_state_amplitude():
    fs = 1000.0
    freqs = np.array([1.0, 5.0, 20.0])
    for name in ("Wk", "Wd"):
        flt = iso.WeightingFilter(name, fs, n_batch=3)
        t = np.arange(int(16 * fs)) / fs
        x = np.sin(2 * np.pi * freqs[:, None] * t[None, :])
        y = flt.filter(x)
        tail = slice(-int(2 * fs), None)  # last 2 s: whole periods of 1, 5 and 20 Hz
        ratio = np.sqrt(np.mean(y[:, tail] ** 2, axis=1) / np.mean(x[:, tail] ** 2, axis=1))
        np.testing.assert_allclose(ratio, np.abs(annex_a(name, freqs)), rtol=0.01)


@pytest.mark.parametrize("name", ["Wk", "Wd"])
def test_step_and_block_agree(name):
    rng = np.random.default_rng(3)
    x = rng.normal(size=(4, 600))
    ref = signal.sosfilt(iso.discrete_weighting_sos(name, 1000.0), x, axis=-1)
    a = iso.WeightingFilter(name, 1000.0, n_batch=4)
    y_step = np.stack([a.step(x[:, k]) for k in range(x.shape[1])], axis=1)
    b = iso.WeightingFilter(name, 1000.0, n_batch=4)
    y_block = np.concatenate([b.filter(x[:, :250]), b.filter(x[:, 250:])], axis=1)
    np.testing.assert_allclose(y_step, ref, rtol=0, atol=1e-12)
    np.testing.assert_allclose(y_block, ref, rtol=0, atol=1e-12)
    np.testing.assert_allclose(a.state, b.state, rtol=0, atol=1e-12)
    # mixing step and block from a checkpointed state
    c = iso.WeightingFilter(name, 1000.0, n_batch=4)
    c.filter(x[:, :300])
    saved = c.state
    y1 = np.stack([c.step(x[:, k]) for k in range(300, 320)], axis=1)
    c.state = saved
    y2 = c.filter(x[:, 300:320])
    np.testing.assert_allclose(y1, y2, rtol=0, atol=1e-12)
    np.testing.assert_allclose(y2, ref[:, 300:320], rtol=0, atol=1e-12)


def test_filter_reset_mask_and_shapes():
    flt = iso.WeightingFilter("Wk", 1000.0, n_batch=3)
    assert flt.state.shape == (4, 3, 2)
    flt.filter(np.ones((3, 50)))
    flt.reset(np.array([True, False, True]))
    st = flt.state
    assert np.all(st[:, [0, 2]] == 0) and np.any(st[:, 1] != 0)
    flt.reset()
    assert np.all(flt.state == 0)
    with pytest.raises(ValueError, match="shape"):
        flt.step(np.ones(2))
    with pytest.raises(ValueError, match="shape"):
        flt.state = np.zeros((3, 3, 2))
    assert iso.WeightingFilter("Wd", 500.0, 2).state.shape == (3, 2, 2)


def test_running_rms():
    r = iso.RunningRMS(3)
    np.testing.assert_array_equal(r.value, 0.0)
    r.update(np.array([3.0, 1.0, 0.0]))
    r.update(np.array([[4.0, 0.0], [1.0, 1.0], [2.0, 2.0]]))
    np.testing.assert_allclose(r.value, [math.sqrt(25 / 3), 1.0, math.sqrt(8 / 3)])
    r.update(np.array([10.0, 10.0, 10.0]), mask=np.array([False, True, False]))
    np.testing.assert_array_equal(r.count, [3, 4, 3])
    saved = r.state
    r.reset(np.array([True, False, False]))
    np.testing.assert_array_equal(r.value[0], 0.0)
    r.state = saved
    assert r.value[0] == pytest.approx(math.sqrt(25 / 3))
    r.reset()
    np.testing.assert_array_equal(r.count, 0)
