"""Start-up Poiseuille and Couette flow between plates (Morris et al. 1997)."""
from __future__ import annotations

import numpy as np

from ..particles import Fluid
from ..scene import VISCOSITIES, Param, Scene, scene
from ..walls import Wall
from .common import scene_kernel, uniform_water


def _channel(name, *, width, n_across, periodic_cells, t_end, s, body_x, lid_speed, u_max,
             diagnostics):
    """Flow between two no-slip plates y = 0 and y = width, periodic in x (Morris et al. 1997)."""
    from ..neighbours import periodic_box
    dx = width / n_across
    length = periodic_cells * dx
    if u_max <= 0.0 and s["sound_speed"] == "rule" and s["c0"] == "auto":
        drive = "body_force" if name == "poiseuille" else "lid_speed"
        raise ValueError(f"setting {drive}=0 drives no flow, and sound_speed=rule takes c0 from "
                         f"the flow speed: give {drive} > 0, or c0")
    fluid, c0, P0 = uniform_water((0.0, length), (0.0, width), dx, s, u_max,
                                  f"n_across={n_across}, periodic_cells={periodic_cells}")
    walls = [Wall.fixed("bottom", 1, 0.0, +1, "no"),
             Wall("top", 1, lambda t: width, -1, "no", tangential=lambda t: lid_speed)]
    params = dict(width=width, n_across=n_across, periodic_cells=periodic_cells, t_end=t_end,
                  dx=dx, **s)
    return Scene(name, params, fluid, scene_kernel(s, dx), walls,
                 box=periodic_box((0.0, length), None), domain=(0.0, length, 0.0, width),
                 u_max=u_max, c0=c0, P0=P0, t_end=t_end, body_force=(body_x, 0.0),
                 diagnostics=diagnostics)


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
          choices=VISCOSITIES[1:]),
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
