"""The rollover threshold as a metric of sweeps and a constraint of optimisations."""

from __future__ import annotations

import json

import numpy as np
import pytest

from ride_env.config import load_config
from ride_env.rollover import roll_params, rollover_analysis
from ride_env.studies import Constraints, optimize, sweep

K2 = "suspension.axle2_k_N_per_m"
LINK = {"suspension.axle3_k_N_per_m": K2}


def test_sweep_reports_the_threshold_and_enforces_the_minimum():
    res = sweep("nominal", x=(K2, [4.2e5, 5.9e5, 7.6e5]), links=LINK, progress=False,
                constraints=Constraints(min_rollover_g=0.4195))
    thr = res.rollover_threshold_g[0]
    assert res.has_rollover and np.all(np.isfinite(thr))
    # against the single-configuration path (scipy root per step)
    for v, t in zip([4.2e5, 5.9e5, 7.6e5], thr, strict=True):
        cfg = load_config("nominal").with_values({K2: v, "suspension.axle3_k_N_per_m": v})
        assert t == pytest.approx(rollover_analysis(roll_params(cfg), step_deg=0.02)
                                  .threshold_g, rel=1e-3)
    assert thr[0] < thr[1] < thr[2]  # stiffer drive springs: more roll stiffness
    np.testing.assert_array_equal(res.feasible[0], thr >= 0.4195 * (1 - 1e-6))
    np.testing.assert_allclose(res.slack["rollover"][0], thr - 0.4195)
    d = res.to_dict()
    assert d["grid"]["rollover_threshold_g"] == [list(thr)]
    assert d["constraints"]["min_rollover_g"] == 0.4195
    plain = sweep("nominal", x=(K2, [4.2e5, 7.6e5]), links=LINK, progress=False)
    assert not plain.has_rollover and plain.to_dict()["grid"]["rollover_threshold_g"] is None
    assert plain.point(0, 0)["rollover_threshold_g"] is None


def test_min_rollover_constraint_binds_in_the_optimum():
    """Softer drive springs ride better and roll more: the unconstrained optimum lies
    below a minimum threshold set just above it; the constrained optimum meets the
    minimum (active) at stiffer springs and a larger J."""
    kw = {"vary": [f"{K2}=410830:762970"], "links": LINK, "n_samples": 4, "n_starts": 1,
          "maxiter": 15}
    free = optimize("nominal", rollover=True, **kw)
    t_free = free.metrics["rollover_threshold_g"]
    limit = t_free + 0.001
    tied = optimize("nominal", constraints=Constraints(min_rollover_g=limit), **kw)
    assert tied.feasible
    assert tied.metrics["rollover_threshold_g"] >= limit * (1 - 1e-6)
    assert "rollover" in tied.active
    assert tied.x[K2] > free.x[K2] * 1.01
    assert tied.J > free.J
    row = next(c for c in tied.constraints_table if c["name"] == "rollover")
    assert row["limit"] == limit and row["value"] == tied.metrics["rollover_threshold_g"]


def test_cli_min_rollover_option(capsys):
    from ride_env.cli import main

    assert main(["sweep", "--x", f"{K2}=410830:762970:2", "--link",
                 f"suspension.axle3_k_N_per_m={K2}", "--min-rollover-g", "0.419",
                 "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["constraints"]["limits"]["rollover"] == 0.419
    assert len(d["grid"]["rollover_threshold_g"][0]) == 2
    assert main(["sweep", "--x", f"{K2}=410830:762970:2", "--min-rollover-g", "-1"]) == 2
    assert "--min-rollover-g" in capsys.readouterr().err
    with pytest.raises(ValueError, match="min_rollover_g"):
        Constraints(min_rollover_g=float("nan"))


def test_sweep_plot_of_the_threshold(tmp_path):
    from ride_env.plots.studies import plot_sweep

    res = sweep("nominal", x=("suspension.axle1_k_N_per_m", [4.1e5, 7.5e5]),
                y=(K2, [4.2e5, 7.6e5]), links=LINK, progress=False,
                constraints=Constraints(min_rollover_g=0.4195))
    written = plot_sweep(res, tmp_path, compact=True)
    assert tmp_path / "rollover.png" in written
    d = json.loads((tmp_path / "rollover.json").read_text())
    # the sidecar holds 7 significant digits (ride_env.plots.studies._round): up to 5e-7
    # relative for a value near 0.1 g, 1.2e-7 near 0.42 g
    np.testing.assert_allclose(d["panels"]["rollover_threshold_g"], res.rollover_threshold_g,
                               rtol=6e-7)
    assert d["min_rollover_g"] == 0.4195
    assert d["masks"]["rollover"] == (res.rollover_threshold_g < 0.4195 * (1 - 1e-6)).tolist()
    plain = sweep("nominal", x=("suspension.axle1_k_N_per_m", [4.1e5, 7.5e5]),
                  y=(K2, [4.2e5, 7.6e5]), links=LINK, progress=False)
    assert not any(p.name.startswith("rollover") for p in plot_sweep(plain, tmp_path / "p"))
