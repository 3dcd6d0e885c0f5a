"""Momentum: the pressure acceleration of eqs. (28)/(51) and the body force b = (0, -g)."""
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
