"""comparison: the reduced theories side by side with the 3D model, one library call per job.

Each job of the ``gelsheets`` command is one call here, returning a typed result:

- read a scene: :func:`load_scene` (a file or a built-in name) -> :class:`~comparison.scene.Scene`;
- the threshold calculator: :func:`threshold_calculator` -> :class:`~comparison.calculator.ThresholdResult`;
- one 3D solve with error bars: :func:`solve_scene` -> :class:`~comparison.solve.SceneSolution`;
- the same scene with the plate model: :func:`solve_scene_plate` -> :class:`~comparison.plate.PlateSceneSolution`;
- bifurcations of the symmetric branch: :func:`scene_bifurcations` -> :class:`fem3d.bifurcation.BifurcationResult`;
- the stable-shape atlas: :func:`build_atlas` -> :class:`comparison.atlas.AtlasResult`;
- the report: :func:`build_report` -> :class:`comparison.report.ReportResult`;
- a plate that takes a target curvature: :func:`design` -> :class:`~comparison.inverse.Design`.

>>> import comparison
>>> scene = comparison.load_scene("appendix_b")
>>> scene.plate.width
0.01
>>> comparison.threshold_calculator(scene.plate, scene.bath, model="drained-timoshenko").regime
'spherical'

Every name is imported on first use, so ``import comparison`` (and the command
line's fast paths) loads neither matplotlib nor scikit-fem.
"""
import importlib

__all__ = ["Scene", "load_scene", "threshold_calculator", "ThresholdResult", "solve_scene", "SceneSolution",
           "solve_scene_plate", "PlateSceneSolution", "scene_bifurcations", "build_atlas", "build_report", "design",
           "Design"]

_LAZY = {"Scene": ".scene", "load_scene": ".scene", "threshold_calculator": ".calculator",
         "ThresholdResult": ".calculator", "solve_scene": ".solve", "SceneSolution": ".solve",
         "solve_scene_plate": ".plate", "PlateSceneSolution": ".plate",
         "scene_bifurcations": ".bifurcation", "build_atlas": ".atlas", "build_report": ".report",
         "design": ".inverse", "Design": ".inverse"}


def __getattr__(name):
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name], __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(__all__)
