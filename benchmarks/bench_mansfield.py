"""Mansfield's free lenticular disk: the plate solver against the closed forms, on a mesh ladder.

The disk of radius 1 and centre thickness 0.01, Poisson ratio 0.3 (FEniCS-Shells' von Kármán
demo of the case reports a critical curvature of 0.0516): for each refinement of the quarter
disk, the critical natural curvature (the cap's loss of stability) and both principal
curvatures at twice the closed-form critical curvature, with their relative errors, DOFs,
solves and wall time; the observed order of the critical curvature's error from successive
levels. The last line is JSON.

Usage: ``python benchmarks/bench_mansfield.py [--refinements 1 2 3]`` (about 45 s on two cores).
"""

import argparse
import json
import math

from _table import print_header, print_row
from platetheory.plate.checks import lenticular_disk_check


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--refinements", type=int, nargs="+", default=[1, 2, 3])
    args = parser.parse_args(argv)
    print_header("refinements", "DOFs", "critical k0", "error", "k_1 at 2 k0_c", "error", "k_2 at 2 k0_c", "error",
                 "solves", "wall (s)")
    checks = []
    for level in args.refinements:
        c = lenticular_disk_check(level)
        checks.append(c)
        e1, e2 = c.post_critical_errors
        print_row(level, f"{c.dofs:,}", f"{c.critical_curvature:.7f}", f"{c.critical_error:+.2e}",
                  f"{c.post_critical_curvatures[0]:.7f}", f"{e1:+.2e}", f"{c.post_critical_curvatures[1]:.7f}",
                  f"{e2:+.2e}", c.solves, f"{c.wall_time_s:.2f}")
    orders = [math.log2(abs(a.critical_error / b.critical_error)) for a, b in zip(checks, checks[1:])]
    print("observed order of the critical curvature's error (per halving of h):",
          ", ".join(f"{p:.2f}" for p in orders))
    finest = checks[-1]
    print(json.dumps(dict(radius=1.0, thickness=0.01, poisson_ratio=0.3, refinements=finest.refinements,
                          dofs=finest.dofs, critical_curvature=finest.critical_curvature,
                          closed_form=finest.critical_closed_form, relative_error=finest.critical_error,
                          post_critical_curvatures=list(finest.post_critical_curvatures),
                          post_critical_closed_form=list(finest.post_critical_closed_form),
                          observed_orders=orders, wall_time_s=finest.wall_time_s)))


if __name__ == "__main__":
    main()
