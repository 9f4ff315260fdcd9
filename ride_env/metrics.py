"""One vocabulary for the ride metrics: keys, labels and units, and the one ISO reducer.

Every ISO 2631-1 metric of the package is a :class:`Metric`. Its names in the three places
that report it:

=====================  ======================  ==========================  ===============
metric                 ``key`` (env ``info``,   ``sim_key``                 ``study_key``
                       evaluation, benchmark,   (``Simulator.weighted_rms``, (analysis and
                       training)                ``RideMetrics``,            studies JSON)
                                                ``SweepResult`` fields)
=====================  ======================  ==========================  ===============
driver a_wz (Wk)       ``a_wz_m_s2``            ``driver_a_wz``             ``driver_a_wz_m_s2``
driver a_wx (Wd)       ``a_wx_m_s2``            ``driver_a_wx``             ``driver_a_wx_m_s2``
driver a_v             ``a_v_m_s2``             ``driver_a_v``              ``driver_a_v_m_s2``
trailer a_wz (Wk)      ``trailer_a_wz_m_s2``    ``trailer_a_wz``            ``trailer_a_wz_m_s2``
driver VDV (Wk)        ``vdv_z_m_s175``         –                           –
=====================  ======================  ==========================  ===============

:data:`ISO_METRICS` are the four weighted RMS values (the env's ``info``, the allowed
``target_metric`` of a task); :data:`EPISODE_METRICS` adds the per-episode metrics of the
evaluation and the benchmark (VDV, stroke peak ratio, exceedance, reward). Look a metric up
by any of its names with :func:`metric`.

:func:`iso_metrics` is the one reducer of running sums of squares to the four ISO values;
a_v uses :func:`ride_env.iso2631.combined`, the package's one a_v formula (ISO 2631-1
§6.5 with k = 1 on every axis, the comfort of a seated person; the package does not use
the lateral axis, a_wy = 0).

Only numpy and :mod:`ride_env.iso2631` are imported here (no gymnasium, matplotlib or
agents), so the simulator, the analysis, the envs and the agents can all use it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ride_env import iso2631

__all__ = [
    "A_V",
    "A_WX",
    "A_WZ",
    "EPISODE_METRICS",
    "EXCEEDANCE",
    "ISO_KEYS",
    "ISO_METRICS",
    "REWARD",
    "RIDE_OUTPUTS",
    "SIM_KEYS",
    "STROKE_PEAK_RATIO",
    "STUDY_KEYS",
    "TRAILER_A_WZ",
    "VDV_Z",
    "Metric",
    "iso_metrics",
    "labels",
    "metric",
    "rename",
]

FloatArray = NDArray[np.float64]

#: Outputs every ride analysis evaluates (the frequency-domain analysis and the
#: simulator's default recording): the three ISO sources, the fifth-wheel stroke and the
#: five wheel forces. Also ``ride_env.analysis.RIDE_OUTPUTS``.
RIDE_OUTPUTS: tuple[str, ...] = (
    "driver_vertical_acc", "driver_longitudinal_acc", "trailer_vertical_acc",
    "fifth_wheel_stroke", "wheel_force1", "wheel_force2", "wheel_force3", "wheel_force4",
    "wheel_force5",
)


@dataclass(frozen=True)
class Metric:
    """One ride metric and its names.

    Attributes:
        key: the name in the env's ``info``, the evaluation's per-episode metrics, the
            benchmark and training (``a_wz_m_s2``).
        sim_key: the name in :meth:`ride_env.sim.Simulator.weighted_rms`,
            :class:`ride_env.RideMetrics` and the studies' result fields
            (``driver_a_wz``); None for a metric the simulator does not reduce.
        label: a short human label for tables and plot titles (``driver a_wz (Wk)``).
        unit: SI unit as printed (``m/s²``; ``1`` for a ratio).
        short: the column head of the benchmark table (``a_wz``).
        source: the model output the metric is computed from (None: several or none).
        weighting: the ISO 2631-1 frequency weighting (``Wk``, ``Wd``) or None.
        description: one line for documentation.
    """

    key: str
    sim_key: str | None
    label: str
    unit: str
    short: str
    source: str | None = None
    weighting: str | None = None
    description: str = ""

    @property
    def study_key(self) -> str | None:
        """The name in the analysis and studies JSON (``driver_a_wz_m_s2``), or None."""
        return None if self.sim_key is None else f"{self.sim_key}_m_s2"

    @property
    def ascii_unit(self) -> str:
        """The unit in ASCII (``m/s^2``), for plain-text console output."""
        return self.unit.replace("²", "^2")

    @property
    def title(self) -> str:
        """``label (unit)``, e.g. an axis label."""
        return f"{self.label} ({self.unit})"


A_WZ = Metric("a_wz_m_s2", "driver_a_wz", "driver a_wz (Wk)", "m/s²", "a_wz",
              "driver_vertical_acc", "Wk", "driver seat vertical weighted RMS (Wk)")
A_WX = Metric("a_wx_m_s2", "driver_a_wx", "driver a_wx (Wd)", "m/s²", "a_wx",
              "driver_longitudinal_acc", "Wd", "driver seat longitudinal weighted RMS (Wd)")
A_V = Metric("a_v_m_s2", "driver_a_v", "driver a_v", "m/s²", "a_v", None, None,
             "driver vibration total value √(a_wx² + a_wz²)")
TRAILER_A_WZ = Metric("trailer_a_wz_m_s2", "trailer_a_wz", "trailer a_wz (Wk)", "m/s²",
                      "trailer a_wz", "trailer_vertical_acc", "Wk",
                      "trailer CG vertical weighted RMS (Wk)")
VDV_Z = Metric("vdv_z_m_s175", None, "driver VDV (Wk)", "m/s^1.75", "VDV",
               "driver_vertical_acc", "Wk",
               "driver vertical vibration dose value (Σ a_wz⁴ Δt)^¼ (ISO 2631-1 §6.3.2)")
STROKE_PEAK_RATIO = Metric("stroke_peak_ratio", None, "max stroke peak / usable stroke", "1",
                           "stroke peak/limit", None, None,
                           "max over dampers of the peak |stroke| / usable stroke")
EXCEEDANCE = Metric("exceedance", None, "max fraction of samples beyond the usable stroke",
                    "1", "beyond stroke", None, None,
                    "max over dampers of the fraction of samples beyond the usable stroke")
REWARD = Metric("reward", None, "mean reward per step", "1", "reward", None, None,
                "mean reward per control step")

#: The four ISO 2631-1 weighted RMS values, in the order of :func:`iso_metrics`.
ISO_METRICS: tuple[Metric, ...] = (A_WZ, A_WX, A_V, TRAILER_A_WZ)
#: Whole-vehicle per-episode metrics of the evaluation and the benchmark.
EPISODE_METRICS: tuple[Metric, ...] = (*ISO_METRICS, VDV_Z, STROKE_PEAK_RATIO, EXCEEDANCE,
                                       REWARD)
#: ``key`` / ``sim_key`` / ``study_key`` of :data:`ISO_METRICS`, in that order.
ISO_KEYS: tuple[str, ...] = tuple(m.key for m in ISO_METRICS)
SIM_KEYS: tuple[str, ...] = tuple(str(m.sim_key) for m in ISO_METRICS)
STUDY_KEYS: tuple[str, ...] = tuple(str(m.study_key) for m in ISO_METRICS)

_BY_NAME: dict[str, Metric] = {}
for _m in EPISODE_METRICS:
    for _name in (_m.key, _m.sim_key, _m.study_key):
        if _name is not None:
            _BY_NAME.setdefault(_name, _m)
del _m, _name


def metric(name: str) -> Metric:
    """The metric of any of its names (``key``, ``sim_key`` or ``study_key``).

    Raises:
        ValueError: an unknown name (the message lists the allowed keys).
    """
    try:
        return _BY_NAME[name]
    except KeyError:
        raise ValueError(f"unknown metric {name!r}; allowed: "
                         f"{', '.join(m.key for m in EPISODE_METRICS)}") from None


def labels(metrics: tuple[Metric, ...] = EPISODE_METRICS) -> dict[str, tuple[str, str]]:
    """``{key: (label, unit)}`` of some metrics (all episode metrics by default)."""
    return {m.key: (m.label, m.unit) for m in metrics}


def iso_metrics(sum_sq_wz: ArrayLike, count_wz: ArrayLike, sum_sq_wx: ArrayLike,
                count_wx: ArrayLike, sum_sq_trailer: ArrayLike, count_trailer: ArrayLike,
                *, names: Literal["key", "sim_key"] = "key") -> dict[str, FloatArray]:
    """The four ISO 2631-1 values from running sums of squares of the weighted signals.

    ``a_w = √(Σ a_w² / n)`` for the driver's Wk vertical, Wd longitudinal and the trailer's
    Wk vertical signal (0 where ``n = 0``, the sums being 0 there), and
    ``a_v = iso2631.combined(a_wx, a_wz)`` (k = 1). The arguments broadcast (scalars or
    arrays of one batch shape, e.g. (n_batch,)); the sums are in (m/s²)², the counts are
    sample counts.

    Args:
        names: the keys of the result: ``"key"`` (the env's ``info``: ``a_wz_m_s2``, …) or
            ``"sim_key"`` (the simulator's: ``driver_a_wz``, …).

    Returns:
        ``{a_wz, a_wx, a_v, trailer a_wz}`` under the chosen names, in the order of
        :data:`ISO_METRICS`, float arrays (m/s²).
    """
    if names not in ("key", "sim_key"):
        raise ValueError(f"names {names!r} is not allowed; allowed: key, sim_key")
    wz = _rms(sum_sq_wz, count_wz)
    wx = _rms(sum_sq_wx, count_wx)
    values = (wz, wx, iso2631.combined(wx, wz), _rms(sum_sq_trailer, count_trailer))
    keys = ISO_KEYS if names == "key" else SIM_KEYS
    return dict(zip(keys, values, strict=True))


def _rms(sum_sq: ArrayLike, count: ArrayLike) -> FloatArray:
    return np.sqrt(np.asarray(sum_sq, dtype=float) / np.maximum(count, 1))


def rename(values: Mapping[str, object], to: Literal["key", "sim_key", "study_key"] = "key"
           ) -> dict[str, object]:
    """The same values under another set of names (unknown names are kept as they are)."""
    out: dict[str, object] = {}
    for k, v in values.items():
        m = _BY_NAME.get(k)
        new = getattr(m, to) if m is not None else None
        out[new if new is not None else k] = v
    return out
