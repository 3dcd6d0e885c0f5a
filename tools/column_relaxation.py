"""``python -m tools.column_relaxation [--settle S] [--free F] [--tau TAU] [NAME=VALUE
...]``: the resting column under damped relaxation, then released: does it come to rest?

The column of docs/cylinder.md section 6 (H = 0.45 m, width 0.5 m, dx = 0.01 m, the lattice
jittered by 0.02 dx, the paper's scheme, ``stabilisation = paper``; NAME=VALUE overrides any
``hydrostatic_column`` setting, e.g. ``density_filter=none xsph_eps=0`` for the conservative
scheme of eqs. 50-51 alone, ``stabilisation=ordered`` for the column's default scheme).  For
``--settle`` seconds every velocity is multiplied by exp(-dt / tau) after each step (as
``Runner.settle`` does), then it runs ``--free`` seconds undamped.  Printed every 0.1 s: the
largest and RMS speed over sqrt(g H), and the total energy (kinetic, gravitational and the
Tait internal energy int p / rho^2 d rho) and its parts against t = 0 [J/m].  A column that
relaxes to an equilibrium would keep its speed near zero after the release, its energy
constant.
"""
from __future__ import annotations

import argparse
import ast
import math

import numpy as np

from sphref.clock import Clock
from sphref.runner import Runner
from sphref.scenes import build_scene

COLUMN = {"depth": 0.45, "width": 0.5, "dx": 0.01, "lattice_jitter": 0.02, "t_end": 0.0,
          "stabilisation": "paper"}


def energies(fluid, scheme, g: float) -> tuple[float, float, float]:
    """Kinetic, gravitational and Tait internal energy [J/m] (the internal energy per mass
    e(rho) = B / rho0 (rho/rho0)^(gamma-1) / (gamma-1) + B / rho, B = rho0 c0^2 / gamma)."""
    B = scheme.rho0 * scheme.c0 ** 2 / scheme.gamma
    x = fluid.rho / scheme.rho0
    ke = 0.5 * float(np.sum(fluid.m * (fluid.u ** 2 + fluid.v ** 2)))
    pe = float(np.sum(fluid.m * g * fluid.y))
    ie = float(np.sum(fluid.m * (B / scheme.rho0 * x ** (scheme.gamma - 1.0)
                                 / (scheme.gamma - 1.0) + B / fluid.rho)))
    return ke, pe, ie


def relax(settle: float, free: float, tau: float, overrides: dict, every: float = 0.1):
    """Damped steps for ``settle`` s, then ``free`` s undamped; yields the printed rows."""
    sc = build_scene("hydrostatic_column", {**COLUMN, **overrides})
    runner = Runner(sc, None)
    fluid = sc.fluid.copy()
    runner.solver.restore(fluid, Clock())
    scheme, g = runner.solver.scheme, float(sc.params["gravity"])
    scale = math.sqrt(g * float(sc.params["depth"]))
    ke0, pe0, ie0 = energies(fluid, scheme, g)
    t, n, due = 0.0, 0, every
    while t < settle + free - 1e-12:
        dt = runner.time_step(fluid, t)
        fluid = runner.advance(fluid, t, n, dt)
        if t < settle:
            damping = math.exp(-dt / tau)
            fluid.u *= damping
            fluid.v *= damping
        t, n = t + dt, n + 1
        if t >= due - 1e-12:
            due += every
            ke, pe, ie = energies(fluid, scheme, g)
            speed = np.hypot(fluid.u, fluid.v) / scale
            yield {"t": t, "phase": "damped" if t <= settle else "free",
                   "max %": 100 * float(speed.max()),
                   "rms %": 100 * float(np.sqrt(np.mean(speed ** 2))),
                   "E - E0": (ke + pe + ie) - (ke0 + pe0 + ie0), "KE": ke,
                   "PE - PE0": pe - pe0, "IE - IE0": ie - ie0}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tools.column_relaxation",
                                 description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--settle", type=float, default=1.0, help="damped seconds")
    ap.add_argument("--free", type=float, default=0.6, help="undamped seconds after them")
    ap.add_argument("--tau", type=float, default=0.01, help="damping time constant [s]")
    ap.add_argument("settings", nargs="*", help="NAME=VALUE settings of hydrostatic_column")
    args = ap.parse_args(argv)
    overrides = {}
    for item in args.settings:
        name, _, value = item.partition("=")
        try:
            overrides[name] = ast.literal_eval(value)
        except (ValueError, SyntaxError):
            overrides[name] = value
    print("| t [s] | phase | max speed [% sqrt(gH)] | RMS | E - E0 [J/m] | KE | PE - PE0 "
          "| IE - IE0 |")
    print("|---|---|---|---|---|---|---|---|")
    for r in relax(args.settle, args.free, args.tau, overrides):
        print(f"| {r['t']:.2f} | {r['phase']} | {r['max %']:.3f} | {r['rms %']:.3f} | "
              f"{r['E - E0']:+.4f} | {r['KE']:.4f} | {r['PE - PE0']:+.4f} | {r['IE - IE0']:+.4f} |",
              flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
