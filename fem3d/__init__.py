"""fem3d: a lean 3D finite-element model of the steady swollen state of layered gel plates.

Built on scikit-fem. The public entry points are :func:`solve_steady_state` (one mesh) and
:func:`estimate_error` / :func:`solve_to_tolerance` (with error bars, an :class:`AccurateState`).
The solver is imported on first use, so ``from fem3d.options import
MeshOptions`` (what a scene parser needs) loads no finite-element code.
"""
import importlib

from .options import MeshOptions

__all__ = ["MeshOptions", "ConvergenceError", "SteadyState", "solve_steady_state", "AccurateState", "estimate_error",
           "solve_to_tolerance", "CurvatureSensitivity", "curvature_sensitivities"]

_LAZY = {"ConvergenceError": ".newton", "SteadyState": ".state", "solve_steady_state": ".solve",
         "AccurateState": ".accuracy", "estimate_error": ".accuracy", "solve_to_tolerance": ".accuracy",
         "CurvatureSensitivity": ".sensitivity", "curvature_sensitivities": ".sensitivity"}


def __getattr__(name):
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name], __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(__all__)
