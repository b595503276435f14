"""``gelsheets swell``: free-swelling stretch of a homogeneous gel, eqs. (2.7) and (2.9)."""

import argparse

from .common import add_bath_options, bath_from_args

__all__ = ["add_swell", "run_swell", "swell_text"]


def add_swell(subparsers) -> argparse.ArgumentParser:
    """Register ``gelsheets swell`` on ``subparsers`` (from ``ArgumentParser.add_subparsers``)."""
    p = subparsers.add_parser("swell", help="free-swelling stretch of a homogeneous gel (eq. 2.7 / 2.9)",
                              description="Free-swelling stretch of a gel in a bath: eq. (2.7), or (2.9) "
                                          "with --fibre-stiffness (fibre-reinforced gel).")
    p.add_argument("--shear-modulus", type=float, required=True, metavar="G", help="dry shear modulus G (Pa)")
    p.add_argument("--chi", type=float, default=0.4, help="Flory parameter (default 0.4)")
    p.add_argument("--fibre-stiffness", type=float, default=None, metavar="GAMMA",
                   help="fibre stiffness gamma of eq. (2.2); gives the stretches along and across the fibres")
    add_bath_options(p)
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(run=run_swell, text=swell_text)
    return p


def run_swell(args: argparse.Namespace) -> dict:
    """Result of ``gelsheets swell`` as a dict."""
    from platetheory.swelling import fibre_free_swelling, free_swelling_stretch

    bath = bath_from_args(args)
    g, chi = args.shear_modulus, args.chi  # validated, with their names, by the solvers
    if args.fibre_stiffness is None:
        stretch = float(free_swelling_stretch(g, chi, bath))
        return {"stretch": stretch, "volume_ratio": stretch**3}
    l_par, l_perp = (float(x) for x in fibre_free_swelling(g, args.fibre_stiffness, chi, bath))
    return {"stretch_parallel": l_par, "stretch_perpendicular": l_perp, "volume_ratio": l_par * l_perp**2}


def swell_text(result: dict) -> str:
    """Human-readable form of a :func:`run_swell` result."""
    if "stretch" in result:
        return f"free-swelling stretch  {result['stretch']:.6g}\nvolume ratio J         {result['volume_ratio']:.6g}"
    return (f"stretch along fibres   {result['stretch_parallel']:.6g}\n"
            f"stretch across fibres  {result['stretch_perpendicular']:.6g}\n"
            f"volume ratio J         {result['volume_ratio']:.6g}")
