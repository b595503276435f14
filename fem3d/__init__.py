"""fem3d: a lean 3D finite-element model of the steady swollen state of layered gel plates.

Built on scikit-fem. The public entry point is :func:`solve_steady_state`.
"""
from .mesh import MeshOptions
from .newton import ConvergenceError
from .solve import SteadyState, solve_steady_state

__all__ = ["MeshOptions", "ConvergenceError", "SteadyState", "solve_steady_state"]
