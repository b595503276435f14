"""The ``gelsheets`` command line: one module per subcommand.

Each subcommand module (:mod:`.swell`, :mod:`.threshold`, :mod:`.solve`,
:mod:`.report`) has an ``add_<name>(subparsers)`` that registers its parser
and sets ``run`` to a function ``run(args) -> dict`` computing the whole
result before anything is printed, and ``text(result) -> str``. Heavy
packages are imported inside the ``run`` functions only, so ``gelsheets
swell`` and ``gelsheets threshold`` answer in a fraction of a second. To add a
subcommand, write its module and append its ``add_`` function to
:data:`SUBCOMMANDS`.

Exit codes: 0 success; 2 bad input (an argparse error, a
:class:`~platetheory.errors.ParameterError`, or data for which the model's
equation has no root, :class:`~platetheory.errors.NoSolutionError`); 1 a solve
that failed (any other :class:`~platetheory.errors.GelsheetsError`, e.g.
non-convergence). Either
error is one line ``gelsheets: error: ...`` on stderr and nothing on stdout.
"""

import argparse
import json
import sys

from .atlas import add_atlas
from .bifurcation import add_bifurcation
from .common import CliError
from .design import add_design
from .report import add_report
from .solve import add_solve
from .swell import add_swell
from .threshold import add_threshold

__all__ = ["main", "build_parser", "SUBCOMMANDS", "CliError", "EXIT_BAD_INPUT", "EXIT_FAILED"]

PROG = "gelsheets"
EXIT_BAD_INPUT = 2
"""Exit code of bad input: argparse errors, ``ParameterError`` and ``NoSolutionError``."""
EXIT_FAILED = 1
"""Exit code of a solve that failed: every other :class:`~platetheory.errors.GelsheetsError`."""


class _Parser(argparse.ArgumentParser):
    """ArgumentParser whose errors are one line (no usage block), raised as :class:`CliError`."""

    def error(self, message):
        raise CliError(message)


SUBCOMMANDS = [add_swell, add_threshold, add_solve, add_report, add_bifurcation, add_atlas, add_design]
"""Registration functions, one per subcommand (``add_<name>(subparsers)``)."""


def build_parser() -> argparse.ArgumentParser:
    """The ``gelsheets`` argument parser with every registered subcommand."""
    parser = _Parser(prog=PROG, description="Shapes of swollen bilayer gel sheets: reduced plate theories "
                                            "and a 3D finite-element model.")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for register in SUBCOMMANDS:
        register(subparsers)
    return parser


def _one_line(message) -> str:
    return " ".join(str(message).split())


def main(argv: list[str] | None = None) -> int:
    """Run ``gelsheets``; return the exit code (0, :data:`EXIT_BAD_INPUT` or :data:`EXIT_FAILED`)."""
    from platetheory.errors import GelsheetsError, NoSolutionError, ParameterError, SolverError

    try:
        args = build_parser().parse_args(argv)
        result = args.run(args)
    except SolverError as exc:  # first: a failed solve is never reported as bad input
        print(f"{PROG}: error: {_one_line(exc)}", file=sys.stderr)
        return EXIT_FAILED
    except (CliError, ParameterError, NoSolutionError) as exc:
        print(f"{PROG}: error: {_one_line(exc)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except GelsheetsError as exc:
        print(f"{PROG}: error: {_one_line(exc)}", file=sys.stderr)
        return EXIT_FAILED
    output = json.dumps(result, indent=2) if args.json else args.text(result)
    print(output)
    return 0
