"""The axisymmetric disk (platetheory.plate.axisymmetric): derivatives, kinematics, closed forms, the 2D plate.

The derivative checks are central differences of step 1e-6 on states and modes of a few hundredths, on a
section whose stretching and bending terms are alike (so no term hides below another's tolerance): their
truncation (h^2 times the third derivative) and roundoff (eps / h times the value) are both about 1e-10 of
the largest entry (measured 1e-11 to 2e-10), so 1e-6 of it leaves room for other states' roundoff and still
catches a wrong term (every mutation of a term tried failed them).
"""

import numpy as np
import pytest

from platetheory.errors import ParameterError, SolverError
from platetheory.mansfield import mansfield_critical_curvature, mansfield_curvatures
from platetheory.plate import (
    AxisymmetricDisk,
    PlateSection,
    axisymmetric_critical_point,
    gel_disk_critical_point,
    gel_section,
    isotropic_section,
    lenticular_profile,
    mode_stability,
    plate_model,
    plate_stability,
    quarter_mesh,
    solve_axisymmetric,
    solve_plate,
)
from platetheory.plate.axisymmetric import _PARITY, _Y0, _koiter, _mode_map, _von_karman

KINEMATICS = ("koiter", "von-karman")
PROFILES = {"uniform": None, "lenticular": lenticular_profile(1.0)}
MANSFIELD = mansfield_critical_curvature(0.01, 1.0, 0.3)
FD_STEP, FD_RTOL = 1e-6, 1e-6


def _section(profile=None, curvature=0.04, thickness=0.01):
    return isotropic_section(1.0, 0.3, thickness, (curvature, curvature, 0.0), profile)


def _balanced(profile):
    """A section whose stretching and bending energies are alike (t = 1 m: D = A / 12) for the derivative
    checks, so that an error in a bending term is not lost below the membrane entries' tolerance."""
    return _section(profile, 0.5, 1.0)


def _family(section):
    return lambda k: section.with_natural_curvature((k, k, 0.0))


def _random(size, fixed, seed):
    x = 0.05 * np.random.default_rng(seed).normal(size=size)
    x[fixed] = 0.0
    return x


def _central(f, x):
    """Central differences of ``f`` in every entry of ``x``, one row per entry."""
    return np.array([(f(x + FD_STEP * e) - f(x - FD_STEP * e)) / (2 * FD_STEP) for e in np.eye(len(x))])


def _mode_energy(disk, x, n, mode, gradient=False):
    """The 2D energy (J) of the state ``x`` plus the mode, or its gradient in the mode's DOFs, integrated in
    theta by the trapezoid rule on 4 n + 8 angles: exact for the trig polynomials of degree < 4 n + 8 the
    terms up to fourth order in the mode are, so the finite differences see the exact theta integral."""
    b, dofs = disk.mode_map(n), disk._mode_dofs
    y0, dy = disk._y(x), np.einsum("pik,pk->pi", b, mode[dofs])
    angles = 2 * np.pi * np.arange(4 * n + 8) / (4 * n + 8)
    total = np.zeros(len(mode)) if gradient else 0.0
    for t in angles:
        factor = np.where(_PARITY, np.cos(n * t), np.sin(n * t))
        out = disk._density(y0 + factor * dy, int(gradient))
        weight = 2 * np.pi / len(angles) * disk.weight
        if gradient:
            np.add.at(total, dofs, weight[:, None] * np.einsum("pik,pi->pk", b, out[1] * factor))
        else:
            total += weight @ out[0]
    return total


@pytest.mark.parametrize("profile", PROFILES)
@pytest.mark.parametrize("kinematics", KINEMATICS)
def test_residual_and_hessian_are_the_derivatives_of_the_energy(kinematics, profile):
    disk = AxisymmetricDisk(_balanced(PROFILES[profile]), 1.0, 3, kinematics, grading=2.0)
    x = _random(disk.size, disk.fixed, 1)
    r, h = disk.residual(x), disk.hessian(x)
    assert np.abs(_central(disk.energy, x) - r).max() <= FD_RTOL * np.abs(r).max()
    assert np.abs(_central(disk.residual, x) - h).max() <= FD_RTOL * np.abs(h).max()
    assert np.array_equal(h, h.T)


@pytest.mark.parametrize("kinematics", KINEMATICS)
def test_the_density_derivatives_hold_at_any_local_state(kinematics):
    # off the axisymmetric states too, where the shear and twist terms (zero on them) enter
    disk = AxisymmetricDisk(_balanced(None), 1.0, 1, kinematics)
    y = _Y0 + 0.1 * np.random.default_rng(4).normal(size=(len(disk.rho), 15))
    _, gradient, hessian = disk._density(y, 2)
    steps = FD_STEP * np.eye(15)
    fd = np.stack([disk._density(y + e, 0)[0] - disk._density(y - e, 0)[0] for e in steps], 1) / (2 * FD_STEP)
    assert np.abs(fd - gradient).max() <= FD_RTOL * np.abs(gradient).max()
    fd = np.stack([disk._density(y + e, 1)[1] - disk._density(y - e, 1)[1] for e in steps], 1) / (2 * FD_STEP)
    assert np.abs(fd - hessian).max() <= FD_RTOL * np.abs(hessian).max()


@pytest.mark.parametrize("n", (0, 1, 2, 3))
@pytest.mark.parametrize("profile", PROFILES)
@pytest.mark.parametrize("kinematics", KINEMATICS)
def test_the_mode_matrix_is_the_second_variation_of_the_2d_energy(kinematics, profile, n):
    disk = AxisymmetricDisk(_balanced(PROFILES[profile]), 1.0, 2, kinematics, grading=2.0)
    x = _random(disk.size, disk.fixed, 2)
    mode = _random(3 * disk.n_field, disk.mode_constraints(n), 3)
    gradient = _mode_energy(disk, x, n, mode, gradient=True)
    fd = _central(lambda m: _mode_energy(disk, x, n, m), mode)
    assert np.abs(fd - gradient).max() <= FD_RTOL * np.abs(gradient).max()
    k = disk.mode_matrix(x, n)
    fd = _central(lambda m: _mode_energy(disk, x, n, m, gradient=True), np.zeros_like(mode))
    assert np.abs(fd - k).max() <= FD_RTOL * np.abs(k).max()
    assert disk.second_variation(x, n, mode[:, None])[0] == pytest.approx(mode @ k @ mode, rel=1e-10)
    if n == 0:  # the axisymmetric mode (U, W) is a variation of the state (u, w)
        keep = np.r_[:disk.n_field, 2 * disk.n_field:3 * disk.n_field]
        assert np.abs(k[np.ix_(keep, keep)] - disk.hessian(x)).max() <= 1e-12 * np.abs(k).max()


def _cartesian_derivatives(phi, point, h=1e-4):
    """First (2, 3) and second (2, 2, 3) Cartesian derivatives of ``phi(x, y)`` by central differences."""
    e = np.eye(2) * h
    first = np.array([(phi(*(point + e[a])) - phi(*(point - e[a]))) / (2 * h) for a in range(2)])
    second = np.array([[(phi(*(point + e[a] + e[b])) - phi(*(point + e[a] - e[b])) - phi(*(point - e[a] + e[b]))
                         + phi(*(point - e[a] - e[b]))) / (4 * h * h) for b in range(2)] for a in range(2)])
    return first, second


@pytest.mark.parametrize("n", (0, 1, 2, 3))
def test_the_polar_derivatives_are_those_of_the_cartesian_mid_surface(n):
    # a state and a mode as polynomials of rho (value, first and second derivative)
    u, w = np.poly1d([-0.05, 0.1, 0.0, 0.0]), np.poly1d([0.3, 0.0, 0.0])
    modes = [np.poly1d([0.1, 0.2, 0.0]), np.poly1d([0.2, 0.0, -0.3, 0.0]), np.poly1d([-0.2, 0.5, 0.0, 0.0])]
    rho0, theta0 = 0.6, 0.4

    def phi(x, y):
        rho, t = np.hypot(x, y), np.arctan2(y, x)
        e_rho, e_theta, e_z = np.array([np.cos(t), np.sin(t), 0]), np.array([-np.sin(t), np.cos(t), 0]), np.eye(3)[2]
        big_u, big_v, big_w = (m(rho) for m in modes)
        return ((rho + u(rho) + big_u * np.cos(n * t)) * e_rho + big_v * np.sin(n * t) * e_theta
                + (w(rho) + big_w * np.cos(n * t)) * e_z)
    first, second = _cartesian_derivatives(phi, rho0 * np.array([np.cos(theta0), np.sin(theta0)]))
    c, s = np.cos(theta0), np.sin(theta0)
    frame, basis = np.array([[c, s], [-s, c]]), np.array([[c, s, 0], [-s, c, 0], [0, 0, 1]])
    g = frame @ first @ basis.T
    hess = np.einsum("ia,jb,abk,lk->ijl", frame, frame, second, basis)
    expected = np.concatenate([g[0], g[1], hess[0, 0], hess[1, 1], hess[0, 1]])

    rho = np.array([rho0])
    values = [np.array([[f(rho0), f.deriv()(rho0), f.deriv(2)(rho0)] for f in fs]).T for fs in ((u, w), modes)]
    state = _mode_map(rho, 0, values[0][0][None], values[0][1][None], values[0][2][None])
    mode = _mode_map(rho, n, values[1][0][None], values[1][1][None], values[1][2][None])
    factor = np.where(_PARITY, np.cos(n * theta0), np.sin(n * theta0))
    y = _Y0 + state[0] @ np.array([1, 0, 0, 0, 0, 1]) + factor * (mode[0] @ np.eye(3).ravel())
    # the second differences' truncation (h^2 = 1e-8) and roundoff (eps / h^2 = 1e-8)
    assert np.abs(y - expected).max() < 1e-6

    # the module docstring's closed forms of the axisymmetric strains and curvatures
    y0 = _Y0 + state[0] @ np.array([1, 0, 0, 0, 0, 1])
    (uu, du, ddu), (_, dw, ddw) = values[0].T
    stretch = np.hypot(1 + du, dw), 1 + uu / rho0
    koiter = [(stretch[0] ** 2 - 1) / 2, (stretch[1] ** 2 - 1) / 2, 0.0, ((1 + du) * ddw - dw * ddu) / stretch[0],
              (rho0 + uu) * dw / (rho0 ** 2 * stretch[0]), 0.0]
    assert _koiter(y0[None])[0][0] == pytest.approx(koiter, rel=1e-12, abs=1e-15)
    assert _von_karman(y0[None])[0][0] == pytest.approx([du + dw ** 2 / 2, uu / rho0, 0, ddw, dw / rho0, 0],
                                                        rel=1e-12, abs=1e-15)


@pytest.mark.parametrize("kinematics", KINEMATICS)
def test_rigid_motions_cost_no_energy_and_the_rotation_is_neutral_at_an_equilibrium(kinematics):
    rho = np.linspace(0.1, 1.0, 5)
    one, zero = np.ones((5, 1)), np.zeros((5, 1))
    # the translation along x: (U, V, W) = (1, -1, 0) at n = 1 moves nothing
    translation = _mode_map(rho, 1, one, zero, zero) @ np.array([1.0, -1.0, 0.0])
    assert np.abs(translation).max() < 1e-15
    disk = AxisymmetricDisk(_section(lenticular_profile(1.0), 0.8 * MANSFIELD), 1.0, 8, kinematics)
    state = solve_axisymmetric(disk)
    nf, x = disk.n_field, state.dofs
    position = np.zeros(nf)
    position[0::2], position[1::2] = disk.nodes, 1.0
    rotation = np.concatenate([x[nf:], -x[nf:], -position - (x[:nf] if kinematics == "koiter" else 0)])
    lowest = mode_stability(disk, state, 1, 1).eigenvalues[0]
    quotient = disk.second_variation(x, 1, rotation[:, None])[0] / (rotation @ disk.mode_mass(1) @ rotation)
    # roundoff of the equilibrium: measured 5e-13 of the lowest n = 1 eigenvalue
    assert lowest > 0 and abs(quotient) < 1e-8 * lowest


@pytest.mark.parametrize("kinematics", KINEMATICS)
def test_the_flat_disk_is_stable_and_free_swelling_is_homogeneous(kinematics):
    flat = AxisymmetricDisk(_section(curvature=0.0), 1.0, 6, kinematics)
    state = solve_axisymmetric(flat)
    assert state.energy == 0.0 and np.all(state.dofs == 0.0)
    for n in range(5):
        stability = mode_stability(flat, state, n)
        assert stability.negative == 0 and stability.eigenvalues[0] > 0
    strain = 0.05
    section = isotropic_section(1.0, 0.3, 0.01, thickness_profile=lenticular_profile(1.0))
    swelling = PlateSection(section.stretching, section.bending, (strain, strain, 0.0), np.zeros(3),
                            section.thickness_profile)
    disk = AxisymmetricDisk(swelling, 1.0, 6, kinematics)
    state = solve_axisymmetric(disk)
    # the target metric (1 + 2 e0) I: stretch sqrt(1 + 2 e0) (Koiter), 1 + e0 (von Kármán)
    stretch = np.sqrt(1 + 2 * strain) if kinematics == "koiter" else 1 + strain
    u, w = state.dofs[:disk.n_field], state.dofs[disk.n_field:]
    assert np.abs(u[0::2] - (stretch - 1) * disk.nodes).max() < 1e-13
    assert np.abs(u[1::2] - (stretch - 1)).max() < 1e-13 and np.abs(w).max() < 1e-13
    assert state.energy < 1e-25  # roundoff of a stiffness of order 1e-2 N/m


def test_mansfield_lenticular_disk_critical_curvature_and_cap():
    family = _family(_section(lenticular_profile(1.0)))
    point = axisymmetric_critical_point(family, 0.5 * MANSFIELD, 1.5 * MANSFIELD, radius=1.0, elements=2,
                                        kinematics="von-karman", rtol=1e-9)
    # the cap (w = k r^2 / 2, u cubic) and the critical mode (W ~ r^2, U, V cubic) are in the Hermite
    # cubics' span: no discretisation error, only the root's tolerance 1e-9
    for _, value in point.levels:
        assert abs(value / MANSFIELD - 1) < 1e-8
    below = 0.8 * MANSFIELD
    cap, _ = mansfield_curvatures(below, 0.01, 1.0, 0.3)
    disk = AxisymmetricDisk(family(below), 1.0, 4, "von-karman")
    state = solve_axisymmetric(disk)
    w = state.dofs[disk.n_field:]
    assert state.centre_curvature == pytest.approx(cap, rel=1e-10)
    assert np.abs(w[0::2] - cap * disk.nodes ** 2 / 2).max() < 1e-10 * cap
    assert np.abs(w[1::2] - cap * disk.nodes).max() < 1e-10 * cap
    koiter = axisymmetric_critical_point(family, 0.5 * MANSFIELD, 1.5 * MANSFIELD, radius=1.0, elements=2)
    # the kinematics differ at the slope squared: the rim's slope at the critical point is the cap's
    # curvature (1 + nu) k0_c / 2 times the radius
    slope = 1.3 / 2 * MANSFIELD
    assert 0 < koiter.parameter / point.parameter - 1 < slope ** 2


def test_the_mesh_ladder_error_bar_covers_a_finer_mesh():
    family = _family(_section())
    coarse = axisymmetric_critical_point(family, 0.04, 0.08, radius=1.0, elements=4, rtol=1e-11)
    fine = axisymmetric_critical_point(family, 0.04, 0.08, radius=1.0, elements=16, rtol=1e-11)
    assert coarse.convergence.regime == "monotone" and coarse.convergence.order > 3
    assert abs(coarse.parameter - fine.parameter) <= coarse.error
    assert fine.error < coarse.error
    # the stations: stable at the start, unstable at the last station solved
    assert fine.stations[0][1] > 0 and min(v for _, v in fine.stations) < 0


def _lowest_2d(refinements, curvature, section):
    problem = plate_model("koiter", quarter_mesh("disk", 2.0, 2.0, refinements),
                          section.with_natural_curvature((curvature, curvature, 0.0)))
    return plate_stability(problem, solve_plate(problem), classes=("SS",), count=2)["SS"].eigenvalues[0]


@pytest.mark.slow
def test_the_uniform_disk_agrees_with_the_2d_koiter_plate_within_its_discretisation_error():
    section = _section(curvature=0.0)
    axisymmetric = axisymmetric_critical_point(_family(section), 0.04, 0.08, radius=1.0, elements=8).parameter
    found = []
    for refinements in (2, 3):
        # the 2D cap loses stability between these (measured 1.0067 and 1.0016 of the axisymmetric value);
        # both solves start flat, so stay on the cap, and lambda(k) is linear over them to 1e-5
        lo, hi = 0.995 * axisymmetric, 1.01 * axisymmetric
        f_lo, f_hi = _lowest_2d(refinements, lo, section), _lowest_2d(refinements, hi, section)
        assert f_lo > 0 > f_hi
        found.append((lo * f_hi - hi * f_lo) / (f_hi - f_lo))
    # the 2D values fall towards the axisymmetric one (the inscribed polygon's area error, second order),
    # which is within the change between the two refinements
    assert found[0] > found[1] > axisymmetric
    assert found[1] - axisymmetric < found[0] - found[1]


def test_the_gel_disk_critical_alpha_is_where_the_swollen_disk_loses_stability():
    from fem3d.parameters import with_parameter
    from platetheory.models import Bath, bilayer
    plate = bilayer(1e7, 0.7, 0.6, 7e-4, length=2e-2, width=2e-2, planform="disk")

    def plate_at(alpha):
        return with_parameter(plate, Bath(), "alpha", alpha)
    point = gel_disk_critical_point(plate_at, 0.75, 0.95, from_end="hi", elements=4)
    assert 0.8 < point.parameter < 0.9 and point.error < 1e-5
    # the swollen disk itself, unscaled: the same sign change (the dry disk's energy is its energy / s^2)
    for alpha, sign in ((point.parameter * (1 - 1e-4), -1), (point.parameter * (1 + 1e-4), 1)):
        gel = gel_section(*plate_at(alpha))
        disk = AxisymmetricDisk(gel.section, gel.length / 2, 16)
        assert sign * mode_stability(disk, solve_axisymmetric(disk), 2, 1).eigenvalues[0] > 0
    with pytest.raises(ParameterError, match="^plate_at = "):
        gel_disk_critical_point(lambda a: (bilayer(1e7, a, 0.6, 7e-4, length=2e-2, width=2e-2), Bath()),
                                0.75, 0.95, from_end="hi")


def test_bad_input_is_refused_naming_the_parameter():
    section = _section()
    anisotropic = PlateSection(np.diag([1.0, 2.0, 0.5]) * 0.01, section.bending)
    for bad, name in ((anisotropic, "stretching"), (section.with_natural_curvature((0.1, 0.2, 0.0)),
                      "natural_curvature"), (section.with_natural_curvature((0.1, 0.1, 0.05)), "natural_curvature"),
                      (isotropic_section(1.0, 0.3, 0.01, thickness_profile=lambda x, y: 1 - 0.5 * x ** 2), "profile"),
                      ("section", "section")):
        with pytest.raises(ParameterError, match=rf"^\w*{name} = "):
            AxisymmetricDisk(bad, 1.0)
    for kwargs, name in (({"radius": 0.0}, "radius"), ({"radius": "1"}, "radius"), ({"elements": 0}, "elements"),
                         ({"elements": 2.0}, "elements"), ({"elements": True}, "elements"),
                         ({"kinematics": "kirchhoff"}, "kinematics"), ({"grading": 0.5}, "grading")):
        with pytest.raises(ParameterError, match=rf"^{name} = "):
            AxisymmetricDisk(section, **{"radius": 1.0, **kwargs})
    disk = AxisymmetricDisk(section, 1.0, 4)
    state = solve_axisymmetric(disk)
    for n in (-1, 1.5, 33, True):
        with pytest.raises(ParameterError, match="^n = "):
            mode_stability(disk, state, n)
    with pytest.raises(ParameterError, match="^x = "):
        disk.energy(np.zeros(3))
    family = _family(section)
    for lo, hi, kwargs, name in ((0.08, 0.04, {}, "hi"), (0.04, 0.08, {"from_end": "middle"}, "from_end"),
                                 (0.04, 0.08, {"stations": 0}, "stations"), (0.07, 0.08, {}, "lo"),
                                 (0.01, 0.03, {}, "hi")):
        with pytest.raises(ParameterError, match=rf"^{name} = "):
            axisymmetric_critical_point(family, lo, hi, radius=1.0, elements=2, **kwargs)


def test_newton_that_cannot_converge_says_what_to_try():
    disk = AxisymmetricDisk(_section(curvature=3.0), 1.0, 4)
    with pytest.raises(SolverError, match="did not converge in 2 iterations.*try a smaller continuation step"):
        solve_axisymmetric(disk, max_iterations=2)


def test_a_deep_cap_at_the_first_station_is_reached_by_continuation_from_the_flat_disk():
    from fem3d.parameters import with_parameter
    from platetheory.models import Bath, bilayer

    disk = bilayer(1e7, 0.5778, 0.6, 7e-4, planform="disk")   # the atlas's disk at h/D 0.07
    point = gel_disk_critical_point(lambda a: with_parameter(disk, Bath(), "alpha", a), 0.4278, 0.7278,
                                    from_end="hi", rtol=1e-3)
    # Newton from the flat disk diverged at alpha 0.7278; the 2D plate on refinements 1-3 found
    # 0.56186 +- 6.6e-4 (measured), the meridian 0.56242 +- 5.6e-4 (its bar the root's tolerance)
    assert abs(point.parameter - 0.56186) <= point.error + 6.6e-4
