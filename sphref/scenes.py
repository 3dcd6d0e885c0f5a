"""The scenes: plain functions of documented parameters (units in brackets) returning a Scene."""
from __future__ import annotations

import math

import numpy as np

from .kernels import make_kernel
from .lattice import square_lattice
from .momentum import body_force
from .particles import Fluid
from .scene import Param, Scene, lattice_mass, scene
from .timestep import resolve_sound_speed
from .walls import SLIPS, Wall


def tait_column_density(depth_below_surface, rho0: float, P0: float, gamma: float,
                        gravity: float):
    """Exact density of a resting weakly-compressible column under eq. (6).

    dp/dy = -rho g with p = P0 [(rho/rho0)^gamma - 1] and p = 0 at the surface integrates to
    rho(y) = rho0 [1 + (gamma - 1) g (H - y) / c0^2]^(1/(gamma - 1)), c0^2 = gamma P0 / rho0.
    """
    c2 = gamma * P0 / rho0
    return rho0 * (1.0 + (gamma - 1.0) * gravity * np.asarray(depth_below_surface) / c2) ** (1.0 / (gamma - 1.0))


def _resting_water(x_range, y_range, surface: float, dx: float, s: dict, depth: float,
                   u_max: float):
    """A lattice of water at rest in hydrostatic (Tait) equilibrium below ``surface``."""
    c0, P0 = resolve_sound_speed(s["sound_speed"], s["c0"], s["rho0"], s["gamma"], s["gravity"],
                                 depth, u_max)
    x, y = square_lattice(x_range, y_range, dx)
    rho = tait_column_density(surface - y, s["rho0"], P0, s["gamma"], s["gravity"])
    return Fluid.new(x, y, rho, lattice_mass(rho, dx)), c0, P0


def _kernel(s: dict, dx: float):
    return make_kernel(s["kernel"], s["h_over_dx"] * dx, None if s["kernel"] in
                       ("wendland_c2", "cubic_spline") else s["R"])


def _tank_walls(length: float, slip: str):
    return [Wall.fixed("left", 0, 0.0, +1, slip), Wall.fixed("right", 0, length, -1, slip),
            Wall.fixed("bottom", 1, 0.0, +1, slip)]


def _terms(s: dict, walls) -> list[str]:
    terms = ["continuity (50)", "pressure (51)", "gravity (51)" if s["gravity"] > 0 else None,
             f"XSPH (52) eps={s['xsph_eps']}" if s["xsph_eps"] > 0 else None,
             f"viscosity {s['viscosity']} mu={s['mu']:g} Pa s" if s["viscosity"] != "none" else None,
             f"density re-init (53) {s['reinit_kernel']} every {s['reinit_every']}"
             if s["reinit_every"] > 0 else None,
             f"mirror walls ({', '.join(w.name + ':' + w.slip for w in walls)}), "
             f"mirror pressure {s['mirror_pressure']}" if walls else None]
    return [t for t in terms if t]


@scene(
    Param("depth", 1.0, "m", "water depth H", 0.01, 100.0),
    Param("width", 1.0, "m", "tank width", 0.01, 1000.0),
    Param("dx", 0.025, "m", "particle spacing", 1e-5, 1.0),
    Param("wall_slip", "free", "-", "mirror walls free-slip or no-slip", choices=SLIPS),
    Param("t_end", 2.0, "s", "end of the run", 0.0, 1e5),
    Param("output_dt", 0.5, "s", "interval of snapshots and checkpoints", 1e-6, 1e6),
)
def hydrostatic_column(*, depth, width, dx, wall_slip, t_end, **s) -> Scene:
    """Still water in a tank with mirror walls (left, right, bottom) and a free surface.

    The particles start on a square lattice with the exact weakly-compressible density of
    the Tait column (``tait_column_density``) and zero velocity; the question is how still
    they stay.
    """
    fluid, c0, P0 = _resting_water((0.0, width), (0.0, depth), depth, dx, s, depth, 0.0)
    walls = _tank_walls(width, wall_slip)
    top_row = fluid.pid[fluid.y > depth - dx]
    g = s["gravity"]

    def diagnostics(f: Fluid, t: float) -> dict:
        top = np.isin(f.pid, top_row)
        return {"surface_y": float(f.y[top].mean() + 0.5 * dx),
                "surface_drift_over_dx": float((f.y[top].mean() + 0.5 * dx - depth) / dx),
                "max_speed_over_sqrt_gH": float(np.sqrt(f.u ** 2 + f.v ** 2).max() / math.sqrt(g * depth))}

    params = dict(depth=depth, width=width, dx=dx, wall_slip=wall_slip, t_end=t_end, **s)
    return Scene("hydrostatic_column", params, fluid, _kernel(s, dx), walls,
                 domain=(0.0, width, 0.0, 2.0 * depth + 10 * dx), depth=depth, u_max=0.0,
                 c0=c0, P0=P0, t_end=t_end, body_force=body_force(s["gravity"]),
                 diagnostics=diagnostics, terms=_terms(s, walls))


@scene(
    Param("column_width", 0.146, "m", "width a of the water column (Koshizuka & Oka 1996)", 0.001, 100.0),
    Param("column_height", 0.292, "m", "height of the water column (2a)", 0.001, 100.0),
    Param("tank_length", 0.584, "m", "tank length (4a)", 0.001, 1000.0),
    Param("dx", 0.146 / 40, "m", "particle spacing", 1e-5, 1.0),
    Param("wall_slip", "free", "-", "mirror walls free-slip or no-slip", choices=SLIPS),
    Param("t_end", 1.0, "s", "end of the run", 0.0, 1e5),
    Param("output_dt", 0.05, "s", "interval of snapshots and checkpoints", 1e-6, 1e6),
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
                                   s, column_height, u_max)
    walls = _tank_walls(tank_length, wall_slip)
    a = column_width
    g = s["gravity"]

    def diagnostics(f: Fluid, t: float) -> dict:
        front = float(f.x.max() + 0.5 * dx)
        return {"front_x": front, "front_over_a": front / a,
                "T_sqrt_2g_over_a": t * math.sqrt(2.0 * g / a) if g > 0 else 0.0}

    params = dict(column_width=column_width, column_height=column_height,
                  tank_length=tank_length, dx=dx, wall_slip=wall_slip, t_end=t_end, **s)
    return Scene("dam_break", params, fluid, _kernel(s, dx), walls,
                 # the tank is open at the top; the guard's box reaches 10 column heights
                 domain=(0.0, tank_length, 0.0, 10.0 * column_height), depth=column_height,
                 u_max=u_max, c0=c0, P0=P0, t_end=t_end, body_force=body_force(s["gravity"]),
                 diagnostics=diagnostics, terms=_terms(s, walls))



def _channel(name, *, width, n_across, periodic_cells, t_end, s, body_x, lid_speed, u_max,
             diagnostics):
    """Flow between two no-slip plates y = 0 and y = width, periodic in x (Morris et al. 1997)."""
    from .neighbours import periodic_box
    dx = width / n_across
    length = periodic_cells * dx
    c0, P0 = resolve_sound_speed(s["sound_speed"], s["c0"], s["rho0"], s["gamma"], 0.0, 0.0,
                                 u_max)
    x, y = square_lattice((0.0, length), (0.0, width), dx)
    rho = np.full(x.size, s["rho0"])
    fluid = Fluid.new(x, y, rho, lattice_mass(rho, dx))
    walls = [Wall.fixed("bottom", 1, 0.0, +1, "no"),
             Wall("top", 1, lambda t: width, -1, "no", tangential=lambda t: lid_speed)]
    params = dict(width=width, n_across=n_across, periodic_cells=periodic_cells, t_end=t_end,
                  dx=dx, **s)
    return Scene(name, params, fluid, _kernel(s, dx), walls,
                 box=periodic_box((0.0, length), None), domain=(0.0, length, 0.0, width),
                 depth=0.0, u_max=u_max, c0=c0, P0=P0, t_end=t_end, body_force=(body_x, 0.0),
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
