"""``gelsheets solve``: 3D finite-element steady state of a scene.

Usage::

    gelsheets solve SCENE [--json] [--quiet] [--tol REL] [--symmetry auto|quarter|full]
                          [--imperfection EPS] [--switch lowest|all] [--vtu FILE]
                          [--vtu-reference deformed|dry]
                          [--modes FILE] [--model 3d|plate [--with-3d]]

The arguments become one call of :func:`comparison.solve.solve_scene` (the
error bars, the refinement to ``--tol``, the stability verdict, the branch
switch of ``--imperfection`` and the reduced predictions are described there),
and its :class:`~comparison.solve.SceneSolution` is rendered as text or JSON.
With ``--model plate`` the scene is solved with the plate model instead
(:func:`comparison.plate.solve_scene_plate`; ``--with-3d`` adds the 3D solve and the
difference), with the same JSON keys for the curvatures, their bars and the stability.

``SCENE`` is a scene TOML file (:mod:`comparison.scene`) or the name of a
built-in scene (``appendix_b``); an existing file of that name wins. Every
input is checked before the solve starts, including that the ``--vtu``
destination directory is writable, so a long solve is never wasted on a bad
argument; the library's errors, which name its parameters, are reported with
this command's options. A solve that takes more than :data:`PROGRESS_DELAY_S`
shows its Newton iterations on stderr (``--quiet`` silences them; stdout holds
only the answer).

Exit status: 0 for a converged solve, 2 for bad input, 1 for a failed solve
(non-convergence raises), with one line ``gelsheets: error: <message>`` on
stderr. The ``--vtu`` file is written before anything is printed, atomically.
"""

import os
import sys
import textwrap
import time

from platetheory.errors import ParameterError
from platetheory.files import writable_directory

from ..scene import BUILTIN_SCENES, load_scene, scene_hash
from ..solve import DEFAULT_TOLERANCE, MODELS, REMEDY_IMPERFECTION, SYMMETRIES, ReducedPredictions, solve_scene
from .common import as_options, parse_real

__all__ = ["add_solve", "run_solve", "solve_text", "PROGRESS_DELAY_S", "SolveProgress"]

PROGRESS_DELAY_S = 2.0
"""Seconds of solving after which the Newton progress appears on stderr."""

_FLAGS = {"tolerance": "--tol", "symmetry": "--symmetry", "imperfection": "--imperfection",
          "switch_modes": "--switch"}
"""The option of each :func:`comparison.solve.solve_scene` parameter, for its error messages."""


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
        "solve", help="3D finite-element steady state of a scene file, with error bars",
        description="Solve the steady swollen state of a layered gel plate with the 3D finite-element "
                    "model and report the centre curvature tensor (1/m) with estimated discretisation "
                    "errors, the Gaussian curvature (1/m^2), the shape class, the stability over every mode "
                    "of the full plate, self-contact and volume ratios, followed by the reduced models' "
                    "predictions for the same plate and their differences from the FEM.")
    p.add_argument("scene", metavar="SCENE",
                   help=f"scene TOML file, or a built-in scene name ({', '.join(BUILTIN_SCENES)})")
    p.add_argument("--json", action="store_true", help="print the full result as JSON")
    p.add_argument("--quiet", action="store_true",
                   help=f"no progress line on stderr (shown for solves longer than {PROGRESS_DELAY_S:g} s)")
    p.add_argument("--tol", metavar="REL", default=None,
                   help=f"refine until the estimated relative error of the principal curvatures is below REL "
                        f"(in [1e-5, 0.5]; default the scene's [mesh] tolerance, else {DEFAULT_TOLERANCE:g}); "
                        "a scene that sets element counts is solved on its own mesh")
    p.add_argument("--symmetry", choices=SYMMETRIES, default=None,
                   help="quarter model where exact (auto, the default), quarter, or the full plate")
    p.add_argument("--vtu", metavar="FILE", default=None,
                   help="also write the whole plate (a quarter model reflected) as a VTU file for ParaView, "
                        "at its deformed positions (written atomically)")
    p.add_argument("--vtu-reference", choices=("deformed", "dry"), default="deformed",
                   help="coordinates of the --vtu and --modes points: deformed (default: ParaView shows the "
                        "shape as it opens) or the dry mesh (then Warp By Vector on 'displacement')")
    p.add_argument("--modes", metavar="FILE", default=None,
                   help="write the unstable mode shapes (or, for a stable state, the lowest mode of each "
                        "reflection class) as point fields of a VTU file")
    p.add_argument("--imperfection", metavar="EPS", default=None,
                   help="if the solved state is unstable, seed its lowest mode with this amplitude (units of "
                        "the plate width L2, in [0, 1]), solve both signs and keep the stable state of lowest "
                        "energy (default 0: report the state as solved; write --imperfection=EPS for EPS like 1e-3)")
    p.add_argument("--switch", choices=("lowest", "all"), default="lowest",
                   help="with --imperfection: follow the lowest negative mode (default) or every one, and "
                        "compare the states found in energy (all: a full-plate solve per mode that breaks the "
                        "quarter model's symmetry)")
    p.add_argument("--model", choices=MODELS, default="3d",
                   help="3d (default): the finite-element model of the layered plate; plate: the plate model "
                        "(a Koiter plate of the drained laminate, error bars from three nested meshes)")
    p.add_argument("--with-3d", action="store_true",
                   help="with --model plate: also solve in 3D and print the difference of every curvature")
    p.set_defaults(run=run_solve, text=solve_text)
    return p


_NOT_FOR_PLATE = (("--vtu", "vtu", None), ("--modes", "modes", None), ("--imperfection", "imperfection", None),
                  ("--symmetry", "symmetry", None), ("--switch", "switch", "lowest"))
"""The 3D options the plate model takes no part in, with their defaults."""


def _check_output(path, option):
    """Raise unless ``path`` can be created or replaced; creates nothing."""
    if path is None:
        return
    valid = "a file path in an existing, writable directory"
    if not path or os.path.basename(path) == "" or os.path.isdir(path):
        raise ParameterError(option, path, valid)
    writable_directory(os.path.dirname(os.path.abspath(path)), option, create=False, value=path)


def _relative(value, reference):
    return f"{100 * (value / reference - 1):+.2g} %" if reference else "n/a"


class SolveProgress:
    r"""Newton progress on a stream, once a solve has run for ``delay`` seconds.

    A callable for the ``progress`` hook of :func:`fem3d.accuracy.solve_to_tolerance`
    (:class:`fem3d.newton.NewtonProgress` and :class:`fem3d.accuracy.StageProgress`):
    on a terminal one line rewritten in place (``\r``), otherwise one plain line per
    Newton iteration; :meth:`close` clears the terminal line. ``delay`` defaults to
    :data:`PROGRESS_DELAY_S`.

    Examples
    --------
    >>> import io
    >>> from fem3d.newton import NewtonProgress
    >>> clock = iter([0.0, 1.0, 3.0]).__next__
    >>> out = io.StringIO()
    >>> progress = SolveProgress(out, delay=2.0, clock=clock)
    >>> progress(NewtonProgress(1, 1e-3, -0.5, "12x1 reported"))   # at 1 s: nothing yet
    >>> progress(NewtonProgress(2, 4e-6, -0.5, "12x1 reported"))
    >>> out.getvalue()
    'gelsheets: solving 12x1 reported: Newton iteration 2, residual 4.00e-06, 3 s elapsed\n'
    """

    def __init__(self, stream, delay=None, clock=time.perf_counter):
        self.stream, self.clock = stream, clock
        self.delay = PROGRESS_DELAY_S if delay is None else delay
        self.start = clock()
        self.tty = bool(getattr(stream, "isatty", lambda: False)())
        self.width = 0

    def __call__(self, info):
        elapsed = self.clock() - self.start
        if elapsed < self.delay:
            return
        where = f" {info.context}" if info.context else ""
        if hasattr(info, "stage"):
            line = f"gelsheets: {info.stage}{where}, {elapsed:.0f} s elapsed"
        else:
            line = (f"gelsheets: solving{where}: Newton iteration {info.iteration}, residual {info.residual:.2e}, "
                    f"{elapsed:.0f} s elapsed")
        if self.tty:
            self.stream.write("\r" + line.ljust(self.width))
            self.width = max(self.width, len(line))
        else:
            self.stream.write(line + "\n")
        self.stream.flush()

    def close(self):
        """Clear the rewritten line of a terminal (plain lines stay)."""
        if self.tty and self.width:
            self.stream.write("\r" + " " * self.width + "\r")
            self.stream.flush()


def _direction_labels(r):
    if r["curvature_alignment"] == "oblique":
        angle = r["principal_angle_deg"]
        return f"(principal, at {angle:+.1f} deg from x)", f"(principal, at {angle + 90:+.1f} deg from x)"
    if r["curvature_alignment"] == "umbilic":
        return "(umbilic: every direction)", "(umbilic: every direction)"
    return "(along x)", "(along y)"


def _count(n, word, plural=None):
    """``"1 Newton iteration"``, ``"2 Newton iterations"``."""
    return f"{n} {word if n == 1 else plural or word + 's'}"


def _scene_lines(scene):
    """The plate, its layers and the bath of a scene dict."""
    plate, bath = scene["plate"], scene["bath"]
    if "diameter" in plate:
        outline, width = f"disk D {plate['diameter']:.4g} m", plate["diameter"]
    else:
        shape = f"{plate['shape']} " if "shape" in plate else ""
        outline, width = f"{shape}L1 {plate['length']:.4g} m x L2 {plate['width']:.4g} m", plate["width"]
    lines = [f"plate         {outline}, h {plate['thickness']:.4g} m "
             f"(L2/h {width / plate['thickness']:.3g}); {_count(len(scene['layer']), 'layer')}, "
             "bottom first"]
    for i, layer in enumerate(scene["layer"]):
        fibres = ""
        if "fibre_direction" in layer:
            e = ", ".join(f"{c:g}" for c in layer["fibre_direction"])
            fibres = f", fibres along ({e}) with gamma {layer['fibre_stiffness']:g}"
        lines.append(f"  layer {i}     G {layer['shear_modulus']:.4g} Pa, chi {layer['chi']:g}, thickness fraction "
                     f"{layer['thickness_fraction']:g} ({layer['thickness_fraction'] * plate['thickness']:.3g} m)"
                     f"{fibres}")
    lines.append(f"bath          T {bath['temperature']:g} K, mu_e {bath['chemical_potential']:g} J/mol, "
                 f"Omega {bath['molar_volume']:g} m^3/mol")
    return lines


def _input_lines(inputs):
    lines = _scene_lines(inputs["scene"])
    mesh = inputs["scene"]["mesh"]
    if "elements_per_side" in mesh:
        request = f"the scene's mesh, {mesh['elements_per_side']} per side, {mesh['elements_per_layer']} per layer"
    else:
        request = f"refine to relative error {inputs['tolerance']:g}"
    seeded = f", --imperfection={inputs['imperfection']:g}" if inputs["imperfection"] else ""
    lines.append(f"request       {request}, {mesh['element']} elements, symmetry {inputs['symmetry']}{seeded}")
    return lines


def _unresolved(row):
    """``"unresolved (<FEM values +- bars>)"`` for a row the FEM error bars do not decide, else None."""
    from ..tables import UNRESOLVED, is_unresolved

    return f"unresolved ({row.note[len(UNRESOLVED):].split('; ')[0]})" if is_unresolved(row) else None


def _verdict(row):
    """A categorical row's verdict: "agrees", "DIFFERS" or "unresolved (...)"."""
    return _unresolved(row) or ("agrees" if row.agrees else "DIFFERS")


def _difference(row):
    unresolved = _unresolved(row)
    if unresolved:
        return unresolved
    if row.relative_difference is not None:
        return f"{100 * row.relative_difference:+.1f} %"
    from ..tables import BOTH_FLAT, FEM_FLAT

    # Flat values are compared absolutely (comparison.tables): the row's note says which case.
    if row.note.startswith(BOTH_FLAT):
        return "flat: agrees"
    if row.note.startswith(FEM_FLAT):
        return "flat: DIFFERS"
    return "n/a"


def _cell(row):
    if isinstance(row.reduced, str):
        return f"{row.reduced}: {_verdict(row)}"
    if row.relative_difference is None:
        return _difference(row)
    return f"{row.reduced:.4g} " + (_unresolved(row) or f"({_difference(row)})")


def _fem_cell(row):
    return f"{row.fem}" if isinstance(row.fem, str) else f"{row.fem:.4g}"


_TITLES = {"natural": "natural curvature",
           "ritz-rectangle": "Ritz rectangle, uniform curvatures (kappa_o nonlinear-drained-plate, nu 1/2)",
           "threshold": "threshold verdict: kappa_o against the bifurcation curvature kappa_ob",
           "mismatch": "layer mismatch delta (FEM: (J_top/J_bottom)^(1/3) of the bonded layers)"}
_UNITS = {"K": " (1/m^2)", "delta": "", "regime": "", "branch": ""}


def _reduced_lines(reduced, fem_label):
    """The reduced predictions by model family: a FEM row, then one row per model."""
    lines = ["reduced       the reduced models for this plate; difference = (reduced - |FEM|) / |FEM|"]
    lines += textwrap.wrap(reduced.sign_convention, 110, initial_indent=" " * 14, subsequent_indent=" " * 14)
    groups = {}
    for row in reduced.rows:
        family, _, name = row.model.partition("/")
        groups.setdefault(family, {}).setdefault(name, []).append(row)
    w = 26
    for family, models in groups.items():
        first = next(iter(models.values()))
        columns = [f"{row.quantity}{_UNITS.get(row.quantity.strip('|'), ' (1/m)')}" for row in first]
        if family == "natural":
            # every compared FEM magnitude meets the same kappa_o: one value, a difference per column
            lines.append(f"  {_TITLES[family]:<{w + 2}}{'kappa_o (1/m)':<16}"
                         + "".join(f"{c:<16}" for c in columns).rstrip())
            lines.append(f"    {'FEM magnitudes':<{w}}{'':<16}"
                         + "".join(f"{_fem_cell(r):<16}" for r in first).rstrip())
            for name, rows in models.items():
                lines.append(f"    {name:<{w}}{rows[0].reduced:<16.4g}"
                             + "".join(f"{_difference(r) + ' ':<16}" for r in rows).rstrip())
        elif family in ("threshold", "mismatch"):
            lines.append(f"  {_TITLES.get(family, family)}")
            if family == "threshold":
                lines.append(f"    {'FEM':<{w}}{fem_label}")
            for name, rows in models.items():
                for row in rows:
                    if family == "threshold":
                        cell = f"{_cell(row)}; {row.note}"
                    elif isinstance(row.reduced, str):  # a predicted sign (fibres)
                        note = row.note.split("; ", 1)[-1] if _unresolved(row) else row.note
                        cell = f"{row.quantity} {row.reduced}, FEM {row.fem}: {_verdict(row)}; {note}"
                    else:
                        cell = f"{row.reduced:.4g} vs {row.fem:.4g} " + (_unresolved(row) or f"({_difference(row)})")
                    lines.append(f"    {name:<{w}}{cell}")
        else:
            lines.append(f"  {_TITLES.get(family, family)}")
            lines.append(f"    {'':<{w}}" + "".join(f"{c:<20}" for c in columns).rstrip())
            lines.append(f"    {'FEM':<{w}}" + "".join(f"{_fem_cell(r):<20}" for r in first).rstrip())
            for name, rows in models.items():
                label = f"{name} lengths" if family == "ritz-rectangle" else name
                lines.append(f"    {label:<{w}}" + "".join(f"{_cell(r) + ' ':<20}" for r in rows).rstrip())
    for reason in reduced.not_applicable:
        lines.append(f"  not applicable: {reason}")
    return lines


def _hint(r):
    """What an unstable state means, and the command that follows its lowest mode."""
    classes = ("; classes: S or A = symmetric or antisymmetric about x = 0 (first letter), then y = 0 (second)"
               if r["negative_directions_by_class"] else "")
    text = ("this state is a saddle of the energy, not a minimum: along each negative direction the energy "
            f"falls, so the plate will not stay here{classes}. ")
    eps = r["inputs"]["imperfection"]
    if eps:
        text += f"Seeding with --imperfection={eps:g} did not reach a stable state; rerun with a larger amplitude:"
    else:
        text += f"Rerun with --imperfection={_amplitude(REMEDY_IMPERFECTION)} to follow the lowest mode to a stable " \
                "state:"
    lines = textwrap.wrap(text, 110, initial_indent="hint          ", subsequent_indent=" " * 14)
    if r.get("rerun"):
        lines.append(" " * 14 + r["rerun"])
    return lines


def _viewing(r):
    dry = r["inputs"]["vtu_reference"] == "dry"
    how = ("dry mesh: in ParaView apply Warp By Vector on 'displacement' to see the shape" if dry else
           "whole plate at its deformed positions: open it in ParaView as it is")
    lines = []
    if r.get("vtu"):
        lines.append(f"vtu           {r['vtu']}: {how}; colour by 'J' (volume ratio) or 'layer'")
    if r.get("modes"):
        lines.append(f"modes         {r['modes']}: point fields mode_<class>_<i>; Warp By Vector on one, with a "
                     "scale factor, shows that mode")
    return lines


_MIXED = ", mixed element (F-bar on a linear J per element: nearly incompressible layers)"


def _run_plate(args, scene, tol):
    """``gelsheets solve --model plate``: the plate model's answer as a dict of :func:`run_solve`'s keys."""
    from ..plate import solve_scene_plate

    for option, name, default in _NOT_FOR_PLATE:
        if getattr(args, name) != default:
            raise ParameterError(option, getattr(args, name), "not with --model plate (3D only)")
    with as_options({"tolerance": "--tol"}, {"tolerance": args.tol}):
        solution = solve_scene_plate(scene, tolerance=tol, with_3d=args.with_3d)
    if not args.json:
        for message in solution.solution.warnings:
            print(f"gelsheets: warning: {message}", file=sys.stderr)
    return {"scene": args.scene, "scene_sha256": scene_hash(scene), **solution.to_dict()}


def plate_text(r):
    """Human-readable summary of a ``--model plate`` result."""
    p, est = r["plate"], r["error_estimate"]
    ladder = ", ".join(f"{lv['refinements']} ({lv['dofs']:,} DOFs)" for lv in p["levels"])
    by_class = ", ".join(f"{k} {v}" for k, v in r["negative_directions_by_class"].items())
    lines = [
        f"scene         {r['scene']}  (sha256 {r['scene_sha256'][:12]})",
        *_scene_lines(r["inputs"]["scene"]),
        f"model         plate ({p['kinematics']} kinematics, drained laminate, natural curvature "
        f"{p['natural_curvature']:.5g} 1/m by {p['curvature_model']}); swollen planform "
        f"{p['swollen_length']:.4g} x {p['swollen_width']:.4g} m (stretch {p['reference_stretch']:.4f})",
        f"mesh          quarter {p['planform']}, refinements {ladder}; tol {est['tolerance']:g} "
        f"({'met' if est['met'] else 'NOT met'}); {r['wall_time_s']:.3g} s in all",
        f"kappa_1       {r['kappa_1']:.6g} +- {r['kappa_1_error']:.2g} 1/m",
        f"kappa_2       {r['kappa_2']:.6g} +- {r['kappa_2_error']:.2g} 1/m",
        f"tensor        kappa_xx {r['kappa_xx']:.6g}  kappa_yy {r['kappa_yy']:.6g}  kappa_xy {r['kappa_xy']:.4g} 1/m",
        f"K             {r['gaussian_curvature']:.6g} +- {r['gaussian_curvature_error']:.2g} 1/m^2",
        f"shape         {r['shape_class']}; largest rotation of the normal {p['max_rotation']:.3g} rad"
        + ("; reached by a switch along the symmetric class's lowest mode" if p["switched"] else ""),
        f"stability     {'stable' if r['stable'] else 'UNSTABLE'}: by class {by_class}",
    ]
    if r["three_d"] is not None:
        t = r["three_d"]
        lines.append(f"3D            {t['elements_per_side']}x{t['elements_per_layer']}, {t['dofs']:,} DOFs, "
                     f"{t['wall_time_s']:.3g} s; plate against 3D:")
        lines += [f"  {c['quantity']:<19} plate {c['plate']:.6g} +- {c['plate_error']:.2g}   3D {c['three_d']:.6g} +- "
                  f"{c['three_d_error']:.2g}   {100 * c['difference']:+.3g} %  {c['verdict']}"
                  for c in t["comparisons"]]
    return "\n".join(lines)


def solve_text(r):
    """Human-readable summary of a :func:`run_solve` result."""
    if r.get("model") == "plate":
        return plate_text(r)
    est = r["error_estimate"]
    meshes = ", ".join(f"{m['elements_per_side']}x{m['elements_per_layer']}" for m in est["meshes"])
    how = (f"explicit mesh; error from probes {meshes}" if est["tolerance"] is None
           else f"refined to tol {est['tolerance']:g} ({'met' if est['met'] else 'NOT met'}); meshes solved {meshes}")
    l1, l2 = _direction_labels(r)
    by_class = r["negative_directions_by_class"]
    classes = "" if by_class is None else "; by class " + ", ".join(f"{k} {v}" for k, v in by_class.items())
    verdict = "stable" if r["stable"] else "UNSTABLE"
    n = r["negative_directions"]
    lines = [
        f"scene         {r['scene']}  (sha256 {r['scene_sha256'][:12]})",
        *_input_lines(r["inputs"]),
        f"mesh          {r['elements_per_side']} per side, {r['elements_per_layer']} per layer, {r['symmetry']} "
        f"model, {r['dofs']} DOFs{_MIXED if r.get('formulation') == 'mixed' else ''}; {how}",
        f"solve         {_count(r['newton_iterations'], 'Newton iteration')}, "
        f"{_count(r['continuation_steps'], 'continuation step')}, {r['wall_time_s']:.3g} s in all",
        f"kappa_1       {r['kappa_1']:.6g} +- {r['kappa_1_error']:.2g} 1/m   {l1}",
        f"kappa_2       {r['kappa_2']:.6g} +- {r['kappa_2_error']:.2g} 1/m   {l2}",
        f"tensor        kappa_xx {r['kappa_xx']:.6g}  kappa_yy {r['kappa_yy']:.6g}  kappa_xy {r['kappa_xy']:.4g} 1/m",
        f"K             {r['gaussian_curvature']:.6g} +- {r['gaussian_curvature_error']:.2g} 1/m^2"
        + (f"   (fit spread {r['curvature_fit_spread']:.2g})" if r.get("curvature_fit_spread") is not None else ""),
        *([] if r.get("kappa_1_geometric") is None else [
            f"mid-surface   kappa_1 {r['kappa_1_geometric']:.6g}, kappa_2 {r['kappa_2_geometric']:.6g} 1/m on the "
            f"geometric middle surface, halfway between the faces ({_relative(r['kappa_1_geometric'], r['kappa_1'])} "
            "from the material surface at mid dry thickness above)"]),
        f"shape         {r['shape']}",
        f"stability     {verdict}: {_count(n, 'negative direction')} of the full plate{classes}",
        f"volume ratio  bottom {r['volume_ratio_bottom']:.6g}   top {r['volume_ratio_top']:.6g}",
    ]
    if r["self_contact"]:
        lines.append(f"self-contact  YES: the sheet passes through itself by {r['self_contact_penetration']:.3g} m "
                     "(no contact in the model: this state is not physical)")
    if r.get("branch"):
        b = r["branch"]
        on = f" on {b['elements_per_side']}x{b['elements_per_layer']}" if "elements_per_side" in b else ""
        lines.append(f"branch        switched{on} from the symmetric state along its {b['mode_class']} mode "
                     f"(eigenvalue {b['mode_eigenvalue']:.3g} Pa/m^2), {_count(b['candidates'], 'candidate')} solved")
        states = b.get("states") or []
        if states:
            stable = sum(bool(st["stable"]) for st in states)
            lines.append(f"states        {len(states)} distinct along the negative modes{on} ({stable} stable there), "
                         "lowest energy first:")
            lines += [f"  {st['mode_class']} {st['sign']:+d}  {'stable  ' if st['stable'] else 'unstable'}  "
                      f"{st['shape_class']:<10} kappa_1 {st['kappa_1']:.5g}, kappa_2 {st['kappa_2']:.5g} 1/m, "
                      f"energy {st['energy']:.8g} J" + ("" if st is states[0] else
                                                       f" (+{st['energy'] - states[0]['energy']:.3g} J)")
                      for st in states]
    if r["stable"] is False:
        lines += _hint(r)
    lines += _reduced_lines(ReducedPredictions.from_dict(r["reduced"]),
                            f"{r['shape_class']}, {'stability not checked' if r['stable'] is None else verdict.lower()}")
    lines += _viewing(r)
    return "\n".join(lines)


def _amplitude(eps):
    """An imperfection as the command line writes it (``1e-3``, ``0.01``)."""
    return f"{eps:.0e}".replace("e-0", "e-") if eps < 1e-2 else f"{eps:g}"


def _rerun_command(args, hint):
    """The command line of this run, seeded with the amplitude of the :class:`~comparison.solve.RerunHint`."""
    import shlex

    words = ["gelsheets", "solve", args.scene] + [flag for flag in ("--json", "--quiet") if getattr(args, flag[2:])]
    for option, value in (("--tol", args.tol), ("--symmetry", args.symmetry), ("--vtu", args.vtu),
                          ("--modes", args.modes)):
        if value is not None:
            words += [option, value]
    if args.vtu_reference != "deformed":
        words += ["--vtu-reference", args.vtu_reference]
    return " ".join(shlex.quote(w) for w in words + [f"--imperfection={_amplitude(hint.imperfection)}"])


def run_solve(args):
    """Run ``gelsheets solve`` for parsed arguments.

    Parameters
    ----------
    args : argparse.Namespace
        With ``scene``, ``json``, ``quiet``, ``tol``, ``symmetry``, ``vtu``, ``vtu_reference``,
        ``modes`` and ``imperfection`` (see :func:`add_solve`).

    Returns
    -------
    dict
        ``scene``, ``scene_sha256``, then :meth:`comparison.solve.SceneSolution.to_dict` (its
        ``inputs`` with ``vtu_reference``), with ``vtu``, ``modes`` and ``rerun`` (the command line
        that follows an unstable state's lowest mode, or None).

    Raises
    ------
    platetheory.errors.GelsheetsError
        Bad input (before the solve), non-convergence, or a failed VTU write.
    """
    scene = load_scene(args.scene)
    tol = None if args.tol is None else parse_real("--tol", args.tol, "a finite real in [1e-05, 0.5]")
    if getattr(args, "model", "3d") == "plate":
        return _run_plate(args, scene, tol)
    if getattr(args, "with_3d", False):
        raise ParameterError("--with-3d", True, "only with --model plate")
    eps = 0.0 if args.imperfection is None else parse_real(
        "--imperfection", args.imperfection, "a finite real in [0, 1] (units of the plate width L2)")
    for path, option in ((args.vtu, "--vtu"), (args.modes, "--modes")):
        _check_output(path, option)
    progress = None if args.quiet else SolveProgress(sys.stderr)
    try:
        solution = solve_scene(scene, tolerance=tol, symmetry=args.symmetry, imperfection=eps,
                               switch_modes=args.switch, progress=progress)
    except ParameterError as err:
        if err.name not in _FLAGS:
            raise
        raise ParameterError(_FLAGS[err.name], err.value, err.valid) from None
    finally:
        if progress is not None:
            progress.close()
    for path, option, writer in ((args.vtu, "--vtu", "write_vtu"), (args.modes, "--modes", "write_modes")):
        if path is None:
            continue
        try:
            getattr(solution, writer)(path, reference=args.vtu_reference)
        except OSError as exc:
            raise ParameterError(option, path, f"a writable file path ({exc.strerror or exc})") from exc
    if not args.json:
        for message in solution.warnings:
            print(f"gelsheets: warning: {message}", file=sys.stderr)
    out = solution.to_dict()
    inputs, branch, messages = out.pop("inputs"), out.pop("branch"), out.pop("warnings")
    return {"scene": args.scene, "scene_sha256": scene_hash(scene), "inputs": {**inputs,
            "vtu_reference": args.vtu_reference}, "vtu": args.vtu, "modes": args.modes, "branch": branch,
            "warnings": messages, **out,
            "rerun": None if solution.rerun is None else _rerun_command(args, solution.rerun)}
