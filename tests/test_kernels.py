"""Kernel properties against independent answers (quadrature, finite differences, symmetry)."""
import math

import numpy as np
import pytest
from scipy.integrate import quad

from sphref.kernels import (KERNEL_IDS, evaluate, gaussian_normalisation_2d, grad_w, kernel_dwdr,
                            kernel_w, make_kernel)

H = 0.013
GAUSSIANS = [("gaussian", R) for R in (2.0, 2.5, 3.0)] + [("gaussian_normalised", R) for R in (2.0, 2.5, 3.0)]
COMPACT = [("wendland_c2", None), ("cubic_spline", None)]


def integral(k):
    """int W dS over the plane, by adaptive quadrature in r."""
    val, _ = quad(lambda r: 2.0 * math.pi * r * kernel_w(k, r * r), 0.0, k.support, limit=200,
                  epsabs=1e-14, epsrel=1e-12)
    return val


@pytest.mark.parametrize("name,R", [g for g in GAUSSIANS if g[0] == "gaussian_normalised"] + COMPACT)
def test_unity_by_quadrature(name, R):
    assert integral(make_kernel(name, H, R)) == pytest.approx(1.0, abs=1e-10)


@pytest.mark.parametrize("R", [2.0, 2.5, 3.0])
def test_plain_gaussian_misses_exp_minus_R2(R):
    # Eq. (12) truncated at R h keeps 1 - exp(-R^2) of its mass
    assert integral(make_kernel("gaussian", H, R)) == pytest.approx(1.0 - math.exp(-R * R), rel=1e-10)


@pytest.mark.parametrize("h,R", [(0.01, 2.0), (0.3, 3.0), (1.0, 4.5)])
def test_closed_form_normalisation_against_numerical_integral(h, R):
    num, _ = quad(lambda r: 2 * math.pi * r * (math.exp(-(r / h) ** 2) - math.exp(-R * R)), 0, R * h,
                  epsabs=0, epsrel=1e-13)
    assert gaussian_normalisation_2d(h, R) == pytest.approx(num, rel=1e-11)


@pytest.mark.parametrize("name,R", GAUSSIANS + COMPACT)
def test_nonnegative_and_monotone(name, R):
    k = make_kernel(name, H, R)
    r = np.linspace(0.0, 1.2 * k.support, 2001)
    w, d = evaluate(k, r)
    assert np.all(w >= 0.0)
    assert np.all(d <= 0.0)
    assert np.all(np.diff(w) <= 1e-15 * w.max())
    assert np.all(w[r > k.support] == 0.0)


@pytest.mark.parametrize("name,R", GAUSSIANS + COMPACT)
def test_derivative_against_finite_difference(name, R):
    k = make_kernel(name, H, R)
    r = np.linspace(0.05, 0.95, 37) * k.support
    eps = 1e-7 * k.h
    fd = np.array([(kernel_w(k, (ri + eps) ** 2) - kernel_w(k, (ri - eps) ** 2)) / (2 * eps) for ri in r])
    _, d = evaluate(k, r)
    assert np.allclose(d, fd, rtol=1e-6, atol=1e-6 * np.abs(fd).max())


@pytest.mark.parametrize("name,R", GAUSSIANS + COMPACT)
def test_gradient_antisymmetric_and_eq23(name, R, rng):
    k = make_kernel(name, H, R)
    for _ in range(20):
        dx, dy = rng.uniform(-0.7, 0.7, 2) * k.support
        r = math.hypot(dx, dy)
        gab = np.array(grad_w(k, dx, dy))
        gba = np.array(grad_w(k, -dx, -dy))
        assert np.allclose(gab, -gba, rtol=0, atol=1e-300)
        if name.startswith("gaussian"):
            # Eq. (23): grad_a W_ab = (2/h^2)(r_b - r_a) W*, W* = norm exp(-q^2)
            wstar = k.norm * math.exp(-(r / k.h) ** 2)
            assert np.allclose(gab, 2.0 / k.h ** 2 * np.array([-dx, -dy]) * wstar, rtol=1e-13)


def test_gradient_points_towards_b():
    k = make_kernel("gaussian_normalised", 1.0, 3.0)
    gx, gy = grad_w(k, -0.5, 0.0)  # b lies at +x of a
    assert gx > 0.0 and gy == 0.0


def test_kernel_by_name_and_errors():
    assert set(KERNEL_IDS) == {"gaussian", "gaussian_normalised", "wendland_c2", "cubic_spline"}
    with pytest.raises(ValueError, match="kernel='quintic'"):
        make_kernel("quintic", 1.0)
    with pytest.raises(ValueError, match="R=9"):
        make_kernel("gaussian", 1.0, 9.0)
    with pytest.raises(ValueError, match="compact support R = 2.0"):
        make_kernel("wendland_c2", 1.0, 3.0)
    with pytest.raises(ValueError, match="smoothing length"):
        make_kernel("gaussian", -1.0, 3.0)
    assert make_kernel("gaussian", 2.0, 3.0).support == 6.0
    assert kernel_dwdr(make_kernel("cubic_spline", 1.0), 2.5) == 0.0


# -- kernel_eval = table: the Gaussians' exponential from a table -----------------------------

@pytest.mark.parametrize("name,R", [("gaussian", 3.0), ("gaussian_normalised", 3.0),
                                    ("gaussian_normalised", 5.0), ("gaussian_normalised", 1.5)])
def test_tabulated_gaussian_within_its_stated_error(name, R):
    """W* = norm exp(-q^2) read from the table against math.exp on a grid 50 times finer than
    the table's, over the whole support: the relative error stays at the stated bound
    ds^2 / 8 (reached between nodes), and W and F come from the same exponential."""
    from sphref.kernels import TABLE_ERROR, kernel_f, kernel_wf
    exact, table = make_kernel(name, H, R), make_kernel(name, H, R, table=True)
    r2 = np.linspace(0.0, exact.support2, 200_001)
    e = np.exp(-r2 * exact.inv_h2)
    f_t = np.array([kernel_f(table, q) for q in r2])
    rel = np.abs(f_t / (-2.0 * table.inv_h2 * table.norm) / e - 1.0)
    assert rel.max() <= TABLE_ERROR * (1.0 + 1e-6)
    assert rel.max() > 0.5 * TABLE_ERROR        # the bound is the error, not a loose guess
    for q in r2[::1000]:
        w, f = kernel_wf(table, q)
        assert (w, f) == (kernel_w(table, q), kernel_f(table, q))
        # W = norm (e - cut): the exponential's error TABLE_ERROR e, never more
        assert abs(w - kernel_w(exact, q)) <= TABLE_ERROR * (1 + 1e-6) * exact.norm * \
            math.exp(-q * exact.inv_h2) + 1e-15 * exact.norm


def test_tabulated_kernel_unity_by_quadrature():
    """The table's interpolation error integrates to below 1e-6 of the unity of eq. (13)."""
    assert integral(make_kernel("gaussian_normalised", H, 3.0, table=True)) == \
        pytest.approx(1.0, abs=1e-6)


def test_table_refused_for_a_polynomial_kernel():
    with pytest.raises(ValueError, match="kernel_eval"):
        make_kernel("wendland_c2", H, table=True)


# -- the exact Gaussians' exponential (kernels.exp_minus) -------------------------------------

def test_exp_minus_within_one_ulp_of_the_exponential():
    """exp_minus against exp in extended precision (np.longdouble, 64-bit mantissa on x86) at
    200 000 random points of its whole range and at its ends: within EXP_ERROR_ULP units in the
    last place; math.exp, for scale, within 0.5 ulp."""
    from sphref.kernels import EXP_ARG_MAX, EXP_ERROR_ULP, exp_minus
    if np.finfo(np.longdouble).nmant < 60:
        pytest.skip("no extended precision on this platform to check one ulp against")
    s = np.concatenate([[0.0, 1e-300, 0.5 * math.log(2.0), 9.0, EXP_ARG_MAX],
                        np.random.default_rng(7).uniform(0.0, EXP_ARG_MAX, 200_000)])
    exact = np.exp(-s.astype(np.longdouble))
    ulp = np.spacing(exact.astype(np.float64)).astype(np.longdouble)
    ours = np.array([exp_minus(v) for v in s])
    err = np.abs(ours - exact) / ulp
    assert float(err.max()) <= EXP_ERROR_ULP
    assert float(err.max()) > 0.5       # not the correctly rounded exp: the bound is what it is
    libm = np.abs(np.array([math.exp(-v) for v in s]) - exact) / ulp
    assert float(libm.max()) <= 0.51
    assert exp_minus(0.0) == 1.0


def test_exp_minus_compiled_and_plain_python_agree_bit_for_bit():
    """The compiled bit casts and their plain-Python twins (what NUMBA_DISABLE_JIT runs) give
    the same exponential to the last bit."""
    from sphref.kernels import EXP_ARG_MAX, exp_minus
    for v in np.random.default_rng(8).uniform(0.0, EXP_ARG_MAX, 2_000):
        assert exp_minus(v) == exp_minus.py_func(v)


@pytest.mark.parametrize("name,R", GAUSSIANS + COMPACT + [("gaussian_normalised", 5.0)])
def test_kernel_from_a_row_exponential_is_the_kernel(name, R):
    """kernel_wf_at (W, F from an exponential computed beforehand, as the pair passes do) gives
    the bits of kernel_w and kernel_f, for every kernel and a tabulated Gaussian."""
    from sphref.kernels import gaussian_exp, is_gaussian, kernel_f, kernel_wf, kernel_wf_at
    kernels = [make_kernel(name, H, R)]
    if name.startswith("gaussian"):
        kernels.append(make_kernel(name, H, R, table=True))
    for k in kernels:
        for r2 in np.linspace(0.0, k.support2, 301):
            e = gaussian_exp(k, r2) if is_gaussian(k) else 0.0
            assert kernel_wf_at(k, r2, e) == kernel_wf(k, r2) == (kernel_w(k, r2), kernel_f(k, r2))
