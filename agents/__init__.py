"""Controllers for the ride environments and their evaluation.

* :mod:`ride_env_agents.classical`: passive, skyhook (on-off, continuous), groundhook, hybrid, ADD,
  mixed skyhook-ADD (batched, full-state); :mod:`ride_env_agents.lqr`: clipped-optimal LQR;
* :mod:`ride_env_agents.tuning`: their per-task tuning (``scripts/tune_baselines.py``);
* :mod:`ride_env_agents.evaluation`: the evaluation protocol (rollouts, metrics, intervals);
* :mod:`ride_env_agents.train`: Stable-Baselines3 training (``ride-env train``);
  :mod:`ride_env_agents.residual`: residual policies;
  :mod:`ride_env_agents.policies`: saved and shipped policies;
* :mod:`ride_env_agents.benchmark`: the benchmark (``ride-env benchmark``),
  :mod:`ride_env_agents.plots`.

The modules that need torch or stable-baselines3 import them on use.
"""

from ride_env_agents.classical import (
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
