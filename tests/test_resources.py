"""Predicted sizes and memory of a 3D solve (fem3d.resources) against the real thing."""

import json
import subprocess
import sys
import time
import tracemalloc

import pytest

from fem3d import MeshOptions
from fem3d.assembly import SwellingProblem
from fem3d.mesh import plate_mesh, quarter_is_exact
from fem3d.resources import available_memory_mb, check_resources, estimate_resources, peak_memory_mb
from platetheory import Bath, ParameterError, bilayer

#: Measured peak memory of a whole solve over predicted must lie in [1 / MEMORY_FACTOR, MEMORY_FACTOR]:
#: the fit's runs are within 3 % (stability phase) and 8 % (Newton phase); the rest is for other
#: machines' interpreters and allocators.
MEMORY_FACTOR = 1.2
OBLIQUE = bilayer(1e5, 0.7, 0.6, 7e-4, top_fibres=(1, 1, 0), fibre_stiffness=10.0)


@pytest.mark.parametrize("plate, options", [
    (bilayer(1e7, 0.7, 0.6, 7e-4), MeshOptions(10)),
    (bilayer(1e7, 0.7, 0.6, 7e-4), MeshOptions(5, 3)),
    (OBLIQUE, MeshOptions(4, 2)),
])
def test_sizes_match_the_assembled_problem(plate, options):
    quarter = quarter_is_exact(plate)
    est = estimate_resources(len(plate.layers), options, quarter, "superlu")
    prob = SwellingProblem(plate_mesh(plate, options), plate, Bath(), options.element)
    assert (est.elements, est.nodes, est.dofs) == (prob.basis.mesh.t.shape[1], prob.nnodes, len(prob.free))
    # The pattern count is exact before the constrained rows and columns are dropped.
    assert est.nonzeros == pytest.approx(prob._nnz, rel=0.05)


CHILD = """
import json, warnings
from fem3d import MeshOptions, solve_steady_state
from fem3d.resources import estimate_resources, peak_memory_mb
from platetheory import bilayer
warnings.simplefilter("ignore")
plate, options = bilayer(1e7, 0.7, 0.6, 7e-4), MeshOptions({n}, {nz})
solve_steady_state(plate, mesh=options, linear_solver="{solver}", stability={stability})
estimate = estimate_resources(2, options, True, "{solver}", {stability})
print(json.dumps([peak_memory_mb(), estimate.peak_mb, estimate.setup_mb]))
"""


@pytest.mark.parametrize("n, nz, solver, stability", [(24, 1, "auto", True), (12, 3, "superlu", True),
                                                      (24, 1, "auto", False)])
def test_predicted_peak_memory_of_a_whole_solve_within_the_stated_factor(n, nz, solver, stability):
    out = subprocess.run([sys.executable, "-c", CHILD.format(n=n, nz=nz, solver=solver, stability=stability)],
                         capture_output=True, text=True, check=True, timeout=120)
    measured, predicted, setup = json.loads(out.stdout.splitlines()[-1])
    assert 1.0 / MEMORY_FACTOR <= measured / predicted <= MEMORY_FACTOR
    # The set-up alone, the former estimate, is exceeded by the solve's later phases.
    assert measured > MEMORY_FACTOR * setup or not stability


def test_a_huge_mesh_is_refused_quickly_without_allocating():
    tracemalloc.start()
    start = time.perf_counter()
    est = estimate_resources(2, MeshOptions(500), quarter_is_exact(OBLIQUE), "superlu")
    with pytest.raises(ParameterError) as info:
        check_resources(est, available=23.9 * 1024)
    elapsed = time.perf_counter() - start
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert elapsed < 0.5 and peak < 1e6
    err = info.value
    assert err.name == "elements_per_side" and err.value == 500
    assert "GB needed, 23.9 GB available" in str(err) and "an integer in [1, " in str(err)
    largest = int(err.valid.split("[1, ")[1].split("]")[0])
    # The range offered must itself pass the check, and one more element per side must not.
    check_resources(estimate_resources(2, MeshOptions(largest), False, "superlu"), available=23.9 * 1024)
    with pytest.raises(ParameterError):
        check_resources(estimate_resources(2, MeshOptions(largest + 1), False, "superlu"), available=23.9 * 1024)


def test_memory_queries_are_positive():
    assert available_memory_mb() > 0 and peak_memory_mb() > 0
