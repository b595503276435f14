"""Do the error bars of ``gelsheets solve --tol`` hold, and are they sharp? Each case against a much finer solve.

For every case the tolerance loop (:func:`fem3d.accuracy.solve_to_tolerance`) picks a mesh and
states an error bar; a reference solve on a mesh finer in both directions (twice the chosen
elements per side, two more elements per layer) gives the "truth". The table prints the value,
the bar, the true error and the effectivity index (bar / true error: >= 1 means the bar holds;
the target is [1, 5], or a bar of at most 0.1 % of the value where the error is below that), and
the cost. The appendix-B case is also compared with the independent high-order value, which is
the better truth: the reference solve shares the centre fit's bias; a case in :data:`REFERENCES` is
compared with its stored limit instead of a fine solve.

Usage: ``python benchmarks/bench_error_bars.py [--tol 0.01] [--cases B,T] [--stress] [--json FILE]``
(``--stress``: a representative part of the stress box, with its baths)
(about 15-25 min on 2 quiet cores for every case at --tol 0.01).
"""

import argparse
import time
import warnings

from comparison.paper import K_REFERENCE
from fem3d import MeshOptions, solve_steady_state
from fem3d.accuracy import IN_PLANE_LEVELS, solve_to_tolerance
from platetheory import Bath, bilayer
from _table import print_header, print_row, write_json

Y = (0.0, 1.0, 0.0)
CASES = {
    "appendix-B (G_b 1e7, alpha 0.7)": bilayer(1e7, 0.7, 0.6, 7e-4),
    "G_b 1e5, alpha 0.7": bilayer(1e5, 0.7, 0.6, 7e-4),
    "G_b 1e7, alpha 0.8, h/L 0.2": bilayer(1e7, 0.8, 0.6, 2e-3),
    "G_b 1e5, alpha 0.7, AR 0.5": bilayer(1e5, 0.7, 0.6, 7e-4, length=5e-3),
    "architecture T (gamma 10)": bilayer(1e5, 0.7, 0.6, 7e-4, top_fibres=Y, fibre_stiffness=10.0),
    "architecture B (gamma 10)": bilayer(1e5, 0.7, 0.6, 7e-4, bottom_fibres=Y, fibre_stiffness=10.0),
    "architecture TB (gamma 10)": bilayer(1e5, 0.7, 0.6, 7e-4, top_fibres=Y, bottom_fibres=Y, fibre_stiffness=10.0),
}
#: A representative part of the stress box (tests/stress/test_fem_envelope.py), with its baths (``--stress``).
DRY_BATH = Bath(chemical_potential=-1e4)
STRESS_CASES = {
    "stress: stiff (G_b 1e9)": (bilayer(1e9, 0.7, 0.6, 7e-4), Bath()),
    "stress: contrast stiff (G_b 1e9, alpha 0.05)": (bilayer(1e9, 0.05, 0.5, 7e-4), Bath()),
    "stress: thick (h/L 0.3)": (bilayer(1e7, 0.7, 0.6, 3e-3), Bath()),
    "stress: soft, dry bath (G_b 1e3)": (bilayer(1e3, 0.7, 0.6, 7e-4), DRY_BATH),
    "stress: poor solvent (chi 1.2)": (bilayer(1e7, 0.7, 0.6, 7e-4, chi=1.2), Bath()),
    "stress: beta 0.05": (bilayer(1e7, 0.5, 0.05, 7e-4), Bath()),
}
QUANTITIES = ("kappa_1", "kappa_2", "gaussian_curvature")
#: Truths that no fine solve of the chosen element gives in reasonable time: on the contrast stiff plate the
#: mixed element converges slowly through the thickness (24 per side, 1-3 per layer: kappa_1 -42.67504,
#: -42.66341, -42.65701 1/m; its 48 x 3 solve had not finished after 30 min), the displacement element slowly
#: in-plane (locking, 4 per layer: -42.6366, -42.6394, -42.6428 at 16, 24, 32 per side) but fast through the
#: thickness (24 per side, 2-5 per layer: -42.6987, -42.6394, -42.6374). The limit of both, with its
#: uncertainty: the 32 x 4 displacement solve plus the 4 -> 5 change at 24 per side, +- the larger of that
#: change and the 24 -> 32 one.
REFERENCES = {
    "stress: contrast stiff (G_b 1e9, alpha 0.05)": {"kappa_1": (-42.6408, 0.0034), "kappa_2": (-42.6408, 0.0034),
                                                     "gaussian_curvature": (1818.24, 0.29)},
}


def run_case(name, plate, tol, max_dofs, bath=Bath()):
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        accurate = solve_to_tolerance(plate, bath, tolerance=tol, max_dofs=max_dofs, stability=False)
    cost = time.perf_counter() - t0
    n, m = accurate.state.elements_per_side, accurate.state.elements_per_layer
    t1 = time.perf_counter()
    if name in REFERENCES:
        truths, reference_mesh = {q: v for q, (v, _) in REFERENCES[name].items()}, "stored limit"
    else:
        n_ref = next(k for k in IN_PLANE_LEVELS if k >= 2 * n)
        ref = solve_steady_state(plate, bath, mesh=MeshOptions(n_ref, m + 2), stability=False)
        truths, reference_mesh = {q: getattr(ref, q) for q in QUANTITIES}, f"{n_ref}x{m + 2}"
    rows = []
    for q in QUANTITIES:
        value, bar, truth = getattr(accurate.state, q), accurate.estimate.errors[q], truths[q]
        err = abs(value - truth)
        rows.append({"case": name, "quantity": q, "value": value, "error_bar": bar, "reference": truth,
                     "true_error": err, "ratio": bar / err if err > 0 else float("inf"),
                     "bar_percent": 100 * bar / abs(value), "formulation": accurate.state.formulation,
                     "mesh": f"{n}x{m}", "reference_mesh": reference_mesh, "met": accurate.met,
                     "cost_s": cost, "reference_s": time.perf_counter() - t1})
    return rows


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tol", type=float, default=0.01)
    parser.add_argument("--cases", default=None, help="comma-separated prefixes of the case names")
    parser.add_argument("--json", default=None)
    parser.add_argument("--max-dofs", type=int, default=60000, help="budget of the tolerance loop (free DOFs)")
    parser.add_argument("--stress", action="store_true", help="the stress-box cases instead")
    args = parser.parse_args(argv)
    rows = []
    print_header("case", "quantity", "value", "bar", "bar %", "fine solve", "true error", "bar/true", "mesh",
                 "ref mesh", "tol met", "cost s")
    cases = STRESS_CASES if args.stress else {name: (plate, Bath()) for name, plate in CASES.items()}
    for name, (plate, bath) in cases.items():
        if args.cases and not any(name.startswith(c) for c in args.cases.split(",")):
            continue
        for r in run_case(name, plate, args.tol, args.max_dofs, bath):
            rows.append(r)
            print_row(r["case"], r["quantity"], f"{r['value']:.6g}", f"{r['error_bar']:.3g}",
                      f"{r['bar_percent']:.3f}", f"{r['reference']:.6g}",
                      f"{r['true_error']:.3g}", f"{r['ratio']:.3g}", f"{r['mesh']} {r['formulation']}",
                      r["reference_mesh"], r["met"],
                      f"{r['cost_s']:.1f}")
        if name.startswith("appendix-B"):
            K = rows[-1]
            true_error = abs(K["value"] - K_REFERENCE)
            print_row(name, f"K vs independent {K_REFERENCE}", f"{K['value']:.6g}", f"{K['error_bar']:.3g}",
                      f"{K['bar_percent']:.3f}", K_REFERENCE, f"{true_error:.3g}", f"{K['error_bar'] / true_error:.3g}", "", "", "", "")
    write_json(args.json, rows)


if __name__ == "__main__":
    main()
