"""The case studies of the thesis's results chapter (Spivey 2007), as data.

Each :class:`CaseStudy` is one of the thesis's parameter-variation programs with its
ranges (shared/reference/thesis_vehicle.md): ±30 % about nominal for axle and tire
stiffness and damping and the trailer axle stiffness, 10–30 Hz for the beaming
frequencies, 50,000–1,000,000 N/m and 2,000–40,000 N s/m for the fifth wheel. J and the
ride-height change are always measured against the nominal vehicle, as in the thesis.

:data:`ADJUSTED_SETS` names the shipped adjusted configurations
(``configs/vehicle/adjusted_*.yaml``); :func:`compare_configs` tabulates metrics, J at
the thesis's weightings, axle loads and ride-height change of a list of configurations;
:func:`driver_band_spectra` returns their driver one-third-octave spectra.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ride_env import iso2631
from ride_env.analysis import ride_metrics
from ride_env.config import VehicleConfig, load_config
from ride_env.static import LOAD_LIMITS_LB
from ride_env.studies.core import THESIS_WEIGHTINGS, Constraints, Evaluator

__all__ = ["ADJUSTED_SETS", "CASE_STUDIES", "CaseStudy", "compare_configs",
           "driver_band_spectra"]


@dataclass(frozen=True)
class CaseStudy:
    """One parameter-variation study of the thesis.

    Attributes:
        name: short identifier (file names).
        title: what is varied.
        program: the thesis's MATLAB program.
        x, y: ``(key, lo, hi)``; with ``relative`` the bounds are factors of the base
            value (0.7, 1.3 = ±30 %), otherwise absolute values in the key's unit.
        relative: whether ``x``/``y`` bounds are relative (one flag per axis).
        links: ``{target: source}`` keys that move together.
        base_overrides: options applied to the nominal vehicle for this study.
        note: what to keep in mind reading the result.
    """

    name: str
    title: str
    program: str
    x: tuple[str, float, float]
    y: tuple[str, float, float] | None = None
    relative: tuple[bool, bool] = (True, True)
    links: Mapping[str, str] = field(default_factory=dict)
    base_overrides: Mapping[str, Any] = field(default_factory=dict)
    note: str = ""

    def base_config(self, nominal: VehicleConfig) -> VehicleConfig:
        """The study's base: the nominal vehicle with :attr:`base_overrides` (named after
        them)."""
        if not self.base_overrides:
            return nominal
        tag = ", ".join(f"{k.split('.')[-1]}={v}" for k, v in self.base_overrides.items())
        return nominal.replace({**self.base_overrides, "name": f"{nominal.name}, {tag}"})

    def bounds(self, base: VehicleConfig) -> list[tuple[str, float, float]]:
        """Absolute ``(key, lo, hi)`` of the varied keys."""
        out = []
        for spec, rel in zip((self.x, self.y), self.relative, strict=True):
            if spec is None:
                continue
            key, lo, hi = spec
            if rel:
                v = float(base.get(key))
                lo, hi = lo * v, hi * v
            out.append((key, float(lo), float(hi)))
        return out

    def axes(self, base: VehicleConfig, n: int) -> list[tuple[str, np.ndarray]]:
        """The sweep axes with ``n`` values each."""
        return [(k, np.linspace(lo, hi, n)) for k, lo, hi in self.bounds(base)]


_PM30 = (0.7, 1.3)

#: The parameter studies of the thesis's results chapter, in its order.
CASE_STUDIES: tuple[CaseStudy, ...] = (
    CaseStudy("axle_stiffness", "tractor axle suspension stiffness: steer k1 against drive "
              "k2 = k3 (±30 %)", "opt_axlek_freq.m",
              ("suspension.axle1_k_N_per_m", *_PM30), ("suspension.axle2_k_N_per_m", *_PM30),
              links={"suspension.axle3_k_N_per_m": "suspension.axle2_k_N_per_m"}),
    CaseStudy("axle_damping", "tractor axle suspension damping: steer c1 against drive "
              "c2 = c3 (±30 %)", "opt_axlec_freq.m",
              ("suspension.axle1_c_N_s_per_m", *_PM30), ("suspension.axle2_c_N_s_per_m", *_PM30),
              links={"suspension.axle3_c_N_s_per_m": "suspension.axle2_c_N_s_per_m"}),
    CaseStudy("tire_stiffness", "tractor tire stiffness: steer against drive (±30 %)",
              "opt_tirek_freq.m", ("tires.steer_k_scale", *_PM30),
              ("tires.drive_k_scale", *_PM30)),
    CaseStudy("tire_damping", "tractor tire damping: steer against drive (±30 %)",
              "opt_tirec_freq.m", ("tires.steer_c_scale", *_PM30),
              ("tires.drive_c_scale", *_PM30)),
    CaseStudy("trailer_axle_beaming", "trailer axle stiffness k4 = k5 (±30 %) against trailer "
              "beaming frequency (10–30 Hz)", "opt_tlr_axlebeam.m",
              ("suspension.axle4_k_N_per_m", *_PM30), ("frames.trailer_beaming_hz", 10.0, 30.0),
              relative=(True, False),
              links={"suspension.axle5_k_N_per_m": "suspension.axle4_k_N_per_m"}),
    CaseStudy("beaming", "tractor against trailer beaming frequency (10–30 Hz)",
              "opt_beam_freq.m", ("frames.tractor_beaming_hz", 10.0, 30.0),
              ("frames.trailer_beaming_hz", 10.0, 30.0), relative=(False, False),
              note="The beaming surface has several local minima; the optimiser uses a "
                   "multi-start from a Sobol screen and the best grid points."),
    CaseStudy("fifth_wheel_rear_cab", "fifth-wheel suspension stiffness (50–1000 kN/m) against "
              "damping (2–40 kN s/m), rear-only cab suspension", "opt_5wkc_freq.m",
              ("suspension.fifth_wheel_k_N_per_m", 5.0e4, 1.0e6),
              ("suspension.fifth_wheel_c_N_s_per_m", 2.0e3, 4.0e4), relative=(False, False),
              base_overrides={"options.fifth_wheel": "suspension"}),
    CaseStudy("fifth_wheel_full_cab", "fifth-wheel suspension stiffness (50–1000 kN/m) against "
              "damping (2–40 kN s/m), full cab suspension", "opt_5wkc_freq.m",
              ("suspension.fifth_wheel_k_N_per_m", 5.0e4, 1.0e6),
              ("suspension.fifth_wheel_c_N_s_per_m", 2.0e3, 4.0e4), relative=(False, False),
              base_overrides={"options.fifth_wheel": "suspension",
                              "options.cab_suspension": "full"}),
)

#: The shipped adjusted sets of the thesis, in the order of its results chapter.
ADJUSTED_SETS: tuple[str, ...] = ("adjusted_axle", "adjusted_tires", "adjusted_trailer",
                                  "adjusted_fifth_wheel", "adjusted_full",
                                  "adjusted_full_fifth_wheel")


def compare_configs(cfgs: Sequence[VehicleConfig | str], reference: VehicleConfig | str,
                    method: str = "thesis_bands", constraints: Constraints | None = None,
                    weightings: Sequence[float] = THESIS_WEIGHTINGS, rollover: bool = False
                    ) -> list[dict[str, Any]]:
    """Metrics of several configurations against a reference, one row each (JSON-ready).

    Each row: config name, driver a_wz, a_wx, a_v and ISO comfort class, trailer a_wz,
    fifth-wheel stroke RMS, J at each K1 of ``weightings`` (against ``reference``), axle
    and axle-group loads (lb) with the federal and South Carolina checks, ride-height
    change at each axle vs the reference (m), constraint slack and violations; with
    ``rollover`` also ``rollover`` = {``threshold_g``, ``liftoff_g`` per axle (None: no
    lift-off before the threshold), ``rocking_g``} of the roll model (batched).
    """
    ref = load_config(reference) if isinstance(reference, str) else reference
    loaded = [load_config(c) if isinstance(c, str) else c for c in cfgs]
    ev = Evaluator(ref, method=method, constraints=constraints or Constraints())
    pm = ev.evaluate(loaded)
    roll = None
    if rollover:
        from ride_env.rollover import roll_params_batch, rollover_thresholds

        roll = rollover_thresholds(roll_params_batch(loaded))
    rows = []
    for i, cfg in enumerate(loaded):
        row = pm.row(i)
        row["config"] = cfg.name
        row["comfort"] = str(iso2631.comfort_class(pm.driver_a_v[i]))
        row["J_by_K1"] = {f"{k1:g}": float(ev.j(pm.driver_a_v[i], pm.trailer_a_wz[i], k1))
                          for k1 in weightings}
        row["limits_ok"] = {
            lim: {g: bool(pm.group_load_lb[g][i] <= LOAD_LIMITS_LB[lim][g])
                  for g in pm.group_load_lb} for lim in LOAD_LIMITS_LB}
        if roll is not None:
            row["rollover"] = {"threshold_g": float(roll.threshold_g[i]),
                               "liftoff_g": roll.liftoff_dict(i),
                               "rocking_g": (None if np.isnan(roll.rocking_g[i])
                                             else float(roll.rocking_g[i]))}
        rows.append(row)
    return rows


def driver_band_spectra(cfgs: Sequence[VehicleConfig | str], method: str = "thesis_bands"
                        ) -> dict[str, dict[str, Any]]:
    """Driver one-third-octave band RMS (unweighted, m/s²) of several configurations.

    Returns name → ``{"fc_hz", "vertical_band_rms_m_s2", "longitudinal_band_rms_m_s2",
    "method"}``, the input of :func:`ride_env.plots.studies.plot_band_spectra`.
    """
    loaded = [load_config(c) if isinstance(c, str) else c for c in cfgs]
    m = ride_metrics(loaded, method=method)  # type: ignore[arg-type]
    return {c.name: {"fc_hz": m.band_centres_hz.tolist(),
                     "vertical_band_rms_m_s2": m.driver_vertical_band_rms[i].tolist(),
                     "longitudinal_band_rms_m_s2": m.driver_longitudinal_band_rms[i].tolist(),
                     "method": method}
            for i, c in enumerate(loaded)}
