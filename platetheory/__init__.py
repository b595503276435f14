"""platetheory: reduced (analytic) models of swelling gel plates."""
from .errors import GelsheetsError, NoSolutionError, ParameterError
from .models import Bath, GelLayer, LayeredPlate, bilayer

__all__ = ["GelsheetsError", "NoSolutionError", "ParameterError",
           "Bath", "GelLayer", "LayeredPlate", "bilayer"]
