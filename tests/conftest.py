"""Shared test data and helpers: the appendix-B scene, and the ``gelsheets`` command run in-process.

The command line is tested in this process (:func:`run_cli`), which is fast
and sees every exception; each subcommand keeps one subprocess smoke test
(``python -m comparison.cli``) for the entry point itself.

Under pytest-xdist (the default run, ``pyproject.toml``) each worker keeps
BLAS and MKL to one thread: two workers with two threads each on two cores
made the suite 1.5x slower (89 s against 58 s, measured).
"""

import os

if "PYTEST_XDIST_WORKER" in os.environ:
    for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(_var, "1")

import contextlib
from dataclasses import dataclass
import io
import json
import subprocess
import sys

import pytest

from comparison.cli import main
from comparison.paper import appendix_b_plate

SQUARE_TOML = """\
[plate]
length = 1e-2
width = 1e-2
thickness = 7e-4
"""
"""The paper's dry square plate table (side 1 cm, h/L = 0.07), without layers."""

APPENDIX_B_TOML = SQUARE_TOML + """\
[[layer]]
thickness_fraction = 0.4
shear_modulus = 1e7
[[layer]]
thickness_fraction = 0.6
shear_modulus = 7e6
"""
"""The appendix-B plate (:func:`comparison.paper.appendix_b_plate`) as scene TOML, without a mesh table."""


@dataclass
class CliRun:
    """What a ``gelsheets`` run gave: exit code and captured output (the shape of ``subprocess.run``'s)."""

    returncode: int
    stdout: str
    stderr: str


def run_cli(*args, cwd=None):
    """Run ``gelsheets ARGS`` in this process (from ``cwd`` if given) and capture its output."""
    out, err = io.StringIO(), io.StringIO()
    previous = os.getcwd()
    try:
        if cwd is not None:
            os.chdir(cwd)
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main([str(a) for a in args])
            except SystemExit as exc:  # argparse's --help
                code = exc.code
    finally:
        os.chdir(previous)
    return CliRun(code, out.getvalue(), err.getvalue())


def run_cli_json(*args, cwd=None):
    """Run ``gelsheets ARGS --json`` in this process; it must exit 0. Its parsed JSON output."""
    run = run_cli(*args, "--json", cwd=cwd)
    assert run.returncode == 0, run.stderr
    return json.loads(run.stdout)


def run_cli_subprocess(*args, cwd=None, timeout=120):
    """Run ``python -m comparison.cli ARGS`` in a subprocess: the smoke test of the entry point."""
    return subprocess.run([sys.executable, "-m", "comparison.cli", *map(str, args)], cwd=cwd, capture_output=True,
                          text=True, timeout=timeout)


@pytest.fixture
def appendix_b():
    """The appendix-B plate."""
    return appendix_b_plate()
