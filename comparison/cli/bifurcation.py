"""``gelsheets bifurcation``: critical values of a scene parameter on the symmetric branch.

Usage::

    gelsheets bifurcation SCENE --parameter NAME --range A B [--json] [--tol T]
                                [--intervals N] [--mesh-check auto|finer|coarser|none] [--follow] [--figure FILE.png]
                                [--model 3d|plate]

The arguments become one call of :func:`comparison.bifurcation.scene_bifurcations`,
whose result is rendered as text or JSON; with ``--model plate``, of
:func:`comparison.plate.plate_bifurcation` (the plate model's side-roll and twist crossings,
each with a bar from three nested meshes). Every input is checked before the
first solve; bad input exits with 2 and one line naming the option and its
valid range.
"""

from ..bifurcation import DEFAULT_INTERVALS, DEFAULT_TOLERANCE, MESH_CHECKS, PARAMETERS, scene_bifurcations
from ..scene import BUILTIN_SCENES, load_scene, scene_hash
from ..solve import MODELS
from .common import as_options, parse_real

__all__ = ["add_bifurcation", "run_bifurcation", "bifurcation_text"]

_FLAGS = {"parameter": "--parameter", "bounds": "--range", "tolerance": "--tol", "intervals": "--intervals",
          "mesh_check": "--mesh-check", "figure": "--figure"}
"""The option of each :func:`comparison.bifurcation.scene_bifurcations` parameter, for its error messages."""


def add_bifurcation(subparsers):
    """Register the ``bifurcation`` subcommand on ``subparsers`` (from ``ArgumentParser.add_subparsers``)."""
    p = subparsers.add_parser(
        "bifurcation", help="critical values of a scene parameter where the symmetric state changes stability",
        description="Follow the symmetric steady state of a scene (quarter model, no imperfection) across a "
                    "range of one parameter and locate every zero of the lowest eigenvalue of a reflection "
                    "class (SS, SA, AS, AA): the bifurcations of the symmetric branch.")
    p.add_argument("scene", metavar="SCENE",
                   help=f"scene TOML file, or a built-in scene name ({', '.join(BUILTIN_SCENES)})")
    p.add_argument("--parameter", required=True, metavar="NAME", help=f"one of {', '.join(PARAMETERS)}")
    p.add_argument("--range", required=True, nargs=2, metavar=("A", "B"),
                   help="the parameter's range, A < B, in its SI unit")
    p.add_argument("--tol", metavar="T", default=None,
                   help=f"relative tolerance on each critical value, in [1e-6, 0.1] (default {DEFAULT_TOLERANCE:g})")
    p.add_argument("--intervals", metavar="N", default=str(DEFAULT_INTERVALS),
                   help=f"continuation intervals across the range, an integer in [1, 100] (default {DEFAULT_INTERVALS})")
    p.add_argument("--mesh-check", default="auto", metavar="|".join(MESH_CHECKS),
                   help="locate each crossing again on the next finer or coarser in-plane mesh level and add the "
                        "discretisation error bound to its error bar ('coarser' needs at least 12 per side; "
                        "default auto: coarser there, finer below; none: the error bar is the bracket only)")
    p.add_argument("--follow", action="store_true",
                   help="switch onto the branches born at the first critical point (both signs of its mode) "
                        "and follow them across the rest of the range")
    p.add_argument("--figure", metavar="FILE.png", default=None,
                   help="write the branch diagram (curvatures against the parameter, solid where stable, dashed "
                        "where not, critical points, reduced predictions) to this PNG")
    p.add_argument("--model", choices=MODELS, default="3d",
                   help="3d (default): the finite-element model; plate: the plate model (Koiter plate of the drained "
                        "laminate; parameters that keep the dry planform: alpha, beta, thickness, bottom_modulus, "
                        "chemical_potential)")
    p.add_argument("--with-3d", action="store_true",
                   help="with --model plate: also locate the crossings in 3D and print the differences")
    p.add_argument("--json", action="store_true", help="print the full result as JSON")
    p.set_defaults(run=run_bifurcation, text=bifurcation_text)
    return p


def _intervals(text):
    try:
        return int(text)
    except ValueError:
        return text


def run_bifurcation(args):
    """Result of ``gelsheets bifurcation`` as a dict.

    Returns
    -------
    dict
        ``scene``, ``scene_sha256``, then :meth:`fem3d.bifurcation.BifurcationResult.to_dict`
        (``parameter``, ``critical``, ``branches``, ``wall_time_s``, counters) and ``figure``
        when one was drawn.
    """
    bounds = tuple(parse_real("--range", v, "two finite reals A < B") for v in args.range)
    tol = DEFAULT_TOLERANCE if args.tol is None else parse_real("--tol", args.tol, "a real in [1e-06, 0.1]")
    if getattr(args, "model", "3d") == "plate":
        return _run_plate(args, bounds, tol)
    if getattr(args, "with_3d", False):
        from platetheory.errors import ParameterError
        raise ParameterError("--with-3d", True, "only with --model plate")
    figure = getattr(args, "figure", None)
    with as_options(_FLAGS, {"bounds": " ".join(args.range), "tolerance": args.tol, "intervals": args.intervals}):
        scene = load_scene(args.scene)
        result = scene_bifurcations(scene, args.parameter, bounds, tolerance=tol, intervals=_intervals(args.intervals),
                                    mesh_check=args.mesh_check, follow=args.follow, figure=figure,
                                    title=f"{args.scene}: branches in {args.parameter} "
                                          "(solid: stable, dashed: unstable)")
    out = {"scene": args.scene, "scene_sha256": scene_hash(scene), **result.to_dict()}
    if figure is not None:
        out["figure"] = figure
    return out


def _run_plate(args, bounds, tol):
    """``gelsheets bifurcation --model plate``."""
    from platetheory.errors import ParameterError

    from ..plate import plate_bifurcation

    for option, value, default in (("--follow", args.follow, False), ("--figure", args.figure, None),
                                   ("--mesh-check", args.mesh_check, "auto")):
        if value != default:
            raise ParameterError(option, value, "not with --model plate (3D only)")
    intervals = parse_real("--intervals", args.intervals, "an integer in [1, 100]")
    if intervals != int(intervals) or not 1 <= intervals <= 100:
        raise ParameterError("--intervals", args.intervals, "an integer in [1, 100]")
    with as_options({**_FLAGS, "parameter": "--parameter"}, {"bounds": " ".join(args.range), "tolerance": args.tol}):
        scene = load_scene(args.scene)
        result = plate_bifurcation(scene, args.parameter, bounds, tolerance=tol, intervals=int(intervals),
                                   with_3d=args.with_3d)
    return {"scene": args.scene, "scene_sha256": scene_hash(scene), **result.to_dict()}


def plate_bifurcation_text(r):
    """Human-readable summary of a ``--model plate`` result."""
    lo, hi = r["range"]
    lines = [f"scene       {r['scene']}  (sha256 {r['scene_sha256'][:12]})",
             f"parameter   {r['parameter']} in [{lo:g}, {hi:g}], plate model ({r['kinematics']}), symmetric branch "
             f"followed from the stable end ({r['stable_end']})"]
    for c in r["critical"]:
        ladder = ", ".join(f"{lv['value']:.6g} ({lv['refinements']})" for lv in c["levels"])
        order = "no order" if c["order"] is None else f"order {c['order']:.2g}"
        lines.append(f"critical    {r['parameter']} = {c['value']:.6g} +- {c['error']:.2g}  class {c['mode_class']}"
                     f"{'  (first)' if c['mode_class'] == r['first'] else ''}; meshes {ladder}; {c['regime']}, {order}")
    a = r["axisymmetric"]
    if a is not None:
        lines.append(f"meridian    failed: {a['failed']}" if "failed" in a else
                     f"meridian    {r['parameter']} = {a['value']:.6g} +- {a['error']:.2g}  wavenumber 2 of the "
                     f"axisymmetric cap (1D, {a['levels'][-1]['elements']} elements), {a['wall_time_s']:.2g} s")
    if r["three_d"] is not None:
        t = r["three_d"]
        lines.append(f"3D          {r['parameter']} = {t['value']:.4g} +- {t['error']:.2g} class {t['mode_class']} "
                     f"(measured by the {t['source']}): plate {100 * t['difference']:+.2g} %, {t['verdict']}")
    if r["three_d_solve"] is not None:
        t = r["three_d_solve"]
        lines.append(f"3D solve    {t['wall_time_s']:.3g} s; plate against 3D:")
        for c in t["comparisons"]:
            if c["three_d"] is None:
                lines.append(f"  {c['mode_class']}  plate {c['plate']:.6g}   3D: no crossing in the range")
                continue
            lines.append(f"  {c['mode_class']}  plate {c['plate']:.6g} +- {c['plate_error']:.2g}   "
                         f"3D {c['three_d']:.6g} +- {c['three_d_error']:.2g}   {100 * c['difference']:+.3g} %  "
                         f"{c['verdict']}")
    lines.append(f"cost        {r['solves']} solves, {r['wall_time_s']:.3g} s in all")
    return "\n".join(lines)


def bifurcation_text(r):
    """Human-readable summary of a :func:`run_bifurcation` result."""
    if r.get("model") == "plate":
        return plate_bifurcation_text(r)
    lo, hi = r["range"]
    lines = [f"scene       {r['scene']}  (sha256 {r['scene_sha256'][:12]})",
             f"parameter   {r['parameter']} in [{lo:g}, {hi:g}], symmetric branch, {r['elements_per_side']} per side, "
             f"{r['elements_per_layer']} per layer",
             f"result      {r['message']}"]
    for c in r["critical"]:
        s = c["state"]
        lines.append(f"critical    {r['parameter']} = {c['value']:.6g} +- {c['error']:.2g}  class {c['mode_class']} "
                     f"({c['mode_name']}); state kappa_1 {s['kappa_1']:.5g}, kappa_2 {s['kappa_2']:.5g} 1/m")
        for check, part in ((c["mesh_check"], "mesh_error"), (c.get("thickness_check"), "thickness_error")):
            if check is None:
                continue
            found = ("sign change not found: no discretisation error in the bar" if check["value"] is None else
                     f"{check['value']:.6g} +- {check['error']:.2g}, secant estimate moved by {check['change']:+.3g}")
            lines.append(f"            on {check['elements_per_side']} per side, {check['elements_per_layer']} per layer "
                         f"({check['direction']}): {found}")
        if c["mesh_check"] is not None:
            parts = [f"bracket {c['bracket_error']:.2g}"] + [f"{name} {c[key]:.2g}" for name, key in
                                                            (("in-plane", "mesh_error"), ("thickness", "thickness_error"))
                                                            if c.get(key) is not None]
            lines.append(f"            error bar = {' + '.join(parts)}")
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
