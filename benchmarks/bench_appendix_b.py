"""Mesh ladder on the paper's appendix B case: DOFs, Newton iterations, timings, K, and its error bar.

Square plate, L = 1 cm, h/L = 0.07, beta = 0.6, G_b = 1e7 Pa, alpha = 0.7.
Times are the solver's own (no interpreter start-up), the median of
``--repeat`` runs; the stability analysis is timed separately. Every SuperLU
row also prints the estimated error of ``fem3d.accuracy.estimate_error`` (two
probe solves, not timed) beside the true error against the independent
reference: the estimate must not be below it. ``--user`` prints instead what a user waits for:
``gelsheets solve appendix_b --tol T --json`` in a fresh process per run, error bars and the
four-class stability included, at the tolerances of a work-precision comparison (1 % and 0.1 %):
the mesh the tolerance loop chose, K with its bar and its true error, the command's own
``wall_time_s`` and the whole process's time (interpreter start-up and imports included), the
medians of ``--repeat`` runs. Run on a quiet machine:

    python benchmarks/bench_appendix_b.py [--repeat 3] [--json out.json] [--user]
"""

import argparse
import json
import statistics
import subprocess
import sys
import time

from comparison.paper import K_REFERENCE, K_REFERENCE_UNCERTAINTY, appendix_b_plate
from fem3d import MeshOptions, solve_steady_state
from fem3d.accuracy import estimate_error
from _table import print_header, print_row, write_json

LADDER = [(4, 1, "hex2"), (6, 1, "hex2"), (8, 1, "hex2"), (10, 1, "hex2"), (12, 1, "hex2"),
          (16, 1, "hex2"), (20, 1, "hex2"), (24, 1, "hex2"), (12, 2, "hex2"),
          (8, 1, "hexs2"), (12, 1, "hexs2"), (16, 1, "hexs2"), (24, 1, "hexs2")]


def run(n, nz, element, linear_solver, repeat, stability):
    plate = appendix_b_plate()
    runs = [solve_steady_state(plate, mesh=MeshOptions(n, nz, element), linear_solver=linear_solver,
                               stability=stability) for _ in range(repeat)]
    med = lambda key: statistics.median(getattr(r, key) for r in runs)  # noqa: E731
    r = runs[0]
    return {"elements_per_side": n, "elements_per_layer": nz, "element": element,
            "linear_solver": linear_solver, "dofs": r.dofs, "newton_iterations": r.newton_iterations,
            "assembly_s": med("assembly_time_s"), "linear_solve_s": med("linear_solve_time_s"),
            "stability_s": med("stability_time_s"),
            "total_s": med("wall_time_s") - med("stability_time_s"),
            "K": r.gaussian_curvature, "stable": r.stable,
            "K_error_estimate": (estimate_error(plate, mesh=MeshOptions(n, nz, element), stability=False)
                                 .estimate.errors["gaussian_curvature"] if linear_solver == "superlu" else None)}


def user_run(tolerance, repeat):
    """``gelsheets solve appendix_b --tol tolerance --json`` ``repeat`` times, each in a new process."""
    runs = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = subprocess.run([sys.executable, "-m", "comparison.cli", "solve", "appendix_b", "--tol", str(tolerance),
                              "--json", "--quiet"], check=True, capture_output=True, text=True).stdout
        runs.append((time.perf_counter() - t0, json.loads(out)))
    whole = statistics.median(t for t, _ in runs)
    d = runs[0][1]
    K, bar = d["gaussian_curvature"], d["gaussian_curvature_error"]
    return {"tolerance": tolerance, "mesh": f"{d['elements_per_side']}x{d['elements_per_layer']}", "dofs": d["dofs"],
            "K": K, "K_error_bar": bar, "K_true_error": abs(K - K_REFERENCE), "stable": d["stable"],
            "wall_time_s": statistics.median(r["wall_time_s"] for _, r in runs), "whole_process_s": whole}


def user_main(repeat, path):
    print(f"gelsheets solve appendix_b --tol T (error bars and four-class stability included; K reference "
          f"{K_REFERENCE} +- {K_REFERENCE_UNCERTAINTY}); medians of {repeat} runs\n")
    print_header("tol", "mesh", "DOFs", "K 1/m^2", "bar", "true error", "true error %", "stable", "wall_time_s",
                 "whole process s")
    rows = [user_run(tol, repeat) for tol in (1e-2, 1e-3)]
    for r in rows:
        print_row(r["tolerance"], r["mesh"], r["dofs"], f"{r['K']:.3f}", f"{r['K_error_bar']:.3g}",
                  f"{r['K_true_error']:.3g}", f"{100 * r['K_true_error'] / K_REFERENCE:.3f}", r["stable"],
                  f"{r['wall_time_s']:.2f}", f"{r['whole_process_s']:.2f}")
    write_json(path, rows)


def _percent(error, value):
    return "" if error is None else f"{100 * error / abs(value):.3f} %"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--json", help="also write the rows to this file")
    ap.add_argument("--solvers", default="superlu,pardiso", help="comma-separated linear solvers to compare")
    ap.add_argument("--user", action="store_true", help="time the command a user runs instead (see above)")
    args = ap.parse_args()
    if args.user:
        user_main(args.repeat, args.json)
        return
    solvers = args.solvers.split(",")
    rows = [run(n, nz, el, "superlu", args.repeat, True) for n, nz, el in LADDER]
    for s in solvers:
        if s != "superlu":
            try:
                rows += [run(n, nz, "hex2", s, args.repeat, False) for n, nz in [(8, 1), (12, 1), (16, 1), (24, 1), (32, 1)]]
            except ImportError:
                print(f"({s} not installed: skipped)")
    rows += [run(32, 1, "hex2", "superlu", 1, False)]
    finest = max((r for r in rows if r["element"] == "hex2"), key=lambda r: r["dofs"])["K"]
    print(f"finest K = {finest:.3f} 1/m^2 (reference {K_REFERENCE} +- {K_REFERENCE_UNCERTAINTY})\n")
    print_header("n", "per layer", "element", "solver", "DOFs", "Newton", "assembly s", "solve s", "total s",
                 "stab. s", "K 1/m^2", "vs finest", "vs ref", "estimated")
    for r in rows:
        r["error_vs_finest"] = abs(r["K"] / finest - 1.0)
        r["error_vs_reference"] = abs(r["K"] / K_REFERENCE - 1.0)
        print_row(r["elements_per_side"], r["elements_per_layer"], r["element"], r["linear_solver"], r["dofs"],
                  r["newton_iterations"], f"{r['assembly_s']:.3f}", f"{r['linear_solve_s']:.3f}",
                  f"{r['total_s']:.3f}", f"{r['stability_s']:.3f}", f"{r['K']:.2f}",
                  f"{100 * r['error_vs_finest']:.3f} %", f"{100 * r['error_vs_reference']:.3f} %",
                  _percent(r["K_error_estimate"], r["K"]))
    for key, what in (("error_vs_finest", "the finest value"), ("error_vs_reference", "the reference")):
        for tol in (1e-2, 1e-3):
            ok = [r for r in rows if r[key] <= tol]
            if ok:
                best = min(ok, key=lambda r: r["total_s"])
                print(f"K within {100 * tol:g} % of {what}: {best['total_s']:.3f} s (n = {best['elements_per_side']}, "
                      f"{best['element']}, {best['linear_solver']}, {best['dofs']} DOFs)")
    write_json(args.json, rows)


if __name__ == "__main__":
    main()
