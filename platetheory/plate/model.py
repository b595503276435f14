"""The contract of a plate model, and the models by name.

A plate model is an energy of a DOF vector on one quarter mesh, with its exact gradient and
Hessian; :func:`~platetheory.plate.solve.solve_plate`, the stability count and the branch
tools work on any object with these members.
"""

from typing import Protocol

import numpy as np
import skfem
from numpy.typing import NDArray
from scipy import sparse

from ..errors import ParameterError
from .koiter import KoiterPlate
from .section import PlateSection
from .vonkarman import VonKarmanPlate

__all__ = ["PlateModel", "KINEMATICS", "plate_model"]


class PlateModel(Protocol):
    """What the solvers need of a plate model (SI quantities of the quarter plate)."""

    mesh: skfem.MeshTri
    section: PlateSection
    size: int

    def with_section(self, section: PlateSection) -> "PlateModel":
        """The same mesh and bases with another section."""

    def energy(self, x: NDArray[np.float64]) -> float:
        """Elastic energy (J)."""

    def residual(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """Gradient of the energy."""

    def hessian(self, x: NDArray[np.float64]) -> sparse.csr_matrix:
        """Hessian of the energy, symmetric."""

    def mass(self) -> sparse.csr_matrix:
        """L2 mass matrix, the metric of the stability eigenproblem."""

    def cylinder(self, curvature: float) -> NDArray[np.float64]:
        """A start: the unstretched cylinder of ``curvature`` (1/m) bent about the y axis."""

    def transfer_from(self, other, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """A state of ``other`` (the same model on another mesh) projected onto this mesh."""

    def constraints(self, reflection_class: str) -> NDArray[np.int64]:
        """DOFs fixed at zero in a reflection class (cut lines and rigid motions)."""

    def deflection(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """The deflection at the mesh vertices (m)."""

    def measure(self, x: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
        """Centre curvature (3,), its plate average (3,) (1/m) and the largest rotation of the normal (rad)."""


KINEMATICS = ("koiter", "von-karman")
"""``"koiter"``: large rotations (:mod:`~platetheory.plate.koiter`); ``"von-karman"``: moderate
rotations (:mod:`~platetheory.plate.vonkarman`), the classical approximation."""


def plate_model(kinematics: str, mesh: skfem.MeshTri, section: PlateSection) -> PlateModel:
    """The plate model of the named kinematics on a quarter mesh."""
    if kinematics == "koiter":
        return KoiterPlate(mesh, section)
    if kinematics == "von-karman":
        return VonKarmanPlate(mesh, section)
    raise ParameterError("kinematics", kinematics, ", ".join(KINEMATICS))
