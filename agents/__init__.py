"""Controllers for the ride environments and their evaluation.

* :mod:`agents.classical`: passive, skyhook (on-off, continuous), groundhook, hybrid, ADD,
  mixed skyhook-ADD (batched, full-state); :mod:`agents.lqr`: clipped-optimal LQR;
* :mod:`agents.tuning`: their per-task tuning (``scripts/tune_baselines.py``);
* :mod:`agents.evaluation`: the evaluation protocol (rollouts, metrics, intervals);
* :mod:`agents.train`: Stable-Baselines3 training (``ride-env train``);
  :mod:`agents.residual`: residual policies; :mod:`agents.policies`: saved and shipped
  policies;
* :mod:`agents.benchmark`: the benchmark (``ride-env benchmark``), :mod:`agents.plots`.

The modules that need torch or stable-baselines3 import them on use.
"""

from agents.classical import (
    ADD,
    CONTROLLERS,
    Groundhook,
    Hybrid,
    MixedSHADD,
    Passive,
    SkyhookContinuous,
    SkyhookOnOff,
    element_points,
    element_sign,
)

__all__ = ["ADD", "CONTROLLERS", "Groundhook", "Hybrid", "MixedSHADD", "Passive",
           "SkyhookContinuous", "SkyhookOnOff", "element_points",
           "element_sign"]
