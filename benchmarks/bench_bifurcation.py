"""Critical alpha of the paper's square from 3D against every reduced threshold, with the cost.

Square, side 1 cm, h/L = 0.07, beta = 0.6, default bath; for G_b = 1e7 and 1e5 Pa,
:func:`fem3d.bifurcation.locate_bifurcations` over alpha in [0.3, 1] gives the crossing of
each reflection class; beside it, the critical alpha of (3.14)/(3.15) in every reading
and of the Ritz pitchfork (dry and swollen lengths), both from
:func:`comparison.atlas.reduced_critical_values` (default natural-curvature model), with
the relative difference from the 3D SS crossing.
At 8 per side one modulus takes about 1-2 minutes on a quiet core.

Usage: ``python benchmarks/bench_bifurcation.py [--elements-per-side 8] [--tol 1e-3] [--moduli 1e7 1e5]``
"""

import argparse

from comparison.atlas import reduced_critical_values
from comparison.paper import REFERENCE_ALPHA, paper_plate
from fem3d import MeshOptions
from fem3d.bifurcation import locate_bifurcations

BOUNDS = (0.3, 1.0)


def reduced_predictions(plate):
    """Critical alpha of every reduced prediction reached from alpha = 1 (None: none in range)."""
    return {name: (roots[0] if roots else None)
            for name, roots in reduced_critical_values(plate, bounds=BOUNDS).items()}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--elements-per-side", type=int, default=8)
    parser.add_argument("--tol", type=float, default=1e-3)
    parser.add_argument("--moduli", type=float, nargs="+", default=[1e7, 1e5])
    args = parser.parse_args(argv)
    for modulus in args.moduli:
        plate = paper_plate(modulus, REFERENCE_ALPHA)
        r = locate_bifurcations(plate, mesh=MeshOptions(elements_per_side=args.elements_per_side),
                                parameter="alpha", bounds=BOUNDS, tol=args.tol)
        print(f"G_b {modulus:g} Pa, {r.elements_per_side} per side: {r.message}; {r.solves} solves, "
              f"{r.newton_iterations} Newton iterations, {r.wall_time_s:.1f} s (stability {r.stability_time_s:.1f} s)")
        print("| class | mode | critical alpha | error | refinements |")
        print("|---|---|---|---|---|")
        for c in r.critical:
            print(f"| {c.mode_class} | {c.mode_name} | {c.value:.5f} | {c.error:.2g} | {c.refinements} |")
        ss = next((c.value for c in r.critical if c.mode_class == "SS"), None)
        print("| reduced prediction | critical alpha | relative difference from 3D SS |")
        print("|---|---|---|")
        for name, value in reduced_predictions(plate).items():
            diff = "—" if value is None or ss is None else f"{100 * (value / ss - 1):+.1f} %"
            print(f"| {name} | {'none in range' if value is None else f'{value:.4f}'} | {diff} |", flush=True)


if __name__ == "__main__":
    main()
