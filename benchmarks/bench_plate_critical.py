"""The plate rung's critical alpha at every 3D critical point the full atlas measured.

For each plate of :data:`comparison.evidence.ATLAS_CRITICAL_POINTS` (the paper's bilayer, square or
disk of 1 cm, G_b and h/L as measured), :func:`comparison.plate.plate_bifurcation` in alpha over
the 3D value +- 0.15 (clipped to [0.03, 0.99]): the plate model's first crossing and its class
against the atlas's, with the relative difference, as the reduced readings' errors are listed in
``docs/atlas.md``. The last line is JSON.

Usage: ``python benchmarks/bench_plate_critical.py [--tol 1e-3] [--intervals 3]`` (about 9 minutes on
two cores).
"""

import argparse
import json
import time

from _table import print_header, print_row
from comparison.evidence import ATLAS_CRITICAL_POINTS
from comparison.plate import plate_bifurcation
from comparison.scene import Scene
from platetheory.models import bilayer


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tol", type=float, default=1e-3)
    parser.add_argument("--intervals", type=int, default=3)
    args = parser.parse_args(argv)
    print_header("planform", "G_b (Pa)", "h/L", "3D alpha_c", "3D class", "plate alpha_c", "plate class",
                 "plate SS, AA", "plate/3D - 1", "wall (s)")
    rows = []
    for p in ATLAS_CRITICAL_POINTS:
        planform = "disk" if p.planform == "disk" else "rectangle"
        plate = bilayer(p.bottom_modulus, p.alpha, 0.6, p.slenderness * 1e-2, planform=planform)
        bounds = (max(0.03, p.alpha - 0.15), min(0.99, p.alpha + 0.15))
        t0 = time.perf_counter()
        try:
            r = plate_bifurcation(Scene(plate), "alpha", bounds, tolerance=args.tol, intervals=args.intervals)
        except Exception as exc:  # a row that fails is reported, the others still run
            print_row(p.planform, f"{p.bottom_modulus:g}", p.slenderness, f"{p.alpha:.4f} +- {p.error:.2g}",
                      p.mode_class, f"failed: {str(exc)[:80]}", "", "", "", f"{time.perf_counter() - t0:.1f}")
            rows.append(dict(planform=p.planform, bottom_modulus=p.bottom_modulus, slenderness=p.slenderness,
                             fem_alpha=p.alpha, failed=str(exc)))
            continue
        first = r.first
        by_class = {c.mode_class: c for c in r.critical}
        wall = time.perf_counter() - t0
        print_row(p.planform, f"{p.bottom_modulus:g}", p.slenderness, f"{p.alpha:.4f} +- {p.error:.2g}", p.mode_class,
                  f"{first.value:.4f} +- {first.error:.1g}", first.mode_class,
                  f"{by_class['SS'].value:.4f}, {by_class['AA'].value:.4f}", f"{first.value / p.alpha - 1:+.2%}",
                  f"{wall:.1f}")
        rows.append(dict(planform=p.planform, bottom_modulus=p.bottom_modulus, slenderness=p.slenderness,
                         fem_alpha=p.alpha, fem_error=p.error, fem_class=p.mode_class, plate_alpha=first.value,
                         plate_error=first.error, plate_class=first.mode_class,
                         plate_ss=by_class["SS"].value, plate_aa=by_class["AA"].value,
                         difference=first.value / p.alpha - 1, wall_time_s=wall))
    print(json.dumps(rows))


if __name__ == "__main__":
    main()
