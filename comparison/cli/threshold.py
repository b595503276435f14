"""``gelsheets threshold``: natural curvature against the sphere → cylinder threshold (section 3.3).

Every number comes from :mod:`platetheory`; this module only reads the
arguments, says why (the verdict with its numbers and margin, and warnings
where the answer is fragile) and formats the result. The lists of models and
readings in the help text are those of the registries
:data:`platetheory.CURVATURE_MODELS` and :data:`platetheory.READINGS`.

Warnings (docs/calculator.md):

* the readings of the threshold disagree on the verdict (which reading it used);
* the plate is not plate-like: ``min(L1, L2)/h`` below
  :data:`platetheory.threshold.PLATE_LIKE_RATIO`;
* the asymptotic mismatch ``alpha^(-1/5)`` of (2.8) is more than
  :data:`MISMATCH_CAVEAT` off the exact one, or does not apply (different ``chi``).

``--json`` output: the keys of :func:`run_threshold`, SI values, and a
``units`` map from every numeric key present (at any depth; the entries of
``natural_curvature`` and ``bifurcation_curvature`` take their dict's unit)
to its SI unit, ``"1"`` for a dimensionless number (:data:`UNITS`).
"""

import argparse

from .common import CliError, add_bath_options, bath_from_args

__all__ = ["add_threshold", "run_threshold", "threshold_text", "MISMATCH_CAVEAT", "CRITICAL", "UNITS"]

MISMATCH_CAVEAT = 0.01
"""Relative difference of the asymptotic from the exact mismatch above which the output says it is off."""

CRITICAL = ("alpha", "aspect-ratio")
"""Inverse problems of ``--critical``: :func:`platetheory.critical_alpha`, :func:`platetheory.critical_aspect_ratio`."""

UNITS = {
    "bottom_modulus": "Pa", "alpha": "1", "beta": "1", "thickness": "m", "length": "m", "width": "m",
    "chi_bottom": "1", "chi_top": "1", "chemical_potential": "J/mol", "temperature": "K", "molar_volume": "m^3/mol",
    "stretch_bottom": "1", "stretch_top": "1", "mismatch": "1", "asymptotic_mismatch": "1",
    "asymptotic_mismatch_error": "1", "side_to_thickness": "1",
    "natural_curvature": "1/m", "shape_factor": "m", "bifurcation_curvature": "1/m", "margin": "1",
    "value": "1", "critical_length": "m",
}
"""SI unit of every numeric key of the ``--json`` output, ``"1"`` when dimensionless (module docstring)."""


def add_threshold(subparsers) -> argparse.ArgumentParser:
    """Register ``gelsheets threshold`` on ``subparsers`` (from ``ArgumentParser.add_subparsers``)."""
    from platetheory.curvature import CURVATURE_MODELS, DEFAULT_MODEL
    from platetheory.threshold import DEFAULT_READING, READINGS

    p = subparsers.add_parser(
        "threshold", help="natural curvature and bifurcation threshold of a bilayer (section 3.3)",
        description="Natural curvature of a rectangular bilayer by every reduced model, the shape factor, "
                    "the bifurcation curvature (3.14)/(3.15) in every reading, the regime verdict with its "
                    "margin, and warnings where the answer is fragile; --critical solves an inverse problem.")
    p.add_argument("--bottom-modulus", type=float, required=True, metavar="GB", help="bottom-layer shear modulus (Pa)")
    p.add_argument("--alpha", type=float, required=True, help="modulus ratio G_t/G_b")
    p.add_argument("--beta", type=float, required=True, help="top-layer thickness fraction h_t/h")
    p.add_argument("--thickness", type=float, required=True, metavar="H", help="dry thickness h (m)")
    p.add_argument("--length", type=float, required=True, metavar="L1", help="dry side L1 along x (m)")
    p.add_argument("--width", type=float, required=True, metavar="L2", help="dry side L2 along y (m)")
    p.add_argument("--chi", type=float, default=0.4, help="Flory parameter of both layers (default 0.4)")
    p.add_argument("--chi-bottom", type=float, default=None, metavar="CHI", help="Flory parameter of the bottom "
                   "layer (default --chi)")
    p.add_argument("--chi-top", type=float, default=None, metavar="CHI", help="Flory parameter of the top layer "
                   "(default --chi)")
    p.add_argument("--model", default=DEFAULT_MODEL, metavar="MODEL",
                   help=f"curvature model of the regime verdict (default {DEFAULT_MODEL}; one of "
                        f"{', '.join(CURVATURE_MODELS)})")
    p.add_argument("--reading", default=DEFAULT_READING, metavar="READING",
                   help=f"threshold reading of the regime verdict (default {DEFAULT_READING}; one of "
                        f"{', '.join(READINGS)})")
    p.add_argument("--critical", default=None, metavar="PARAMETER",
                   help=f"also solve the inverse problem for one of {', '.join(CRITICAL)}: the modulus ratio "
                        "(this plate with another top modulus), or the aspect ratio L1/L2 at fixed L2, at which "
                        "the natural curvature meets the threshold (same --model and --reading)")
    add_bath_options(p)
    p.add_argument("--json", action="store_true", help="machine-readable output, with a units map")
    p.set_defaults(run=run_threshold, text=threshold_text)
    return p


def _percent(x):
    return f"{100 * x:.3g} %"


def _verdict_text(r, width):
    from platetheory.curvature import FLAT_TOLERANCE

    ko, kob = abs(r.natural_curvature), r.bifurcation_curvature
    if r.verdict == "flat":
        return (f"kappa_o {ko:.3g} 1/m, |kappa_o| L2 = {ko * width:.2g} <= {FLAT_TOLERANCE:g}: flat "
                "(the layers swell alike; nothing to bifurcate)")
    sign = "<" if ko < kob else ">="
    return f"kappa_o {ko:.4g} 1/m {sign} kappa_ob {kob:.4g} 1/m (margin {_percent(r.margin)}): {r.verdict}"


def _readings_warning(by_reading, thresholds, basis):
    groups = {}
    for reading, verdict in by_reading.items():
        groups.setdefault(verdict, []).append(f"{reading} ({thresholds[reading]:.4g} 1/m)")
    if len(groups) < 2:
        return None
    sides = "; ".join(f"{verdict} in {', '.join(readings)}" for verdict, readings in groups.items())
    return (f"the readings of the threshold disagree: {sides}. The verdict uses reading {basis} (--reading); the "
            "paper does not say whether h and S are dry or swollen, so treat the verdict as uncertain")


def _mismatch_warning(plate, swollen, error):
    bottom, top = plate.layers
    if bottom.chi != top.chi:
        return ("asymptotic mismatch alpha^(-1/5) (2.8) does not apply: the layers have different chi "
                f"({bottom.chi:g}, {top.chi:g}); use the exact {swollen.mismatch:.5g}. The revised readings (3.15) "
                "use alpha^(-1/5) as well")
    if abs(error) <= MISMATCH_CAVEAT:
        return None
    return (f"asymptotic mismatch alpha^(-1/5) (2.8) is {_percent(error)} off the exact {swollen.mismatch:.5g}: "
            f"(2.8) holds for soft gels (1/J -> 0), here 1/J_bottom = {swollen.bottom_stretch ** -3:.3g}")


def _critical(args, plate, bath, alpha):
    from platetheory.threshold import critical_alpha, critical_aspect_ratio

    basis = f"model {args.model}, reading {args.reading}"
    if args.critical == "alpha":
        value = critical_alpha(plate, args.reading, args.model, bath)
        side = "nearly developable" if alpha < value else "spherical"
        return {"parameter": "alpha", "value": value,
                "meaning": f"alpha_c = {value:.4g} ({basis}): softer tops (alpha < alpha_c) are nearly developable, "
                           f"stiffer ones spherical; this plate's alpha {alpha:g} is on the {side} side"}
    value = critical_aspect_ratio(plate, args.reading, args.model, bath)
    length = value * plate.width
    side = "nearly developable" if plate.aspect_ratio > value else "spherical"
    return {"parameter": "aspect-ratio", "value": value, "critical_length": length,
            "meaning": f"AR_c = {value:.4g}, L1 = {1e3 * length:.4g} mm at L2 = {1e3 * plate.width:.4g} mm ({basis}): "
                       f"longer plates are nearly developable, shorter ones spherical; this plate's AR "
                       f"{plate.aspect_ratio:.4g} is on the {side} side"}


def run_threshold(args: argparse.Namespace) -> dict:
    """Result of ``gelsheets threshold`` as a dict (keys and units: :data:`UNITS`)."""
    from platetheory.curvature import CURVATURE_MODELS, natural_curvature
    from platetheory.errors import ParameterError
    from platetheory.mismatch import asymptotic_mismatch, swollen_bilayer
    from platetheory.models import bilayer
    from platetheory.threshold import PLATE_LIKE_RATIO, READINGS, bifurcation_curvature, regime

    if args.model not in CURVATURE_MODELS:
        raise ParameterError("model", args.model, f"one of {', '.join(CURVATURE_MODELS)}")
    if args.reading not in READINGS:
        raise ParameterError("reading", args.reading, f"one of {', '.join(READINGS)}")
    if args.critical is not None and args.critical not in CRITICAL:
        raise CliError(f"--critical {args.critical!r}: valid: one of {', '.join(CRITICAL)}")
    bath = bath_from_args(args)
    chi_bottom = args.chi if args.chi_bottom is None else args.chi_bottom
    chi_top = args.chi if args.chi_top is None else args.chi_top
    plate = bilayer(args.bottom_modulus, args.alpha, args.beta, args.thickness, args.length, args.width,
                    chi=chi_bottom, chi_top=chi_top)
    bottom = plate.layers[0]
    swollen = swollen_bilayer(plate, bath)
    curvature = {m: natural_curvature(plate, bath, m) for m in CURVATURE_MODELS}
    threshold = {r: bifurcation_curvature(plate, r, bath) for r in READINGS}
    verdicts = {r: regime(plate, r, args.model, bath, natural_curvature_value=curvature[args.model])
                for r in READINGS}
    verdict = verdicts[args.reading]
    asymptotic = float(asymptotic_mismatch(plate.alpha))
    error = asymptotic / swollen.mismatch - 1.0
    warnings = []
    if verdict.verdict != "flat":
        warnings.append(_readings_warning({r: v.verdict for r, v in verdicts.items()}, threshold, args.reading))
    if plate.side_to_thickness < PLATE_LIKE_RATIO:
        warnings.append(f"not plate-like: min(L1, L2)/h = {plate.side_to_thickness:.3g} < {PLATE_LIKE_RATIO:g}; "
                        "the reduced plate theories assume a thin plate (h much smaller than its sides), so the "
                        "curvatures and the verdict do not apply")
    warnings.append(_mismatch_warning(plate, swollen, error))
    result = {
        "inputs": {"bottom_modulus": bottom.shear_modulus, "alpha": plate.alpha, "beta": plate.beta,
                   "thickness": plate.thickness, "length": plate.length, "width": plate.width,
                   "chi_bottom": chi_bottom, "chi_top": chi_top, "model": args.model, "reading": args.reading,
                   "critical": args.critical, "chemical_potential": bath.chemical_potential,
                   "temperature": bath.temperature, "molar_volume": bath.molar_volume},
        "stretch_bottom": swollen.bottom_stretch,
        "stretch_top": swollen.top_stretch,
        "mismatch": swollen.mismatch,
        "asymptotic_mismatch": asymptotic,
        "asymptotic_mismatch_error": error,
        "side_to_thickness": plate.side_to_thickness,
        "natural_curvature": curvature,
        "shape_factor": float(plate.shape_factor),
        "bifurcation_curvature": threshold,
        "regime": verdict.verdict,
        "regime_basis": {"model": args.model, "reading": args.reading},
        "margin": verdict.margin,
        "verdict": _verdict_text(verdict, plate.width),
        "regime_by_reading": {r: v.verdict for r, v in verdicts.items()},
        "warnings": [w for w in warnings if w],
    }
    if args.critical is not None:
        result["critical"] = _critical(args, plate, bath, plate.alpha)
    result["units"] = {key: UNITS[key] for key in _numeric_keys(result)}
    return result


def _numeric_keys(result):
    """Keys of ``result`` (at any depth) whose values are numbers, or dicts of numbers, in first-seen order."""
    keys = []
    for key, value in result.items():
        if isinstance(value, dict):
            if all(isinstance(v, float) for v in value.values()):
                keys.append(key)
            else:
                keys += [k for k in _numeric_keys(value) if k not in keys]
        elif isinstance(value, (int, float)) and not isinstance(value, bool):
            keys.append(key)
    return keys


def threshold_text(r: dict) -> str:
    """Human-readable form of a :func:`run_threshold` result."""
    i = r["inputs"]
    chi = f"chi {i['chi_bottom']:g}" if i["chi_bottom"] == i["chi_top"] else \
        f"chi bottom {i['chi_bottom']:g}, top {i['chi_top']:g}"
    lines = [f"plate                  G_b {i['bottom_modulus']:g} Pa, alpha {i['alpha']:g}, beta {i['beta']:g}, "
             f"h {i['thickness']:g} m, L1 {i['length']:g} m x L2 {i['width']:g} m, {chi}",
             f"bath                   mu_e {i['chemical_potential']:g} J/mol, T {i['temperature']:g} K, "
             f"Omega {i['molar_volume']:g} m^3/mol",
             f"free-swelling stretch  bottom {r['stretch_bottom']:.5g}   top {r['stretch_top']:.5g}",
             f"swelling mismatch      exact (2.7) {r['mismatch']:.5g}   asymptotic alpha^(-1/5) (2.8) "
             f"{r['asymptotic_mismatch']:.5g} ({100 * r['asymptotic_mismatch_error']:+.2g} %)",
             "natural curvature (1/m):"]
    # + 0.0 after rounding: a root solve's -1e-20 of a flat plate prints as 0.0000, not -0.0000
    lines += [f"  {name:<26} {round(value, 4) + 0.0:10.4f}" for name, value in r["natural_curvature"].items()]
    lines.append(f"shape factor S         {r['shape_factor']:.6g} m")
    lines.append("bifurcation curvature (1/m), eqs. (3.14)/(3.15):")
    lines += [f"  {name:<26} {value:10.4f}  {r['regime_by_reading'][name]}"
              for name, value in r["bifurcation_curvature"].items()]
    basis = r["regime_basis"]
    lines.append(f"regime                 {r['regime']}  (model {basis['model']}, reading {basis['reading']})")
    lines.append(f"  {r['verdict']}")
    if "critical" in r:
        lines.append(f"critical {r['critical']['parameter']:<14} {r['critical']['meaning']}")
    lines += [f"warning: {w}" for w in r["warnings"]]
    return "\n".join(lines)
