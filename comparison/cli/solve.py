"""``gelsheets solve``: 3D finite-element steady state of a scene.

Usage::

    gelsheets solve SCENE [--json] [--tol REL] [--symmetry auto|quarter|full]
                          [--imperfection EPS] [--vtu FILE] [--modes FILE]

Every FEM number comes with an error bar (:mod:`fem3d.accuracy`): a scene with
element counts is solved on that mesh and its error estimated from two coarser
probes; otherwise the mesh is refined until the estimated relative error of the
principal curvatures is below ``--tol`` (or the scene's ``[mesh] tolerance``,
default :data:`DEFAULT_TOLERANCE`). Stability is counted over every reflection
class of the full plate (:mod:`fem3d.stability`); with ``--imperfection`` an
unstable state is left along its lowest mode (:mod:`fem3d.branches`).

``SCENE`` is a scene TOML file (:mod:`comparison.scene`) or the name of a
built-in scene (``appendix_b``); an existing file of that name wins. Every
input is checked before the solve starts, including that the ``--vtu``
destination directory is writable, so a long solve is never wasted on a bad
argument.

Exit status: 0 for a converged solve, 2 for bad input, 1 for a failed solve
(non-convergence raises), with one line ``gelsheets: error: <message>`` on
stderr. The ``--vtu`` file is written before anything is printed, atomically.

:mod:`fem3d` is imported only once the input is valid, so the error paths stay fast.
"""

import os
import sys
import warnings

from fem3d.options import check_imperfection, check_tolerance
from platetheory.errors import ParameterError
from platetheory.files import writable_directory

from ..scene import BUILTIN_SCENES, resolve_scene, scene_hash

__all__ = ["add_solve", "run_solve", "DEFAULT_TOLERANCE"]

DEFAULT_TOLERANCE = 1e-2
"""Relative error of the principal curvatures ``gelsheets solve`` refines to by default."""


def add_solve(subparsers):
    """Register the ``solve`` subcommand.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        From ``ArgumentParser.add_subparsers``.

    Returns
    -------
    argparse.ArgumentParser
        The ``solve`` parser; :func:`run_solve` takes its parsed arguments.
    """
    from fem3d.options import SYMMETRIES

    p = subparsers.add_parser(
        "solve", help="3D finite-element steady state of a scene file, with error bars",
        description="Solve the steady swollen state of a layered gel plate with the 3D finite-element "
                    "model and report the centre curvature tensor (1/m) with estimated discretisation "
                    "errors, the Gaussian curvature (1/m^2), the stability over every mode of the full "
                    "plate, self-contact and volume ratios.")
    p.add_argument("scene", metavar="SCENE",
                   help=f"scene TOML file, or a built-in scene name ({', '.join(BUILTIN_SCENES)})")
    p.add_argument("--json", action="store_true", help="print the full result as JSON")
    p.add_argument("--tol", metavar="REL", default=None,
                   help=f"refine until the estimated relative error of the principal curvatures is below REL "
                        f"(in [1e-5, 0.5]; default the scene's [mesh] tolerance, else {DEFAULT_TOLERANCE:g}); "
                        "a scene that sets element counts is solved on its own mesh")
    p.add_argument("--symmetry", choices=SYMMETRIES, default=None,
                   help="quarter model where exact (auto, the default), quarter, or the full plate")
    p.add_argument("--vtu", metavar="FILE", default=None,
                   help="also write the deformed plate as a VTU file for ParaView (written atomically)")
    p.add_argument("--modes", metavar="FILE", default=None,
                   help="write the unstable mode shapes (or, for a stable state, the lowest mode of each "
                        "reflection class) as point fields of a VTU file")
    p.add_argument("--imperfection", metavar="EPS", default=None,
                   help="if the solved state is unstable, seed its lowest mode with this amplitude (units of "
                        "the plate width L2, in [0, 1]), solve both signs and keep the stable state of lowest "
                        "energy (default 0: report the state as solved; write --imperfection=EPS for EPS like 1e-3)")
    p.set_defaults(run=run_solve, text=solve_text)
    return p


def _imperfection(text):
    """``--imperfection`` as a float in [0, 1] (0 when absent)."""
    if text is None:
        return 0.0
    try:
        eps = float(text)
    except ValueError:
        raise ParameterError("--imperfection", text, "a finite real in [0, 1] (units of the plate width L2)") from None
    return check_imperfection("--imperfection", eps)


def _tolerance(text, scene):
    """``--tol`` (or the scene's, or the default) as a float in [1e-5, 0.5]."""
    if text is None:
        return scene.tolerance if scene.tolerance is not None else DEFAULT_TOLERANCE
    try:
        value = float(text)
    except ValueError:
        raise ParameterError("--tol", text, "a finite real in [1e-05, 0.5]") from None
    return check_tolerance("--tol", value)


def _check_output(path, option):
    """Raise unless ``path`` can be created or replaced; creates nothing."""
    if path is None:
        return
    valid = "a file path in an existing, writable directory"
    if not path or os.path.basename(path) == "" or os.path.isdir(path):
        raise ParameterError(option, path, valid)
    writable_directory(os.path.dirname(os.path.abspath(path)), option, create=False, value=path)


def _direction_labels(r):
    if r["curvature_alignment"] == "oblique":
        angle = r["principal_angle_deg"]
        return f"(principal, at {angle:+.1f} deg from x)", f"(principal, at {angle + 90:+.1f} deg from x)"
    if r["curvature_alignment"] == "umbilic":
        return "(umbilic: every direction)", "(umbilic: every direction)"
    return "(along x)", "(along y)"


def solve_text(r):
    """Human-readable summary of a :func:`run_solve` result."""
    est = r["error_estimate"]
    meshes = ", ".join(f"{m['elements_per_side']}x{m['elements_per_layer']}" for m in est["meshes"])
    how = (f"explicit mesh; error from probes {meshes}" if est["tolerance"] is None
           else f"refined to tol {est['tolerance']:g} ({'met' if est['met'] else 'NOT met'}); meshes solved {meshes}")
    l1, l2 = _direction_labels(r)
    by_class = r["negative_directions_by_class"]
    classes = "" if by_class is None else "  by class " + " ".join(f"{k} {v}" for k, v in by_class.items())
    verdict = "stable" if r["stable"] else "UNSTABLE"
    n = r["negative_directions"]
    lines = [
        f"scene         {r['scene']}  (sha256 {r['scene_sha256'][:12]})",
        f"mesh          {r['elements_per_side']} per side, {r['elements_per_layer']} per layer, {r['symmetry']} "
        f"model, {r['dofs']} DOFs; {how}",
        f"solve         {r['newton_iterations']} Newton iterations, {r['continuation_steps']} continuation steps, "
        f"{r['wall_time_s']:.3g} s in all",
        f"kappa_1       {r['kappa_1']:.6g} +- {r['kappa_1_error']:.2g} 1/m   {l1}",
        f"kappa_2       {r['kappa_2']:.6g} +- {r['kappa_2_error']:.2g} 1/m   {l2}",
        f"tensor        kappa_xx {r['kappa_xx']:.6g}  kappa_yy {r['kappa_yy']:.6g}  kappa_xy {r['kappa_xy']:.4g} 1/m",
        f"K             {r['gaussian_curvature']:.6g} +- {r['gaussian_curvature_error']:.2g} 1/m^2",
        f"stability     {verdict}: {n} negative direction{'' if n == 1 else 's'} of the full plate{classes}",
        f"volume ratio  bottom {r['volume_ratio_bottom']:.6g}   top {r['volume_ratio_top']:.6g}",
    ]
    if r["self_contact"]:
        lines.append(f"self-contact  YES: the sheet passes through itself by {r['self_contact_penetration']:.3g} m "
                     "(no contact in the model: this state is not physical)")
    if r.get("branch"):
        b = r["branch"]
        lines.append(f"branch        switched from the symmetric state along its {b['mode_class']} mode "
                     f"(eigenvalue {b['mode_eigenvalue']:.3g} Pa/m^2), {b['candidates']} candidates solved")
    for name in ("vtu", "modes"):
        if r.get(name):
            lines.append(f"{name:<13} written to {r[name]}")
    return "\n".join(lines)


def run_solve(args):
    """Run ``gelsheets solve`` for parsed arguments.

    Parameters
    ----------
    args : argparse.Namespace
        With ``scene``, ``json``, ``tol``, ``symmetry``, ``vtu``, ``modes`` and
        ``imperfection`` (see :func:`add_solve`).

    Returns
    -------
    dict
        :meth:`fem3d.accuracy.AccurateState.to_dict` (the state, ``<quantity>_error`` keys,
        ``error_estimate``) plus ``scene``, ``scene_sha256``, ``vtu``, ``modes``, ``branch``
        and ``warnings``.

    Raises
    ------
    platetheory.errors.GelsheetsError
        Bad input (before the solve), non-convergence, or a failed VTU write.
    """
    import dataclasses

    scene = resolve_scene(args.scene)
    eps = _imperfection(args.imperfection)
    tol = _tolerance(args.tol, scene)
    for path, option in ((args.vtu, "--vtu"), (args.modes, "--modes")):
        _check_output(path, option)
    mesh = scene.mesh if args.symmetry is None else dataclasses.replace(scene.mesh, symmetry=args.symmetry)

    from fem3d import MeshOptions
    from fem3d.accuracy import estimate_error, solve_to_tolerance
    from fem3d.branches import switch_branch

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        if scene.explicit_mesh:
            accurate = estimate_error(scene.plate, scene.bath, mesh)
        else:
            accurate = solve_to_tolerance(scene.plate, scene.bath, tol, mesh=mesh)
        branch = None
        if eps > 0 and not accurate.state.stable:
            switch = switch_branch(accurate.state, scene.plate, scene.bath, eps)
            if switch.switched:
                s = switch.selected
                on = MeshOptions(elements_per_side=s.elements_per_side, elements_per_layer=s.elements_per_layer,
                                 element=s.element, symmetry=s.symmetry)
                accurate = estimate_error(scene.plate, scene.bath, on, start=s.displacement_at)
                branch = {"mode_class": switch.mode_class, "mode_eigenvalue": switch.mode_eigenvalue,
                          "candidates": len(switch.candidates)}
    result = accurate.state
    for path, option, writer in ((args.vtu, "--vtu", "write_vtu"), (args.modes, "--modes", "write_modes")):
        if path is None:
            continue
        try:
            getattr(result, writer)(path)
        except OSError as exc:
            raise ParameterError(option, path, f"a writable file path ({exc.strerror or exc})") from exc
    messages = [str(w.message) for w in caught]
    for message in messages:
        if not args.json:
            print(f"gelsheets: warning: {message}", file=sys.stderr)
    return {"scene": args.scene, "scene_sha256": scene_hash(scene), "vtu": args.vtu, "modes": args.modes,
            "branch": branch, "warnings": messages, **accurate.to_dict()}
