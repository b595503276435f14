"""The stable-shape atlas: which shape a plate takes, from 3D with stability, next to every reduced threshold.

Three products, all computed through the sweep machinery (:func:`comparison.sweep.run_sweep`:
cache on disk, process pool or Dask, resumable):

- **Maps** (:class:`MapSpec`): the class of the lowest-energy *stable* state
  (:data:`SHAPE_CLASSES`) over ``alpha`` and a second parameter. Cells are
  adaptive (:class:`AdaptiveGrid`): a coarse grid first, then only the cells
  whose corners disagree are split, so the solves go where the picture needs
  them. The boundaries of the dome region are not guessed from cell colours:
  at a few values of the second parameter (*stations*) the symmetric branch is
  followed in ``alpha`` and its bifurcations located
  (:func:`fem3d.bifurcation.locate_bifurcations`); the critical values are
  joined into a curve. Every reduced threshold is drawn on the same axes.
- **The scaling test** of (3.14)/(3.15) (:func:`scaling_fits`): the critical
  dimensionless natural curvature against each reading's ``eps^2``, fitted
  through the origin.
- **The critical-value table** (:func:`critical_table`): for each plate family,
  the 3D critical ``alpha`` with its bracket, against every reduced formula.

A cell's state: the symmetric solve (quarter model, bent start); if it is
unstable, :func:`fem3d.branches.switch_branch` follows its lowest mode to the
stable state of lowest energy. Reduced thresholds come from
:mod:`platetheory.threshold` and :mod:`platetheory.ritz`; the natural curvature
is tabulated once per material in ``alpha`` (:func:`material_table`), using
that ``kappa_o h`` and every threshold's ``T S^2 / h`` do not depend on the
plate's lengths.

The package: :mod:`.config` (what is mapped), :mod:`.grid` (adaptive cells), :mod:`.cells` (the tasks),
:mod:`.reduced` (every reduced threshold), :mod:`.results` (typed results), :mod:`.build` (the driver),
:mod:`.plot` (figures, matplotlib) and :mod:`.page` (the report's section).
"""

from .config import (ATLAS_VERSION, SHAPE_CLASSES, NO_STABLE_STATE, DIAGONAL_ANGLE_DEG, RITZ_DISK_CONSTANT,
                     PREDICTIONS, shape_class, Axis, MapSpec, AtlasConfig, QUICK, FULL, ALPHA_AXIS, BOUNDARY_BOUNDS,
                     atlas_maps)
from .grid import AdaptiveGrid
from .cells import solve_cell, solve_boundary, solve_plate_boundary
from .reduced import MaterialTable, material_table, REDUCED_PARAMETERS, reduced_critical_values, diagram_overlays
from .results import (BoundaryStation, AtlasMap, ScalingFit, fit_through_origin, scaling_points, scaling_fits,
                      critical_table, stable_state_counts, AtlasResult, PLATE_MODEL)
from .build import HeadlineRow, headline_rows, build_atlas

__all__ = ["ATLAS_VERSION", "SHAPE_CLASSES", "NO_STABLE_STATE", "DIAGONAL_ANGLE_DEG", "RITZ_DISK_CONSTANT",
           "PREDICTIONS", "shape_class", "Axis", "MapSpec", "AtlasConfig", "QUICK", "FULL", "ALPHA_AXIS",
           "BOUNDARY_BOUNDS", "atlas_maps", "AdaptiveGrid", "solve_cell", "solve_boundary", "solve_plate_boundary",
           "MaterialTable",
           "material_table", "REDUCED_PARAMETERS", "reduced_critical_values", "diagram_overlays", "BoundaryStation",
           "AtlasMap", "ScalingFit", "fit_through_origin", "scaling_points", "scaling_fits", "critical_table",
           "stable_state_counts", "HeadlineRow", "headline_rows", "AtlasResult", "PLATE_MODEL", "build_atlas"]
