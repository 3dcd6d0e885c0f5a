"""The resting column: still water in a tank with mirror walls."""
from __future__ import annotations

import math

import numpy as np

from ..eos import tait_column_density
from ..cylinder.fill import place_cylinder
from ..momentum import body_force
from ..particles import Fluid
from ..refinement import REFINE_PARAMS, cylinder_spacing, refined_scene
from ..scene import CYLINDER_PARAMS, SHIFTING_REGIONS, STABILISATION_DOC, STABILISATIONS, \
    Param, Scene, lattice_mass, scene, settle_params
from ..walls import SLIPS
from .common import resting_water, scene_kernel, tank_walls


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
    Param("stabilisation", "ordered", "-", "ordered (default here: a disorder of the lattice "
          "decays, docs/choices.md, 'The ordered scheme'); " + STABILISATION_DOC,
          choices=STABILISATIONS),
    Param("shifting_region", "fluid", "-", "shifted particles: fluid (default here) or "
          "cylinder", choices=SHIFTING_REGIONS),
    *CYLINDER_PARAMS,
    *REFINE_PARAMS,
    *settle_params(0.0),
)


def hydrostatic_column(*, depth, width, dx, wall_slip, t_end, lattice_jitter, seed, **s) -> Scene:
    """Still water in a tank with mirror walls (left, right, bottom) and a free surface.

    The particles start on a square lattice with the exact weakly-compressible density of
    the Tait column (``tait_column_density``) and zero velocity; the question is how still
    they stay.  ``lattice_jitter`` displaces each particle by a seeded normal random vector of
    that RMS (in dx) per component (kept dx/10 inside the walls), with the density of the
    column at its new height: on the perfect lattice symmetry alone keeps the particles still;
    a jitter asks whether the arrangement is a stable equilibrium of the scheme.  The column
    runs the ordered scheme by default (``stabilisation = ordered``: Monaghan's artificial
    viscosity, delta-SPH and shifting in the whole fluid), under which a jitter's motion
    decays; ``stabilisation = paper`` is the paper's inviscid scheme.
    ``refine_ratio`` and ``refine_region`` fill a region with finer particles
    (``sphref.refinement``): the column with particles of two sizes should stay as still.
    """
    fluid, c0, P0 = resting_water((0.0, width), (0.0, depth), depth, dx, s, depth, 0.0,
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
    walls = tank_walls(width, wall_slip)
    kernel = scene_kernel(s, dx)
    fluid, refinement, notes = refined_scene(
        s, fluid, dx, (0.0, width, 0.0, depth), lambda d: scene_kernel(s, d),
        lambda x, y: tait_column_density(depth - y, s["rho0"], P0, s["gamma"], s["gravity"]),
        s["cylinder"] != "none")
    cyl_kernel, cyl_dx = cylinder_spacing(refinement, kernel, dx)
    fluid, cyl = place_cylinder(fluid, s, cyl_kernel, walls, cyl_dx, lambda x, y:
                                tait_column_density(depth - y, s["rho0"], P0, s["gamma"],
                                                    s["gravity"]), refinement=refinement)
    spacing = dx if fluid.h is None else fluid.h / s["h_over_dx"]   # each particle's own
    top_row = fluid.pid[fluid.y > depth - spacing]
    half_of = np.zeros(int(fluid.pid.max()) + 1)
    half_of[fluid.pid] = 0.5 * spacing
    g = s["gravity"]

    def diagnostics(f: Fluid, t: float) -> dict:
        top = np.isin(f.pid, top_row)
        level = float(f.y[top].mean() + 0.5 * dx) if f.h is None else \
            float(np.mean(f.y[top] + half_of[f.pid[top]]))       # the top row's upper edge
        return {"surface_y": level,
                "surface_drift_over_dx": float((level - depth) / dx),
                "max_speed_over_sqrt_gH": float(np.sqrt(f.u ** 2 + f.v ** 2).max() / math.sqrt(g * depth))}

    params = dict(depth=depth, width=width, dx=dx, wall_slip=wall_slip, t_end=t_end,
                  lattice_jitter=lattice_jitter, seed=seed, **s)
    return Scene("hydrostatic_column", params, fluid, kernel, walls,
                 domain=(0.0, width, 0.0, 2.0 * depth + 10 * dx), u_max=0.0,
                 c0=c0, P0=P0, t_end=t_end, body_force=body_force(s["gravity"]),
                 diagnostics=diagnostics,
                 cylinder=cyl, notes=notes, refinement=refinement)
