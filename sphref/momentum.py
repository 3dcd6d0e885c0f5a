"""Momentum: the pressure acceleration of eqs. (28)/(51) and the body force b = (0, -g)."""
from __future__ import annotations

from numba import njit


@njit(cache=True, inline="always")
def pressure_term(m_b, pa_rho2, pb_rho2, wx, wy):
    """Eq. (51): summand of -sum_b m_b (p_a / rho_a^2 + p_b / rho_b^2) grad_a W_ab.

    ``pa_rho2`` = p_a / rho_a^2, ``pb_rho2`` = p_b / rho_b^2; returns the (x, y) components,
    which are the two lines of eq. (28).
    """
    c = -m_b * (pa_rho2 + pb_rho2)  # Eq. (51)
    return c * wx, c * wy


def body_force(gravity: float):
    """Eq. (51): b_a = (0, -g)  [m/s^2]."""
    return 0.0, -gravity
