"""Conditioning and Newton effort of the 3D model across the parameter box (issue 5, item 2).

For each case, on a coarse mesh (4 elements per side, one per layer; 6 per
side for the thin plate, which the mesh check would otherwise flag), report
Newton iterations, continuation steps, wall time, and the spectrum of the
constrained tangent at the solution: its largest and smallest eigenvalues
(nondimensional, stress unit ``R T / Omega``) and the condition number
``|lambda|_max / |lambda|_min``. The spectrum is computed densely (the coarse
tangents have a few hundred DOFs), so it does not depend on an iterative
eigensolver. The solver's own stability check (shift-invert Lanczos) is run
too and its failures are reported.

Run: ``python benchmarks/bench_conditioning.py`` (about a minute on one core).
"""

import time
import warnings

import numpy as np

from fem3d import ConvergenceError, MeshOptions, solve_steady_state
from fem3d.stability import StabilityError
from platetheory import Bath, GelLayer, LayeredPlate, bilayer
from _table import print_header, print_row

DRY = Bath(chemical_potential=-1e4)
COARSE = MeshOptions(elements_per_side=4)


def cases():
    """(label, plate, bath, mesh) over the corners and edges of the box."""
    out = []
    for G in (1e3, 1e6, 1e9):
        for alpha in (0.05, 0.7):
            for bath, bname in ((Bath(), "mu 0"), (DRY, "mu -1e4")):
                out.append((f"G {G:.0e} alpha {alpha} {bname}", bilayer(G, alpha, 0.6, 7e-4), bath, COARSE))
    out += [
        ("thin h/L 0.01 (6/side)", bilayer(1e7, 0.7, 0.6, 1e-4), Bath(), MeshOptions(6)),
        ("thick h/L 0.3", bilayer(1e7, 0.7, 0.6, 3e-3), Bath(), COARSE),
        ("slender AR 0.1", bilayer(1e7, 0.7, 0.6, 7e-4, 1e-3, 1e-2), Bath(), COARSE),
        ("fibres gamma 100 (T)", bilayer(1e6, 0.7, 0.6, 7e-4, top_fibres=(0, 1, 0), fibre_stiffness=100.0),
         Bath(), COARSE),
        ("chi 1.2", bilayer(1e7, 0.7, 0.6, 7e-4, chi=1.2), Bath(), COARSE),
        ("beta 0.05", bilayer(1e7, 0.5, 0.05, 7e-4), Bath(), COARSE),
        ("beta 0.95", bilayer(1e7, 0.5, 0.95, 7e-4), Bath(), COARSE),
        ("J ratio > 10x (chi 1.2 / 0)", LayeredPlate((GelLayer(1e8, 1.2, 0.5), GelLayer(1e5, 0.0, 0.5)),
                                                     1e-2, 1e-2, 7e-4), Bath(), COARSE),
    ]
    return out


def spectrum(state):
    """Largest and smallest-magnitude eigenvalues of the constrained tangent at ``state``."""
    problem = state.problem
    x = (state.displacement / problem.plate_mesh.length_scale)[problem.free]
    _, K = problem.residual_and_tangent(problem.full_vector(x))
    lam = np.linalg.eigvalsh(K.toarray())
    return lam[-1], lam[0], lam[np.argmin(np.abs(lam))]


def run_case(label, plate, bath, mesh):
    """One row of the table, as a dict."""
    row = {"case": label}
    t0 = time.perf_counter()
    try:
        try:
            state = solve_steady_state(plate, bath, mesh=mesh)
            row["eigsh"] = "ok"
        except StabilityError:
            row["eigsh"] = "StabilityError"
            state = solve_steady_state(plate, bath, mesh=mesh, stability=False)
    except ConvergenceError as exc:
        row.update(outcome="ConvergenceError", its=exc.iterations, wall=time.perf_counter() - t0)
        return row
    lmax, lmin, lsmall = spectrum(state)
    row.update(outcome="converged", its=state.newton_iterations, cont=state.continuation_steps,
               wall=time.perf_counter() - t0, dofs=state.dofs, lmax=lmax, lmin=lmin,
               cond=abs(lmax) / abs(lsmall), stable=lmin > 0, K=state.gaussian_curvature)
    return row


def main():
    """Print the table (Markdown)."""
    warnings.simplefilter("ignore")
    print_header("case", "outcome", "Newton its", "cont. steps", "wall (s)", "DOFs", "lambda_max", "lambda_min",
                 "cond", "stable", "stability analysis", "K (1/m^2)")
    for case in cases():
        r = run_case(*case)
        if r["outcome"] != "converged":
            print_row(r["case"], r["outcome"], r["its"], "-", f"{r['wall']:.2f}", *[""] * 7)
            continue
        print_row(r["case"], "converged", r["its"], r["cont"], f"{r['wall']:.2f}", r["dofs"], f"{r['lmax']:.3g}",
                  f"{r['lmin']:.3g}", f"{r['cond']:.2e}", r["stable"], r["eigsh"], f"{r['K']:.4g}")

if __name__ == "__main__":
    main()
