"""Momentum: the pressure acceleration of eqs. (28)/(51) and the body force b = (0, -g).

Beside eq. (51) (``pressure_gradient = eq51``, the paper, the default) two alternatives of the
pressure acceleration -grad p / rho, under their own names:

* ``difference``: -(1/rho_a) sum_b V_b (p_b - p_a) grad_a W_ab (the difference form, Monaghan
  1992): exact for a constant pressure on any
  arrangement of particles (the zeroth-order error of eq. 51, p_a sum_b V_b grad_a W_ab, is
  gone), but not antisymmetric in a and b, so momentum is no longer conserved pair by pair;
* ``corrected``: the same sum multiplied by L_a^-1, L_a = sum_b V_b x_ba (x) grad_a W_ab (the
  kernel-gradient correction of Randles & Libersky 1996 and Bonet & Lok 1999, used in the
  momentum equation by Oger et al. 2007): exact for a linear pressure on any arrangement, so a
  hydrostatic pressure is balanced by gravity particle by particle, also at a free surface and
  in a disordered packing.

Both sum over every source (fluid, mirrors, a cylinder's virtual particles) as eq. (51) does.
"""
from __future__ import annotations

import math

from numba import njit


@njit(cache=True, inline="always")


def pressure_term(m_b, pa_rho2, pb_rho2, wx, wy):
    """Eq. (51): summand of -sum_b m_b (p_a / rho_a^2 + p_b / rho_b^2) grad_a W_ab.

    ``pa_rho2`` = p_a / rho_a^2, ``pb_rho2`` = p_b / rho_b^2; returns the (x, y) components,
    which are the two lines of eq. (28).
    """
    c = -m_b * (pa_rho2 + pb_rho2)  # Eq. (51)
    return c * wx, c * wy


PRESSURE_GRADIENTS = ("eq51", "difference", "corrected")


@njit(cache=True, inline="always")
def corrected_pressure_gradient(L11, L12, L21, L22, sx, sy, corrected):
    """<grad p>_a from the sums sx, sy = sum_b V_b (p_b - p_a) grad_a W_ab and the matrix
    L_a = sum_b V_b x_ba (x) grad_a W_ab (``diffusion.renormalisation_terms`` sums both):
    L_a^-1 (sx, sy) with ``corrected`` (Bonet & Lok 1999), (sx, sy) itself without (the
    difference form, Monaghan 1992).  Where L_a is singular (a particle with too few
    neighbours to span the plane) the uncorrected sum."""
    if corrected:
        det = L11 * L22 - L12 * L21
        if det != 0.0 and abs(det) > 1e-12 * (abs(L11 * L22) + abs(L12 * L21)):
            return (L22 * sx - L12 * sy) / det, (-L21 * sx + L11 * sy) / det
    return sx, sy


def body_force(gravity: float):
    """Eq. (51): b_a = (0, -g)  [m/s^2]."""
    return 0.0, -gravity


class StreamRamp:
    """A uniform body force f(t) = f0 sin^2(pi t / (2 T)) for t < T, f0 after (smooth start).

    The far-field stream it drives, U(t) = int f dt, and the distance it has travelled,
    s(t) = int U dt, in closed form.  T is chosen so that s(T) = a / 8: the ramp is over
    before the first comparison with potential flow.
    """

    def __init__(self, f0: float, a: float):
        self.f0 = f0
        self.T = math.sqrt(a / (8.0 * f0 * (0.25 - 1.0 / math.pi ** 2)))

    def describe(self) -> str:
        """The ramp in words (the run's scheme, sphref.scheme)."""
        return f"body force ramped by sin^2 over {self.T:.4g} s"

    def ramp(self, t: float) -> float:
        return math.sin(0.5 * math.pi * t / self.T) ** 2 if t < self.T else 1.0

    def f(self, t: float) -> float:
        return self.f0 * self.ramp(t)

    def U(self, t: float) -> float:
        T, f0 = self.T, self.f0
        if t < T:
            return 0.5 * f0 * (t - T / math.pi * math.sin(math.pi * t / T))
        return 0.5 * f0 * T + f0 * (t - T)

    def s(self, t: float) -> float:
        T, f0 = self.T, self.f0
        if t < T:
            return 0.5 * f0 * (0.5 * t * t + (T / math.pi) ** 2 * (math.cos(math.pi * t / T) - 1.0))
        return f0 * T * T * (0.25 - 1.0 / math.pi ** 2) + 0.5 * f0 * T * (t - T) + 0.5 * f0 * (t - T) ** 2

    def time_at(self, distance: float) -> float:
        """The time at which the stream has travelled ``distance`` (bisection; s is monotone)."""
        lo, hi = 0.0, 1.0
        while self.s(hi) < distance:
            hi *= 2.0
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if self.s(mid) < distance else (lo, mid)
        return 0.5 * (lo + hi)
