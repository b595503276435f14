"""``gelsheets design``: a plate that takes a target curvature, designed reduced-first and verified in 3D."""

import argparse
import sys

from .common import parse_real

__all__ = ["add_design", "run_design", "design_text"]


def add_design(subparsers) -> argparse.ArgumentParser:
    """Register ``gelsheets design`` on ``subparsers``."""
    p = subparsers.add_parser(
        "design", help="a plate that takes a target curvature (reduced design, 3D Gauss-Newton, verified)",
        description="Set the free variables of BASE_SCENE so that the plate takes the target curvature: the "
                    "reduced plate inverted first (the Ritz plate of the swollen laminate, or the directional strip of "
                    "fibres), then Gauss-Newton steps on 3D solves with adjoint "
                    "sensitivities, until the 3D curvature meets the target within --tol, error bar included. "
                    "Prints the design, its stability, the robustness of kappa_1 to +-5 % in each layer's modulus "
                    "and Flory parameter and to the bath; an infeasible target ends with exit code 2 and the reason.")
    p.add_argument("scene", metavar="BASE_SCENE", help="a scene TOML file or a built-in name (appendix_b)")
    p.add_argument("--kappa-1", required=True, metavar="K1",
                   help="principal curvature of larger magnitude (1/m; the appendix-B dome has about -38)")
    p.add_argument("--kappa-2", default=None, metavar="K2", help="the smaller one (1/m; default: whatever the "
                                                                   "design gives; a roll is 0, a dome K1)")
    p.add_argument("--direction", default="x", metavar="x|y|DEG",
                   help="direction of kappa_1 in the plate: an axis, or degrees from x towards y (default x)")
    p.add_argument("--free", action="append", default=[], metavar="NAME=LO:HI", required=True,
                   help="a free variable with its bounds (SI), repeatable: alpha, beta, thickness, "
                        "bottom_modulus, aspect_ratio, fibre_stiffness, fibre_angle (degrees), "
                        "chemical_potential, chi_<i> or shear_modulus_<i> (layer i from the bottom)")
    p.add_argument("--tol", default="0.02", metavar="REL", help="relative tolerance, error bar included "
                                                                "(default 0.02)")
    p.add_argument("--no-margin", action="store_true", help="skip the search of the 3D threshold along the most "
                                                             "sensitive variable (a bifurcation, tens of seconds)")
    p.add_argument("--out", default=None, metavar="FILE", help="write the design as a scene file for gelsheets solve")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(run=run_design, text=design_text)
    return p


def _free(text: str):
    from comparison.inverse import FreeVariable
    from platetheory.errors import ParameterError

    name, sep, bounds = text.partition("=")
    lo, sep2, hi = bounds.partition(":")
    if not (sep and sep2):
        raise ParameterError("--free", text, "NAME=LO:HI, e.g. alpha=0.5:0.95")
    return FreeVariable(name.strip(), parse_real(f"--free {name}", lo, "a number"),
                        parse_real(f"--free {name}", hi, "a number"))


def run_design(args: argparse.Namespace) -> dict:
    """Result of ``gelsheets design`` as a dict (the design, every 3D step, stability and robustness)."""
    from comparison.inverse import CurvatureTarget, design
    from comparison.scene import load_scene, scene_to_toml
    from platetheory.files import atomic_write_text

    scene = load_scene(args.scene)
    direction = args.direction if args.direction in ("x", "y") else parse_real(
        "--direction", args.direction, "x, y or an angle from x in degrees")
    target = CurvatureTarget(parse_real("--kappa-1", args.kappa_1, "a curvature (1/m)"),
                             None if args.kappa_2 is None
                             else parse_real("--kappa-2", args.kappa_2, "a curvature (1/m)"),
                             direction, parse_real("--tol", args.tol, "a relative tolerance"))
    def report(step):
        if not args.json:
            print(f"gelsheets: 3D step: {step.values} -> {step.kappa} 1/m ({step.dofs:,} DOFs, "
                  f"{step.wall_time_s:.1f} s){' met' if step.met else ''}", file=sys.stderr, flush=True)

    result = design(scene, target, [_free(f) for f in args.free], progress=report, margin=not args.no_margin)
    if args.out is not None:
        atomic_write_text(args.out, scene_to_toml(result.scene))
    state = result.solution.state.state
    return {
        "scene": args.scene, "target": {"kappa_1": target.kappa_1, "kappa_2": target.kappa_2,
                                        "direction": target.direction, "tolerance": target.tolerance},
        "met": result.met, "values": {k: float(v) for k, v in result.values.items()},
        "matched": list(result.matched), "kappa": list(result.steps[-1].kappa),
        "kappa_error": list(result.steps[-1].errors),
        "angle": result.steps[-1].angle,
        "kappa_1": state.kappa_1, "kappa_2": state.kappa_2, "stable": result.stable,
        "negative_directions": state.negative_directions,
        "negative_directions_by_class": state.negative_directions_by_class, "self_contact": result.self_contact,
        "reduced": {"values": {k: float(v) for k, v in result.reduced.values.items()},
                    "kappa_1": result.reduced.kappa_1, "kappa_2": result.reduced.kappa_2,
                    "natural_curvature": result.reduced.natural_curvature, "pitchfork": result.reduced.pitchfork,
                    "margin": result.reduced.margin, "branch": result.reduced.branch,
                    "model": result.reduced.model, "wall_time_s": result.reduced.wall_time_s},
        "steps": [{"values": {k: float(v) for k, v in s.values.items()}, "kappa": list(s.kappa),
                   "kappa_error": list(s.errors), "met": s.met, "angle": s.angle, "dofs": s.dofs,
                   "wall_time_s": s.wall_time_s}
                  for s in result.steps],
        "robustness": [{"change": r.change, "delta_kappa_1": float(r.delta_kappa_1)} for r in result.robustness],
        "margin": None if result.margin is None else {
            "parameter": result.margin.parameter, "value": result.margin.value,
            "searched": list(result.margin.searched),
            "critical": result.margin.critical, "error": result.margin.error, "margin": result.margin.margin,
            "message": result.margin.message, "wall_time_s": result.margin.wall_time_s},
        "jacobian": result.jacobian.tolist(), "imperfection": result.imperfection, "out": args.out,
        "solve": None if args.out is None else "gelsheets solve " + args.out + (
            f" --imperfection {result.imperfection:g}" if result.imperfection else ""),
        "wall_time_s": result.wall_time_s}


def _margin_text(m) -> str:
    if m is None:
        return "not searched (--no-margin)"
    if m["margin"] is None:
        return m["message"]
    return f"{'' if m['critical'] is not None else 'at least '}{m['margin']:.1%} along {m['parameter']}: {m['message']}"


def design_text(r: dict) -> str:
    """Human-readable form of a :func:`run_design` result."""
    from comparison.inverse.problem import matched_text

    t = r["target"]
    direction = t["direction"] if isinstance(t["direction"], str) else f"{t['direction']:g} degrees"
    target = f"kappa_1 {t['kappa_1']:g} 1/m along {direction}" + (
        "" if t["kappa_2"] is None else f", kappa_2 {t['kappa_2']:g} 1/m")
    values = ", ".join(f"{k} {v:.6g}" for k, v in r["values"].items())
    reduced = ", ".join(f"{k} {v:.6g}" for k, v in r["reduced"]["values"].items())
    rd = r["reduced"]
    threshold = ("no pitchfork (the fibres choose the roll)" if rd["pitchfork"] is None else
                 f"natural curvature {rd['natural_curvature']:.4g} against the pitchfork {rd['pitchfork']:.4g} 1/m "
                 f"({rd['branch']} branch)")
    lines = [f"target      {target}, within {t['tolerance']:g} (error bar included)",
             f"reduced     {reduced}: {rd['model']} {rd['kappa_1']:.4g} / {rd['kappa_2']:.4g} 1/m, {threshold}"]
    for i, s in enumerate(r["steps"], 1):
        kappa = matched_text(r["matched"], s["kappa"], s["kappa_error"])
        lines.append(f"3D step {i:<3} {', '.join(f'{k} {v:.6g}' for k, v in s['values'].items())}: {kappa} 1/m, "
                     f"larger at {s['angle']:.3g} deg ({s['dofs']:,} DOFs, {s['wall_time_s']:.1f} s)"
                     f"{'  met' if s['met'] else ''}")
    classes = ("by class " + ", ".join(f"{c} {n}" for c, n in r["negative_directions_by_class"].items())
               if r["negative_directions_by_class"] else f"{r['negative_directions']} negative directions (full plate)")
    lines += [f"design      {values}: {'meets the target' if r['met'] else 'does not meet the target'}",
              f"stability   {'stable' if r['stable'] else 'UNSTABLE'}: {classes}; self-contact "
              f"{'yes' if r['self_contact'] else 'none'}",
              "margin      " + _margin_text(r["margin"]),
              "robustness  " + "; ".join(f"{x['change']}: {x['delta_kappa_1']:+.3g} 1/m" for x in r["robustness"])]
    if r["out"]:
        lines.append(f"written     {r['out']} (solve it with {r['solve']})")
    lines.append(f"cost        {r['wall_time_s']:.1f} s in all")
    return "\n".join(lines)
