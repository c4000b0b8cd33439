"""Command line: ``rotor-gym <command> [--case FILE.toml] [--set section.key=value] [--json]``.

Commands (each in the module that registers it with :mod:`rotor_gym.cli.registry`): info,
simulate, demo (:mod:`~rotor_gym.cli.commands`); trim, floquet, moving-block, wake-matrices
(:mod:`~rotor_gym.cli.analysis_commands`); study list | run | plot
(:mod:`~rotor_gym.cli.study_commands`). Every command takes the same case options;
``--json`` prints one JSON document on stdout; a user's mistake is one line on stderr and
exit code 2.
"""

from __future__ import annotations

import sys

from rotor_gym.cli import (  # noqa: F401  (register the commands)
    analysis_commands,
    commands,
    study_commands,
)
from rotor_gym.cli.registry import COMMANDS, run

__all__ = ["main", "COMMANDS"]


def main(argv: list[str] | None = None) -> int:
    """The ``rotor-gym`` entry point (see :func:`rotor_gym.cli.registry.run`)."""
    return run(argv)


if __name__ == "__main__":
    sys.exit(main())
