"""The spectral regression suite, short versions, and the ``spectra-check`` command.

The acceptance runs (600 s, three configurations) are in docs/SIMULATOR.md; here the same
checks run on 30-40 s records. Their tolerances come from the check's own statistics: the
RMS interval of one record (exactly [1, 1] for deterministic harmonic amplitudes, the
chi-squared interval of the realised harmonic powers for Rayleigh amplitudes) and Welch's
chi-squared band with the degrees of freedom of the shorter record.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from ride_env.cli import main
from ride_env.config import load_config
from ride_env.spectral_check import (
    SpectralCase,
    allowed_outside,
    expected_welch,
    spectral_check,
    standard_cases,
    welch_dof,
)


@pytest.fixture(scope="module")
def short_run():
    return spectral_check(standard_cases(), duration_s=30.0, seed=1)


def test_short_acceptance_run_passes(short_run):
    assert short_run.passed, short_run.failures()
    names = [c.name for c in short_run.cases]
    assert names == ["nominal", "iso_c_20mps", "unloaded_full_cab"]
    for case in short_run.cases:
        assert [p.output for p in case.psd] == [
            "driver_vertical_acc", "driver_longitudinal_acc", "trailer_vertical_acc",
            "fifth_wheel_stroke", "wheel_force1", "wheel_force2", "wheel_force3",
            "wheel_force4", "wheel_force5"]
        for r in case.rms:
            # deterministic amplitudes: no scatter, the record's interval is ±2 % exactly
            assert r.dof == np.inf
            assert abs(r.rel_error) < 0.005, (case.name, r.quantity, r.rel_error)


def test_rayleigh_roads_widen_the_rms_interval_by_their_statistics():
    case = standard_cases()[:1]
    r = spectral_check(case, duration_s=40.0, seed=3, amplitudes="rayleigh")
    assert r.passed, r.failures()
    wz = next(q for q in r.cases[0].rms if q.quantity == "driver_a_wz")
    assert np.isfinite(wz.dof) and wz.hi > 0.05  # tens of independent harmonics only
    longer = spectral_check(case, duration_s=160.0, seed=3, amplitudes="rayleigh")
    wz_long = next(q for q in longer.cases[0].rms if q.quantity == "driver_a_wz")
    # 4x the record, 4x the harmonics: the statistical part of the interval halves
    ratio = (wz.hi - 0.02) / (wz_long.hi - 0.02)
    assert 1.6 < ratio < 2.6


def test_a_wrong_model_fails_specifically():
    """Compare the simulation of one vehicle with the frequency domain of a vehicle with a
    stiffer seat damper: the failures name the quantities and the frequencies."""
    nom = load_config("nominal")
    wrong = nom.replace({"suspension.seat_c_N_s_per_m":
                         2.0 * nom.get("suspension.seat_c_N_s_per_m")})
    r = spectral_check([SpectralCase("nominal", nom)], duration_s=30.0, reference=[wrong])
    assert not r.passed
    msgs = r.failures()
    assert any("driver_a_wz RMS" in m and "allowed" in m for m in msgs), msgs
    assert not any("wheel_force" in m for m in msgs)  # the seat does not move the wheels
    table = r.table()
    assert "FAIL" in table and "driver_a_wz" in table


def test_welch_statistics_helpers():
    dof, k = welch_dof(600_000, 16384)
    assert k == 72 and 130 < dof < 2 * k  # 50 % overlapped Hann: ~1.9 dof per segment
    assert allowed_outside(800, 0.99) > 8  # above the expected 1 %
    # the expected Welch estimate of one line integrates to its mean square
    fs, nper = 1000.0, 4096
    f_lines = np.arange(1, 20001) * 0.01
    ms = np.zeros(20000)
    ms[1000] = 2.0  # 10.01 Hz
    f_bins = np.arange(0, 200) * fs / nper
    e = expected_welch(f_bins, f_lines, ms[None], nper, fs)[0]
    assert np.sum(e) * fs / nper == pytest.approx(2.0, rel=1e-3)


def test_cli_json_and_plots(tmp_path, capsys):
    rc = main(["spectra-check", "--config", "nominal", "--duration", "20", "--json",
               "--plots", str(tmp_path)])
    out = json.loads(capsys.readouterr().out)
    assert rc == 0 and out["passed"] is True
    assert out["cases"][0]["welch"]["window"] == "hann"
    assert (tmp_path / "spectra_nominal.png").stat().st_size > 10_000
    assert json.loads((tmp_path / "spectra.json").read_text())["passed"] is True


def test_cli_usage_errors_exit_2(capsys):
    assert main(["spectra-check", "--config", "nominal", "--duration", "5"]) == 2
    assert "--duration 5.0 is not allowed; must be a finite number >= 20" in capsys.readouterr().err
