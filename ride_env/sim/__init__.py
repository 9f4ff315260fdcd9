"""Time-domain simulation of the 15-DOF model (numpy/scipy only; no gymnasium, no matplotlib).

* :class:`Simulator`: batched exact-step simulation (ZOH state, FOH road), semi-active
  dampers, ISO 2631-1 weighting filters and running RMS; :class:`TimeResponse` results.
* :class:`RoadInput`, :func:`random_road`: road profiles read under every axle.
* :class:`SemiActiveDamper`: a controllable damper's range and lag.
* :func:`discretize`: the exact discrete matrices.
* :func:`ride_env.spectral_check.spectral_check` (outside this package: it needs the
  frequency-domain analysis): the time-domain vs frequency-domain
  regression suite (not imported here: it pulls in scipy.stats).

See ``docs/SIMULATOR.md``.
"""

from ride_env.sim.dampers import CONTROLLABLE_ELEMENTS, SemiActiveDamper
from ride_env.sim.discretize import DiscreteModel, discretize, output_matrices
from ride_env.sim.road_input import DEFAULT_BAND_HZ, RoadInput, RoadReader, random_road
from ride_env.sim.simulator import DEFAULT_OUTPUTS, ISO_OUTPUTS, Simulator, TimeResponse

__all__ = [
    "CONTROLLABLE_ELEMENTS",
    "DEFAULT_BAND_HZ",
    "DEFAULT_OUTPUTS",
    "ISO_OUTPUTS",
    "DiscreteModel",
    "RoadInput",
    "RoadReader",
    "SemiActiveDamper",
    "Simulator",
    "TimeResponse",
    "discretize",
    "output_matrices",
    "random_road",
]
