"""The plate rung of the model hierarchy: a von Kármán plate solved by finite elements.

Between the reduced formulas of :mod:`platetheory` and the 3D model of :mod:`fem3d`: a plate
with a section's stretching and bending stiffness, natural strain and curvature, and a
thickness profile, on the quarter of a rectangle, disk or ellipse, by C1 Argyris
triangles for the deflection and quartic triangles for the in-plane displacement (von Kármán,
moderate rotations) or Argyris triangles for all three components of the mid-surface (Koiter,
large rotations). A free disk of an isotropic section reduces to its meridian
(:mod:`~platetheory.plate.axisymmetric`: 1D elements, and its modes of each wavenumber). This
subpackage imports scikit-fem; ``import platetheory`` does not import it.
"""
from .mesh import REFLECTION_CLASSES, class_constraints, quarter_mesh
from .section import PlateSection, isotropic_section, lenticular_profile, plane_stress_tensor
from .solve import ClassStability, PlateState, plate_stability, solve_plate
from .vonkarman import VonKarmanPlate
from .koiter import KoiterPlate
from .model import KINEMATICS, PlateModel, plate_model
from .branch import PlateCriticalPoint, critical_point, critical_points, follow_branch, switch_branch
from .gel import GelSection, gel_section
from .gelplate import GelPlateSolution, PlateLevel, solve_gel_plate
from .axisymmetric import (AXISYMMETRIC_KINEMATICS, AxisymmetricCriticalPoint, AxisymmetricDisk, AxisymmetricState,
                           ModeStability, axisymmetric_critical_point, gel_disk_critical_point, mode_stability,
                           solve_axisymmetric)

__all__ = ["REFLECTION_CLASSES", "quarter_mesh", "class_constraints",
           "PlateSection", "isotropic_section", "lenticular_profile", "plane_stress_tensor",
           "VonKarmanPlate", "KoiterPlate", "PlateModel", "KINEMATICS", "plate_model",
           "PlateState", "ClassStability", "solve_plate", "plate_stability",
           "PlateCriticalPoint", "critical_point", "critical_points", "follow_branch", "switch_branch",
           "GelSection", "gel_section", "GelPlateSolution", "PlateLevel", "solve_gel_plate",
           "AxisymmetricDisk", "AXISYMMETRIC_KINEMATICS", "AxisymmetricState", "ModeStability",
           "AxisymmetricCriticalPoint", "solve_axisymmetric", "mode_stability", "axisymmetric_critical_point",
           "gel_disk_critical_point"]
