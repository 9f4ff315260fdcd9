"""The ``ride-env`` sub-commands of the agents: ``train`` and ``benchmark``.

They are registered with :mod:`ride_env.cli` through the entry-point group
``ride_env.commands`` (``pyproject.toml``), so that :mod:`ride_env` never imports
:mod:`agents`. Each module has ``register(subparsers)``; the training and benchmark code
is imported only when a command runs.
"""
