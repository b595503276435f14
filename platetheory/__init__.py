"""platetheory: reduced (analytic) models of swelling gel plates.

Imports numpy and scipy only; :mod:`platetheory.symbolic` (sympy) is imported
explicitly by the tests and docs that need it.
"""
from .errors import GelsheetsError, NoSolutionError, ParameterError
from .models import PLANFORMS, Bath, GelLayer, LayeredPlate, bilayer
from .swelling import chemical_potential, fibre_free_swelling, free_swelling_stretch
from .mismatch import asymptotic_mismatch, directional_mismatch, swelling_mismatch
from .curvature import CURVATURE_MODELS, natural_curvature
from .shape import (shape_factor, shape_factor_disk, shape_factor_ellipse, shape_factor_polygon,
                    shape_factor_rectangle)
from .threshold import (BIFURCATION_CONSTANT, READINGS, bifurcation_curvature, critical_alpha,
                        critical_aspect_ratio, regime)
from .ritz import (RitzState, pitchfork_curvature, ritz_curvatures, stretching_coefficient_disk,
                   stretching_coefficient_rectangle)

__all__ = ["GelsheetsError", "NoSolutionError", "ParameterError",
           "Bath", "GelLayer", "LayeredPlate", "PLANFORMS", "bilayer",
           "chemical_potential", "free_swelling_stretch", "fibre_free_swelling",
           "swelling_mismatch", "asymptotic_mismatch", "directional_mismatch",
           "CURVATURE_MODELS", "natural_curvature",
           "shape_factor", "shape_factor_rectangle", "shape_factor_disk", "shape_factor_ellipse",
           "shape_factor_polygon",
           "BIFURCATION_CONSTANT", "READINGS", "bifurcation_curvature", "regime", "critical_alpha",
           "critical_aspect_ratio",
           "RitzState", "ritz_curvatures", "pitchfork_curvature", "stretching_coefficient_rectangle",
           "stretching_coefficient_disk"]
