"""The threshold's constant in the thin limit: the plate model's critical point as h/L -> 0.

(3.14) says the critical natural curvature is ``kappa_bar = |kappa_o| h = C eps^2`` with ``eps = h/S``;
the atlas fitted ``C`` to the 3D crossings at h/L 0.03-0.14, where the thickness still counts. The plate
model has no thickness effect beyond its section, so its critical point followed to thinner sheets
gives the constant of plate theory itself. For the paper's bilayer square (and the disk) at each h/L:
:func:`comparison.plate.plate_bifurcation` in alpha (range from the formula's estimate), the plate's
first crossing, ``kappa_bar`` (default natural-curvature model) and ``kappa_bar / eps^2`` for the dry
and the swollen lengths; then each ratio extrapolated to h/L = 0 by a straight line in ``(h/L)^2``
through the two thinnest sheets. Last line: JSON.

Usage: ``python benchmarks/bench_plate_scaling.py [--moduli 1e7 1e5] [--planform rectangle|disk]
[--ratios 0.005 0.01 0.02 0.03 0.05]`` (about 20 s per plate on two cores).
"""

import argparse
import json
import time

from _table import print_header, print_row
from comparison.plate import plate_bifurcation
from comparison.scene import Scene
from platetheory.curvature import DEFAULT_MODEL, natural_curvature
from platetheory.models import bilayer
from platetheory.threshold import BIFURCATION_CONSTANT, bifurcation_curvature, critical_alpha

READINGS = ("dry", "swollen")


def _ratios(plate):
    """``kappa_bar / eps^2`` of each reading at this plate (its alpha the critical one)."""
    h = plate.thickness
    kappa_bar = abs(natural_curvature(plate, model=DEFAULT_MODEL)) * h
    return kappa_bar, {r: kappa_bar / (bifurcation_curvature(plate, r) * h / BIFURCATION_CONSTANT) for r in READINGS}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--moduli", type=float, nargs="+", default=[1e7, 1e5])
    parser.add_argument("--planform", choices=("rectangle", "disk"), default="rectangle")
    parser.add_argument("--ratios", type=float, nargs="+", default=[0.005, 0.01, 0.02, 0.03, 0.05])
    args = parser.parse_args(argv)
    print_header("G_b (Pa)", "h/L", "plate alpha_c", "class", "kappa_bar", "C dry", "C swollen", "wall (s)")
    rows = []
    for modulus in args.moduli:
        mine = []
        for ratio in sorted(args.ratios):
            h = ratio * 1e-2
            estimate = critical_alpha(bilayer(modulus, 0.7, 0.6, h, planform=args.planform), "swollen")
            gap = 1 - estimate
            bounds = (max(0.02, 1 - 2.5 * gap), min(0.999, 1 - 0.3 * gap))
            t0 = time.perf_counter()
            r = plate_bifurcation(Scene(bilayer(modulus, 0.7, 0.6, h, planform=args.planform)), "alpha", bounds,
                                  tolerance=1e-5, intervals=3)
            wall = time.perf_counter() - t0
            first = r.first
            kappa_bar, c = _ratios(bilayer(modulus, first.value, 0.6, h, planform=args.planform))
            print_row(f"{modulus:g}", ratio, f"{first.value:.6f} +- {first.error:.1g}", first.mode_class,
                      f"{kappa_bar:.4g}", f"{c['dry']:.4f}", f"{c['swollen']:.4f}", f"{wall:.1f}")
            mine.append(dict(planform=args.planform, bottom_modulus=modulus, h_over_l=ratio, alpha=first.value,
                             alpha_error=first.error, mode_class=first.mode_class, kappa_bar=kappa_bar,
                             c_dry=c["dry"], c_swollen=c["swollen"], wall_time_s=wall))
        (a, b) = mine[:2]
        for reading in READINGS:
            ca, cb = a[f"c_{reading}"], b[f"c_{reading}"]
            limit = ca - (cb - ca) * a["h_over_l"] ** 2 / (b["h_over_l"] ** 2 - a["h_over_l"] ** 2)
            print_row(f"{modulus:g}", "-> 0", "", "", "", f"{limit:.4f}" if reading == "dry" else "",
                      f"{limit:.4f}" if reading == "swollen" else "", "")
            for row in mine:
                row[f"c_{reading}_limit"] = limit
        rows += mine
    print(json.dumps(rows))


if __name__ == "__main__":
    main()
