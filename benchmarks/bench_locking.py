"""Volumetric locking of stiff gels: the displacement element against the mixed one (fem3d.mixed).

Stiff bilayers (square, 1 cm, 0.7 mm; bottom G_b, top alpha G_b; chi 0.4 in pure solvent) are
solved on in-plane ladders (one element per layer) and thickness ladders (16 per side, 1-3 per
layer) with both formulations. Each row gives ``kappa_1`` and its error against the reference,
the mixed element's solve on the finest mesh (``--finest`` per side, 2 per layer), and the
Newton iterations and wall time of the solve. A locking element shows as a coarse-mesh error
that shrinks slowly and an oscillation through the thickness; the row ``nu`` gives the
layers' effective Poisson ratios about free swelling.

    python benchmarks/bench_locking.py [--cases NAME ...] [--finest N] [--json FILE]

Several minutes on 2 cores (the G_b 1e9 plates need 20-40 Newton iterations per mesh).
"""

import argparse
import time
import warnings

from _table import print_header, print_row, write_json

CASES = {"G_b1e8 a0.05": (1e8, 0.05), "G_b1e8 a0.7": (1e8, 0.7), "G_b1e9 a0.05": (1e9, 0.05),
         "G_b1e9 a0.7": (1e9, 0.7)}
LADDER = (8, 12, 16, 24)
PER_LAYER = (1, 2, 3)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", nargs="+", choices=sorted(CASES), default=list(CASES))
    parser.add_argument("--finest", type=int, default=32)
    parser.add_argument("--json")
    args = parser.parse_args()

    from platetheory import Bath, bilayer
    from platetheory.swelling import effective_poisson_ratio
    from fem3d import MeshOptions, solve_steady_state

    warnings.simplefilter("ignore")
    rows = []
    print_header("case", "nu (bottom, top)", "formulation", "mesh", "kappa_1 (1/m)", "error (1/m)", "rel. error",
                 "Newton its", "wall (s)")
    for name in args.cases:
        G, alpha = CASES[name]
        plate = bilayer(G, alpha, 0.6, 7e-4)
        nu = effective_poisson_ratio([G, alpha * G])
        reference = solve_steady_state(plate, Bath(), MeshOptions(args.finest, 2, formulation="mixed"),
                                       stability=False)
        meshes = [(n, 1) for n in LADDER] + [(16, m) for m in PER_LAYER[1:]]
        for formulation in ("displacement", "mixed"):
            for n, m in meshes:
                t0 = time.perf_counter()
                state = solve_steady_state(plate, Bath(), MeshOptions(n, m, formulation=formulation),
                                           stability=False)
                wall = time.perf_counter() - t0
                error = state.kappa_1 - reference.kappa_1
                row = {"case": name, "nu": [float(v) for v in nu], "formulation": formulation,
                       "elements_per_side": n, "elements_per_layer": m, "kappa_1": state.kappa_1,
                       "reference": reference.kappa_1, "error": error, "newton_iterations": state.newton_iterations,
                       "wall_time_s": wall}
                rows.append(row)
                print_row(name, f"{nu[0]:.4f}, {nu[1]:.4f}", formulation, f"{n}x{m}", f"{state.kappa_1:.5f}",
                          f"{error:+.2e}", f"{abs(error / reference.kappa_1):.2e}", state.newton_iterations,
                          f"{wall:.2f}")
        print_row(name, "", "reference", f"{args.finest}x2 mixed", f"{reference.kappa_1:.5f}", "", "",
                  reference.newton_iterations, "")
    write_json(args.json, rows)


if __name__ == "__main__":
    main()
