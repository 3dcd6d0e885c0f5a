"""Equation of state: Tait, eq. (6), and its sound speed, eq. (7)."""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

GAMMA_WATER = 7.0


@njit(cache=True)
def tait_pressure(rho, rho0, P0, gamma):
    """Eq. (6): Tait equation of state p = P0 [(rho / rho0)^gamma - 1]  [Pa]."""
    return P0 * ((rho / rho0) ** gamma - 1.0)  # Eq. (6)


@njit(cache=True, parallel=True)
def tait_pressures(rho, rho0, P0, gamma):
    """Eq. (6) at every density of the array ``rho``, the particles shared among the threads
    (the bits of :func:`tait_pressure`)."""
    p = np.empty(rho.size)
    for i in prange(rho.size):
        p[i] = tait_pressure(rho[i], rho0, P0, gamma)
    return p


@njit(cache=True)
def tait_density(p, rho0, P0, gamma):
    """Inverse of eq. (6): rho = rho0 (1 + p / P0)^(1/gamma)  [kg/m^3]."""
    return rho0 * (1.0 + p / P0) ** (1.0 / gamma)


def sound_speed(P0: float, rho0: float, gamma: float = GAMMA_WATER) -> float:
    """Eq. (7): reference sound speed c_s = sqrt(gamma P0 / rho0)  [m/s]."""
    return math.sqrt(gamma * P0 / rho0)  # Eq. (7)


def reference_pressure(c0: float, rho0: float, gamma: float = GAMMA_WATER) -> float:
    """P0 that gives the sound speed c0 in eq. (7): P0 = rho0 c0^2 / gamma  [Pa]."""
    return rho0 * c0 * c0 / gamma


def local_sound_speed(rho: np.ndarray, rho0: float, P0: float, gamma: float = GAMMA_WATER):
    """c(rho) = sqrt(dp/drho) = c_s (rho / rho0)^((gamma - 1) / 2) for eq. (6)  [m/s]."""
    return sound_speed(P0, rho0, gamma) * (np.asarray(rho) / rho0) ** (0.5 * (gamma - 1.0))


def tait_column_density(depth_below_surface, rho0: float, P0: float, gamma: float,
                        gravity: float):
    """Exact density of a resting weakly-compressible column under eq. (6).

    dp/dy = -rho g with p = P0 [(rho/rho0)^gamma - 1] and p = 0 at the surface integrates to
    rho(y) = rho0 [1 + (gamma - 1) g (H - y) / c0^2]^(1/(gamma - 1)), c0^2 = gamma P0 / rho0;
    at gamma = 1 its limit rho0 exp(g (H - y) / c0^2).
    """
    c2 = gamma * P0 / rho0
    d = np.asarray(depth_below_surface)
    if gamma == 1.0:          # the limit gamma -> 1 (a linear equation of state)
        return rho0 * np.exp(gravity * d / c2)
    return rho0 * (1.0 + (gamma - 1.0) * gravity * d / c2) ** (1.0 / (gamma - 1.0))
