"""Published checks of the plate solver that no one here wrote.

:func:`lenticular_disk_check` solves Mansfield's free lenticular disk (thickness
``t0 (1 - r^2/a^2)``, uniform natural curvature; closed forms in
:mod:`platetheory.mansfield`): the critical natural curvature at which the cap bifurcates,
and both principal curvatures of the nearly cylindrical shape at twice that curvature.
"""

import time
from dataclasses import dataclass

import numpy as np

from ..mansfield import mansfield_critical_curvature, mansfield_curvatures
from .branch import critical_point, follow_branch, switch_branch
from .mesh import quarter_mesh
from .section import isotropic_section, lenticular_profile
from .model import plate_model
from .solve import solve_plate

__all__ = ["LenticularDiskCheck", "lenticular_disk_check"]

# from the critical point to twice the closed-form critical curvature
POST_CRITICAL_STEPS = 8


@dataclass(frozen=True)
class LenticularDiskCheck:
    """The plate solver against Mansfield's closed forms on one mesh.

    Curvatures in 1/m; ``*_closed_form`` from :mod:`platetheory.mansfield`; the post-critical
    pair is at twice the closed-form critical curvature, larger first.
    """

    refinements: int
    dofs: int
    critical_curvature: float
    critical_closed_form: float
    post_critical_curvatures: tuple[float, float]
    post_critical_closed_form: tuple[float, float]
    solves: int
    wall_time_s: float

    @property
    def critical_error(self) -> float:
        """Relative error of the critical curvature."""
        return self.critical_curvature / self.critical_closed_form - 1

    @property
    def post_critical_errors(self) -> tuple[float, float]:
        """Relative errors of the two principal curvatures past the critical point."""
        (k1, k2), (c1, c2) = self.post_critical_curvatures, self.post_critical_closed_form
        return k1 / c1 - 1, k2 / c2 - 1


def lenticular_disk_check(refinements: int = 3, thickness: float = 0.01, radius: float = 1.0,
                          poisson_ratio: float = 0.3, young_modulus: float = 1.0,
                          kinematics: str = "von-karman") -> LenticularDiskCheck:
    """Solve Mansfield's disk and compare with the closed forms (FEniCS-Shells' case by default).

    The cap is followed from half the closed-form critical curvature; the critical point is
    where the symmetric class's lowest eigenvalue crosses zero; the branch is switched along
    that mode 5 % past it and followed to twice the closed-form critical curvature. The closed
    forms are von Kármán's (the default kinematics); the Koiter plate differs from them by the
    rotations it does not neglect, of the order of the slope squared.
    """
    t0 = time.perf_counter()
    closed = mansfield_critical_curvature(thickness, radius, poisson_ratio)
    section = isotropic_section(young_modulus, poisson_ratio, thickness, thickness_profile=lenticular_profile(radius))
    problem = plate_model(kinematics, quarter_mesh("disk", 2 * radius, 2 * radius, refinements), section)

    def family(k):
        return section.with_natural_curvature((k, k, 0.0))

    critical = critical_point(problem, family, 0.5 * closed, 1.5 * closed)
    below = solve_plate(problem.with_section(family(0.9 * critical.parameter)))
    start = 1.05 * critical.parameter
    past = problem.with_section(family(start))
    cap = solve_plate(past, start=below.dofs)
    switched = switch_branch(past, cap, critical.mode, 0.01 * radius)
    branch = follow_branch(problem, family, np.linspace(start, 2 * closed, POST_CRITICAL_STEPS + 1)[1:], switched)
    solves = critical.solves + 3 + len(branch)
    return LenticularDiskCheck(refinements, problem.size, critical.parameter, closed,
                               branch[-1].principal_curvatures,
                               mansfield_curvatures(2 * closed, thickness, radius, poisson_ratio),
                               solves, time.perf_counter() - t0)
