"""The cylinder's geometry: boundary points on r = a, the particles of its boundary method's
layout, the angular interpolation between them, and what follows from the geometry alone: the
resultant of a surface pressure and the return of particles that crossed the surface."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

PRESSURES = ("surface", "adami", "balance")
SAMPLINGS = ("mls", "shepard", "carried")   # cylinder_sampling
CARRY_DEPTH = 1.0   # default of cylinder_carry_depth [dx] (docs/cylinder.md section 8)
MK_SPACING_RATIO = 2.0   # beta = fluid spacing / boundary-particle spacing (Monaghan & Kajtar: 2)



@dataclass
class Cylinder:
    """The geometry of one cylinder (centre xc, yc, radius a), with the particles of its
    boundary method's layout; the method and its settings are the scheme's
    (``sphref.scheme.CylinderMethod``)."""

    xc: float
    yc: float
    a: float
    dx: float
    # boundary points on r = a
    theta: np.ndarray
    xs: np.ndarray
    ys: np.ndarray
    nx: np.ndarray
    ny: np.ndarray
    # virtual particles (eq31, adami2012) or boundary particles (monaghan_kajtar2009)
    xk: np.ndarray
    yk: np.ndarray
    nxk: np.ndarray
    nyk: np.ndarray
    V: float
    j0: np.ndarray      # angular interpolation: value_k = w0 c[j0] + (1 - w0) c[j1]
    j1: np.ndarray
    w0: np.ndarray
    has_virtual: bool = True  # the method's particles take part in the SPH sums as neighbours
    depth: np.ndarray | None = None  # a - r_k of each virtual particle [m]

    @property
    def ns(self) -> int:
        return self.theta.size

    @property
    def nk(self) -> int:
        return self.xk.size

    def interpolate(self, c: np.ndarray) -> np.ndarray:
        """Values at the virtual particles, interpolated in theta from the boundary points."""
        return self.w0 * c[self.j0] + (1.0 - self.w0) * c[self.j1]

    def surface_point(self):
        """The point on r = a at each virtual particle's angle."""
        return self.xc + self.a * self.nxk, self.yc + self.a * self.nyk

    def mirror_points(self):
        """r_m = x_c + (2a - r_k) e_r: each virtual particle's image across the surface."""
        rm = self.a + self.depth
        return self.xc + rm * self.nxk, self.yc + rm * self.nyk

    def signed_distance(self, x, y) -> np.ndarray:
        """Distance from the surface, positive in the fluid [m] (the square root of the sum of
        squares: a quarter of np.hypot's time, and within an ulp of it)."""
        rx, ry = x - self.xc, y - self.yc
        return np.sqrt(rx * rx + ry * ry) - self.a


def make_cylinder(xc: float, yc: float, diameter: float, dx: float, kernel,
                  layers: int | None = None, layout: str = "rings") -> Cylinder:
    """Boundary points and virtual (``layout="rings"``) or boundary (``"surface"``) particles;
    the boundary method's class (:data:`sphref.boundaries.BOUNDARIES`) chooses the layout."""
    a = 0.5 * diameter
    if a < 2.0 * dx:
        raise ValueError(f"setting cylinder_d={diameter:g} m is too small: it must be at least "
                         f"4 dx = {4 * dx:g} m")
    ns = max(8, int(round(2.0 * math.pi * a / dx)))
    theta = 2.0 * math.pi * np.arange(ns) / ns
    nx, ny = np.cos(theta), np.sin(theta)
    if layout == "surface":
        nb = int(round(MK_SPACING_RATIO * 2.0 * math.pi * a / dx))
        tk = 2.0 * math.pi * np.arange(nb) / nb
        radii = np.full(nb, a)
    else:
        if layers is None:     # enough rings to fill one support
            layers = int(math.ceil(kernel.support / dx))
        if layers < 1:
            raise ValueError(f"setting cylinder_layers={layers} gives no virtual particles; "
                             f"allowed: auto, or 1 <= cylinder_layers <= 100")
        rings = [a - (l + 0.5) * dx for l in range(layers) if a - (l + 0.5) * dx > 0.0]
        counts = [max(1, int(round(2.0 * math.pi * r / dx))) for r in rings]
        tk = np.concatenate([2.0 * math.pi * (np.arange(c) + 0.5 * (l % 2)) / c
                             for l, c in enumerate(counts)])
        radii = np.concatenate([np.full(c, r) for r, c in zip(rings, counts)])
    nxk, nyk = np.cos(tk), np.sin(tk)
    # angular interpolation from the boundary points
    s = tk / (2.0 * math.pi) * ns
    j0 = np.floor(s).astype(np.int64) % ns
    j1 = (j0 + 1) % ns
    w0 = 1.0 - (s - np.floor(s))
    return Cylinder(float(xc), float(yc), a, float(dx), theta, xc + a * nx, yc + a * ny, nx, ny,
                    xc + radii * nxk, yc + radii * nyk, nxk, nyk, dx * dx, j0, j1, w0,
                    has_virtual=layout == "rings", depth=a - radii)


def reflect_crossed(cyl: Cylinder, fluid, counted: np.ndarray | None = None) -> int:
    """Return fluid particles that crossed the surface: r -> 2a - r, normal velocity reversed.

    The same rule as at the mirror walls (``wall_crossing = reflect``, ``walls.reflect_crossed``):
    the image across the (locally flat) surface continues in the fluid.  Counted in the series
    (``cylinder_reflections``): a run with crossings has not kept the fluid out by itself.
    Returns the number returned among the particles ``counted`` (all where None: with a
    refined region the active ones, ``sphref.refinement.Refinement.passive``; the passive
    coarse particles around the cylinder are no part of the fluid's sums there).
    """
    inside = np.nonzero(cyl.signed_distance(fluid.x, fluid.y) < 0.0)[0]
    if inside.size == 0:
        return 0
    n_counted = int(inside.size if counted is None else np.count_nonzero(counted[inside]))
    rx, ry = fluid.x[inside] - cyl.xc, fluid.y[inside] - cyl.yc
    r = np.hypot(rx, ry)
    nx, ny = rx / r, ry / r
    rr = 2.0 * cyl.a - r
    fluid.x[inside] = cyl.xc + rr * nx
    fluid.y[inside] = cyl.yc + rr * ny
    vn = fluid.u[inside] * nx + fluid.v[inside] * ny
    fluid.u[inside] -= 2.0 * vn * nx
    fluid.v[inside] -= 2.0 * vn * ny
    return n_counted


def pressure_resultant(cyl: Cylinder, p_s: np.ndarray) -> np.ndarray:
    """F = - oint p n ds over r = a by the trapezoidal rule on the boundary points [N/m]."""
    ds = 2.0 * math.pi * cyl.a / cyl.ns
    return -np.array([np.sum(p_s * cyl.nx), np.sum(p_s * cyl.ny)]) * ds
