"""What the scenes share: water at rest on a lattice, the kernel, tank walls."""
from __future__ import annotations

import math

import numpy as np

from ..eos import tait_column_density
from ..kernels import make_kernel
from ..lattice import square_lattice
from ..particles import Fluid
from ..scene import lattice_mass
from ..timestep import resolve_sound_speed
from ..walls import Wall


def resting_water(x_range, y_range, surface: float, dx: float, s: dict, depth: float,
                   u_max: float, settings: str):
    """A lattice of water at rest in hydrostatic (Tait) equilibrium below ``surface``;
    ``settings`` names the scene settings that fix its size (for error messages)."""
    c0, P0 = resolve_sound_speed(s, s["gravity"], depth, u_max)
    x, y = square_lattice(x_range, y_range, dx, settings)
    with np.errstate(over="ignore"):
        rho = tait_column_density(surface - y, s["rho0"], P0, s["gamma"], s["gravity"])
    if not np.all(np.isfinite(rho)):
        raise ValueError(f"settings c0={s['c0']:g}, sound_speed={s['sound_speed']}, gamma="
                         f"{s['gamma']:g}, gravity={s['gravity']:g}: the resting column has no "
                         f"finite density (c0 = {c0:.3g} m/s against sqrt(g H) = "
                         f"{math.sqrt(s['gravity'] * depth):.3g} m/s)")
    return Fluid.new(x, y, rho, lattice_mass(rho, dx)), c0, P0


def uniform_water(x_range, y_range, dx: float, s: dict, u_max: float, settings: str):
    """A lattice of water at rho0 without gravity (a channel, a stream); ``settings`` names the
    scene settings that fix its size (for error messages)."""
    c0, P0 = resolve_sound_speed(s, 0.0, 0.0, u_max)
    x, y = square_lattice(x_range, y_range, dx, settings)
    rho = np.full(x.size, s["rho0"])
    return Fluid.new(x, y, rho, lattice_mass(rho, dx)), c0, P0


def scene_kernel(s: dict, dx: float):
    return make_kernel(s["kernel"], s["h_over_dx"] * dx, None if s["kernel"] in
                       ("wendland_c2", "cubic_spline") else s["R"],
                       table=s.get("kernel_eval", "exact") == "table")


def tank_walls(length: float, slip: str):
    return [Wall.fixed("left", 0, 0.0, +1, slip), Wall.fixed("right", 0, length, -1, slip),
            Wall.fixed("bottom", 1, 0.0, +1, slip)]
