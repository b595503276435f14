"""Stability by reflection class along the paper's alpha sweeps (Fig. 1): where the dome gives way.

Square, h/L = 0.07, beta = 0.6, the default mesh; for G_b = 1e7 and 1e5 Pa and alpha from 1
down to 0.3, the symmetric state's negative directions of the full plate in each class
(SS, SA, AS, AA: parity about x = 0, then y = 0) and the lowest eigenvalue of each (Pa/m^2).

Usage: ``python benchmarks/bench_stability_sweep.py [--elements-per-side 12]``
"""

import argparse

from comparison.paper import paper_plate
from fem3d import MeshOptions, solve_steady_state

ALPHAS = (1.0, 0.9, 0.8, 0.7, 0.6, 0.5, 0.4, 0.3)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--elements-per-side", type=int, default=12)
    args = parser.parse_args(argv)
    print("| G_b Pa | alpha | kappa_1 1/m | kappa_2 1/m | SS | SA | AS | AA | total | lowest SS | lowest AA | stability s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for modulus in (1e7, 1e5):
        for alpha in ALPHAS:
            s = solve_steady_state(paper_plate(modulus, alpha), mesh=MeshOptions(args.elements_per_side))
            c, low = s.negative_directions_by_class, s.lowest_eigenvalues
            print(f"| {modulus:g} | {alpha:g} | {s.kappa_1:.2f} | {s.kappa_2:.2f} | {c['SS']} | {c['SA']} | {c['AS']} "
                  f"| {c['AA']} | {s.negative_directions} | {low['SS']:.3g} | {low['AA']:.3g} | "
                  f"{s.stability_time_s:.2f} |", flush=True)


if __name__ == "__main__":
    main()
