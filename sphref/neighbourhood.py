"""The neighbourhood of a stage: ghosts, the sources' positions and masses, and the lists.

The fluid's neighbour list among fluid, ghosts and the cylinder's virtual particles is built
with a skin (SKIN h): it holds every pair within support + skin, so it stays valid while no
fluid particle has moved more than skin / 2 since it was built, and both stages of a step and
the following steps use it (a Verlet list; pairs beyond the support add exactly zero).
:class:`NeighbourhoodBuilder` builds it, moves it with the fluid (``refresh``) and rebuilds it
when it goes stale; a resumed run rebuilds it as it was (``restore``), for the same bits.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .neighbours import SKIN, Neighbours, build_cells, neighbour_list, separation_array
from .particles import Fluid, Ghosts
from .refinement import of_size, split_sizes
from .walls import make_ghosts, place_ghosts


@dataclass
class Neighbourhood:
    """Ghosts and the neighbour list of the fluid among fluid, ghosts and virtual particles.

    Built with a skin: the list holds every pair within support + skin, so it stays valid
    while no fluid particle has moved more than skin / 2 since it was built (both stages of a
    step use one list; pairs beyond the support add exactly zero).  With a cylinder it also
    holds, in ``near``, the sources near each set of fixed points that its boundary method
    names (``CylinderBoundary.listed_points``: the boundary points, the virtual particles, ...).
    """

    ghosts: Ghosts
    nb: Neighbours
    x: np.ndarray    # sources: fluid, then ghosts, then the cylinder's virtual particles
    y: np.ndarray
    m: np.ndarray
    x_ref: np.ndarray  # fluid positions when built
    y_ref: np.ndarray
    n_src: int = 0     # fluid + ghosts: the sources that are not virtual particles
    w_ref: tuple = ()  # wall positions when built
    t_ref: float = 0.0  # time when built
    near: dict = field(default_factory=dict)   # name -> Neighbours of the boundary's points
    h: np.ndarray | None = None   # the sources' smoothing lengths (Fluid.h); None: the kernel's
    cross: Neighbours | None = None   # with refine_coupling = apr the pairs of two sizes, nb
    #                                   those of one size (sphref.refinement.split_sizes)


class NeighbourhoodBuilder:
    """Builds and keeps the neighbourhood of one scene's fluid (see the module notes)."""

    def __init__(self, kernel, walls, box, boundary, rho0: float, refinement=None):
        self.k, self.walls, self.box, self.rho0 = kernel, walls, box, rho0
        self.apart = refinement is not None and refinement.apart   # no sum mixes two sizes
        self.fine_h = None if refinement is None else refinement.fine.h
        self.boundary = boundary            # None: no cylinder
        self.cyl = boundary.cyl if boundary is not None else None
        self.skin = SKIN * kernel.h
        self.rebuilds = 0     # lists rebuilt because they went stale (moved > skin/2)

    def build(self, fluid: Fluid, t: float) -> Neighbourhood:
        reach = self.k.support + self.skin
        g = make_ghosts(fluid, self.walls, t, reach)
        x, y, m = self.sources(fluid, g)
        cells = build_cells(x, y, reach, self.box)
        nb = neighbour_list(cells, fluid.x, fluid.y)
        h = self.source_h(fluid, g)
        cross = None
        if self.apart:        # each particle's own support (h_a / h of the kernel's) and the skin
            own = fluid.h * (self.k.support / self.k.h) + self.skin
            nb, cross = split_sizes(nb, h, x, y, self.box, own)
        hood = Neighbourhood(g, nb, x, y, m, fluid.x.copy(), fluid.y.copy(), fluid.n + g.n,
                             w_ref=tuple(w.position(t) for w in self.walls), t_ref=t,
                             h=h, cross=cross)
        if self.boundary is not None:
            hood.near = {name: neighbour_list(cells, xq, yq)
                         for name, (xq, yq) in self.boundary.listed_points().items()}
            if self.apart:            # the cylinder lies among the fine particles: theirs only
                hood.near = {name: of_size(nb_q, h, self.fine_h)
                             for name, nb_q in hood.near.items()}
        return hood

    def restore(self, fluid: Fluid, x_ref, y_ref, t_ref: float, t: float) -> Neighbourhood:
        """The list as it was built at ``t_ref`` from positions (x_ref, y_ref), moved to the
        fluid at ``t``: a resumed run continues with the same list, so with the same bits as
        an uninterrupted one."""
        then = fluid.copy()
        then.x, then.y = np.asarray(x_ref, float).copy(), np.asarray(y_ref, float).copy()
        hood = self.build(then, t_ref)
        hood.x_ref, hood.y_ref = then.x, then.y
        return self.refresh(hood, fluid, t)

    def sources(self, fluid: Fluid, g: Ghosts):
        """Positions and masses of the sources: fluid, ghosts, virtual particles (rho0 V)."""
        parts = [(fluid.x, fluid.y, fluid.m)]
        if g.n:
            parts.append((g.x, g.y, fluid.m[g.src]))
        if self.cyl is not None and self.cyl.has_virtual:
            c = self.cyl
            parts.append((c.xk, c.yk, np.full(c.nk, self.rho0 * c.V)))
        if len(parts) == 1:
            return fluid.x, fluid.y, fluid.m
        return tuple(np.concatenate([q[i] for q in parts]) for i in range(3))

    def source_h(self, fluid: Fluid, g: Ghosts) -> np.ndarray | None:
        """The sources' smoothing lengths where the particles differ in size: the fluid's, each
        ghost its source's, and a cylinder's virtual particles the fine particles' (the
        cylinder lies in the refined region, ``sphref.cylinder.fill.place_in_fine``)."""
        if fluid.h is None:
            return None
        parts = [fluid.h, fluid.h[g.src]]
        if self.cyl is not None and self.cyl.has_virtual:
            parts.append(np.full(self.cyl.nk, self.fine_h))
        return np.concatenate(parts)

    def refresh(self, hood: Neighbourhood, fluid: Fluid, t: float) -> Neighbourhood:
        """The neighbourhood moved to the fluid's new positions, or rebuilt if it is stale.

        Stale: some fluid particle has moved more than skin/2 since the list was built, once the
        walls' own motion is added (a mirror moves with its source and twice its wall's shift).
        """
        if self.stale(hood, fluid, t):
            self.rebuilds += 1
            return self.build(fluid, t)
        return self.moved(hood, fluid, t)

    def current(self, hood: Neighbourhood | None, fluid: Fluid, t: float) -> Neighbourhood:
        """The neighbourhood for a reading that changes nothing (the cylinder's series row, the
        free surface of a snapshot): the kept list ``hood`` moved to the fluid, or, where there
        is none or it has gone stale, a list built for the reading alone, neither kept nor
        counted, so that the run goes on as without it."""
        if hood is None or self.stale(hood, fluid, t):
            return self.build(fluid, t)
        return self.moved(hood, fluid, t)

    def stale(self, hood: Neighbourhood, fluid: Fluid, t: float) -> bool:
        """Whether some fluid particle has moved more than skin/2 since the list was built."""
        sx, sy = separation_array(fluid.x, fluid.y, hood.x_ref, hood.y_ref, self.box)  # shifts
        moved = float(np.sqrt(np.max(sx * sx + sy * sy))) if fluid.n else 0.0
        if hood.w_ref:
            moved += 2.0 * max(abs(w.position(t) - w0) for w, w0 in zip(self.walls, hood.w_ref))
        return moved > 0.5 * self.skin

    def moved(self, hood: Neighbourhood, fluid: Fluid, t: float) -> Neighbourhood:
        """The list of ``hood`` with the ghosts and sources at the fluid's positions."""
        g = place_ghosts(hood.ghosts, fluid, self.walls, t) if hood.ghosts.n else hood.ghosts
        x, y, m = self.sources(fluid, g)
        return Neighbourhood(g, hood.nb, x, y, m, hood.x_ref, hood.y_ref, hood.n_src,
                             w_ref=hood.w_ref, t_ref=hood.t_ref, near=hood.near, h=hood.h,
                             cross=hood.cross)
