"""Shared fixtures."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ride_env import build_model, load_config

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="session")
def thesis() -> dict:
    """Reference numbers of the thesis (copied with their source into tests/data)."""
    return json.loads((DATA / "thesis_reference.json").read_text())


@pytest.fixture(scope="session")
def nominal():
    """The shipped nominal configuration."""
    return load_config("nominal")


@pytest.fixture(scope="session")
def nominal_model(nominal):
    """The nominal vehicle model (batch of one)."""
    return build_model(nominal)


def declared_commands() -> list:
    """The ``ride_env.commands`` entry points declared in ``pyproject.toml`` (what an
    install registers; an editable install made before they were added lacks them)."""
    import tomllib
    from importlib.metadata import EntryPoint

    from ride_env.cli import COMMAND_GROUP

    doc = tomllib.loads((Path(__file__).parents[1] / "pyproject.toml").read_text())
    eps = doc["project"]["entry-points"][COMMAND_GROUP]
    return [EntryPoint(name, value, COMMAND_GROUP) for name, value in sorted(eps.items())]


@pytest.fixture(scope="session")
def cli():
    """``ride_env.cli.main`` with the declared sub-commands of the agents (train, benchmark)
    loaded from ``pyproject.toml``, whether or not the install's metadata has them."""
    import functools

    from ride_env.cli import main

    return functools.partial(main, plugins=declared_commands())
