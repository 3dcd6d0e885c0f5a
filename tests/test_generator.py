"""The piston generator of eq. (48) and the programs of Fig. 5; the flume scene's checks."""
import math

import pytest
from scipy.integrate import quad

from sphref.generator import Piston, piston_displacement_eq48, piston_velocity_eq48
from sphref.scenes import build_scene


@pytest.mark.parametrize("n", [0, 1, 3, 6])
def test_closed_form_displacement_is_the_integral_of_eq48(n):
    A, eta = 0.3, 7.0
    for t in (0.05, 0.4, 1.3, 4.0):
        exact = quad(lambda s: float(piston_velocity_eq48(s, A, eta, n)), 0.0, t,
                     epsabs=1e-14, epsrel=1e-12)[0]
        assert float(piston_displacement_eq48(t, A, eta, n)) == pytest.approx(exact, rel=1e-9, abs=1e-14)


@pytest.mark.parametrize("n", [1, 3, 5])
def test_eq48_starts_smoothly_to_order_n(n):
    """1 - e_n(tau) exp(-tau) = tau^(n+1)/(n+1)! + O(tau^(n+2)): n derivatives vanish at 0."""
    A, eta, t = 1.0, 2.0, 1e-3
    v = float(piston_velocity_eq48(t, A, eta, n))
    assert v == pytest.approx((eta * t) ** (n + 1) / math.factorial(n + 1), rel=1e-2)
    assert float(piston_velocity_eq48(-1.0, A, eta, n)) == 0.0
    assert float(piston_velocity_eq48(50.0, A, eta, n)) == pytest.approx(A, rel=1e-12)


def test_half_pulse_ends_displaced_and_finite_pulse_ends_where_it_started():
    half = Piston("half", 0.2, 10.0, 3, 1.0)
    fin = Piston("finite", 0.2, 10.0, 3, 1.0)
    T = 20.0
    assert float(half.displacement(T)) == pytest.approx(0.2 * 1.0, rel=1e-12)
    assert half.final_displacement() == pytest.approx(0.2)
    assert float(fin.displacement(T)) == pytest.approx(0.0, abs=1e-12)
    assert fin.final_displacement() == 0.0
    for p in (half, fin):
        assert float(p.velocity(T)) == pytest.approx(0.0, abs=1e-12)
        assert float(p.velocity(p.duration)) == pytest.approx(0.0, abs=1e-6 * p.A_m * 3)
    # the finite pulse goes back: negative velocity in its second half
    assert float(fin.velocity(1.5)) < 0.0 < float(fin.velocity(0.5))


def test_unknown_program_is_refused():
    with pytest.raises(ValueError, match="generator='wave'"):
        Piston("wave", 0.1, 1.0, 2, 1.0)


def test_flume_scene_builds_with_and_without_cylinder():
    sc = build_scene("cylinder_flume", {"dx": 0.0125})
    assert sc.cylinder is not None and sc.walls[0].name == "piston"
    assert sc.walls[0].velocity(0.5) == pytest.approx(float(sc.forcing.velocity(0.5)))
    bare = build_scene("cylinder_flume", {"dx": 0.0125, "cylinder": "none"})
    assert bare.cylinder is None and bare.fluid.n > sc.fluid.n
    paper = build_scene("cylinder_flume", {"dx": 0.0125, "preset": "paper"})
    assert paper.c0 == pytest.approx(math.sqrt(7 * 1e3 / 1e3))
    assert paper.params["dt"] == 2e-4 and paper.params["viscosity"] == "none"
    with pytest.raises(ValueError, match="stroke"):
        build_scene("cylinder_flume", {"dx": 0.0125, "cylinder_x": 0.2})


def _columns(heights, dx):
    """One particle per column x_i = i dx carrying the column's area H(x_i) dx as its volume."""
    import numpy as np
    from sphref.particles import Fluid
    x = np.arange(int(round(1.0 / dx)) + 1) * dx
    rho = np.full(len(x), 1000.0)
    return Fluid.new(x, np.zeros_like(x), rho, rho * heights(x) * dx), x


def test_volume_gauge_reads_a_linear_column_exactly_and_smooths_a_quadratic_by_h2_over_4():
    from sphref.gauges import volume_gauge
    dx, h = 0.01, 0.013       # errors: the cut e^-16, the sampling 2 exp(-pi^2 h^2 / dx^2) ~ 1e-7
    f, x = _columns(lambda x: 0.3 + 0.05 * x, dx)
    assert volume_gauge(f, 0.5, h) == pytest.approx(0.3 + 0.05 * 0.5, rel=1e-6)
    # the 1-D Gaussian's second moment is h^2/2: a quadratic column reads H + H'' h^2 / 4
    f, x = _columns(lambda x: 0.3 + 2.0 * (x - 0.5) ** 2, dx)
    assert volume_gauge(f, 0.5, h) == pytest.approx(0.3 + 4.0 * h ** 2 / 4.0, rel=1e-6)


def test_flume_gauges_read_zero_at_rest_with_either_method():
    from sphref.gauges import highest_particle_gauge
    for method in ("volume", "highest"):
        sc = build_scene("cylinder_flume", {"dx": 0.0125, "gauge_method": method})
        row = sc.diagnostics(sc.fluid, 0.0)
        for xg in sc.params["gauges"]:
            assert row[f"eta_{xg:g}"] == pytest.approx(0.0, abs=1e-12)
    assert highest_particle_gauge(sc.fluid, 0.75, 0.0125) == pytest.approx(0.3)
