"""The time step: rates of eq. (49) from the neighbour sums, and the predictor-corrector (54)-(55).

One stage (:meth:`Solver.rates`) builds the mirror particles of the walls, the neighbour list
of the fluid among fluid and ghosts, then two gather passes:

1. the corrected velocity G of eq. (52) (absent when ``xsph_eps = 0``);
2. the density rate M of eq. (50) and the acceleration F of eq. (51), summed term by term.

Only what the scene needs is computed: no ghosts without walls, no XSPH pass when it is off.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from .continuity import continuity_term, reinitialise_density
from .eos import tait_pressure
from .kernels import grad_w
from .momentum import body_force, pressure_term
from .neighbours import build_cells, neighbour_list, separation
from .particles import Fluid, Ghosts
from .walls import ghost_state, make_ghosts, reflect_crossed
from .xsph import corrected_velocity


@njit(cache=True, parallel=True)
def fluid_rates(nf, x, y, m, rho, p, Gu, Gv, start, index, k, box, bx, by):
    """M_a (eq. 50) and F_a (eq. 51) of the nf fluid particles, a gather over their neighbours."""
    M = np.empty(nf)
    Fx = np.empty(nf)
    Fy = np.empty(nf)
    for a in prange(nf):
        pa_rho2 = p[a] / (rho[a] * rho[a])
        sm = 0.0
        fx = 0.0
        fy = 0.0
        for n in range(start[a], start[a + 1]):
            b = index[n]
            dx, dy = separation(x[a], y[a], x[b], y[b], box)
            wx, wy = grad_w(k, dx, dy)
            sm += continuity_term(m[b], Gu[a], Gv[a], Gu[b], Gv[b], wx, wy)
            px, py = pressure_term(m[b], pa_rho2, p[b] / (rho[b] * rho[b]), wx, wy)
            fx += px
            fy += py
        M[a] = sm
        Fx[a] = fx + bx
        Fy[a] = fy + by
    return M, Fx, Fy


@dataclass
class Rates:
    """The right-hand sides of eq. (49) for the fluid particles."""

    M: np.ndarray
    Fx: np.ndarray
    Fy: np.ndarray
    Gu: np.ndarray
    Gv: np.ndarray


class Solver:
    """Assembles the work of one scene and advances its fluid."""

    def __init__(self, scene):
        s = scene.params
        self.scene = scene
        self.k = scene.kernel
        self.walls = scene.walls
        self.box = scene.box
        self.rho0 = float(s["rho0"])
        self.gamma = float(s["gamma"])
        self.gravity = float(s["gravity"])
        self.P0 = scene.P0
        self.c0 = scene.c0
        self.xsph_eps = float(s["xsph_eps"])
        self.mirror_pressure = s["mirror_pressure"]
        self.reinit_every = int(s["reinit_every"])
        self.reinit_kernel = s["reinit_kernel"]
        self.bx, self.by = body_force(self.gravity)
        self.reflect = s["wall_crossing"] == "reflect" and bool(scene.walls)
        self.reflections = 0  # particles returned across a wall so far (wall_crossing=reflect)
        self.last_ghosts = Ghosts.empty()

    # -- one stage -------------------------------------------------------------------------
    def sources(self, fluid: Fluid, t: float):
        """Fluid and ghost particles, with their densities and pressures, and the neighbour list."""
        p = tait_pressure(fluid.rho, self.rho0, self.P0, self.gamma)
        g = make_ghosts(fluid, self.walls, t, self.k.support)
        self.last_ghosts = g
        if g.n:
            rho_g, p_g = ghost_state(g, fluid, p, self.mirror_pressure, self.gravity,
                                     self.rho0, self.P0, self.gamma)
            x = np.concatenate([fluid.x, g.x])
            y = np.concatenate([fluid.y, g.y])
            m = np.concatenate([fluid.m, fluid.m[g.src]])
            rho = np.concatenate([fluid.rho, rho_g])
            p = np.concatenate([p, p_g])
        else:
            x, y, m, rho = fluid.x, fluid.y, fluid.m, fluid.rho
        cells = build_cells(x, y, self.k.support, self.box)
        nb = neighbour_list(cells, fluid.x, fluid.y)
        return x, y, m, rho, p, g, nb

    def with_ghosts(self, g: Ghosts, fu: np.ndarray, fv: np.ndarray):
        if not g.n:
            return fu, fv
        gu, gv = g.map_vector(fu, fv)
        return np.concatenate([fu, gu]), np.concatenate([fv, gv])

    def rates(self, fluid: Fluid, t: float) -> Rates:
        nf = fluid.n
        x, y, m, rho, p, g, nb = self.sources(fluid, t)
        u, v = self.with_ghosts(g, fluid.u, fluid.v)
        if self.xsph_eps > 0.0:
            Gu, Gv = corrected_velocity(nf, x, y, m, rho, u, v, nb.start, nb.index, self.k,
                                        self.box, self.xsph_eps)
        else:
            Gu, Gv = fluid.u, fluid.v
        Gu_all, Gv_all = self.with_ghosts(g, Gu, Gv)
        M, Fx, Fy = fluid_rates(nf, x, y, m, rho, p, Gu_all, Gv_all, nb.start, nb.index,
                                self.k, self.box, self.bx, self.by)
        return Rates(M, Fx, Fy, Gu, Gv)

    # -- the step ---------------------------------------------------------------------------
    def wrap(self, fluid: Fluid, t: float) -> None:
        """Bring particles back into the periodic box, and across walls they crossed."""
        if self.reflect:
            self.reflections += reflect_crossed(fluid, self.walls, t)
        b = self.box
        if b.Lx > 0.0:
            fluid.x = b.x0 + np.mod(fluid.x - b.x0, b.Lx)
        if b.Ly > 0.0:
            fluid.y = b.y0 + np.mod(fluid.y - b.y0, b.Ly)

    def step(self, fluid: Fluid, t: float, dt: float) -> Fluid:
        """Eqs. (54)-(55): the two-stage predictor-corrector; returns the state at t + dt."""
        r0 = self.rates(fluid, t)
        half = fluid.copy()
        half.rho = fluid.rho + 0.5 * dt * r0.M   # Eq. (54)
        half.u = fluid.u + 0.5 * dt * r0.Fx
        half.v = fluid.v + 0.5 * dt * r0.Fy
        half.x = fluid.x + 0.5 * dt * r0.Gu
        half.y = fluid.y + 0.5 * dt * r0.Gv
        self.wrap(half, t + 0.5 * dt)
        r1 = self.rates(half, t + 0.5 * dt)
        new = fluid.copy()
        new.rho = fluid.rho + dt * r1.M          # Eq. (55)
        new.u = fluid.u + dt * r1.Fx
        new.v = fluid.v + dt * r1.Fy
        new.x = fluid.x + dt * r1.Gu
        new.y = fluid.y + dt * r1.Gv
        self.wrap(new, t + dt)
        return new

    def reinitialise(self, fluid: Fluid, t: float) -> None:
        """Eq. (53) over fluid and ghosts, with the scene's kernel choice."""
        x, y, m, rho, _, _, nb = self.sources(fluid, t)
        fluid.rho = reinitialise_density(nb, x, y, m, rho, self.k, self.box, fluid.n,
                                         self.reinit_kernel)

    def sort_for_locality(self, fluid: Fluid) -> None:
        """Reorder the fluid arrays by cell, so that neighbours sit close in memory."""
        cells = build_cells(fluid.x, fluid.y, self.k.support, self.box)
        fluid.reorder(cells.order)
