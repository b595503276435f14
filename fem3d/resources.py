"""Memory and time of a 3D solve, predicted before anything is allocated.

Everything here is arithmetic on the mesh sizes: no scikit-fem import, no
mesh. The estimate has three parts, each calibrated on measured runs
(``benchmarks/bench_scaling.py`` prints predicted against measured):

* **assembly**: the vectorised assembly (:mod:`fem3d.assembly`) keeps per
  element and quadrature point the basis gradients (``grad``, ``gradw`` and
  their two contraction layouts, each ``(nq, nb, 3)``), scikit-fem's basis
  values and gradients ``(nb, 4, nq)`` and the scatter map of the element
  matrices ``(3 nb)^2``; a tangent assembly holds on top the tangent modulus
  ``A`` ``(nq, 81)``, one block's contraction ``(nq, 3, nb)`` and the element
  matrices with their scattered entries, ``(3 nb)^2`` twice
  (:func:`assembly_words`), and building the scatter map holds five to six more
  words per element-matrix entry while the problem is set up: that transient
  is the peak of most large solves (measured at 62,724 DOFs: 1,041 MB while
  the problem is set up, 971 MB after the first factorisation).
  :data:`MEASURED_OVER_LISTED` (scikit-fem's mapping data and temporaries) was
  fitted on the measured peak RSS of 72-6,272 elements, both mesh families,
  within 3 %, and the set-up term on the same runs after the assembly's
  tangent no longer set the peak.
* **factorisation**: entries of the factor from a power law in the tangent's
  nonzeros and the elements through the thickness, fitted on PARDISO's
  reported factor sizes (:data:`FILL_FIT`, 2.4k-190k DOFs, within 10 %);
  SuperLU stores L and U, measured 1.85x as many entries.
* **time**: assembly at :data:`ASSEMBLY_S_PER_ELEMENT` and factorisation as
  a power of the factor entries (:data:`FACTOR_TIME_FIT`), measured on 2
  cores: a rough guide (within 1.5x at 20k+ DOFs), not a promise.

A whole solve holds more than its set-up: during the Newton iterations a
tangent is assembled while the last one and its factors are alive, and the
stability analysis builds the pattern of every DOF (a second set-up transient)
and factorises each reflection class. Their peaks are fitted on full solves
(:data:`NEWTON_PEAK_FIT`, :data:`STABILITY_PEAK_FIT`), and the prediction is
the largest of the three phases.

Peak memory of a whole solve (stability analysis included), measured / predicted
(MB; PARDISO; appendix B plate ``appB`` with one hex2 per layer, architecture T
``fibT3`` with three; the fit's seven runs, within 3 %): appB 9,124 DOFs 326 / 317,
16,004: 508 / 497, 35,524: 1,003 / 1,010, 62,724: 1,681 / 1,729; fibT3 6,252:
266 / 259, 23,724: 775 / 779, 41,612: 1,307 / 1,318. Before the fit the estimate
was that of one iteration, which the stability analysis exceeded by 1.4-1.5x.
Out of the fit: appB 140,164 DOFs 3,596 / 3,782, fibT3 92,364 DOFs 2,881 / 2,858.
The set-up alone (``benchmarks/bench_scaling.py``: set-up, one tangent and one
factorisation) against ``setup_mb``: within 4 % on appB from 2,404 to 190,404
DOFs; on fibT3 from 92k DOFs that one factorisation rises 9 % above it.
Seconds per iteration measured / predicted (that run): appB 35,524 0.83 / 1.10,
140,164 3.9 / 5.8, 190,404 5.7 / 8.4; fibT3 92,364 4.6 / 5.4, 163,084 13.5 / 10.9.

:func:`check_resources` refuses a mesh whose estimate exceeds the available
memory, before the solver builds it.
"""

from dataclasses import dataclass
import os
import sys
from typing import TYPE_CHECKING

from platetheory.errors import ParameterError

if TYPE_CHECKING:
    from .options import MeshOptions

__all__ = ["ResourceEstimate", "estimate_resources", "check_resources", "available_memory_mb", "peak_memory_mb",
           "assembly_words", "BASELINE_MB", "MEASURED_OVER_LISTED", "FILL_FIT", "SOLVER_FILL", "FACTOR_TIME_FIT",
           "NEWTON_PEAK_FIT", "STABILITY_PEAK_FIT", "ASSEMBLY_S_PER_ELEMENT"]

_NODES_PER_ELEMENT = {"hex2": 27, "hexs2": 20}
#: Quadrature points per element (``fem3d.assembly.INTORDER`` = 4: 3 x 3 x 3 Gauss points).
_NQ = 27
_MB = 2.0**20


def assembly_words(nb: int, nq: int = _NQ) -> tuple[float, int, float]:
    """8-byte words per element held by the assembly: ``(persistent, extra during a tangent, extra during set-up)``.

    Persistent: ``grad``, ``gradw`` and their two contraction layouts (``4 nq nb 3``),
    scikit-fem's basis values and gradients (``nb nq 4``), the int64 scatter map and its
    boolean mask (``(3 nb)^2 (1 + 1/8)``). Tangent: ``A`` (``nq 81``), one block's
    contraction (``nq 3 nb``), the element matrices and their scattered entries (``2 (3 nb)^2``).
    Set-up: building the scatter map (:meth:`fem3d.assembly.SwellingProblem._pattern`) holds
    int64 arrays over the element-matrix entries (their positions and the kept ones) and over
    the DOF pattern's nonzeros, ``5.6 (3 nb)^2`` in all: fitted on the peaks of
    ``benchmarks/bench_scaling.py`` (35k-190k DOFs), which this term sets.
    """
    persistent = 4 * nq * nb * 3 + nb * nq * 4 + (3 * nb) ** 2 * 9 / 8
    return persistent, nq * 81 + nq * 3 * nb + 2 * (3 * nb) ** 2, 5.6 * (3 * nb) ** 2


#: Resident memory (MB) of the process before the solve (interpreter, numpy, scipy, scikit-fem): fitted.
BASELINE_MB = 86.0
#: Measured memory per element over the arrays :func:`assembly_words` lists (0.538 / 0.462 MB).
MEASURED_OVER_LISTED = 1.164
#: PARDISO's factor entries ``c * nnz(K)^p * (elements through the thickness)^q``.
FILL_FIT = (0.0548, 1.221, 0.355)
#: Factor entries of each solver relative to :data:`FILL_FIT`, and bytes per entry (value and index).
SOLVER_FILL = {"pardiso": (1.0, 8.8), "superlu": (1.85, 12.0)}
#: Factorisation seconds ``c * entries^p`` per solver, fitted at 20k-190k DOFs on 2 cores: PARDISO on
#: 14 rows of two ``bench_scaling.py`` runs with the pattern-sharing factorisation of :mod:`fem3d.linsolve`
#: (within 1.5x); SuperLU on an earlier calibration.
FACTOR_TIME_FIT = {"pardiso": (3.99e-8, 1.03), "superlu": (1.38e-10, 1.5)}
#: Newton-phase peak over the persistent arrays: ``a * set-up + b * factor`` (MB), fitted with
#: non-negative least squares on the seven solves of the module docstring (within 8 %).
NEWTON_PEAK_FIT = (1.15, 1.26)
#: Stability-phase peak over the persistent arrays: this times the set-up transient (same fit, within 3 %).
STABILITY_PEAK_FIT = 1.94
#: Assembly seconds per element for one residual and tangent (27-node hexahedra, 2 cores; 0.19-0.42 ms
#: measured over 72-6,272 elements, the block-wise assembly).
ASSEMBLY_S_PER_ELEMENT = 2.8e-4


@dataclass(frozen=True)
class ResourceEstimate:
    """Predicted size and peak memory of a solve, and the time of one of its Newton iterations.

    Attributes
    ----------
    elements_per_side : int
        As requested (``MeshOptions.elements_per_side``).
    elements, nodes, dofs : int
        Mesh elements, nodes and free displacement DOFs (exact for ``hex2``).
    nonzeros : int
        Nonzeros of the tangent on the free DOFs (within a few % of the assembled one).
    linear_solver : str
        ``"superlu"`` or ``"pardiso"``: the solver the estimate is for.
    assembly_mb, factor_mb : float
        Assembly arrays, and one factorisation (factors and work space).
    setup_mb, newton_mb, stability_mb : float
        Predicted peak resident memory of the process while the problem is set up, during
        the Newton iterations, and during the stability analysis (0 when not requested).
    peak_mb : float
        The largest of the three: the predicted peak of the solve.
    seconds_per_iteration : float
        Rough time of one Newton iteration (assembly plus factorisation).
    """

    elements_per_side: int
    elements: int
    nodes: int
    dofs: int
    nonzeros: int
    linear_solver: str
    assembly_mb: float
    factor_mb: float
    setup_mb: float
    newton_mb: float
    stability_mb: float
    peak_mb: float
    seconds_per_iteration: float
    _inputs: tuple | None = None

    def __str__(self) -> str:
        return (f"{self.dofs:,} DOFs, {self.nonzeros:,} nonzeros: about {self.peak_mb / 1024:.2g} GB and "
                f"{self.seconds_per_iteration:.2g} s per Newton iteration with {self.linear_solver}")


def _grid(n, quarter):
    return -(-n // 2) if quarter else n


def _counts(nx, nz, element, quarter):
    """(elements, nodes, free DOFs, tangent nonzeros) of an ``nx x nx x nz`` structured hexahedral mesh."""
    elements = nx * nx * nz
    if element == "hex2":
        nodes = (2 * nx + 1) ** 2 * (2 * nz + 1)
        # Two nodes couple iff they share an element in each direction; in 1D a
        # quadratic mesh of n elements has 9 n - (n - 1) such ordered pairs.
        pairs = (8 * nx + 1) ** 2 * (8 * nz + 1)
    else:
        vertices = (nx + 1) ** 2 * (nz + 1)
        nodes = vertices + 2 * nx * (nx + 1) * (nz + 1) + (nx + 1) ** 2 * nz
        # Serendipity: 20-node elements, measured pairs per node ~ those of hex2 scaled by (20/27)^2 x nodes.
        pairs = (8 * nx + 1) ** 2 * (8 * nz + 1) * (20 / 27) ** 2 * nodes / ((2 * nx + 1) ** 2 * (2 * nz + 1))
    # Symmetry planes x = 0 and y = 0 and one vertical DOF (quarter), or six rigid-motion DOFs.
    constrained = 2 * round(nodes / (2 * nx + 1)) + 1 if quarter else 6
    dofs = 3 * nodes - constrained
    nonzeros = 9 * pairs * (dofs / (3 * nodes)) ** 2
    return elements, nodes, dofs, int(nonzeros)


def _solver_name(linear_solver, dofs):
    if linear_solver == "auto":
        from .linsolve import PARDISO_FROM, _has_pypardiso
        return "pardiso" if dofs >= PARDISO_FROM and _has_pypardiso() else "superlu"
    if linear_solver not in SOLVER_FILL:
        raise ParameterError("linear_solver", linear_solver, "auto, " + " or ".join(SOLVER_FILL))
    return linear_solver


def estimate_resources(layers: int, options: "MeshOptions", quarter: bool,
                       linear_solver: str = "auto", stability: bool = True) -> ResourceEstimate:
    """Predict DOFs, nonzeros, memory and time of a solve (module docstring), without allocating.

    Parameters
    ----------
    layers : int
        Number of layers of the plate.
    options : MeshOptions
        Only ``elements_per_side``, ``elements_per_layer`` and ``element`` are read.
    quarter : bool
        Quarter model (``fem3d.mesh.quarter_is_exact`` and ``symmetry != "full"``).
    linear_solver : {"auto", "superlu", "pardiso"}
    stability : bool
        The solve analyses the stability of its state (the default of ``solve_steady_state``).

    Returns
    -------
    ResourceEstimate

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> e = estimate_resources(2, SimpleNamespace(elements_per_side=12, elements_per_layer=1, element="hex2"), True,
    ...                        "superlu")
    >>> e.dofs, e.elements
    (2404, 72)
    """
    n, nz, element = options.elements_per_side, options.elements_per_layer, options.element
    assert n is not None and nz is not None  # MeshOptions fills in its defaults
    nx = _grid(n, quarter)
    elements, nodes, dofs, nnz = _counts(nx, layers * nz, element, quarter)
    solver = _solver_name(linear_solver, dofs)
    persistent, tangent, setup = (8 * MEASURED_OVER_LISTED * elements * w / _MB
                                  for w in assembly_words(_NODES_PER_ELEMENT[element]))
    c, p, q = FILL_FIT
    ratio, size = SOLVER_FILL[solver]
    entries = ratio * c * nnz**p * (layers * nz) ** q
    factor_mb = size * entries / _MB
    held = BASELINE_MB + persistent
    a, b = NEWTON_PEAK_FIT
    setup_mb, newton_mb = held + setup, held + a * setup + b * factor_mb
    stability_mb = held + STABILITY_PEAK_FIT * setup if stability else 0.0
    ct, pt = FACTOR_TIME_FIT[solver]
    seconds = ASSEMBLY_S_PER_ELEMENT * elements * (_NODES_PER_ELEMENT[element] / 27) ** 2 + ct * entries**pt
    return ResourceEstimate(n, elements, nodes, dofs, nnz, solver, persistent + tangent, factor_mb, setup_mb,
                            newton_mb, stability_mb, max(setup_mb, newton_mb, stability_mb), seconds,
                            (layers, nz, element, quarter, solver, stability))


def _proc_mb(path, field):
    """A ``kB`` field of a Linux ``/proc`` file in MB, or None where there is no such file or field."""
    try:
        with open(path) as fh:
            for line in fh:
                if line.startswith(field + ":"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return None


def available_memory_mb() -> float | None:
    """Memory (MB) available to a new allocation: ``MemAvailable`` on Linux, physical memory elsewhere, or None."""
    available = _proc_mb("/proc/meminfo", "MemAvailable")
    if available is not None:
        return available
    try:
        return os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE") / _MB
    except (AttributeError, ValueError, OSError):
        return None


def check_resources(estimate: ResourceEstimate, available: float | None = None) -> ResourceEstimate:
    """Raise ``ParameterError("elements_per_side", ...)`` when ``estimate`` needs more memory than is available.

    Parameters
    ----------
    estimate : ResourceEstimate
    available : float, optional
        Available memory (MB); default :func:`available_memory_mb` (no check when unknown).

    Returns
    -------
    ResourceEstimate
        ``estimate``, when it fits.

    Raises
    ------
    ParameterError
        Names ``elements_per_side``, the estimate against the available memory
        and the range of ``elements_per_side`` that fits.
    """
    available = available_memory_mb() if available is None else available
    if available is None or estimate.peak_mb <= available:
        return estimate
    assert estimate._inputs is not None  # recorded by estimate_resources
    layers, nz, element, quarter, solver, stability = estimate._inputs
    fits = [n for n in range(1, estimate.elements_per_side)
            if _peak(n, layers, nz, element, quarter, solver, stability) <= available]
    valid = f"an integer in [1, {fits[-1]}]" if fits else "none fits"
    raise ParameterError("elements_per_side", estimate.elements_per_side,
                         f"{estimate.peak_mb / 1024:.1f} GB needed, {available / 1024:.1f} GB available "
                         f"({estimate.dofs:,} DOFs with {solver}); {valid} with elements_per_layer = {nz}")


def _peak(n, layers, nz, element, quarter, solver, stability):
    from types import SimpleNamespace
    return estimate_resources(layers, SimpleNamespace(elements_per_side=n, elements_per_layer=nz, element=element),
                              quarter, solver, stability).peak_mb


def peak_memory_mb() -> float | None:
    """Peak resident memory (MB) of this process so far, or None where unavailable.

    On Linux the high-water mark of this process's own address space (``VmHWM`` of
    ``/proc/self/status``): ``getrusage``'s ``ru_maxrss`` survives ``fork`` and ``exec``,
    so a fresh child of a large process would report its parent's peak.
    """
    peak = _proc_mb("/proc/self/status", "VmHWM")
    if peak is not None:
        return peak
    try:
        import resource
    except ImportError:
        return None
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return rss / _MB if sys.platform == "darwin" else rss / 1024.0
