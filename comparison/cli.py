"""The ``gelsheets`` command line.

One function per subcommand: ``add_<name>(subparsers)`` registers the parser
and sets ``run`` to a function ``run(args) -> dict`` that computes the whole
result before anything is printed. Heavy packages are imported inside the
``run`` functions only, so ``gelsheets swell`` and ``gelsheets threshold``
answer in a fraction of a second. To add a subcommand, write its ``add_``
function and append it to :data:`SUBCOMMANDS`.

Bad input (argparse errors, :class:`platetheory.errors.GelsheetsError`) ends
with exit code 2 and one line ``gelsheets: error: ...`` on stderr.
"""

import argparse
import json
import sys

from .solve_cmd import add_solve

__all__ = ["main", "build_parser", "SUBCOMMANDS", "CliError"]

PROG = "gelsheets"


class CliError(Exception):
    """Bad command-line input; printed as one line, exit code 2."""


class _Parser(argparse.ArgumentParser):
    """ArgumentParser whose errors are one line (no usage block) and exit code 2."""

    def error(self, message):
        raise CliError(message)


def _add_bath_options(parser):
    group = parser.add_argument_group("bath")
    group.add_argument("--chemical-potential", type=float, default=0.0, metavar="MU",
                       help="bath chemical potential mu_e (J/mol, default 0: pure solvent)")
    group.add_argument("--temperature", type=float, default=293.0, metavar="T", help="temperature (K, default 293)")
    group.add_argument("--molar-volume", type=float, default=1.8e-5, metavar="OMEGA",
                       help="solvent molar volume (m^3/mol, default 1.8e-5: water)")


def _bath(args):
    from platetheory.models import Bath
    return Bath(temperature=args.temperature, chemical_potential=args.chemical_potential,
                molar_volume=args.molar_volume)


# ---------------------------------------------------------------- swell
def add_swell(subparsers):
    """Register ``gelsheets swell``: free-swelling stretch, eqs. (2.7) and (2.9)."""
    p = subparsers.add_parser("swell", help="free-swelling stretch of a homogeneous gel (eq. 2.7 / 2.9)",
                              description="Free-swelling stretch of a gel in a bath: eq. (2.7), or (2.9) "
                                          "with --fibre-stiffness (fibre-reinforced gel).")
    p.add_argument("--shear-modulus", type=float, required=True, metavar="G", help="dry shear modulus G (Pa)")
    p.add_argument("--chi", type=float, default=0.4, help="Flory parameter (default 0.4)")
    p.add_argument("--fibre-stiffness", type=float, default=None, metavar="GAMMA",
                   help="fibre stiffness gamma of eq. (2.2); gives the stretches along and across the fibres")
    _add_bath_options(p)
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(run=run_swell, text=_swell_text)


def run_swell(args):
    """Result of ``gelsheets swell`` as a dict."""
    from platetheory.swelling import fibre_free_swelling, free_swelling_stretch

    bath = _bath(args)
    g, chi = args.shear_modulus, args.chi  # validated, with their names, by the solvers
    if args.fibre_stiffness is None:
        stretch = float(free_swelling_stretch(g, chi, bath))
        return {"stretch": stretch, "volume_ratio": stretch**3}
    l_par, l_perp = (float(x) for x in fibre_free_swelling(g, args.fibre_stiffness, chi, bath))
    return {"stretch_parallel": l_par, "stretch_perpendicular": l_perp, "volume_ratio": l_par * l_perp**2}


def _swell_text(result):
    if "stretch" in result:
        return f"free-swelling stretch  {result['stretch']:.6g}\nvolume ratio J         {result['volume_ratio']:.6g}"
    return (f"stretch along fibres   {result['stretch_parallel']:.6g}\n"
            f"stretch across fibres  {result['stretch_perpendicular']:.6g}\n"
            f"volume ratio J         {result['volume_ratio']:.6g}")


# ---------------------------------------------------------------- threshold
def add_threshold(subparsers):
    """Register ``gelsheets threshold``: natural curvature vs sphere → cylinder threshold (section 3.3)."""
    from_models = ("nonlinear-drained-beam, nonlinear-drained-plate, drained-timoshenko, "
                   "non-euclidean-plate, classical-timoshenko-dry")
    p = subparsers.add_parser(
        "threshold", help="natural curvature and bifurcation threshold of a bilayer (section 3.3)",
        description="Natural curvature of a rectangular bilayer by every reduced model, the shape factor, "
                    "the bifurcation curvature (3.14)/(3.15) in every reading, and the regime verdict.")
    p.add_argument("--bottom-modulus", type=float, required=True, metavar="GB", help="bottom-layer shear modulus (Pa)")
    p.add_argument("--alpha", type=float, required=True, help="modulus ratio G_t/G_b")
    p.add_argument("--beta", type=float, required=True, help="top-layer thickness fraction h_t/h")
    p.add_argument("--thickness", type=float, required=True, metavar="H", help="dry thickness h (m)")
    p.add_argument("--length", type=float, required=True, metavar="L1", help="dry side L1 along x (m)")
    p.add_argument("--width", type=float, required=True, metavar="L2", help="dry side L2 along y (m)")
    p.add_argument("--chi", type=float, default=0.4, help="Flory parameter of both layers (default 0.4)")
    p.add_argument("--model", default="nonlinear-drained-beam", metavar="MODEL",
                   help=f"curvature model of the regime verdict (default nonlinear-drained-beam; one of {from_models})")
    p.add_argument("--reading", default="dry-revised", metavar="READING",
                   help="threshold reading of the regime verdict (default dry-revised; one of dry, dry-revised, "
                        "swollen, swollen-revised)")
    _add_bath_options(p)
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(run=run_threshold, text=_threshold_text)


def run_threshold(args):
    """Result of ``gelsheets threshold`` as a dict."""
    from platetheory.curvature import CURVATURE_MODELS, natural_curvature
    from platetheory.errors import ParameterError
    from platetheory.mismatch import asymptotic_mismatch
    from platetheory.models import bilayer
    from platetheory.shape import shape_factor_rectangle
    from platetheory.swelling import free_swelling_stretch
    from platetheory.threshold import READINGS, bifurcation_curvature

    if args.model not in CURVATURE_MODELS:
        raise ParameterError("model", args.model, f"one of {', '.join(CURVATURE_MODELS)}")
    if args.reading not in READINGS:
        raise ParameterError("reading", args.reading, f"one of {', '.join(READINGS)}")
    bath = _bath(args)
    plate = bilayer(args.bottom_modulus, args.alpha, args.beta, args.thickness, args.length, args.width,
                    chi=args.chi)
    bottom, top = plate.layers
    l_ob = float(free_swelling_stretch(bottom.shear_modulus, bottom.chi, bath))
    l_ot = float(free_swelling_stretch(top.shear_modulus, top.chi, bath))
    curvature = {m: natural_curvature(plate, bath, m) for m in CURVATURE_MODELS}
    threshold = {r: bifurcation_curvature(plate, r, bath) for r in READINGS}
    kappa_o, kappa_ob = curvature[args.model], threshold[args.reading]
    return {
        "stretch_bottom": l_ob,
        "stretch_top": l_ot,
        "mismatch": l_ot / l_ob,
        "asymptotic_mismatch": float(asymptotic_mismatch(plate.layers[1].shear_modulus
                                                         / plate.layers[0].shear_modulus)),
        "natural_curvature": curvature,
        "shape_factor": float(shape_factor_rectangle(plate.length, plate.width)),
        "bifurcation_curvature": threshold,
        "regime": "spherical" if abs(kappa_o) < kappa_ob else "nearly developable",
        "regime_basis": {"model": args.model, "reading": args.reading},
    }


def _threshold_text(r):
    lines = [f"free-swelling stretch  bottom {r['stretch_bottom']:.5g}   top {r['stretch_top']:.5g}",
             f"swelling mismatch      exact {r['mismatch']:.5g}   asymptotic alpha^(-1/5) "
             f"{r['asymptotic_mismatch']:.5g}",
             "natural curvature (1/m):"]
    lines += [f"  {name:<26} {value:10.4f}" for name, value in r["natural_curvature"].items()]
    lines.append(f"shape factor S         {r['shape_factor']:.6g} m")
    lines.append("bifurcation curvature (1/m), eqs. (3.14)/(3.15):")
    lines += [f"  {name:<26} {value:10.4f}" for name, value in r["bifurcation_curvature"].items()]
    basis = r["regime_basis"]
    lines.append(f"regime                 {r['regime']}  (model {basis['model']}, reading {basis['reading']})")
    return "\n".join(lines)


# ---------------------------------------------------------------- report
def add_report(subparsers):
    """Register ``gelsheets report``: every study, the disagreement tables, the audit, the figures."""
    from .sweep import add_sweep_arguments

    p = subparsers.add_parser(
        "report", help="solve the paper's studies and write the HTML report of reduced-vs-FEM disagreement",
        description="Solve (or read from the cache) the paper's FEM studies, compare each point with every "
                    "reduced model, audit the paper's claims and write DIR/index.html, DIR/figures/*.png, "
                    "DIR/tables/*.csv and DIR/results.json.")
    p.add_argument("--quick", action="store_true", help="coarse meshes and fewer points (~40 s on 2 cores)")
    p.add_argument("--out", default="gelsheets-report", metavar="DIR", help="output directory (default gelsheets-report)")
    p.add_argument("--study", action="append", default=None, metavar="NAME", dest="studies",
                   help="restrict to this study (repeatable): fig1, fig2, fig3, fig45, figB6")
    add_sweep_arguments(p)
    p.add_argument("--json", action="store_true", help="machine-readable summary")
    p.set_defaults(run=run_report, text=_report_text)


def run_report(args):
    """Result of ``gelsheets report`` as a dict (the report itself is on disk)."""
    from .report import build_report

    r = build_report(args.out, quick=args.quick, jobs=args.jobs, scheduler=args.scheduler,
                     cache_dir=args.cache_dir, studies=args.studies)
    return {"index": r.index, "files": r.files, "solves": r.solves, "sweep_time_s": r.sweep_time_s,
            "wall_time_s": r.wall_time_s}


def _report_text(r):
    return (f"report written to {r['index']}\n{len(r['files'])} files; {r['solves']} FEM points; "
            f"{r['wall_time_s']:.1f} s")


SUBCOMMANDS = [add_swell, add_threshold, add_solve, add_report]
"""Registration functions, one per subcommand (``add_<name>(subparsers)``)."""


def build_parser():
    """The ``gelsheets`` argument parser with every registered subcommand."""
    parser = _Parser(prog=PROG, description="Shapes of swollen bilayer gel sheets: reduced plate theories "
                                            "and a 3D finite-element model.")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for register in SUBCOMMANDS:
        register(subparsers)
    return parser


def _one_line(message):
    return " ".join(str(message).split())


def main(argv=None):
    """Run ``gelsheets``; return the exit code (0 success, 2 bad input)."""
    from platetheory.errors import GelsheetsError

    try:
        args = build_parser().parse_args(argv)
        result = args.run(args)
    except (CliError, GelsheetsError) as exc:
        print(f"{PROG}: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    output = json.dumps(result, indent=2) if args.json else args.text(result)
    print(output)
    return 0


if __name__ == "__main__":
    sys.exit(main())
