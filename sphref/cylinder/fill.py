"""The fluid around a cylinder at t = 0: the ring fill and its packing by particle shifting."""
from __future__ import annotations

import math

import numpy as np

from ..particles import Fluid
from ..scene import AUTO


def ring_radii(a: float, dx: float, n_rings: int):
    """Radii a + (l + 1/2) dx, l = 0 .. n_rings - 1, and round(2 pi r / dx) particles on each."""
    radii = [a + (l + 0.5) * dx for l in range(n_rings)]
    return radii, [int(round(2.0 * math.pi * r / dx)) for r in radii]


def place_cylinder(fluid: Fluid, s: dict, kernel, walls, dx: float, rho_of=None,
                   placed_by: str | None = None, refinement=None):
    """The scene's cylinder (settings ``cylinder*``), and the fluid around it.

    ``cylinder_fill=rings`` (default): the lattice is removed within one support radius (rounded
    up to whole dx) of the surface and replaced by concentric rings at a + (l + 1/2) dx, each
    with round(2 pi r / dx) particles (staggered by half a spacing from ring to ring): the
    mirror image of the virtual rings at a - (l + 1/2) dx, as the lattice's first row is of the
    mirrors at a straight wall.  Their mass is rho V with the volume of ``ring_volume``
    (setting ``cylinder_fill_mass``): by default the fluid area the removed cells leave, so
    the fill's mass is rho times its area.  No particle starts closer than dx/2 to the
    surface; the seam with the lattice lies a support radius away.  ``cylinder_fill=lattice``:
    the square lattice, less the particles closer than ``cylinder_clearance`` dx to the surface
    (0.5: measured to avoid penetration at D/dx = 10; costs a volume of about
    2 pi a clearance dx).  ``rho_of(x, y)`` gives the initial density
    of new particles (default: rho0).  A cylinder closer to a wall than one support radius is
    refused: its virtual particles would need mirror images of their own.  ``placed_by`` names
    the scene's own settings that placed the cylinder (for the error messages; default its
    centre and diameter).
    """
    method = s.get("cylinder", "none")
    if method == "none":
        return fluid, None
    if refinement is not None:
        return place_in_fine(fluid, s, kernel, walls, dx, rho_of, placed_by, refinement)
    from .boundaries import make_cylinder
    d = s["cylinder_d"]
    if d <= 0.0:
        raise ValueError(f"setting cylinder_d={d:g} must be > 0 when cylinder={method}")
    xc, yc, a = s["cylinder_x"], s["cylinder_y"], 0.5 * d
    where = placed_by or f"cylinder_x={xc:g}, cylinder_y={yc:g}, cylinder_d={d:g}"
    support = (f"one support radius ({kernel.support:.4g} m = R h, h = h_over_dx dx, "
               f"dx={dx:.4g} m)")
    for w in walls:
        gap = float(w.signed_distance(np.array([xc]), np.array([yc]), 0.0)[0]) - a
        if gap < kernel.support:
            raise ValueError(f"settings {where}: the gap {gap:g} m to the wall '{w.name}' must "
                             f"be at least {support}")
    reach = a + kernel.support
    if fluid.n and (xc - reach < fluid.x.min() - 0.5 * dx or xc + reach > fluid.x.max() + 0.5 * dx
                    or yc - reach < fluid.y.min() - 0.5 * dx or yc + reach > fluid.y.max() + 0.5 * dx):
        raise ValueError(
            f"settings {where}: the cylinder (centre ({xc:g}, {yc:g}) m) and {support} around it "
            f"must lie inside the water, x in "
            f"[{fluid.x.min() + reach:.4g}, {fluid.x.max() - reach:.4g}] m and y in "
            f"[{fluid.y.min() + reach:.4g}, {fluid.y.max() - reach:.4g}] m for its centre")
    layers = None if s["cylinder_layers"] == AUTO else s["cylinder_layers"]
    cyl = make_cylinder(method, xc, yc, d, dx, kernel, layers)
    gap = cyl.signed_distance(fluid.x, fluid.y)
    if s.get("cylinder_fill", "rings") == "lattice":
        keep = gap >= s["cylinder_clearance"] * dx
        return Fluid.new(fluid.x[keep], fluid.y[keep], fluid.rho[keep], fluid.m[keep],
                         fluid.u[keep], fluid.v[keep]), cyl
    n_rings = int(math.ceil(kernel.support / dx))
    keep = gap >= n_rings * dx
    radii, counts = ring_radii(a, dx, n_rings)
    th = np.concatenate([2.0 * math.pi * (np.arange(c) + 0.5 * (l % 2)) / c
                         for l, c in enumerate(counts)])
    r = np.concatenate([np.full(c, rr) for rr, c in zip(radii, counts)])
    xr, yr = xc + r * np.cos(th), yc + r * np.sin(th)
    inside = np.ones(xr.size, bool)     # rings cut by a wall or the domain are not placed
    for w in walls:
        inside &= w.signed_distance(xr, yr, 0.0) > 0.5 * dx
    xr, yr = xr[inside], yr[inside]
    rho_r = np.full(xr.size, float(s["rho0"])) if rho_of is None else rho_of(xr, yr)
    V_r = ring_volume(s["cylinder_fill_mass"], int(np.count_nonzero(~keep)),
                      xr.size, a, dx)
    x = np.concatenate([fluid.x[keep], xr])
    y = np.concatenate([fluid.y[keep], yr])
    rho = np.concatenate([fluid.rho[keep], rho_r])
    m = np.concatenate([fluid.m[keep], rho_r * V_r])
    filled = Fluid.new(x, y, rho, m)
    if s.get("cylinder_fill", "rings") == "packed":
        if not cyl.has_virtual:
            raise ValueError(f"setting cylinder_fill=packed needs virtual particles (cylinder = "
                             f"eq31, marrone2011 or adami2012), not cylinder={method}; use "
                             f"cylinder_fill=rings")
        filled = pack_near_cylinder(filled, cyl, walls, kernel, dx, n_rings + PACK_EXTRA_ROWS,
                                    float(s["rho0"]), rho_of, placed_by=where)
    return filled, cyl


def place_in_fine(fluid: Fluid, s: dict, kernel, walls, dx: float, rho_of, placed_by,
                  refinement):
    """:func:`place_cylinder` in a fluid of two sizes (``sphref.refinement``): the cylinder
    is placed among the fine particles alone (``kernel`` and ``dx`` are theirs; its boundary's
    sums see the fine particles only, ``sphref.neighbourhood``), and the coarse particles
    closer to its surface than half their spacing (in the body's cells) are removed.  The
    other coarse particles stay, passive, so that the coarse lattice is whole around the body
    where the fluid carries it out of the region.  The region must hold the cylinder with two
    fine support radii around it (the fine fill's rings) and the coarse support beyond."""
    fine = refinement.is_fine(fluid)
    xc, yc, a = s["cylinder_x"], s["cylinder_y"], 0.5 * s["cylinder_d"]
    reach = a + 2.0 * kernel.support
    x0, x1, y0, y1 = refinement.region
    deep = refinement.h / kernel.h * kernel.support           # the coarse support
    if not (x0 + deep < xc - reach and xc + reach < x1 - deep and y0 + deep < yc - reach
            and yc + reach < y1 - deep):
        where = placed_by or f"cylinder_x={xc:g}, cylinder_y={yc:g}, cylinder_d={2 * a:g}"
        raise ValueError(
            f"settings refine_region={list(refinement.region)}, {where}: the refined region "
            f"must hold the cylinder with two fine support radii around it ({reach:.4g} m "
            f"from its centre) and the coarse support ({deep:.4g} m) beyond")
    far = fine | (np.hypot(fluid.x - xc, fluid.y - yc) >= a + 0.5 * refinement.dx)
    part = Fluid.new(fluid.x[fine], fluid.y[fine], fluid.rho[fine], fluid.m[fine],
                     fluid.u[fine], fluid.v[fine])
    placed, cyl = place_cylinder(part, s, kernel, walls, dx, rho_of, placed_by)
    coarse = far & ~fine
    out = Fluid.new(*(np.concatenate([getattr(placed, k), getattr(fluid, k)[coarse]])
                      for k in ("x", "y", "rho", "m", "u", "v")))
    out.h = np.concatenate([np.full(placed.n, kernel.h), fluid.h[coarse]])
    return out, cyl


def ring_volume(rule: str, n_removed: int, n_rings: int, a: float, dx: float) -> float:
    """The volume V of each ring particle (its mass is rho V), setting ``cylinder_fill_mass``.

    ``area`` (default): the removed lattice particles stood for n_removed cells of dx^2; of
    that area the cylinder takes pi a^2, and the ring particles share the rest,

        V = (n_removed dx^2 - pi a^2) / n_rings,

    so that the fill's mass is rho times the fluid's area, as everywhere else.  The lattice
    is cut by particle centres, not by cells: the kept cells along the cut reach into the
    rings' annulus, and ``lattice`` (V = dx^2, the lattice's own) counts that strip twice.  At
    D/dx = 10 with four rings: 250 cells removed, 176 ring particles in 171.5 dx^2 of fluid,
    2.6 % too much mass around the cylinder; in still water it sinks and drives a
    circulation through the whole column (docs/cylinder.md section 9).
    """
    if rule == "lattice" or n_rings == 0:
        return dx * dx
    return (n_removed * dx * dx - math.pi * a * a) / n_rings


PACK_EXTRA_ROWS = 4      # the packed region: the rings and this many lattice rows beyond them
PACK_ITERATIONS = 60     # measured at D/dx = 8: std of C near the cylinder 0.025 -> 0.0025


def pack_near_cylinder(fluid: Fluid, cyl, walls, kernel, dx: float, reach: float, rho0: float,
                       rho_of=None, iterations: int = PACK_ITERATIONS,
                       placed_by: str = "") -> Fluid:
    """Relax the ring fill and its seam with the lattice by particle shifting (our choice).

    The shifting of Lind et al. (2012, J. Comput. Phys. 231, 1499-1523), used here as a
    packing of the initial state, not in the time loop: each particle within ``reach`` dx of
    the surface moves down the gradient of the particle concentration

        C_a = sum_b V_b W_ab,   dr_a = -(h^2 / 4) grad C_a   (at most dx / 10 per iteration),

    the sources b being the fluid, its wall mirrors and the cylinder's virtual particles (the
    solid as particles), so the seam's gaps and overlaps even out.  The particles farther
    out stay on the lattice.  The densities are reset to ``rho_of`` at the new positions,
    masses rho dx^2.  Measured in the flume at D/dx = 8 (docs/choices.md): the spurious speed
    at the seam after 0.5 s fell from 0.075 to 0.027 m/s (RMS).  A packed region that reaches
    the free surface is refused (the surface's concentration deficit would pull it apart).
    """
    from ..neighbours import find_neighbours
    from ..operators import kernel_sums
    from ..walls import make_ghosts
    x, y = fluid.x.copy(), fluid.y.copy()
    V = fluid.m / fluid.rho
    move = np.nonzero(cyl.signed_distance(x, y) < reach * dx)[0]
    h2 = kernel.h ** 2

    def sums(x, y, q):
        g = make_ghosts(Fluid.new(x, y, fluid.rho, fluid.m), walls, 0.0, kernel.support)
        xs = np.concatenate([x, g.x, cyl.xk])
        ys = np.concatenate([y, g.y, cyl.yk])
        Vs = np.concatenate([V, V[g.src], np.full(cyl.nk, cyl.V)])
        nb = find_neighbours(xs, ys, kernel.support, xq=x[q], yq=y[q])
        return kernel_sums(nb, x[q], y[q], xs, ys, Vs, kernel)

    C_all, _ = sums(x, y, np.arange(x.size))
    surface = np.nonzero(C_all < 0.75 * np.median(C_all))[0]
    if surface.size:
        d2 = np.min((x[move, None] - x[None, surface]) ** 2 + (y[move, None] - y[None, surface]) ** 2,
                    axis=1)
        if (d2 < kernel.support ** 2).any():
            raise ValueError(f"settings cylinder_fill=packed, {placed_by}, dx={dx:.4g}: the packed "
                             "region (the rings and "
                             f"{PACK_EXTRA_ROWS} rows beyond) reaches the free surface; "
                             "use cylinder_fill=rings or a deeper cylinder")
    for _ in range(iterations):
        _, grad = sums(x, y, move)
        sx, sy = -0.25 * h2 * grad[:, 0], -0.25 * h2 * grad[:, 1]
        step = np.hypot(sx, sy)
        cap = np.where(step > 0.1 * dx, 0.1 * dx / np.maximum(step, 1e-300), 1.0)
        x[move] += sx * cap
        y[move] += sy * cap
    rho = fluid.rho.copy()
    rho[move] = rho_of(x[move], y[move]) if rho_of is not None else rho0
    return Fluid.new(x, y, rho, rho * V)        # each particle keeps its volume
