"""The finite-volume reference of potential_flow_cylinder (verification/compressible_cylinder.py)
checked against the analytic linear answer, symmetry and the amplitude scaling of its
second-order part."""
import math

import numpy as np
import pytest

from sphref.momentum import StreamRamp
from sphref.scenes.cylinder_stream import compressible_forcing
from verification.cases.potential_flow_cylinder import surface_pressure
from verification.compressible_cylinder import ScaledForcing, periodic_interpolation, solve

A = 0.05
RHO0 = 1000.0
BASE = StreamRamp(1.0, A)
C0 = 10.0 * BASE.U(BASE.time_at(0.5 * A))
TIMES = [BASE.time_at(q * A) for q in (0.125, 0.5)]


def _run(amplitude, n_theta):
    forcing = ScaledForcing(BASE, amplitude)
    out, hist, solver = solve(forcing, C0, A, TIMES, n_theta=n_theta)
    return out, hist, solver, forcing


@pytest.fixture(scope="module")
def linear_runs():
    return {n: _run(0.1, n) for n in (32, 64)}


def test_in_the_linear_limit_the_force_tends_to_the_analytic_compressible_answer(linear_runs):
    """Forcing scaled down tenfold (Mach 0.01, the same ramp): F -> rho pi a^2 f_c, f_c the ramp
    convolved with R(ka) (docs/cylinder.md section 4), converging as the grid is refined."""
    errs = {}
    for n, (out, _, _, _) in linear_runs.items():
        errs[n] = [abs(fx / (RHO0 * math.pi * A * A * 0.1 *
                             float(compressible_forcing(BASE, C0, A, [t])[0])) - 1.0)
                   for t, _, _, fx in out]
    assert max(errs[64]) < 0.005
    assert all(e64 < 0.5 * e32 for e32, e64 in zip(errs[32], errs[64]))


def test_the_flow_is_symmetric_about_the_stream_axis(linear_runs):
    out, _, solver, _ = linear_runs[64]
    t, th, p, fx = out[-1]
    mirrored = p[::-1]                 # theta_j -> -theta_j on the cell-centre grid
    assert np.max(np.abs(p - mirrored)) < 1e-9 * np.max(np.abs(p))
    assert abs(solver.force()[1]) < 1e-9 * abs(fx)


def test_the_uniform_part_of_the_surface_pressure_is_of_second_order_in_the_amplitude(linear_runs):
    """The part of p(a, theta) beyond the linear answer that is uniform in theta grows as the
    amplitude squared: in units of rho a f (itself linear) it doubles when the amplitude does
    (to within the next order, O(amplitude), and the grid's error: 2.014 measured at n = 64)."""
    parts = []
    for amp, (out, forcing) in ((0.05, _run(0.05, 64)[::3]), (0.1, linear_runs[64][::3])):
        t, th, p, _ = out[-1]
        f_c = amp * float(compressible_forcing(BASE, C0, A, [t])[0])
        U, f = forcing.U(t), forcing.f(t)
        parts.append(np.mean(p - surface_pressure(th, f_c, U, RHO0, A)) / (RHO0 * A * f))
    assert parts[0] > 0.0
    assert parts[1] / parts[0] == pytest.approx(2.0, rel=0.03)


def test_periodic_interpolation_is_exact_for_a_trigonometric_polynomial():
    th = (np.arange(16) + 0.5) * 2.0 * math.pi / 16
    g = lambda x: 1.0 + np.cos(x) - 0.3 * np.sin(2 * x) + 0.1 * np.cos(5 * x)
    x = np.linspace(-1.0, 7.0, 23)
    assert np.max(np.abs(periodic_interpolation(th, g(th), x) - g(x))) < 1e-13
