"""``gelsheets threshold``: natural curvature against the sphere → cylinder threshold (section 3.3).

Every number comes from :mod:`platetheory`; this module only reads the
arguments and formats the result. The lists of models and readings in the
help text are those of the registries :data:`platetheory.CURVATURE_MODELS`
and :data:`platetheory.READINGS`.
"""

import argparse

from .common import add_bath_options, bath_from_args

__all__ = ["add_threshold", "run_threshold", "threshold_text"]


def add_threshold(subparsers) -> argparse.ArgumentParser:
    """Register ``gelsheets threshold`` on ``subparsers`` (from ``ArgumentParser.add_subparsers``)."""
    from platetheory.curvature import CURVATURE_MODELS, DEFAULT_MODEL
    from platetheory.threshold import DEFAULT_READING, READINGS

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
    p.add_argument("--model", default=DEFAULT_MODEL, metavar="MODEL",
                   help=f"curvature model of the regime verdict (default {DEFAULT_MODEL}; one of "
                        f"{', '.join(CURVATURE_MODELS)})")
    p.add_argument("--reading", default=DEFAULT_READING, metavar="READING",
                   help=f"threshold reading of the regime verdict (default {DEFAULT_READING}; one of "
                        f"{', '.join(READINGS)})")
    add_bath_options(p)
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(run=run_threshold, text=threshold_text)
    return p


def run_threshold(args: argparse.Namespace) -> dict:
    """Result of ``gelsheets threshold`` as a dict."""
    from platetheory.curvature import CURVATURE_MODELS, natural_curvature
    from platetheory.errors import ParameterError
    from platetheory.mismatch import asymptotic_mismatch, swollen_bilayer
    from platetheory.models import bilayer
    from platetheory.shape import shape_factor_rectangle
    from platetheory.threshold import READINGS, bifurcation_curvature, regime

    if args.model not in CURVATURE_MODELS:
        raise ParameterError("model", args.model, f"one of {', '.join(CURVATURE_MODELS)}")
    if args.reading not in READINGS:
        raise ParameterError("reading", args.reading, f"one of {', '.join(READINGS)}")
    bath = bath_from_args(args)
    plate = bilayer(args.bottom_modulus, args.alpha, args.beta, args.thickness, args.length, args.width,
                    chi=args.chi)
    swollen = swollen_bilayer(plate, bath)
    curvature = {m: natural_curvature(plate, bath, m) for m in CURVATURE_MODELS}
    threshold = {r: bifurcation_curvature(plate, r, bath) for r in READINGS}
    verdict = regime(plate, args.reading, args.model, bath, natural_curvature_value=curvature[args.model])
    return {
        "stretch_bottom": swollen.bottom_stretch,
        "stretch_top": swollen.top_stretch,
        "mismatch": swollen.mismatch,
        "asymptotic_mismatch": float(asymptotic_mismatch(plate.alpha)),
        "natural_curvature": curvature,
        "shape_factor": float(shape_factor_rectangle(plate.length, plate.width)),
        "bifurcation_curvature": threshold,
        "regime": verdict.verdict,
        "regime_basis": {"model": args.model, "reading": args.reading},
    }


def threshold_text(r: dict) -> str:
    """Human-readable form of a :func:`run_threshold` result."""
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
