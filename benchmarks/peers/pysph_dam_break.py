"""The dam break of Koshizuka & Oka (1996) in PySPH 1.0b2, matched to sphref's ``dam_break``.

Run with PySPH's own interpreter (its own virtual environment):

    PEER="DX TF C0 HDX" python pysph_dam_break.py OUTDIR [--openmp]

Prints one JSON line: fluid and boundary particle counts, steps, wall seconds of the run
(compilation excluded: PySPH caches its generated extension, so the driver runs a warm-up
first), the loop time (from the end of the first step to the end of the last, timed in
``post_step``: set-up, the first step and the output are left out, as for sphref), the
neighbours within the kernel's support per fluid particle (fluid and boundary sources, by
PySPH's own neighbour search) and the surge front x_max(t).  Matched to sphref: the column a x 2a at spacing dx
with m = rho0 dx^2 and h = hdx dx set from this dx (the stock example keeps the mass of its
default spacing), the Gaussian kernel with support 3h, the same c0 and the same number of
force evaluations per step (two: EPECIntegrator, like the predictor-corrector (54)-(55)).
Not matched, by design of the two codes: PySPH's WCSPH scheme with Monaghan's artificial
viscosity (alpha = 0.1, no XSPH) and dummy boundary particles (4 layers) instead of mirrors.
"""
import json
import os
import sys
import time

import numpy as np
from pysph.base.kernels import Gaussian
from pysph.base.utils import get_particle_array_wcsph
from pysph.solver.application import Application
from pysph.sph.integrator import EPECIntegrator
from pysph.sph.scheme import WCSPHScheme

A = 0.146
RHO0 = 1000.0
G = 9.81
LAYERS = 4


class DamBreak(Application):
    def initialize(self):
        self.dx, self.tf, self.c0, self.hdx = (float(v) for v in os.environ["PEER"].split())
        self.front = []
        self.stamps = []

    def create_particles(self):
        dx, h = self.dx, self.hdx * self.dx
        n = int(round(A / dx))
        i, j = np.meshgrid(np.arange(n), np.arange(2 * n), indexing="ij")
        xf, yf = (i.ravel() + 0.5) * dx, (j.ravel() + 0.5) * dx
        L, top = 4 * A, 4 * A
        bx, by = np.meshgrid(np.arange(-LAYERS, int(round(L / dx)) + LAYERS) + 0.5,
                             np.arange(-LAYERS, int(round(top / dx))) + 0.5, indexing="ij")
        bx, by = bx.ravel() * dx, by.ravel() * dx
        solid = (bx < 0) | (bx > L) | (by < 0)
        fluid = get_particle_array_wcsph(name="fluid", x=xf, y=yf, m=RHO0 * dx * dx, h=h,
                                         rho=RHO0)
        wall = get_particle_array_wcsph(name="boundary", x=bx[solid], y=by[solid],
                                        m=RHO0 * dx * dx, h=h, rho=RHO0)
        self.scheme.setup_properties([fluid, wall])
        return [fluid, wall]

    def create_scheme(self):
        return WCSPHScheme(["fluid"], ["boundary"], dim=2, rho0=RHO0, c0=1.0, h0=1.0, hdx=1.3,
                           gy=-G, alpha=0.1, beta=0.0)

    def configure_scheme(self):
        h = self.hdx * self.dx
        self.scheme.c0 = self.c0
        self.scheme.configure(h0=h, hdx=self.hdx, c0=self.c0)
        self.scheme.configure_solver(kernel=Gaussian(dim=2), integrator_cls=EPECIntegrator,
                                     dt=0.25 * h / self.c0, tf=self.tf, adaptive_timestep=False,
                                     pfreq=10 ** 9)

    def post_step(self, solver):
        self.stamps.append((time.perf_counter(), time.process_time()))
        if solver.count % 10 == 0:
            self.front.append((solver.t, float(self.particles[0].x.max() + 0.5 * self.dx)))


def neighbours_per_fluid(particles):
    """Mean number of sources (fluid and boundary, self included) within the Gaussian's support
    3h of a fluid particle, by PySPH's linked-list search."""
    from pysph.base.nnps import LinkedListNNPS
    from cyarray.api import UIntArray
    nnps = LinkedListNNPS(dim=2, particles=particles, radius_scale=3.0)
    nnps.update()
    nbrs, total = UIntArray(), 0
    n = particles[0].get_number_of_particles()
    for src in range(len(particles)):
        nnps.set_context(src_index=src, dst_index=0)
        for i in range(n):
            nnps.get_nearest_particles(src, 0, i, nbrs)
            total += nbrs.length
    return total / n


if __name__ == "__main__":
    outdir, extra = sys.argv[1], sys.argv[2:]
    app = DamBreak(fname="dam_break", output_dir=outdir)
    t0 = time.perf_counter()
    app.run(["--disable-output", "-q", "-d", outdir] + extra)
    wall = time.perf_counter() - t0
    fl, wl = app.particles
    (w0, c0), (w1, c1) = app.stamps[0], app.stamps[-1]
    print(json.dumps({"n_fluid": int(fl.get_number_of_particles()),
                      "n_boundary": int(wl.get_number_of_particles()),
                      "steps": int(app.solver.count), "wall_s": wall,
                      "loop_s": w1 - w0, "loop_cpu_s": c1 - c0,
                      "loop_steps": len(app.stamps) - 1,
                      "neighbours_per_fluid": neighbours_per_fluid(app.particles),
                      "front": app.front}))
