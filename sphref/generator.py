"""The piston wave generator: eq. (48) and the two programs of Fig. 5.

Eq. (48) (Wilde & Wilde 2001):

    v_g(t) = A_m {1 - [1 + tau + tau^2/2! + ... + tau^n/n!] exp(-tau)},   tau = eta t,

a smooth start from rest (v_g and its first n derivatives vanish at t = 0) towards A_m.  Its
displacement has a closed form: with e_n(tau) = sum_{j<=n} tau^j / j!,

    x_g(t) = (A_m / eta) [tau - (n + 1) + exp(-tau) sum_{j=0}^{n} (n + 1 - j) tau^j / j!],

(d/dtau of the bracket is 1 - e_n(tau) exp(-tau); it vanishes at tau = 0).

The programs of Fig. 5 are described only in words (docs/choices.md); both are superpositions of
time-shifted copies of eq. (48), V(t) = v_g(t) for t >= 0 and 0 before:

* ``half``   (Fig. 5a): V(t) - V(t - t_d): the velocity rises, holds about A_m for t_d, and
  returns to zero; the plate ends displaced by exactly A_m t_d, at rest.
* ``finite`` (Fig. 5b): V(t) - 2 V(t - t_d) + V(t - 2 t_d): forward for t_d, then back; the
  plate ends where it started (displacement A_m t_d - A_m t_d = 0), at rest.

``t_d`` (the pulse duration) is a setting beside A_m, eta and n.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

PROGRAMS = {"half": ((0.0, 1.0), (1.0, -1.0)),                      # (shift in t_d, weight)
            "finite": ((0.0, 1.0), (1.0, -2.0), (2.0, 1.0))}


def _partial_exp(tau, n: int, weights=None):
    """sum_{j=0}^{n} w_j tau^j / j! (w_j = 1 by default)."""
    tau = np.asarray(tau, float)
    term = np.ones_like(tau)
    total = (1.0 if weights is None else weights[0]) * term
    for j in range(1, n + 1):
        term = term * tau / j
        total = total + (1.0 if weights is None else weights[j]) * term
    return total


def piston_velocity_eq48(t, A_m: float, eta: float, n: int):
    """Eq. (48): v_g(t) = A_m {1 - [1 + tau + ... + tau^n / n!] exp(-tau)}, tau = eta t; 0 for t < 0."""
    tau = eta * np.maximum(np.asarray(t, float), 0.0)
    v = A_m * (1.0 - _partial_exp(tau, n) * np.exp(-tau))   # Eq. (48)
    return np.where(np.asarray(t) > 0.0, v, 0.0)


def piston_displacement_eq48(t, A_m: float, eta: float, n: int):
    """Integral of eq. (48): x_g(t) = (A_m/eta)[tau - (n+1) + exp(-tau) sum (n+1-j) tau^j/j!]."""
    tau = eta * np.maximum(np.asarray(t, float), 0.0)
    w = [n + 1 - j for j in range(n + 1)]
    x = A_m / eta * (tau - (n + 1) + np.exp(-tau) * _partial_exp(tau, n, w))
    return np.where(np.asarray(t) > 0.0, x, 0.0)


@dataclass(frozen=True)
class Piston:
    """A generator program: eq. (48) superposed at shifts of t_d (see the module notes)."""

    program: str
    A_m: float       # velocity amplitude [m/s]
    eta: float       # growth rate [1/s]
    n: int           # order of the smooth start
    t_d: float       # pulse duration [s]

    def __post_init__(self):
        if self.program not in PROGRAMS:
            raise ValueError(f"setting generator={self.program!r} is unknown; allowed: "
                             f"{', '.join(PROGRAMS)}")

    def describe(self) -> str:
        """The program in words (the run's scheme, sphref.scheme)."""
        return (f"piston {self.program} pulse, eq. (48): A_m = {self.A_m:g} m/s, eta = "
                f"{self.eta:g} 1/s, n = {self.n}, t_d = {self.t_d:g} s")

    def velocity(self, t):
        return sum(w * piston_velocity_eq48(np.asarray(t, float) - s * self.t_d, self.A_m,
                                            self.eta, self.n) for s, w in PROGRAMS[self.program])

    def displacement(self, t):
        return sum(w * piston_displacement_eq48(np.asarray(t, float) - s * self.t_d, self.A_m,
                                                self.eta, self.n) for s, w in PROGRAMS[self.program])

    def final_displacement(self) -> float:
        """A_m t_d for the half pulse, 0 for the finite pulse (exactly, in the limit t -> inf)."""
        return sum(-w * s for s, w in PROGRAMS[self.program]) * self.A_m * self.t_d

    @property
    def duration(self) -> float:
        """Until the velocity is back to 1e-6 A_m after the last shift (tau of the tail)."""
        tail = 1.0
        while float(piston_velocity_eq48(tail, 1.0, 1.0, self.n)) < 1.0 - 1e-6:   # tau = tail
            tail *= 1.5
        return PROGRAMS[self.program][-1][0] * self.t_d + tail / self.eta

    def max_speed(self) -> float:
        t = np.linspace(0.0, self.duration, 4001)
        return float(np.abs(self.velocity(t)).max())

    def max_displacement(self) -> float:
        t = np.linspace(0.0, self.duration, 4001)
        return float(np.abs(self.displacement(t)).max())


def _scalar(f):
    """t -> float(f(t)) for a scalar t, remembering the last t and its value: a step asks for
    the plate at the same instant many times (ghosts, crossings, checks)."""
    last = [None, 0.0]

    def at(t):
        if t != last[0]:
            last[0], last[1] = t, float(f(t))
        return last[1]
    return at


def piston_wall(piston: Piston, x0: float = 0.0, slip: str = "free"):
    """The generator plate as a moving vertical mirror wall x = x0 + x_g(t) with the fluid on its right."""
    from .walls import Wall
    return Wall("piston", 0, _scalar(lambda t: x0 + float(piston.displacement(t))), +1, slip,
                velocity=_scalar(piston.velocity))
