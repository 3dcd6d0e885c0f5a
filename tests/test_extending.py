"""A boundary method is one class plus one registry entry: a toy boundary registered at test
time runs through the solver without the solver knowing its name."""
import numpy as np

from sphref import boundaries as B
from sphref.eos import reference_pressure
from sphref.integrator import Solver
from sphref.kernels import make_kernel
from sphref.lattice import square_lattice
from sphref.particles import Fluid
from sphref.scene import SOLVER_DEFAULTS, Scene


class Frozen(B.CylinderBoundary):
    """Virtual particles at rest with the sampled surface pressure carried along b."""
    name = "toy_frozen"

    def state(self, hood, rho, p, u, v, t):
        V = self.volumes(hood, rho)
        p_s = self.surface_pressure(hood, V, p)
        p_k = self.carried_pressure(p_s, t)
        z = np.zeros(self.cyl.nk)
        return B.CylinderState(self.density(p_k), p_k, z, z, z, z, p_s)


def test_a_registered_toy_boundary_runs(monkeypatch):
    monkeypatch.setitem(B.BOUNDARIES, Frozen.name, Frozen)
    dx = 0.01
    k = make_kernel("gaussian_normalised", 1.3 * dx, 3.0)
    x, y = square_lattice((-0.2, 0.2), (-0.2, 0.2), dx)
    keep = np.hypot(x, y) > 0.05 + 0.5 * dx
    fluid = Fluid.new(x[keep], y[keep], 1000.0, 1000.0 * dx * dx, np.full(keep.sum(), 0.1))
    cyl = B.make_cylinder("toy_frozen", 0.0, 0.0, 0.1, dx, k)
    s = {**SOLVER_DEFAULTS, "gravity": 0.0, "dx": dx}
    sc = Scene("toy", s, fluid, k, [], c0=10.0, P0=reference_pressure(10.0, 1000.0, 7.0),
               cylinder=cyl)
    sol = Solver(sc)
    assert isinstance(sol.boundary, Frozen)
    r = sol.rates(fluid, 0.0)
    assert np.all(np.isfinite(r.M)) and np.all(np.isfinite(r.Fx))
    rep = sol.cylinder_report(fluid, 0.0)
    assert np.isfinite(rep["fx"]) and np.isfinite(rep["fx_pairs"])
