"""Inverse design: from a target curvature to a plate that takes it, verified in 3D.

:func:`design` takes a base scene, a :class:`CurvatureTarget` (the larger principal curvature
``kappa_1`` along an axis or at an angle, optionally the smaller one) and the free variables with their
bounds (:class:`FreeVariable`, any of :data:`DESIGN_PARAMETERS`), and returns a :class:`Design`:

1. **Reduced first** (:mod:`comparison.inverse.reduced`). The reduced plate (the Ritz plate of the
   swollen laminate, or the directional strip of a plate with fibres) is inverted by bounded least
   squares over the free variables: milliseconds a try. The design must sit on the stable side of the
   Ritz pitchfork with a margin of :data:`REDUCED_MARGIN`. A target the reduced model can reach only
   on the other side, or not within the bounds, is refused (:class:`InfeasibleDesign`, naming the
   bound or the limit), as is a saddle, or a roll off the axes, of a plate without fibres.
2. **Then 3D** (:mod:`comparison.inverse.correction`). The design is solved in 3D
   (:func:`comparison.solve.solve_scene`, with error bars) and corrected by Gauss-Newton steps on the
   free variables, the Jacobian of the curvature tensor from the adjoint of the equilibrium
   (:func:`fem3d.sensitivity.curvature_sensitivities`: one solve with the factorised tangent per
   component of the tensor, whatever the number of variables), each step held inside the bounds and
   to :data:`MAX_RELATIVE_STEP` of each variable's range. A plate with a preferred direction (a
   rectangle, fibres) matches the tensor's components along and across the target's direction, and
   no twist between them; a square or a disk of isotropic layers its principal curvatures. It stops
   when the 3D curvature meets the target within the tolerance with its error bar included and its error
   alone is within :data:`CENTRED` of it.
3. **Verified and judged.** The final state's stability in every reflection class and its
   self-contact; the change of ``kappa_1`` for +-5 % in each layer's modulus and Flory parameter and
   for a poorer bath, from the same adjoint derivatives (:class:`RobustnessRow`); the margin from the
   3D threshold along the free variable that moves ``kappa_1`` most, the critical point of the
   symmetric branch located by :func:`comparison.bifurcation.scene_bifurcations` between the design
   and that variable's bound (:class:`ThresholdMargin`; a plate with fibres has no threshold).
"""

from .correction import (CENTRED, IMPERFECTION, MARGIN_ELEMENTS_PER_SIDE, MAX_ITERATIONS, MAX_RELATIVE_STEP,
                         POTENTIAL_CHANGE, ROBUSTNESS_CHANGE, design)
from .problem import (DESIGN_PARAMETERS, CurvatureTarget, Design, DesignStep, FreeVariable, InfeasibleDesign,
                      ReducedDesign, RobustnessRow, ThresholdMargin)
from .reduced import REDUCED_MARGIN, reduced_design

__all__ = ["CurvatureTarget", "FreeVariable", "ReducedDesign", "DesignStep", "RobustnessRow", "Design",
           "InfeasibleDesign", "design", "reduced_design", "DESIGN_PARAMETERS", "REDUCED_MARGIN", "CENTRED",
           "MAX_ITERATIONS", "MAX_RELATIVE_STEP", "ROBUSTNESS_CHANGE", "POTENTIAL_CHANGE", "IMPERFECTION",
           "ThresholdMargin", "MARGIN_ELEMENTS_PER_SIDE"]
