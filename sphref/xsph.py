"""The XSPH velocity correction of eq. (52) (Monaghan 1992)."""
from __future__ import annotations

import numpy as np
from numba import njit, prange

from .kernels import kernel_w
from .neighbours import separation


@njit(cache=True, inline="always")
def xsph_term(m_a, rho_a, rho_b, u_a, v_a, u_b, v_b, w):
    """Eq. (52): summand m_a / (rho_a + rho_b) (v_b - v_a) W_ab of G_a - v_a."""
    c = m_a / (rho_a + rho_b) * w  # Eq. (52)
    return c * (u_b - u_a), c * (v_b - v_a)


@njit(cache=True, parallel=True)
def corrected_velocity(nf, x, y, m, rho, u, v, start, index, k, box, eps):
    """Eq. (52): G_a = v_a + 2 eps sum_b m_a / (rho_a + rho_b) (v_b - v_a) W_ab.

    Notes
    -----
    Eq. (52) as printed has no coefficient: it is this form with eps = 0.5 (the default), the
    usual XSPH of Monaghan (1992) with the mean density (rho_a + rho_b)/2 and equal masses.
    ``eps`` is a setting (NOTES.md).
    """
    Gu = np.empty(nf)
    Gv = np.empty(nf)
    for a in prange(nf):
        su = 0.0
        sv = 0.0
        for n in range(start[a], start[a + 1]):
            b = index[n]
            dx, dy = separation(x[a], y[a], x[b], y[b], box)
            du, dv = xsph_term(m[a], rho[a], rho[b], u[a], v[a], u[b], v[b],
                               kernel_w(k, dx * dx + dy * dy))
            su += du
            sv += dv
        Gu[a] = u[a] + 2.0 * eps * su
        Gv[a] = v[a] + 2.0 * eps * sv
    return Gu, Gv
