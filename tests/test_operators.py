"""Every operator against a brute-force O(N^2) NumPy sum, plus exact-answer checks."""
import numpy as np
import pytest
from oracle import gaussian_normalised_grad, gaussian_normalised_w, pair_separations

from sphref import operators as op
from sphref.kernels import make_kernel
from sphref.neighbours import find_neighbours, periodic_box

R = 3.0


def setup(cloud, periodic=False):
    x, y, h = cloud["x"], cloud["y"], cloud["h"]
    k = make_kernel("gaussian_normalised", h, R)
    box = periodic_box((0, 1), (0, 1)) if periodic else periodic_box()
    nb = find_neighbours(x, y, k.support, box)
    dx, dy = pair_separations(x, y, x, y, box.Lx, box.Ly)
    W = gaussian_normalised_w(np.hypot(dx, dy), h, R)
    gx, gy = gaussian_normalised_grad(dx, dy, h, R)
    return k, box, nb, W, gx, gy


@pytest.fixture(params=[False, True], ids=["open", "periodic"])
def env(request, cloud):
    return cloud, *setup(cloud, request.param)


def test_summation_density_and_interpolation(env, rng):
    c, k, box, nb, W, gx, gy = env
    x, y, m, rho = c["x"], c["y"], c["m"], c["rho"]
    assert np.allclose(op.summation_density(nb, x, y, m, k, box), W @ m, rtol=1e-12)  # eq. (16)
    f = rng.normal(size=x.size)
    assert np.allclose(op.interpolate(nb, x, y, x, y, m, rho, f, k, box), W @ (m / rho * f),
                       rtol=1e-11, atol=1e-12)  # eq. (15)
    ref = (W @ (m / rho * f)) / (W @ (m / rho))  # eq. (17)
    assert np.allclose(op.shepard_interpolate(nb, x, y, x, y, m, rho, f, k, box), ref, rtol=1e-11)


def test_gradients(env, rng):
    c, k, box, nb, W, gx, gy = env
    x, y, m, rho = c["x"], c["y"], c["m"], c["rho"]
    f = rng.normal(size=x.size)
    # Eq. (18)
    coef = m[None, :] * (f[:, None] / rho[:, None] ** 2 + f[None, :] / rho[None, :] ** 2)
    ref = rho[:, None] * np.column_stack([(coef * gx).sum(1), (coef * gy).sum(1)])
    assert np.allclose(op.gradient_symmetric(nb, x, y, m, rho, f, k, box), ref, rtol=1e-10, atol=1e-9)
    # difference form and its corrected version
    V = m / rho
    df = V[None, :] * (f[None, :] - f[:, None])
    g = np.column_stack([(df * gx).sum(1), (df * gy).sum(1)])
    assert np.allclose(op.gradient_difference(nb, x, y, m, rho, f, k, box), g, rtol=1e-10, atol=1e-9)
    dxb, dyb = pair_separations(x, y, x, y, box.Lx, box.Ly)
    M = np.empty((x.size, 2, 2))
    M[:, 0, 0] = -(V * gx * dxb).sum(1)
    M[:, 0, 1] = -(V * gx * dyb).sum(1)
    M[:, 1, 0] = -(V * gy * dxb).sum(1)
    M[:, 1, 1] = -(V * gy * dyb).sum(1)
    ref = np.linalg.solve(M, g[:, :, None])[:, :, 0]
    assert np.allclose(op.gradient_corrected(nb, x, y, m, rho, f, k, box), ref, rtol=1e-9, atol=1e-8)


def test_divergences_and_vorticity(env, rng):
    c, k, box, nb, W, gx, gy = env
    x, y, m, rho = c["x"], c["y"], c["m"], c["rho"]
    u, v = rng.normal(size=x.size), rng.normal(size=x.size)
    du = u[None, :] - u[:, None]
    dv = v[None, :] - v[:, None]
    ref19 = (m[None, :] * (du * gx + dv * gy)).sum(1) / rho
    ref20 = (m[None, :] * (u[None, :] * gx + v[None, :] * gy)).sum(1) / rho
    r2 = rho ** 2
    ref21 = rho * (m[None, :] * ((u[:, None] / r2[:, None] + u[None, :] / r2[None, :]) * gx
                                 + (v[:, None] / r2[:, None] + v[None, :] / r2[None, :]) * gy)).sum(1)
    for form, ref in ((19, ref19), (20, ref20), (21, ref21), (24, ref19)):
        got = op.divergence(nb, x, y, m, rho, u, v, k, box, form=form)
        assert np.allclose(got, ref, rtol=1e-10, atol=1e-8 * np.abs(ref).max()), form
    curl = (m[None, :] * (-du * gy + dv * gx)).sum(1) / rho  # (v_a - v_b) x grad W
    assert np.allclose(op.vorticity(nb, x, y, m, rho, u, v, k, box), curl, rtol=1e-10,
                       atol=1e-8 * np.abs(curl).max())
    with pytest.raises(ValueError, match="form=22"):
        op.divergence(nb, x, y, m, rho, u, v, k, box, form=22)


def test_exact_answers_on_a_regular_lattice():
    from sphref.lattice import square_lattice
    dx = 0.02
    x, y = square_lattice((0, 1), (0, 1), dx)
    m = np.full(x.size, 1000 * dx * dx)
    rho = np.full(x.size, 1000.0)
    k = make_kernel("gaussian_normalised", 1.3 * dx, R)
    nb = find_neighbours(x, y, k.support)
    inner = (np.abs(x - 0.5) < 0.2) & (np.abs(y - 0.5) < 0.2)
    omega = 0.7
    u, v = -omega * (y - 0.5), omega * (x - 0.5)
    # a rigid rotation: curl v = 2 Omega (the sign the corrected eq. 26 keeps), div v = 0
    assert np.allclose(op.vorticity(nb, x, y, m, rho, u, v, k)[inner], 2 * omega, rtol=1e-3)
    assert np.allclose(op.divergence(nb, x, y, m, rho, u, v, k)[inner], 0.0, atol=1e-12)
    # a uniform expansion: div v = 2
    assert np.allclose(op.divergence(nb, x, y, m, rho, x, y, k, form=24)[inner], 2.0, rtol=1e-3)
    # the corrected gradient of a linear field is exact, surface included
    g = op.gradient_corrected(nb, x, y, m, rho, 1 + 2 * x - 5 * y, k)
    assert np.allclose(g, [2.0, -5.0], atol=1e-9)
