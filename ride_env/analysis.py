"""Frequency-domain ride analysis: PSDs, ISO 2631-1 weighted RMS, comfort, strokes.

Two methods, always reported by name:

* ``thesis_bands`` (the thesis's MATLAB program): one-third-octave bands with
  nominal centres 0.1–50 Hz, edges 0.89·fc and 1.12·fc, a three-point trapezoid
  of the response PSD per band (the PSD evaluated exactly at the three points),
  each band weighted by the ISO 2631-1 Table 3 factor at its centre;
* ``exact``: the analog weighting |W(f)|² times the response PSD integrated by
  the trapezoid rule on a fine logarithmic grid over the same 0.1–50 Hz.

Unweighted RMS values (strokes, wheel forces) use the same method's grid: the
sum of the band mean squares for ``thesis_bands``, the trapezoid for ``exact``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from ride_env import iso2631
from ride_env.config import VehicleConfig
from ride_env.frequency import FrequencyResponse, frequency_response
from ride_env.metrics import A_V, A_WX, A_WZ, RIDE_OUTPUTS
from ride_env.model import VehicleModel, build_model
from ride_env.road import road_psd

__all__ = [
    "METHODS",
    "RIDE_OUTPUTS",
    "RideMetrics",
    "analysis_grid_hz",
    "ride_metrics",
    "road_psd_for",
]

METHODS = ("thesis_bands", "exact")
AnalysisMethod = Literal["thesis_bands", "exact"]

# RIDE_OUTPUTS (the outputs every ride analysis evaluates) lives in ride_env.metrics.


def analysis_grid_hz(method: AnalysisMethod, f_lo_hz: float = 0.1, f_hi_hz: float = 50.0,
                     n_exact: int = 4000) -> np.ndarray:
    """Frequencies (Hz) a method evaluates: the three points of every band, or a fine grid."""
    if method == "thesis_bands":
        fc, _, _ = iso2631.third_octave_bands(f_lo_hz, f_hi_hz)
        lo, hi = iso2631.band_edges(fc, "thesis")
        return np.unique(np.concatenate([lo, fc, hi]))
    if method == "exact":
        # covers the outer band edges too (band spectra); RMS values integrate f_lo..f_hi
        return np.geomspace(0.88 * f_lo_hz, 1.13 * f_hi_hz, int(n_exact))
    raise ValueError(f"method {method!r} is not allowed; allowed: {', '.join(METHODS)}")


def road_psd_for(model: VehicleModel, road: str | Sequence[str], f_hz: np.ndarray) -> np.ndarray:
    """Road displacement PSD under axle 1 (m²/Hz), (n_batch, n_f), at each member's speed."""
    roads = [road] * model.n_batch if isinstance(road, str) else list(road)
    if len(roads) != model.n_batch:
        raise ValueError(f"need one road per batch member ({model.n_batch}), got {len(roads)}")
    return np.stack([road_psd(r).temporal(f_hz, float(v))
                     for r, v in zip(roads, model.speed_m_s, strict=True)])


@dataclass(frozen=True)
class RideMetrics:
    """Ride metrics of a batch of configurations (arrays with a leading batch axis).

    Accelerations in m/s², strokes in m, forces in N.
    """

    method: str
    road: tuple[str, ...]
    speed_m_s: np.ndarray
    driver_a_wz: np.ndarray
    driver_a_wx: np.ndarray
    driver_a_v: np.ndarray
    trailer_a_wz: np.ndarray
    fifth_wheel_stroke_rms_m: np.ndarray
    wheel_force_rms_N: np.ndarray | None
    comfort: tuple[str, ...]
    band_centres_hz: np.ndarray
    driver_vertical_band_rms: np.ndarray
    driver_longitudinal_band_rms: np.ndarray
    trailer_vertical_band_rms: np.ndarray
    response: FrequencyResponse = field(repr=False)
    road_psd_m2_per_hz: np.ndarray = field(repr=False)
    #: True where the fifth wheel is conventional (a rigid joint): its stroke RMS is then
    #: the deflection of the joint's penalty spring (nanometres), a constraint artefact
    #: that reports and plots leave out
    fifth_wheel_rigid: np.ndarray | None = None

    def psd(self, output: str) -> np.ndarray:
        """Response PSD |H|²·S_road of an output on the method's grid, (n_batch, n_f)."""
        return np.abs(self.response[output]) ** 2 * self.road_psd_m2_per_hz

    def to_dict(self, index: int = 0) -> dict[str, Any]:
        """JSON-ready metrics of one batch member."""
        i = index
        return {
            "method": self.method,
            "speed_m_s": float(self.speed_m_s[i]),
            "road": self.road[i],
            "driver": {A_WZ.key: float(self.driver_a_wz[i]),
                       A_WX.key: float(self.driver_a_wx[i]),
                       A_V.key: float(self.driver_a_v[i]),
                       "comfort": self.comfort[i]},
            "trailer": {A_WZ.key: float(self.trailer_a_wz[i])},
            "fifth_wheel_stroke_rms_m": float(self.fifth_wheel_stroke_rms_m[i]),
            "fifth_wheel_rigid": (None if self.fifth_wheel_rigid is None
                                  else bool(self.fifth_wheel_rigid[i])),
            "wheel_force_rms_N": (None if self.wheel_force_rms_N is None
                                  else [float(v) for v in self.wheel_force_rms_N[i]]),
        }


def _unweighted_rms(method: str, f: np.ndarray, psd: np.ndarray, fc: np.ndarray,
                    f_lo: float, f_hi: float) -> np.ndarray:
    if method == "thesis_bands":
        return np.sqrt(np.sum(iso2631.band_rms_thesis(f, psd, fc) ** 2, axis=-1))
    return iso2631.band_rms_exact(f, psd, [0.5 * (f_lo + f_hi)], edges=([f_lo], [f_hi]))[..., 0]


def ride_metrics(model: VehicleModel | VehicleConfig | Sequence[VehicleConfig],
                 method: AnalysisMethod = "thesis_bands", road: str | Sequence[str] | None = None,
                 f_lo_hz: float = 0.1, f_hi_hz: float = 50.0, n_exact: int = 4000,
                 freq_method: Literal["direct", "modal"] = "modal",
                 wheel_forces: bool = True) -> RideMetrics:
    """ISO 2631-1 ride metrics of a batch of vehicles on their road.

    Args:
        model: a batched model, or configuration(s) to build one from.
        method: ``thesis_bands`` or ``exact`` (see module docstring).
        road: road name(s); default: each configuration's ``operating.road`` (required
            when a bare model is passed).
        f_lo_hz, f_hi_hz: analysis band (Hz).
        n_exact: grid size of the exact method.
        freq_method: how the frequency responses are evaluated (equal to round-off).
        wheel_forces: also evaluate the five wheel-force RMS values (a sweep that does not
            need them runs about twice as fast); ``wheel_force_rms_N`` is None otherwise.
    """
    if method not in METHODS:
        raise ValueError(f"method {method!r} is not allowed; allowed: {', '.join(METHODS)}")
    if isinstance(model, VehicleConfig | list | tuple):
        cfgs = [model] if isinstance(model, VehicleConfig) else list(model)
        if road is None:
            road = [c.operating.road for c in cfgs]
        model = build_model(cfgs)
    if road is None:
        raise ValueError("road is required when a bare VehicleModel is passed")
    roads = (road,) * model.n_batch if isinstance(road, str) else tuple(road)
    f = analysis_grid_hz(method, f_lo_hz, f_hi_hz, n_exact)
    outs = RIDE_OUTPUTS if wheel_forces else RIDE_OUTPUTS[:4]
    resp = frequency_response(model, outs, f, method=freq_method)
    s_road = road_psd_for(model, roads, f)
    psd = np.abs(resp.H) ** 2 * s_road[:, None, :]
    fc, _, _ = iso2631.third_octave_bands(f_lo_hz, f_hi_hz)

    def weighted(i: int, name: str) -> np.ndarray:
        if method == "thesis_bands":
            return iso2631.weighted_rms_thesis(f, psd[:, i], name, f_lo_hz, f_hi_hz)
        return iso2631.weighted_rms_exact(f, psd[:, i], name, f_lo_hz, f_hi_hz)

    a_wz = weighted(0, "Wk")
    a_wx = weighted(1, "Wd")
    a_v = iso2631.combined(a_wx, a_wz)
    t_wz = weighted(2, "Wk")
    stroke = _unweighted_rms(method, f, psd[:, 3], fc, f_lo_hz, f_hi_hz)
    wf = _unweighted_rms(method, f, psd[:, 4:9], fc, f_lo_hz, f_hi_hz) if wheel_forces else None
    comfort = iso2631.comfort_class(a_v)
    comfort_t = (comfort,) if isinstance(comfort, str) else tuple(str(c) for c in comfort)
    band = (iso2631.band_rms_thesis if method == "thesis_bands"
            else lambda ff, pp, cc: iso2631.band_rms_exact(ff, pp, cc, edges="thesis"))
    return RideMetrics(
        method=method, road=roads, speed_m_s=model.speed_m_s.copy(),
        driver_a_wz=np.atleast_1d(a_wz), driver_a_wx=np.atleast_1d(a_wx),
        driver_a_v=np.atleast_1d(a_v), trailer_a_wz=np.atleast_1d(t_wz),
        fifth_wheel_stroke_rms_m=stroke, wheel_force_rms_N=wf, comfort=comfort_t,
        band_centres_hz=fc,
        driver_vertical_band_rms=band(f, psd[:, 0], fc),
        driver_longitudinal_band_rms=band(f, psd[:, 1], fc),
        trailer_vertical_band_rms=band(f, psd[:, 2], fc),
        response=resp, road_psd_m2_per_hz=s_road,
        fifth_wheel_rigid=(None if "fifth_wheel_rigid" not in model.params
                           else np.asarray(model.params["fifth_wheel_rigid"]) > 0.5))
