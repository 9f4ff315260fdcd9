"""The ``ride-env`` command line.

Each sub-command lives in its own module under :mod:`ride_env.commands` with a
``register(subparsers)`` function that adds its parser and sets ``func`` (called
with the parsed namespace, returning the exit code). Errors a user can fix
(:class:`~ride_env.config.ConfigError`, ``ValueError``) are printed as one line
and exit with code 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from ride_env import __version__

#: Modules that provide sub-commands, in help order.
COMMAND_MODULES: tuple[str, ...] = (
    "ride_env.commands.analyze",
    "ride_env.commands.sweep",
    "ride_env.commands.optimize",
    "ride_env.commands.spectra_check",
    "ride_env.commands.train",
    "ride_env.commands.benchmark",
)


def build_parser() -> argparse.ArgumentParser:
    """The top-level parser with every available sub-command."""
    parser = argparse.ArgumentParser(
        prog="ride-env",
        description="Ride comfort analysis and semi-active suspension control of a 15-DOF "
                    "tractor semi-trailer model.")
    parser.add_argument("--version", action="version", version=f"ride-env {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMAND_MODULES:
        try:
            mod = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name == name:  # sub-command not shipped (yet)
                continue
            raise
        mod.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``ride-env`` console script."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except (ValueError, KeyError) as exc:  # ConfigError is a ValueError
        print(f"ride-env {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
