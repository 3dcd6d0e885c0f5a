"""Density diffusion (delta-SPH): an alternative to the periodic re-initialisation of eq. (53).

Setting ``density_filter`` (coefficient ``delta``, default 0.1), beside ``reinit`` (the
paper's eq. 53 every ``reinit_every`` steps) and ``none``:

* ``molteni2009`` -- Molteni & Colagrossi (2009), eq. (7):
  D_a = delta h c0 sum_b psi_ab . grad_a W_ab V_b,  psi_ab = 2 (rho_b - rho_a) x_ba / |x_ab|^2;
  it diffuses the hydrostatic density gradient too, so under gravity it drives a slow flow;
* ``antuono2010`` -- Antuono, Colagrossi, Marrone & Molteni (2010), eq. (10): psi_ab less
  (<grad rho>^L_a + <grad rho>^L_b), the renormalised density gradients, so that psi vanishes
  for a linear density field (a resting column is an equilibrium).

D_a is added to the density rate M_a of eq. (50) at both stages.  The sums run over the fluid
and its wall mirrors, not the cylinder's virtual particles: no density flux through the
cylinder.  Both forms are antisymmetric in the pair (psi_ab = psi_ba, grad_a W_ab = -grad_b
W_ba), so sum_a V_a D_a = 0 over the fluid: the diffusion moves density, it creates none.
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange

from .kernels import grad_w
from .neighbours import separation

FORMS = ("molteni2009", "antuono2010")


@njit(cache=True, parallel=True)
def renormalised_density_gradient(nf, x, y, m, rho, start, index, n_src, k, box):
    """<grad rho>^L_a = L_a^-1 sum_b V_b (rho_b - rho_a) grad_a W_ab, L_a = [sum_b V_b x_ba (x) grad_a W_ab]
    (Antuono et al. 2010, eq. 11): exact for a linear density field, also at a free surface."""
    gx = np.zeros(nf)
    gy = np.zeros(nf)
    for a in prange(nf):
        b11 = b12 = b21 = b22 = sx = sy = 0.0
        for n in range(start[a], start[a + 1]):
            b = index[n]
            if b >= n_src or b == a:
                continue
            dx, dy = separation(x[a], y[a], x[b], y[b], box)     # x_ab
            wx, wy = grad_w(k, dx, dy)
            V = m[b] / rho[b]
            b11 -= V * wx * dx                                   # x_ba = -x_ab
            b12 -= V * wx * dy
            b21 -= V * wy * dx
            b22 -= V * wy * dy
            sx += V * (rho[b] - rho[a]) * wx
            sy += V * (rho[b] - rho[a]) * wy
        det = b11 * b22 - b12 * b21
        if abs(det) > 1e-12 * (abs(b11 * b22) + abs(b12 * b21)) and det != 0.0:
            gx[a] = (b22 * sx - b12 * sy) / det
            gy[a] = (-b21 * sx + b11 * sy) / det
    return gx, gy


@njit(cache=True, parallel=True)
def density_diffusion(nf, x, y, m, rho, gx, gy, start, index, n_src, k, box, coef):
    """D_a = coef sum_b psi_ab . grad_a W_ab V_b with coef = delta h c0 (Molteni & Colagrossi
    2009, eq. 7), psi_ab = 2 (rho_b - rho_a) x_ba / r^2 - (g_a + g_b); g = 0 gives their form,
    g = <grad rho>^L the form of Antuono et al. (2010), eq. (10)."""
    D = np.empty(nf)
    for a in prange(nf):
        s = 0.0
        for n in range(start[a], start[a + 1]):
            b = index[n]
            if b >= n_src or b == a:
                continue
            dx, dy = separation(x[a], y[a], x[b], y[b], box)     # x_ab
            r2 = dx * dx + dy * dy
            if r2 == 0.0:
                continue
            wx, wy = grad_w(k, dx, dy)
            psi_x = -2.0 * (rho[b] - rho[a]) * dx / r2 - (gx[a] + gx[b])
            psi_y = -2.0 * (rho[b] - rho[a]) * dy / r2 - (gy[a] + gy[b])
            s += (psi_x * wx + psi_y * wy) * m[b] / rho[b]
        D[a] = coef * s
    return D
