"""Hard cases of the 3D solver: Newton iterations, timings and peak memory, against appendix B.

Each case runs in a fresh process (so its peak resident memory is its own),
after a tiny warm-up solve in that process (one-time imports are not a solve's cost),
``--repeat`` times (timings are the medians, as the machine's speed drifts; peak
memory is the first solve's), each solve followed by an appendix-B default solve
(12 elements per side) in the same process: the ``x appB`` column is the case's
median total time over the median of those appendix-B solves. Times are the solver's own
(``SteadyState`` timings; ``total`` is the wall time of
``solve_steady_state``, stability analysis included); ``predicted MB`` is
:func:`fem3d.resources.estimate_resources`'s peak for the solve. Newton iterations are
all of a solve's; for a mesh with several elements per layer, which starts from
the solve with one, ``15 (10 + 5)`` gives that solve's and the mesh's own.

The cases are the slow scenes of the speed issue:

* ``thin seeded``: h/L 0.01, G_b 1e7, alpha 0.7, ``imperfection = 0.02``;
* ``fibres 45 deg``: top-layer fibres at 45 degrees, gamma 10, G_b 1e5 (full plate);
* ``architecture T``: fibres along y in the top layer, gamma 10, G_b 1e5,
  12 elements per side and 3 per layer;
* ``G_b 1e9 / alpha 0.05``: the strongest contrast (continuation);
* ``three layers``: G 1e7 / 5e6 / 1e6 (fractions 0.3 / 0.3 / 0.4), whose
  symmetric state is unstable.

Run on a quiet machine (several minutes; ``--small``: coarse meshes, about a minute):

    python benchmarks/bench_hard_cases.py [--small] [--only NAME ...] [--repeat N]
"""

import argparse
import concurrent.futures
import multiprocessing
import resource
import sys
import warnings
from _table import print_header, print_row

DIAGONAL = (0.5**0.5, 0.5**0.5, 0.0)
REFERENCE = "appendix B (default)"


def cases(small):
    """``{name: (plate, bath, mesh, imperfection)}``; ``small``: coarse meshes with the same physics."""
    from platetheory import Bath, GelLayer, LayeredPlate, bilayer
    from fem3d import MeshOptions

    n = (lambda full, coarse: coarse) if small else (lambda full, coarse: full)  # noqa: E731
    return {
        "appendix B (default)": (bilayer(1e7, 0.7, 0.6, 7e-4), Bath(), MeshOptions(), 0.0),
        "thin seeded": (bilayer(1e7, 0.7, 0.6, 1e-4), Bath(), MeshOptions(n(12, 8)), 0.02),
        "fibres 45 deg": (bilayer(1e5, 0.7, 0.6, 7e-4, top_fibres=DIAGONAL, fibre_stiffness=10.0), Bath(),
                          MeshOptions(n(12, 6)), 0.0),
        "architecture T": (bilayer(1e5, 0.7, 0.6, 7e-4, top_fibres=(0.0, 1.0, 0.0), fibre_stiffness=10.0), Bath(),
                           MeshOptions(n(12, 6), n(3, 2)), 0.0),
        "G_b 1e9 / alpha 0.05": (bilayer(1e9, 0.05, 0.6, 7e-4), Bath(), MeshOptions(n(12, 4)), 0.0),
        "three layers": (LayeredPlate((GelLayer(1e7, thickness_fraction=0.3), GelLayer(5e6, thickness_fraction=0.3),
                                       GelLayer(1e6, thickness_fraction=0.4)), 1e-2, 1e-2, 7e-4), Bath(),
                         MeshOptions(n(12, 6)), 0.0),
    }


def _peak_mb():
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak / 2**20 if sys.platform == "darwin" else peak / 2**10  # bytes on macOS, KiB on Linux


def run_case(name, small, repeat):
    """Solve one case ``repeat`` times (in the calling process); the row as a dict of medians."""
    import statistics

    from fem3d import ConvergenceError, MeshOptions, solve_steady_state
    from platetheory import bilayer

    warnings.simplefilter("ignore")
    # A tiny warm-up solve first, so that no row pays the process's one-time imports
    # (scikit-fem's element set-up, pypardiso and MKL): the table compares the cost per solve.
    solve_steady_state(bilayer(1e7, 0.7, 0.6, 7e-4), mesh=MeshOptions(2))
    table = cases(small)
    reference = table[REFERENCE]
    plate, bath, mesh, imperfection = table[name]
    runs, references = [], []
    try:
        for i in range(repeat):
            runs.append(solve_steady_state(plate, bath, mesh, imperfection=imperfection))
            if i == 0:
                peak_mb = _peak_mb()  # the first solve's, before any appendix-B solve in this process
            # An appendix-B solve after each solve of the case: the VM's speed drifts by up to 2x
            # within a run, so a ratio to a reference measured minutes earlier drifts with it.
            if name != REFERENCE:
                references.append(solve_steady_state(*reference[:3]).wall_time_s)
    except ConvergenceError as err:
        return {"case": name, "outcome": "ConvergenceError", "its": err.iterations, "peak_mb": _peak_mb()}
    s = runs[0]
    median = lambda key: statistics.median(getattr(r, key) for r in runs)  # noqa: E731
    total = median("wall_time_s")
    from fem3d.mesh import quarter_is_exact
    from fem3d.resources import estimate_resources
    predicted = estimate_resources(len(plate.layers), mesh, quarter_is_exact(plate) and mesh.symmetry != "full").peak_mb
    its = s.newton_iterations
    if s.layer_start_iterations:  # "in all (one element per layer + the mesh's)"
        its = f"{its} ({s.layer_start_iterations} + {its - s.layer_start_iterations})"
    return {"case": name, "outcome": "converged", "dofs": s.dofs, "its": its,
            "cont": s.continuation_steps, "assembly_s": median("assembly_time_s"),
            "solve_s": median("linear_solve_time_s"), "stability_s": median("stability_time_s"),
            "total_s": total, "ratio": total / statistics.median(references) if references else 1.0,
            "peak_mb": peak_mb, "predicted_mb": predicted, "K": s.gaussian_curvature, "stable": s.stable}


def run_fresh(name, small, repeat):
    """:func:`run_case` in a new interpreter, so that ``peak_mb`` is the case's alone."""
    with concurrent.futures.ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
        return pool.submit(run_case, name, small, repeat).result()


def main():
    """Print the table (Markdown)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--small", action="store_true", help="coarse meshes (same physics)")
    ap.add_argument("--only", nargs="*", help="case names to run (appendix B always runs)")
    ap.add_argument("--repeat", type=int, default=3, help="solves per case; the timings are their medians")
    args = ap.parse_args()
    names = list(cases(args.small))
    rows = [run_fresh(n, args.small, args.repeat) for n in names if n == REFERENCE or not args.only or n in args.only]
    print_header("case", "DOFs", "Newton its", "cont. steps", "assembly s", "solve s", "stability s", "total s",
                 "peak MB", "predicted MB", "x appB", "K 1/m^2", "stable")
    for r in rows:
        if r["outcome"] != "converged":
            print_row(r["case"], "", f"{r['its']} ({r['outcome']})", *[""] * 5, f"{r['peak_mb']:.0f}", "", "", "", "")
            continue
        print_row(r["case"], r["dofs"], r["its"], r["cont"], f"{r['assembly_s']:.2f}", f"{r['solve_s']:.2f}",
                  f"{r['stability_s']:.2f}", f"{r['total_s']:.2f}", f"{r['peak_mb']:.0f}", f"{r['predicted_mb']:.0f}",
                  f"{r['ratio']:.1f}", f"{r['K']:.6g}", r["stable"])

if __name__ == "__main__":
    main()
