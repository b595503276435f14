"""``gelsheets solve``: 3D finite-element steady state of a scene.

Usage::

    gelsheets solve SCENE [--json] [--vtu FILE] [--imperfection EPS]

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

from fem3d.options import check_imperfection
from platetheory.errors import ParameterError
from platetheory.files import writable_directory

from ..scene import BUILTIN_SCENES, resolve_scene, scene_hash

__all__ = ["add_solve", "run_solve"]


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
    p = subparsers.add_parser(
        "solve", help="3D finite-element steady state of a scene file",
        description="Solve the steady swollen state of a layered gel plate with the 3D finite-element "
                    "model and report the centre curvatures (1/m), Gaussian curvature (1/m^2), "
                    "stability and volume ratios.")
    p.add_argument("scene", metavar="SCENE",
                   help=f"scene TOML file, or a built-in scene name ({', '.join(BUILTIN_SCENES)})")
    p.add_argument("--json", action="store_true", help="print the full result as JSON")
    p.add_argument("--vtu", metavar="FILE", default=None,
                   help="also write the deformed plate as a VTU file for ParaView (written atomically)")
    p.add_argument("--imperfection", metavar="EPS", default=None,
                   help="amplitude, in units of the plate width L2 and in [0, 1], of a cylindrical "
                        "imperfection seeded in the start, to find the stable branch past the "
                        "sphere-to-cylinder bifurcation (default 0; write --imperfection=EPS for EPS like 1e-3)")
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


def _check_vtu(path):
    """Raise unless ``path`` can be created or replaced; creates nothing."""
    if path is None:
        return
    valid = "a file path in an existing, writable directory"
    if not path or os.path.basename(path) == "" or os.path.isdir(path):
        raise ParameterError("--vtu", path, valid)
    writable_directory(os.path.dirname(os.path.abspath(path)), "--vtu", create=False, value=path)


def solve_text(r):
    """Human-readable summary of a :func:`run_solve` result."""
    verdict = "stable" if r["stable"] else "UNSTABLE"
    lines = [
        f"scene         {r['scene']}  (sha256 {r['scene_sha256'][:12]})",
        f"solve         converged in {r['newton_iterations']} Newton iterations, "
        f"{r['dofs']} DOFs, {r['wall_time_s']:.3g} s",
        f"kappa_1       {r['kappa_1']:.6g} 1/m   (along x)",
        f"kappa_2       {r['kappa_2']:.6g} 1/m   (along y)",
        f"K             {r['gaussian_curvature']:.6g} 1/m^2",
        f"stability     {verdict} ({r['negative_directions']} negative directions)",
        f"volume ratio  bottom {r['volume_ratio_bottom']:.6g}   top {r['volume_ratio_top']:.6g}",
    ]
    if r.get("vtu"):
        lines.append(f"vtu           written to {r['vtu']}")
    return "\n".join(lines)


def run_solve(args):
    """Run ``gelsheets solve`` for parsed arguments.

    Parameters
    ----------
    args : argparse.Namespace
        With ``scene``, ``json``, ``vtu`` and ``imperfection`` (see :func:`add_solve`).

    Returns
    -------
    dict
        ``SteadyState.to_dict()`` plus ``scene``, ``scene_sha256`` and ``vtu``.

    Raises
    ------
    platetheory.errors.GelsheetsError
        Bad input (before the solve), non-convergence, or a failed VTU write.
    """
    scene = resolve_scene(args.scene)
    eps = _imperfection(args.imperfection)
    _check_vtu(args.vtu)

    from fem3d import solve_steady_state

    result = solve_steady_state(scene.plate, scene.bath, mesh=scene.mesh, imperfection=eps)
    if args.vtu is not None:
        try:
            result.write_vtu(args.vtu)
        except OSError as exc:
            raise ParameterError("--vtu", args.vtu, f"a writable file path ({exc.strerror or exc})") from exc
    return {"scene": args.scene, "scene_sha256": scene_hash(scene), "vtu": args.vtu, **result.to_dict()}
