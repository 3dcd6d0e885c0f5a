"""The scenes: plain functions of documented parameters (units in brackets) returning a Scene."""
from __future__ import annotations

import math

import numpy as np

from .kernels import make_kernel
from .lattice import square_lattice
from .momentum import body_force
from .particles import Fluid
from .scene import CYLINDER_METHODS, CYLINDER_PARAMS, CYLINDER_PRESSURES, resolve_filters, Param, Scene, lattice_mass, scene
from .timestep import resolve_sound_speed
from .walls import SLIPS, Wall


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


def _resting_water(x_range, y_range, surface: float, dx: float, s: dict, depth: float,
                   u_max: float, settings: str):
    """A lattice of water at rest in hydrostatic (Tait) equilibrium below ``surface``;
    ``settings`` names the scene settings that fix its size (for error messages)."""
    c0, P0 = resolve_sound_speed(s["sound_speed"], s["c0"], s["rho0"], s["gamma"], s["gravity"],
                                 depth, u_max)
    x, y = square_lattice(x_range, y_range, dx, settings)
    with np.errstate(over="ignore"):
        rho = tait_column_density(surface - y, s["rho0"], P0, s["gamma"], s["gravity"])
    if not np.all(np.isfinite(rho)):
        raise ValueError(f"settings c0={s['c0']:g}, sound_speed={s['sound_speed']}, gamma="
                         f"{s['gamma']:g}, gravity={s['gravity']:g}: the resting column has no "
                         f"finite density (c0 = {c0:.3g} m/s against sqrt(g H) = "
                         f"{math.sqrt(s['gravity'] * depth):.3g} m/s)")
    return Fluid.new(x, y, rho, lattice_mass(rho, dx)), c0, P0


def _kernel(s: dict, dx: float):
    return make_kernel(s["kernel"], s["h_over_dx"] * dx, None if s["kernel"] in
                       ("wendland_c2", "cubic_spline") else s["R"])


def _tank_walls(length: float, slip: str):
    return [Wall.fixed("left", 0, 0.0, +1, slip), Wall.fixed("right", 0, length, -1, slip),
            Wall.fixed("bottom", 1, 0.0, +1, slip)]


def _terms(s: dict, walls) -> list[str]:
    density, shifting = resolve_filters(s, s.get("cylinder", "none") != "none")
    terms = ["continuity (50)", "pressure (51)", "gravity (51)" if s["gravity"] > 0 else None,
             f"XSPH (52) eps={s['xsph_eps']}" if s["xsph_eps"] > 0 else None,
             f"viscosity {s['viscosity']} mu={s['mu']:g} Pa s" if s["viscosity"] != "none" else None,
             f"density re-init (53) {s['reinit_kernel']} every {s['reinit_every']}"
             if density == "reinit" and s["reinit_every"] > 0 else None,
             f"density diffusion {density} delta={s['delta']:g}"
             if density not in ("reinit", "none") else None,
             f"particle shifting {shifting} A={s['shifting_a']:g} ({s['shifting_region']})"
             if shifting != "none" else None,
             f"mirror walls ({', '.join(w.name + ':' + w.slip for w in walls)}), "
             f"mirror pressure {s['mirror_pressure']}" if walls else None]
    return [t for t in terms if t]


def ring_radii(a: float, dx: float, n_rings: int):
    """Radii a + (l + 1/2) dx, l = 0 .. n_rings - 1, and round(2 pi r / dx) particles on each."""
    radii = [a + (l + 0.5) * dx for l in range(n_rings)]
    return radii, [int(round(2.0 * math.pi * r / dx)) for r in radii]


def place_cylinder(fluid: Fluid, s: dict, kernel, walls, dx: float, rho_of=None,
                   placed_by: str | None = None):
    """The scene's cylinder (settings ``cylinder*``), and the fluid around it.

    ``cylinder_fill=rings`` (default): the lattice is removed within one support radius (rounded
    up to whole dx) of the surface and replaced by concentric rings at a + (l + 1/2) dx, each
    with round(2 pi r / dx) particles of mass rho dx^2 (staggered by half a spacing from ring
    to ring): the mirror image of the virtual rings at a - (l + 1/2) dx, as the lattice's first
    row is of the mirrors at a straight wall.  No particle starts closer than dx/2 to the
    surface and the fluid's volume is right; the seam with the lattice lies a support radius
    away.  ``cylinder_fill=lattice``: the square lattice, less the particles closer than
    ``cylinder_clearance`` dx to the surface (0.5: measured to avoid penetration at D/dx = 10;
    costs a volume of about 2 pi a clearance dx).  ``rho_of(x, y)`` gives the initial density
    of new particles (default: rho0).  A cylinder closer to a wall than one support radius is
    refused: its virtual particles would need mirror images of their own.  ``placed_by`` names
    the scene's own settings that placed the cylinder (for the error messages; default its
    centre and diameter).
    """
    method = s.get("cylinder", "none")
    if method == "none":
        return fluid, None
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
    cyl = make_cylinder(method, xc, yc, d, dx, kernel, s["cylinder_layers"],
                        s["cylinder_pressure"], s["cylinder_sampling"], s["cylinder_mk_strength"],
                        viscous=s["viscosity"] != "none")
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
    x = np.concatenate([fluid.x[keep], xr])
    y = np.concatenate([fluid.y[keep], yr])
    rho = np.concatenate([fluid.rho[keep], rho_r])
    filled = Fluid.new(x, y, rho, lattice_mass(rho, dx))
    if s.get("cylinder_fill", "rings") == "packed":
        filled = pack_near_cylinder(filled, cyl, walls, kernel, dx, n_rings + PACK_EXTRA_ROWS,
                                    float(s["rho0"]), rho_of, placed_by=where)
    return filled, cyl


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
    from .operators import kernel_sums
    from .neighbours import find_neighbours
    from .walls import make_ghosts
    if not cyl.has_virtual:
        raise ValueError(f"setting cylinder_fill=packed needs virtual particles (cylinder = eq31, marrone2011 "
                         f"or adami2012), not cylinder={cyl.method}; use cylinder_fill=rings")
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
    return Fluid.new(x, y, rho, lattice_mass(rho, dx))


def _cylinder_term(s: dict) -> list[str]:
    if s.get("cylinder", "none") == "none":
        return []
    from .boundaries import BOUNDARIES
    return [f"cylinder {s['cylinder']} (D = {s['cylinder_d']:g} m at ({s['cylinder_x']:g}, "
            f"{s['cylinder_y']:g}), {BOUNDARIES[s['cylinder']].describe(s)}, sampling "
            f"{s['cylinder_sampling']})"]


@scene(
    Param("depth", 1.0, "m", "water depth H", 0.01, 100.0),
    Param("width", 1.0, "m", "tank width", 0.01, 1000.0),
    Param("dx", 0.025, "m", "particle spacing", 1e-5, 1.0),
    Param("wall_slip", "free", "-", "mirror walls free-slip or no-slip", choices=SLIPS),
    Param("t_end", 2.0, "s", "end of the run", 0.0, 1e5),
    Param("output_dt", 0.5, "s", "interval of snapshots and checkpoints", 1e-6, 1e6),
    Param("lattice_jitter", 0.0, "dx", "RMS random displacement of the initial lattice (a seed "
          "of disorder; 0 = the perfect lattice)", 0.0, 0.3),
    Param("seed", 1, "-", "random seed of lattice_jitter", 0, 2**31 - 1),
    *CYLINDER_PARAMS,
)
def hydrostatic_column(*, depth, width, dx, wall_slip, t_end, lattice_jitter, seed, **s) -> Scene:
    """Still water in a tank with mirror walls (left, right, bottom) and a free surface.

    The particles start on a square lattice with the exact weakly-compressible density of
    the Tait column (``tait_column_density``) and zero velocity; the question is how still
    they stay.  ``lattice_jitter`` displaces each particle by a seeded normal random vector of
    that RMS (in dx) per component (kept dx/10 inside the walls), with the density of the
    column at its new height: on the perfect lattice symmetry alone keeps the particles still;
    a jitter asks whether the arrangement is a stable equilibrium of the scheme.
    """
    fluid, c0, P0 = _resting_water((0.0, width), (0.0, depth), depth, dx, s, depth, 0.0,
                                   f"depth={depth:g}, width={width:g}, dx={dx:g}")
    if lattice_jitter:
        rng = np.random.default_rng(seed)
        fluid.x = fluid.x + lattice_jitter * dx * rng.standard_normal(fluid.n)
        fluid.y = fluid.y + lattice_jitter * dx * rng.standard_normal(fluid.n)
        # kept inside the tank: at least dx/10 from each wall (a large jitter would put a few
        # particles beyond a wall, which the first step would reflect)
        fluid.x = np.clip(fluid.x, 0.1 * dx, width - 0.1 * dx)
        fluid.y = np.maximum(fluid.y, 0.1 * dx)
        fluid.rho = tait_column_density(depth - fluid.y, s["rho0"], P0, s["gamma"], s["gravity"])
        fluid.m = lattice_mass(fluid.rho, dx)
    walls = _tank_walls(width, wall_slip)
    kernel = _kernel(s, dx)
    fluid, cyl = place_cylinder(fluid, s, kernel, walls, dx, lambda x, y: tait_column_density(
        depth - y, s["rho0"], P0, s["gamma"], s["gravity"]))
    top_row = fluid.pid[fluid.y > depth - dx]
    g = s["gravity"]

    def diagnostics(f: Fluid, t: float) -> dict:
        top = np.isin(f.pid, top_row)
        return {"surface_y": float(f.y[top].mean() + 0.5 * dx),
                "surface_drift_over_dx": float((f.y[top].mean() + 0.5 * dx - depth) / dx),
                "max_speed_over_sqrt_gH": float(np.sqrt(f.u ** 2 + f.v ** 2).max() / math.sqrt(g * depth))}

    params = dict(depth=depth, width=width, dx=dx, wall_slip=wall_slip, t_end=t_end,
                  lattice_jitter=lattice_jitter, seed=seed, **s)
    return Scene("hydrostatic_column", params, fluid, kernel, walls,
                 domain=(0.0, width, 0.0, 2.0 * depth + 10 * dx), u_max=0.0,
                 c0=c0, P0=P0, t_end=t_end, body_force=body_force(s["gravity"]),
                 diagnostics=diagnostics, terms=_terms(s, walls) + _cylinder_term(s),
                 cylinder=cyl)


@scene(
    Param("column_width", 0.146, "m", "width a of the water column (Koshizuka & Oka 1996)", 0.001, 100.0),
    Param("column_height", 0.292, "m", "height of the water column (2a)", 0.001, 100.0),
    Param("tank_length", 0.584, "m", "tank length (4a)", 0.001, 1000.0),
    Param("dx", 0.146 / 40, "m", "particle spacing", 1e-5, 1.0),
    Param("wall_slip", "free", "-", "mirror walls free-slip or no-slip", choices=SLIPS),
    Param("t_end", 1.0, "s", "end of the run", 0.0, 1e5),
    Param("output_dt", 0.05, "s", "interval of snapshots and checkpoints", 1e-6, 1e6),
    *CYLINDER_PARAMS,
)
def dam_break(*, column_width, column_height, tank_length, dx, wall_slip, t_end, **s) -> Scene:
    """A water column collapsing in a tank (Koshizuka & Oka 1996; Martin & Moyce 1952).

    The column (width a, height 2a) rests against the left wall of a tank of length 4a, open
    at the top, in hydrostatic equilibrium at t = 0.  Diagnostics: the surge front x_front
    (the largest x of the fluid) and its dimensionless forms x_front / a and t sqrt(2 g / a).
    """
    if column_width >= tank_length:
        raise ValueError(f"setting column_width={column_width} must be smaller than tank_length={tank_length}")
    u_max = math.sqrt(2.0 * s["gravity"] * column_height)
    fluid, c0, P0 = _resting_water((0.0, column_width), (0.0, column_height), column_height, dx,
                                   s, column_height, u_max, f"column_width={column_width:g}, "
                                   f"column_height={column_height:g}, dx={dx:g}")
    walls = _tank_walls(tank_length, wall_slip)
    kernel = _kernel(s, dx)
    fluid, cyl = place_cylinder(fluid, s, kernel, walls, dx, lambda x, y: tait_column_density(
        column_height - y, s["rho0"], P0, s["gamma"], s["gravity"]))
    a = column_width
    g = s["gravity"]

    def diagnostics(f: Fluid, t: float) -> dict:
        front = float(f.x.max() + 0.5 * dx)
        return {"front_x": front, "front_over_a": front / a,
                "T_sqrt_2g_over_a": t * math.sqrt(2.0 * g / a) if g > 0 else 0.0}

    params = dict(column_width=column_width, column_height=column_height,
                  tank_length=tank_length, dx=dx, wall_slip=wall_slip, t_end=t_end, **s)
    return Scene("dam_break", params, fluid, kernel, walls,
                 # the tank is open at the top; the guard's box reaches 10 column heights
                 domain=(0.0, tank_length, 0.0, 10.0 * column_height),
                 u_max=u_max, c0=c0, P0=P0, t_end=t_end, body_force=body_force(s["gravity"]),
                 diagnostics=diagnostics, terms=_terms(s, walls) + _cylinder_term(s),
                 cylinder=cyl)



def _channel(name, *, width, n_across, periodic_cells, t_end, s, body_x, lid_speed, u_max,
             diagnostics):
    """Flow between two no-slip plates y = 0 and y = width, periodic in x (Morris et al. 1997)."""
    from .neighbours import periodic_box
    dx = width / n_across
    length = periodic_cells * dx
    if u_max <= 0.0 and s["sound_speed"] == "rule" and s["c0"] <= 0.0:
        drive = "body_force" if name == "poiseuille" else "lid_speed"
        raise ValueError(f"setting {drive}=0 drives no flow, and sound_speed=rule takes c0 from "
                         f"the flow speed: give {drive} > 0, or c0")
    c0, P0 = resolve_sound_speed(s["sound_speed"], s["c0"], s["rho0"], s["gamma"], 0.0, 0.0,
                                 u_max)
    x, y = square_lattice((0.0, length), (0.0, width), dx,
                          f"n_across={n_across}, periodic_cells={periodic_cells}")
    rho = np.full(x.size, s["rho0"])
    fluid = Fluid.new(x, y, rho, lattice_mass(rho, dx))
    walls = [Wall.fixed("bottom", 1, 0.0, +1, "no"),
             Wall("top", 1, lambda t: width, -1, "no", tangential=lambda t: lid_speed)]
    params = dict(width=width, n_across=n_across, periodic_cells=periodic_cells, t_end=t_end,
                  dx=dx, **s)
    return Scene(name, params, fluid, _kernel(s, dx), walls,
                 box=periodic_box((0.0, length), None), domain=(0.0, length, 0.0, width),
                 u_max=u_max, c0=c0, P0=P0, t_end=t_end, body_force=(body_x, 0.0),
                 diagnostics=diagnostics, terms=_terms(s, walls) + [f"body force ({body_x:g}, 0)"])


def _centreline(width, dx):
    def diagnostics(f: Fluid, t: float) -> dict:
        mid = np.abs(f.y - 0.5 * width) <= 0.51 * dx
        return {"u_centre": float(f.u[mid].mean()) if mid.any() else float("nan")}
    return diagnostics


CHANNEL_PARAMS = (
    Param("width", 1.0e-3, "m", "distance L between the plates", 1e-6, 10.0),
    Param("n_across", 40, "-", "particles across the channel (dx = L / n_across)", 4, 2000),
    Param("periodic_cells", 12, "-", "periodic length in x, in particle spacings", 9, 10000),
    Param("viscosity", "morris1997", "-", "viscous force (see `sphref scenes`, solver settings)",
          choices=("szmidt2014", "szmidt2014_rescaled", "morris1997", "monaghan1992")),
    Param("mu", 1.0e-3, "Pa s", "dynamic viscosity (Morris et al. 1997: nu = 1e-6 m^2/s)", 1e-12, 1e6),
    Param("gravity", 0.0, "m/s^2", "no gravity: the flow is driven along x", 0.0, 0.0),
    Param("t_end", 1.0, "s", "end of the run (steady after about L^2/nu)", 0.0, 1e5),
    Param("series_dt", 0.01, "s", "interval of rows in series.csv", 1e-7, 1e6),
    Param("output_dt", 0.25, "s", "interval of snapshots and checkpoints", 1e-6, 1e6),
)


@scene(*CHANNEL_PARAMS,
       Param("body_force", 2.0e-4, "m/s^2", "driving body force F along x (Morris et al. 1997)",
             0.0, 1e6))
def poiseuille(*, width, n_across, periodic_cells, t_end, body_force, **s) -> Scene:
    """Start-up plane Poiseuille flow between no-slip plates driven by a body force F along x.

    Morris, Fox & Zhu (1997), section 4.1: L = 1e-3 m, nu = 1e-6 m^2/s, F = 2e-4 m/s^2, so
    the steady centreline speed is F L^2 / (8 nu) = 2.5e-5 m/s (Re = 2.5e-2).
    """
    nu = s["mu"] / s["rho0"]
    return _channel("poiseuille", width=width, n_across=n_across, periodic_cells=periodic_cells,
                    t_end=t_end, s={**s, "body_force": body_force}, body_x=body_force,
                    lid_speed=0.0, u_max=body_force * width ** 2 / (8.0 * nu),
                    diagnostics=_centreline(width, width / n_across))


@scene(*CHANNEL_PARAMS,
       Param("lid_speed", 2.5e-5, "m/s", "speed U0 of the upper plate (Morris et al. 1997)", 0.0, 1e3))
def couette(*, width, n_across, periodic_cells, t_end, lid_speed, **s) -> Scene:
    """Start-up Couette flow: fluid at rest between a fixed plate and one moving at U0 along x.

    Morris, Fox & Zhu (1997), section 4.1: L = 1e-3 m, nu = 1e-6 m^2/s, U0 = 2.5e-5 m/s.
    """
    return _channel("couette", width=width, n_across=n_across, periodic_cells=periodic_cells,
                    t_end=t_end, s={**s, "lid_speed": lid_speed}, body_x=0.0,
                    lid_speed=lid_speed, u_max=lid_speed, diagnostics=_centreline(width, width / n_across))


class StreamRamp:
    """A uniform body force f(t) = f0 sin^2(pi t / (2 T)) for t < T, f0 after (smooth start).

    The far-field stream it drives, U(t) = int f dt, and the distance it has travelled,
    s(t) = int U dt, in closed form.  T is chosen so that s(T) = a / 8: the ramp is over
    before the first comparison with potential flow.
    """

    def __init__(self, f0: float, a: float):
        self.f0 = f0
        self.T = math.sqrt(a / (8.0 * f0 * (0.25 - 1.0 / math.pi ** 2)))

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


@scene(
    Param("cylinder", "marrone2011", "-", "cylinder boundary: marrone2011 (default: fixed ghost "
          "particles, docs/cylinder.md), eq31 (the paper), adami2012, monaghan_kajtar2009",
          choices=CYLINDER_METHODS[1:]),
    Param("cylinder_pressure", "balance", "-", "pressure of the virtual particles: balance "
          "(default here), surface or adami", choices=CYLINDER_PRESSURES),
    Param("cylinder_fill", "packed", "-", "fluid near the cylinder at t = 0: packed (default "
          "here), rings or lattice", choices=("rings", "packed", "lattice")),
    Param("shifting_region", "fluid", "-", "shifted particles: fluid (default here: no free "
          "surface) or cylinder", choices=("fluid", "cylinder")),
    *[p for p in CYLINDER_PARAMS if p.name not in ("cylinder", "cylinder_x", "cylinder_y",
                                                    "cylinder_d", "cylinder_pressure",
                                                    "cylinder_fill")],
    Param("cylinder_d", 0.1, "m", "cylinder diameter D", 1e-4, 100.0),
    Param("d_over_dx", 20, "-", "resolution D / dx", 4, 1000),
    Param("domain_over_d", 8.0, "-", "channel height H and periodic length, in diameters", 3.0, 100.0),
    Param("f0", 1.0, "m/s^2", "final body force f0 along x", 1e-6, 1e3),
    Param("gravity", 0.0, "m/s^2", "no gravity: the stream is driven along x", 0.0, 0.0),
    Param("t_end", 0.0, "s", "end of the run; 0 = when the stream has travelled half a radius",
          0.0, 1e5),
    Param("series_dt", 0.002, "s", "interval of rows in series.csv", 1e-7, 1e6),
    Param("output_dt", 0.05, "s", "interval of snapshots and checkpoints", 1e-6, 1e6),
)
def cylinder_stream(*, cylinder, cylinder_d, d_over_dx, domain_over_d, f0, t_end, **s) -> Scene:
    """A fixed cylinder in a stream started from rest by a smooth uniform body force.

    The channel is periodic in x (length L = H) with free-slip mirror walls at y = 0 and y = H
    = ``domain_over_d`` D; the cylinder sits at the centre (blockage D / H).  The fluid starts
    at rest with rho = rho0; the body force ramps as :class:`StreamRamp`.  Diagnostics: the
    far-field stream U(t) of the ramp and the distance s(t) it has travelled.  The reference
    for the early flow is potential flow (verification case ``potential_flow_cylinder``).
    """
    from .neighbours import periodic_box
    D = cylinder_d
    dx = D / d_over_dx
    H = domain_over_d * D
    stream = StreamRamp(f0, 0.5 * D)
    t_half = stream.time_at(0.25 * D)   # the stream has travelled half a radius
    t_end = t_end or t_half
    u_max = stream.U(max(t_end, t_half))  # the sound speed does not depend on a short t_end
    c0, P0 = resolve_sound_speed(s["sound_speed"], s["c0"], s["rho0"], s["gamma"], 0.0, 0.0,
                                 u_max)
    x, y = square_lattice((0.0, H), (0.0, H), dx,
                          f"d_over_dx={d_over_dx:g}, domain_over_d={domain_over_d:g}")
    rho = np.full(x.size, s["rho0"])
    fluid = Fluid.new(x, y, rho, lattice_mass(rho, dx))
    walls = [Wall.fixed("bottom", 1, 0.0, +1, "free"), Wall.fixed("top", 1, H, -1, "free")]
    kernel = _kernel(s, dx)
    cs = {**s, "cylinder": cylinder, "cylinder_x": 0.5 * H, "cylinder_y": 0.5 * H,
          "cylinder_d": D}
    fluid, cyl = place_cylinder(fluid, cs, kernel, walls, dx, placed_by=f"cylinder_d={D:g}, "
                                f"domain_over_d={domain_over_d:g}, d_over_dx={d_over_dx:g}")

    def diagnostics(f: Fluid, t: float) -> dict:
        return {"U_stream": stream.U(t), "s_stream": stream.s(t), "f_body": stream.f(t),
                "u_mean": float(np.sum(f.m * f.u) / np.sum(f.m))}

    params = dict(cylinder_d=D, d_over_dx=d_over_dx, domain_over_d=domain_over_d, f0=f0,
                  t_end=t_end, dx=dx, **{**s, "cylinder": cylinder})
    sc = Scene("cylinder_stream", params, fluid, kernel, walls,
               box=periodic_box((0.0, H), None), domain=(0.0, H, 0.0, H),
               u_max=u_max, c0=c0, P0=P0, t_end=t_end, body_force=(f0, 0.0),
               diagnostics=diagnostics, body_ramp=stream.ramp, cylinder=cyl,
               terms=_terms(cs, walls) + _cylinder_term(cs) + [f"body force f0 = {f0:g} m/s^2 "
                                                              f"along x, sin^2 ramp over "
                                                              f"{stream.T:.4g} s"])
    sc.stream = stream
    return sc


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


@scene(
    Param("depth", 0.3, "m", "still-water depth d", 0.02, 10.0),
    Param("length", 3.0, "m", "basin length from the generator plate to the far wall", 0.2, 100.0),
    Param("dx", 0.0125, "m", "particle spacing (make run: 0.0125 m, D/dx = 8)", 1e-4, 0.1),
    Param("d_over_dx", 0, "-", "resolution D/dx; sets dx = cylinder_d / d_over_dx (0 = use dx)",
          0, 1000),
    Param("generator", "half", "-", "piston program: half (Fig. 5a) or finite (Fig. 5b) pulse",
          choices=("half", "finite")),
    Param("A_m", 0.2, "m/s", "velocity amplitude A_m of eq. (48)", 0.0, 10.0),
    Param("eta", 10.0, "1/s", "growth parameter eta of eq. (48)", 0.01, 1e4),
    Param("n", 3, "-", "order n of eq. (48)", 0, 20),
    Param("t_d", 1.0, "s", "pulse duration: the time between the shifted copies of eq. (48)", 1e-3, 1e3),
    Param("piston_slip", "free", "-", "generator plate free-slip or no-slip", choices=SLIPS),
    Param("wall_slip", "free", "-", "bottom and far wall free-slip or no-slip", choices=SLIPS),
    Param("cylinder", "marrone2011", "-", "cylinder boundary: marrone2011 (default: fixed ghost "
          "particles, docs/cylinder.md), eq31 (the paper), adami2012, monaghan_kajtar2009, "
          "none (the same flume without it)", choices=CYLINDER_METHODS),
    Param("cylinder_pressure", "balance", "-",
          "pressure of the virtual particles: balance (default here), adami or surface",
          choices=CYLINDER_PRESSURES),
    *[p for p in CYLINDER_PARAMS if p.name not in ("cylinder", "cylinder_x", "cylinder_y",
                                                    "cylinder_d", "cylinder_pressure",
                                                    "cylinder_fill")],
    Param("cylinder_fill", "packed", "-",
          "fluid near the cylinder at t = 0: packed (default here: the ring fill relaxed by "
          "particle shifting; measured 2.8x less spurious speed at the seam at D/dx = 8), "
          "rings or lattice", choices=("rings", "packed", "lattice")),
    Param("cylinder_d", 0.1, "m", "cylinder diameter D", 0.005, 10.0),
    Param("cylinder_x", 1.5, "m", "distance of the cylinder's centre from the plate at rest",
          0.0, 100.0),
    Param("cylinder_gap", 0.05, "m", "gap between the cylinder and the bottom", 0.0, 10.0),
    Param("gauges", GAUGES, "m", "wave gauges: x positions of the free-surface elevation records",
          0.0, 1e3),
    Param("gauge_method", "volume", "-", "how a gauge reads the surface: volume (the water "
          "column's SPH volume, smoothed over h, minus its value at rest) or highest (the "
          "highest particle within dx, plus dx/2)", choices=("volume", "highest")),
    Param("preset", "default", "-", "default (sound-speed rule, automatic dt) or paper "
          "(P0 = 1e3 Pa, dt = 2e-4 s, inviscid; eq31 with Adami's pressure, eq. 53, no shifting)",
          choices=("default", "paper")),
    Param("t_end", 1.8, "s", "end of the run (the crest has passed the cylinder by 1.5 s)",
          0.0, 1e5),
    Param("series_dt", 0.01, "s", "interval of rows in series.csv (and cylinder_pressure.csv)",
          1e-7, 1e6),
    Param("output_dt", 0.25, "s", "interval of snapshots and checkpoints", 1e-6, 1e6),
)
def cylinder_flume(*, depth, length, dx, d_over_dx, generator, A_m, eta, n, t_d, piston_slip,
                   wall_slip, cylinder_d, cylinder_x, cylinder_gap, gauges, gauge_method, preset,
                   t_end, **s) -> Scene:
    """The paper's experiment (Fig. 4): a basin with a piston generator and a cylinder near the bottom.

    The dimensions are a laboratory flume's (the paper gives none; NOTES.md): water depth
    0.3 m, basin 3 m from the plate at rest to the far wall, a cylinder of D = 0.1 m with its
    centre 1.5 m from the plate and a gap of 0.05 m (D/2) to the bottom, so its top is at
    0.15 m, half the depth.  The generator is the piston of eq. (48) (``sphref.generator``):
    a moving free-slip (or no-slip) mirror wall, with its corner with the bottom.  With the
    default A_m = 0.2 m/s (A_m / sqrt(g d) = 0.12) the long-wave elevation is d A_m / sqrt(g d)
    = 3.5 cm.  ``preset = paper`` takes the paper's P0 = 1e3 Pa (c0 = 2.65 m/s), dt = 2e-4 s,
    an inviscid fluid and the paper's method: eq. (31) (with Adami's pressure), eq. (53)
    every ``reinit_every`` steps, no shifting.  Series columns ``eta_<x>`` are the free-surface elevations at the
    gauges, read as ``gauge_method`` says (``volume_gauge`` or ``highest_particle_gauge``).
    """
    from .generator import Piston, piston_wall
    if d_over_dx:
        dx = cylinder_d / d_over_dx
    if preset == "paper":
        s = {**s, "sound_speed": "paper", "dt": 2.0e-4, "viscosity": "none",
             "density_filter": "reinit", "shifting": "none"}
        if s["cylinder"] != "none":
            s = {**s, "cylinder": "eq31", "cylinder_pressure": "adami"}
    piston = Piston(generator, A_m, eta, n, t_d)
    u_max = max(piston.max_speed(), A_m)
    size = f"depth={depth:g}, length={length:g}, " + (f"d_over_dx={d_over_dx:g}" if d_over_dx
                                                       else f"dx={dx:g}")
    fluid, c0, P0 = _resting_water((0.0, length), (0.0, depth), depth, dx, s, depth, u_max, size)
    walls = [piston_wall(piston, 0.0, piston_slip), Wall.fixed("right", 0, length, -1, wall_slip),
             Wall.fixed("bottom", 1, 0.0, +1, wall_slip)]
    kernel = _kernel(s, dx)
    cs = {**s, "cylinder_x": cylinder_x, "cylinder_y": cylinder_gap + 0.5 * cylinder_d,
          "cylinder_d": cylinder_d}
    if cylinder_x - 0.5 * cylinder_d - piston.max_displacement() < kernel.support and \
            cs["cylinder"] != "none":
        raise ValueError(f"settings cylinder_x={cylinder_x:g}, cylinder_d={cylinder_d:g}: the "
                         f"plate's stroke ({piston.max_displacement():.3g} m, from generator="
                         f"{generator}, A_m={A_m:g}, eta={eta:g}, n={n:g}, t_d={t_d:g}) would "
                         f"reach the cylinder")
    fluid, cyl = place_cylinder(fluid, cs, kernel, walls, dx, lambda x, y: tait_column_density(
        depth - y, s["rho0"], P0, s["gamma"], s["gravity"]), placed_by=f"cylinder_x={cylinder_x:g}, "
        f"cylinder_gap={cylinder_gap:g}, cylinder_d={cylinder_d:g}, {size}")
    gauges = tuple(float(x) for x in gauges)
    g = s["gravity"]
    h = s["h_over_dx"] * dx
    if gauge_method == "volume":
        datum = {xg: volume_gauge(fluid, xg, h) for xg in gauges}   # the water column at rest

        def read(f, xg):
            return volume_gauge(f, xg, h) - datum[xg]
    else:
        def read(f, xg):
            return highest_particle_gauge(f, xg, dx) - depth

    def diagnostics(f: Fluid, t: float) -> dict:
        out = {"piston_x": float(piston.displacement(t)), "piston_u": float(piston.velocity(t))}
        for xg in gauges:
            out[f"eta_{xg:g}"] = float(read(f, xg))
        return out

    params = dict(depth=depth, length=length, dx=dx, d_over_dx=d_over_dx, generator=generator,
                  A_m=A_m, eta=eta, n=n, t_d=t_d, piston_slip=piston_slip, wall_slip=wall_slip,
                  cylinder_d=cylinder_d, cylinder_x=cylinder_x, cylinder_gap=cylinder_gap,
                  gauges=gauges, gauge_method=gauge_method, preset=preset, t_end=t_end, **s)
    sc = Scene("cylinder_flume", params, fluid, kernel, walls,
               domain=(-piston.max_displacement() - dx, length, 0.0, 4.0 * depth),
               u_max=u_max, c0=c0, P0=P0, t_end=t_end, body_force=body_force(g),
               diagnostics=diagnostics, cylinder=cyl,
               terms=_terms(cs, walls) + _cylinder_term(cs)
               + [f"piston {generator} pulse, eq. (48): A_m = {A_m:g} m/s, eta = {eta:g} 1/s, "
                  f"n = {n}, t_d = {t_d:g} s"])
    sc.piston = piston
    return sc
