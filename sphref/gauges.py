"""Wave gauges: the free-surface elevation at fixed x from the particles."""
from __future__ import annotations

import math

import numpy as np

from .particles import Fluid


GAUGES = (0.75, 1.5, 2.25)


def volume_gauge(f: Fluid, xg: float, h: float) -> float:
    """The height of the water column at x_g from the particles' volumes (our choice; docs/choices.md).

        H(x_g) = sum_a (m_a / rho_a) w(x_g - x_a),   w(s) = exp(-(s/h)^2) / (h sqrt(pi)),

    the 1-D Gaussian of eq. (12) (unit integral, cut at 4 h, where it is e^-16): the area of
    water per unit length, smoothed over h.  It is mass-conserving and does not pick the noisiest particle;
    anything below the surface that holds no water (a cylinder) only shifts it, and the gauge
    reports H(x_g, t) - H(x_g, 0).  It reads the compression of the column too: a wave of
    height eta compresses it by about eta g d / c0^2 (1 % at c0 = 10 sqrt(g d)).
    """
    s = (f.x - xg) / h
    near = np.abs(s) < 4.0
    return float(np.sum(f.m[near] / f.rho[near] * np.exp(-s[near] ** 2)) / (h * math.sqrt(math.pi)))


def highest_particle_gauge(f: Fluid, xg: float, dx: float) -> float:
    """The surface at x_g as the highest particle within dx of it, plus dx/2 (its top).

    Biased upward where the surface particles are disordered: it takes the maximum of noisy
    positions (measured: +9 % to +21 % of a 0.9 cm wave at d/dx = 20, reports/validation).
    """
    near = np.abs(f.x - xg) <= dx
    return float(f.y[near].max() + 0.5 * dx) if near.any() else math.nan
