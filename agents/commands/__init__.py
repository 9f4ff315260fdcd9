"""The ``ride-env`` sub-commands of the agents: ``train``, ``benchmark`` and ``tune``.

They are registered with :mod:`ride_env.cli` through the entry-point group
``ride_env.commands`` (``pyproject.toml``), so that :mod:`ride_env` never imports
:mod:`agents`. Each module has ``register(subparsers)``; the training and benchmark code
is imported only when a command runs.
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Sequence

__all__ = ["missing_train_extra"]


def missing_train_extra(command: str, modules: Sequence[str]) -> int | None:
    """Import ``modules`` of the ``train`` extra; if one is missing, print one line saying
    how to install it and return the exit code 2 (None when all import)."""
    for name in modules:
        try:
            importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if not exc.name or exc.name.split(".")[0] != name.split(".")[0]:
                raise
            print(f"ride-env {command}: error: {exc.name} is not installed; install the "
                  "training extra: pip install 'ride_env[train]'", file=sys.stderr)
            return 2
    return None
