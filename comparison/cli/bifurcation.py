"""``gelsheets bifurcation``: critical values of a scene parameter on the symmetric branch.

Usage::

    gelsheets bifurcation SCENE --parameter NAME --range A B [--json] [--tol T]
                                [--intervals N] [--mesh-check auto|finer|coarser|none] [--follow] [--figure FILE.png]

The symmetric state of the scene is followed by continuation across
``[A, B]`` and every sign change of a reflection class's lowest eigenvalue is
located to relative tolerance ``T`` (:func:`fem3d.bifurcation.locate_bifurcations`);
with ``--follow`` the branches born at the first critical point are followed across
the rest of the range (:func:`fem3d.bifurcation.follow_bifurcated_branches`);
``--figure`` draws the branch diagram with the reduced predictions
(:func:`comparison.atlasplot.branch_diagram`).
Values are in the parameter's SI unit (``thickness`` in m, ``chemical_potential``
in J/mol, ``bottom_modulus`` in Pa). Every input is checked before the first
solve; bad input exits with 2 and one line naming the option and its valid range.
"""


from platetheory.errors import ParameterError

from ..scene import BUILTIN_SCENES, resolve_scene, scene_hash
from .common import parse_real

__all__ = ["add_bifurcation", "run_bifurcation", "bifurcation_text", "DEFAULT_TOLERANCE"]

DEFAULT_TOLERANCE = 1e-3
"""Relative tolerance on a critical value of ``gelsheets bifurcation``."""

#: Mirrors :data:`fem3d.bifurcation.PARAMETERS`, so that the parser loads no finite-element code.
_PARAMETERS = ("alpha", "thickness", "aspect_ratio", "beta", "fibre_stiffness", "chemical_potential",
               "bottom_modulus")


def add_bifurcation(subparsers):
    """Register the ``bifurcation`` subcommand on ``subparsers`` (from ``ArgumentParser.add_subparsers``)."""
    p = subparsers.add_parser(
        "bifurcation", help="critical values of a scene parameter where the symmetric state changes stability",
        description="Follow the symmetric steady state of a scene (quarter model, no imperfection) across a "
                    "range of one parameter and locate every zero of the lowest eigenvalue of a reflection "
                    "class (SS, SA, AS, AA): the bifurcations of the symmetric branch.")
    p.add_argument("scene", metavar="SCENE",
                   help=f"scene TOML file, or a built-in scene name ({', '.join(BUILTIN_SCENES)})")
    p.add_argument("--parameter", required=True, metavar="NAME", help=f"one of {', '.join(_PARAMETERS)}")
    p.add_argument("--range", required=True, nargs=2, metavar=("A", "B"),
                   help="the parameter's range, A < B, in its SI unit")
    p.add_argument("--tol", metavar="T", default=None,
                   help=f"relative tolerance on each critical value, in [1e-6, 0.1] (default {DEFAULT_TOLERANCE:g})")
    p.add_argument("--intervals", metavar="N", default="6",
                   help="continuation intervals across the range, an integer in [1, 100] (default 6)")
    p.add_argument("--mesh-check", default="auto", metavar="auto|finer|coarser|none",
                   help="locate each crossing again on the next finer or coarser in-plane mesh level and add the "
                        "discretisation error bound to its error bar ('coarser' needs at least 12 per side; "
                        "default auto: coarser there, finer below; none: the error bar is the bracket only)")
    p.add_argument("--follow", action="store_true",
                   help="switch onto the branches born at the first critical point (both signs of its mode) "
                        "and follow them across the rest of the range")
    p.add_argument("--figure", metavar="FILE.png", default=None,
                   help="write the branch diagram (curvatures against the parameter, solid where stable, dashed "
                        "where not, critical points, reduced predictions) to this PNG")
    p.add_argument("--json", action="store_true", help="print the full result as JSON")
    p.set_defaults(run=run_bifurcation, text=bifurcation_text)
    return p


def _check_figure(path):
    """``path`` of ``--figure``: a ``.png`` in a writable directory (checked before any solve)."""
    import os

    from platetheory.files import writable_directory

    if path is None:
        return None
    if not path.lower().endswith(".png"):
        raise ParameterError("--figure", path, "a file name ending in .png")
    writable_directory(os.path.dirname(os.path.abspath(path)), "--figure", create=False, value=path)
    return path


def _arguments(args):
    """Validated ``(parameter, (A, B), tol, intervals)``."""
    if args.parameter not in _PARAMETERS:
        raise ParameterError("--parameter", args.parameter, f"one of {', '.join(_PARAMETERS)}")
    lo, hi = (parse_real("--range", v, "two finite reals A < B") for v in args.range)
    if not lo < hi:
        raise ParameterError("--range", " ".join(args.range), "two finite reals A < B")
    tol = DEFAULT_TOLERANCE if args.tol is None else parse_real("--tol", args.tol, "a real in [1e-06, 0.1]")
    if not 1e-6 <= tol <= 0.1:
        raise ParameterError("--tol", args.tol, "a real in [1e-06, 0.1]")
    try:
        intervals = int(args.intervals)
    except ValueError:
        raise ParameterError("--intervals", args.intervals, "an integer in [1, 100]") from None
    if not 1 <= intervals <= 100:
        raise ParameterError("--intervals", args.intervals, "an integer in [1, 100]")
    if args.mesh_check not in ("auto", "finer", "coarser", "none"):
        raise ParameterError("--mesh-check", args.mesh_check, "auto, finer, coarser or none")
    return args.parameter, (lo, hi), tol, intervals


def run_bifurcation(args):
    """Result of ``gelsheets bifurcation`` as a dict.

    Returns
    -------
    dict
        :meth:`fem3d.bifurcation.BifurcationResult.to_dict` (``parameter``, ``critical``,
        ``branches``, ``wall_time_s``, counters) plus ``scene`` and ``scene_sha256``.
    """
    parameter, bounds, tol, intervals = _arguments(args)
    figure = _check_figure(getattr(args, "figure", None))
    scene = resolve_scene(args.scene)

    import time

    from fem3d.bifurcation import check_parameter, follow_bifurcated_branches, locate_bifurcations, with_parameter

    try:
        check_parameter(scene.plate, parameter)
    except ParameterError as exc:
        raise ParameterError("--parameter", parameter, exc.valid) from None
    for value in bounds:
        try:
            with_parameter(scene.plate, scene.bath, parameter, value)
        except ParameterError as exc:
            raise ParameterError("--range", " ".join(args.range), exc.valid) from None
    try:
        result = locate_bifurcations(scene.plate, scene.bath, scene.mesh, parameter=parameter, bounds=bounds,
                                     tol=tol, intervals=intervals,
                                     mesh_check=None if args.mesh_check == "none" else args.mesh_check)
    except ParameterError as exc:
        if exc.name != "mesh_check":
            raise
        raise ParameterError("--mesh-check", args.mesh_check, exc.valid) from None
    if args.follow:
        t0 = time.perf_counter()
        result.bifurcated = follow_bifurcated_branches(result, scene.plate, scene.bath, scene.mesh, intervals=intervals)
        result.wall_time_s += time.perf_counter() - t0
    out = {"scene": args.scene, "scene_sha256": scene_hash(scene), **result.to_dict()}
    if figure is not None:
        from ..atlas import diagram_overlays
        from ..atlasplot import branch_diagram

        branch_diagram(figure, out, diagram_overlays(scene.plate, scene.bath, parameter, bounds),
                       title=f"{args.scene}: branches in {parameter} (solid: stable, dashed: unstable)")
        out["figure"] = figure
    return out


def bifurcation_text(r):
    """Human-readable summary of a :func:`run_bifurcation` result."""
    lo, hi = r["range"]
    lines = [f"scene       {r['scene']}  (sha256 {r['scene_sha256'][:12]})",
             f"parameter   {r['parameter']} in [{lo:g}, {hi:g}], symmetric branch, {r['elements_per_side']} per side, "
             f"{r['elements_per_layer']} per layer",
             f"result      {r['message']}"]
    for c in r["critical"]:
        s = c["state"]
        lines.append(f"critical    {r['parameter']} = {c['value']:.6g} +- {c['error']:.2g}  class {c['mode_class']} "
                     f"({c['mode_name']}); state kappa_1 {s['kappa_1']:.5g}, kappa_2 {s['kappa_2']:.5g} 1/m")
        check = c["mesh_check"]
        if check is not None:
            found = ("sign change not found: the error bar is the bracket only" if check["value"] is None else
                     f"{check['value']:.6g} +- {check['error']:.2g}, secant estimate moved by {check['change']:+.3g}; "
                     f"error bar = bracket {c['bracket_error']:.2g} + mesh {c['mesh_error']:.2g}")
            lines.append(f"            on {check['elements_per_side']} per side ({check['direction']}): {found}")
    if not r["critical"]:
        lines.append("critical    none: no reflection class changes sign in the range")
    for branch in r["branches"]:
        title = ("symmetric branch" if branch["kind"] == "symmetric" else
                 f"bifurcated branch, {branch['mode_class']} mode, sign {branch['sign']:+d}")
        lines.append(f"{title}: value  stable  negative by class  kappa_1  kappa_2 (1/m)  energy (J)")
        for p in branch["points"]:
            by = p["negative_directions_by_class"] or {"full": p["negative_directions"]}
            counts = " ".join(f"{k}{v}" for k, v in by.items())
            lines.append(f"            {p['value']:<10.5g} {'yes' if p['stable'] else 'no ':<4} {counts:<18} "
                         f"{p['kappa_1']:<8.5g} {p['kappa_2']:<8.5g} {p['energy']:.8g}")
    if r.get("figure"):
        lines.append(f"figure      {r['figure']}")
    lines.append(f"cost        {r['solves']} solves, {r['newton_iterations']} Newton iterations, "
                 f"{r['stability_time_s']:.3g} s stability, {r['wall_time_s']:.3g} s in all")
    return "\n".join(lines)
