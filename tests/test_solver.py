"""The solver: one step against a plain NumPy implementation, conservation, guard, resume."""
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from oracle import gaussian_normalised_grad, gaussian_normalised_w, same_bits_with_threads

from sphref.integrator import Solver
from sphref.neighbours import periodic_box
from sphref.particles import Fluid
from sphref.runner import InstabilityError, Runner, resume
from sphref.scenes import build_scene

ROOT = Path(__file__).resolve().parent.parent


def numpy_ghosts(x, y, W, support):
    """Mirrors across x = 0, x = W, y = 0 and the two bottom corners, free-slip, by hand."""
    out = []  # (src, xg, yg, sx, sy)
    for i in range(x.size):
        nl, nr, nb = x[i] < support, W - x[i] < support, y[i] < support
        if nl:
            out.append((i, -x[i], y[i], -1, 1))
        if nr:
            out.append((i, 2 * W - x[i], y[i], -1, 1))
        if nb:
            out.append((i, x[i], -y[i], 1, -1))
        if nl and nb:
            out.append((i, -x[i], -y[i], -1, -1))
        if nr and nb:
            out.append((i, 2 * W - x[i], -y[i], -1, -1))
    return out


def numpy_rates(x, y, u, v, rho, m, prm):
    h, R, rho0, P0, gam, g, eps, W = (prm[k] for k in ("h", "R", "rho0", "P0", "gamma", "g", "eps", "W"))
    p = P0 * ((rho / rho0) ** gam - 1)
    gh = numpy_ghosts(x, y, W, R * h)
    src = np.array([t[0] for t in gh], int)
    X = np.concatenate([x, [t[1] for t in gh]])
    Y = np.concatenate([y, [t[2] for t in gh]])
    sx = np.array([t[3] for t in gh], float)
    sy = np.array([t[4] for t in gh], float)
    U = np.concatenate([u, sx * u[src]])
    V = np.concatenate([v, sy * v[src]])
    Pg = p[src] - rho[src] * g * (Y[x.size:] - y[src])
    RHO = np.concatenate([rho, rho0 * (1 + Pg / P0) ** (1 / gam)])
    P = np.concatenate([p, Pg])
    M_ = np.concatenate([m, m[src]])
    dx = x[:, None] - X[None, :]
    dy = y[:, None] - Y[None, :]
    Wab = gaussian_normalised_w(np.hypot(dx, dy), h, R)
    gx, gy = gaussian_normalised_grad(dx, dy, h, R)
    c = m[:, None] / (rho[:, None] + RHO[None, :]) * Wab          # eq. (52)
    Gu = u + 2 * eps * (c * (U[None, :] - u[:, None])).sum(1)
    Gv = v + 2 * eps * (c * (V[None, :] - v[:, None])).sum(1)
    GU = np.concatenate([Gu, sx * Gu[src]])
    GV = np.concatenate([Gv, sy * Gv[src]])
    M = (M_[None, :] * ((Gu[:, None] - GU[None, :]) * gx + (Gv[:, None] - GV[None, :]) * gy)).sum(1)
    coef = -M_[None, :] * (p[:, None] / rho[:, None] ** 2 + P[None, :] / RHO[None, :] ** 2)
    return M, (coef * gx).sum(1), (coef * gy).sum(1) - g, Gu, Gv


def numpy_step(f, dt, prm):
    M0, Fx0, Fy0, Gu0, Gv0 = numpy_rates(f.x, f.y, f.u, f.v, f.rho, f.m, prm)
    xh, yh = f.x + dt / 2 * Gu0, f.y + dt / 2 * Gv0
    uh, vh, rh = f.u + dt / 2 * Fx0, f.v + dt / 2 * Fy0, f.rho + dt / 2 * M0
    M1, Fx1, Fy1, Gu1, Gv1 = numpy_rates(xh, yh, uh, vh, rh, f.m, prm)
    return (f.x + dt * Gu1, f.y + dt * Gv1, f.u + dt * Fx1, f.v + dt * Fy1, f.rho + dt * M1)


def test_one_step_against_numpy(rng):
    sc = build_scene("hydrostatic_column", {"dx": 0.05, "depth": 0.5, "width": 0.6,
                                            "stabilisation": "paper"})   # eqs. 50-53 only
    f = sc.fluid.copy()
    f.u = rng.normal(0, 0.05, f.n)
    f.v = rng.normal(0, 0.05, f.n)
    f.rho = f.rho * rng.uniform(0.999, 1.001, f.n)
    solver = Solver(sc)
    dt = 1e-3
    new = solver.step(f, 0.0, dt)
    prm = dict(h=sc.kernel.h, R=sc.kernel.R, rho0=1000.0, P0=sc.P0, gamma=7.0, g=9.81, eps=0.5, W=0.6)
    ref = numpy_step(f, dt, prm)
    for got, want in zip((new.x, new.y, new.u, new.v, new.rho), ref):
        assert np.allclose(got, want, rtol=1e-12, atol=1e-12)
    assert f.n > 100


def periodic_fluid(rng, n_side=16, L=1.0):
    dx = L / n_side
    g = (np.arange(n_side) + 0.5) * dx
    X, Y = np.meshgrid(g, g)
    f = Fluid.new(X.ravel() + rng.uniform(-0.1, 0.1, n_side ** 2) * dx,
                  Y.ravel() + rng.uniform(-0.1, 0.1, n_side ** 2) * dx,
                  1000.0 * rng.uniform(0.99, 1.01, n_side ** 2), 1000.0 * dx * dx,
                  u=rng.normal(0, 0.1, n_side ** 2), v=rng.normal(0, 0.1, n_side ** 2))
    return f, dx


def test_momentum_conserved_in_a_periodic_box(rng):
    f, dx = periodic_fluid(rng)
    # the paper's scheme: every pair term antisymmetric (shifting's Taylor correction is not)
    sc = build_scene("hydrostatic_column", {"dx": dx, "gravity": 0.0, "c0": 10.0,
                                            "stabilisation": "paper"})
    sc.fluid, sc.walls, sc.box = f, [], periodic_box((0, 1), (0, 1))
    solver = Solver(sc)
    p0 = np.array([np.sum(f.m * f.u), np.sum(f.m * f.v)])
    for _ in range(20):
        f = solver.step(f, 0.0, 1e-3)
    p1 = np.array([np.sum(f.m * f.u), np.sum(f.m * f.v)])
    scale = np.sum(f.m * np.hypot(f.u, f.v))
    assert np.all(np.abs(p1 - p0) < 1e-13 * scale)
    assert f.x.min() >= 0.0 and f.x.max() < 1.0  # wrapped into the box


def test_mass_conserved_exactly_in_the_dam_break():
    sc = build_scene("dam_break", {"dx": 0.0146, "t_end": 0.05})
    res = Runner(sc).run(progress=False)
    assert res.fluid.n == sc.fluid.n
    assert res.series["total_mass"].nunique() == 1
    assert np.array_equal(np.sort(res.fluid.pid), np.arange(sc.fluid.n))


def test_guard_stops_with_step_time_particles_and_keeps_last_good_state(tmp_path):
    probe = build_scene("dam_break", {"dx": 0.0146})
    band = 1.05 * float(np.abs(probe.fluid.rho / probe.params["rho0"] - 1.0).max())
    sc = build_scene("dam_break", {"dx": 0.0146, "density_band": band, "t_end": 0.1})
    runner = Runner(sc, tmp_path / "run")
    runner.start()
    with pytest.raises(InstabilityError, match=r"unstable at step \d+, t = .* density outside") as err:
        runner.run(progress=False)
    assert err.value.particles.size > 0
    status = json.loads((tmp_path / "run" / "status.json").read_text())
    assert status["state"] == "unstable" and status["step"] == err.value.step
    assert (tmp_path / "run" / "last_good.npz").exists()
    assert (tmp_path / "run" / "snapshots" / "last_good.vtu").exists()


def test_a_run_that_goes_unstable_keeps_its_series_on_the_error(tmp_path):
    probe = build_scene("dam_break", {"dx": 0.0146})
    band = 1.05 * float(np.abs(probe.fluid.rho / probe.params["rho0"] - 1.0).max())
    ov = {"dx": 0.0146, "density_band": band, "t_end": 0.1, "series_dt": 1e-7}
    with pytest.raises(InstabilityError) as err:             # in memory
        Runner(build_scene("dam_break", ov)).run(progress=False)
    ser = err.value.series
    # one row per step up to the last good state, none from the step that failed
    assert err.value.step > 10 and len(ser) == err.value.step
    assert ser["step"].tolist() == list(range(err.value.step)) and ser["t"].max() < err.value.t
    runner = Runner(build_scene("dam_break", ov), tmp_path / "run")    # and on disk
    runner.start()
    with pytest.raises(InstabilityError) as err_disk:
        runner.run(progress=False)
    on_disk = pd.read_csv(tmp_path / "run" / "series.csv")
    assert err_disk.value.series.equals(on_disk) and len(on_disk) == err.value.step


def test_guard_on_nan_and_wall_crossing():
    sc = build_scene("dam_break", {"dx": 0.0146, "wall_crossing": "stop"})
    runner = Runner(sc)
    f = sc.fluid.copy()
    f.u[3] = np.nan
    with pytest.raises(InstabilityError, match="NaN or inf.*pid 3"):
        runner.guard.check(f, 7, 0.1)
    f = sc.fluid.copy()
    f.y[5] = -1e-3
    with pytest.raises(InstabilityError, match="crossed the wall 'bottom'"):
        runner.guard.check(f, 7, 0.1)


def test_fixed_dt_breaking_a_limit_is_refused_unless_forced():
    with pytest.raises(ValueError, match=r"dt=0.01 s breaks the acoustic limit"):
        Runner(build_scene("dam_break", {"dx": 0.0146, "dt": 0.01}))
    Runner(build_scene("dam_break", {"dx": 0.0146, "dt": 0.01, "force_dt": True}))
    # the paper's preset: P0 = 1e3 Pa and dt = 2e-4 s at this spacing
    r = Runner(build_scene("dam_break", {"dx": 0.0146, "dt": 2e-4, "sound_speed": "paper"}))
    assert r.scene.c0 == pytest.approx(np.sqrt(7.0))


def test_resume_gives_the_same_bits(tmp_path):
    base = {"dx": 0.0146, "output_dt": 0.02, "series_dt": 0.01}
    a = Runner(build_scene("dam_break", {**base, "t_end": 0.06}), tmp_path / "a")
    a.start()
    ra = a.run(progress=False)
    b = Runner(build_scene("dam_break", {**base, "t_end": 0.03}), tmp_path / "b")
    b.start()
    b.run(progress=False)
    rb = resume(tmp_path / "b", t_end=0.06, progress=False, threads=2)   # another thread count
    assert rb.step == ra.step
    for k in ("x", "y", "u", "v", "rho", "pid"):
        assert np.array_equal(getattr(ra.fluid, k), getattr(rb.fluid, k)), k
    sa, sb = ra.series, rb.series
    assert np.array_equal(sa["step"].to_numpy(), sb["step"].to_numpy())
    assert np.array_equal(sa["kinetic_energy"].to_numpy(), sb["kinetic_energy"].to_numpy())


SCRIPT = """
import hashlib, numpy as np
from sphref.scenes import build_scene
from sphref.runner import Runner
r = Runner(build_scene("dam_break", {"dx": 0.0146, "t_end": 0.03})).run(progress=False)
f = r.fluid
print(hashlib.sha256(b"".join(a.tobytes() for a in (f.x, f.y, f.u, f.v, f.rho))).hexdigest())
"""


def test_bit_identical_with_one_and_two_threads():
    assert same_bits_with_threads(SCRIPT, ROOT)


def test_kept_neighbour_list_matches_a_fresh_list_every_step():
    """The Verlet list (kept while no particle moved more than skin/2) changes only the order
    of the sums: the state after 40 steps agrees with rebuilding every step to round-off."""
    sc = build_scene("dam_break", {"dx": 0.0146})
    kept, fresh = Solver(sc), Solver(sc)
    a, b = sc.fluid.copy(), sc.fluid.copy()
    t, dt = 0.0, 2e-4
    for _ in range(40):
        a = kept.step(a, t, dt)
        fresh.hood = None
        b = fresh.step(b, t, dt)
        t += dt
    assert kept.lists.rebuilds < 40
    for k in ("x", "y", "u", "v", "rho"):
        ref = np.abs(getattr(b, k)).max()
        assert np.allclose(getattr(a, k), getattr(b, k), rtol=0, atol=1e-10 * max(ref, 1.0)), k


def test_a_resume_counts_the_rebuild_of_a_list_that_is_stale_at_its_checkpoint():
    """A checkpoint whose kept list is stale at its state: the uninterrupted run rebuilds it at
    its next stage and counts it; the resumed solver, restoring the list, does the same (the
    series' list_rebuilds and later checkpoints are the uninterrupted run's)."""
    from sphref.clock import Clock
    sc = build_scene("dam_break", {"dx": 0.0146})
    solver = Solver(sc)
    fluid = sc.fluid.copy()
    t, dt = 0.0, 2e-4
    for _ in range(5):
        fluid = solver.step(fluid, t, dt)
        t += dt
    clock = solver.stamp(Clock(t=t, step=5))
    moved = fluid.copy()
    moved.x = moved.x + 0.6 * solver.lists.skin        # every particle beyond skin/2
    uninterrupted = solver.lists.rebuilds
    solver.step(moved.copy(), t, dt)
    uninterrupted = solver.lists.rebuilds - uninterrupted   # the rebuild at the next stage
    resumed = Solver(sc)
    resumed.restore(moved, clock)
    assert uninterrupted >= 1
    assert resumed.lists.rebuilds == clock.rebuilds + 1
    resumed.step(moved.copy(), t, dt)
    assert resumed.lists.rebuilds - clock.rebuilds == uninterrupted


def test_tabulated_kernel_run_stays_within_round_off_of_the_exact_one():
    """kernel_eval = table changes each pair's kernel by at most 6e-7 relative: over 40 steps of
    the dam break the particles move apart from the exact run by far less than a spacing, yet
    not by zero (the table is really used)."""
    params = {"dx": 0.146 / 15, "t_end": 0.02}
    exact = Runner(build_scene("dam_break", params)).run(progress=False)
    table = Runner(build_scene("dam_break", {**params, "kernel_eval": "table"})).run(progress=False)
    dx = params["dx"]
    gap = np.hypot(exact.fluid.x - table.fluid.x, exact.fluid.y - table.fluid.y).max()
    assert 0.0 < gap < 1e-6 * dx
    assert np.abs(exact.fluid.rho / table.fluid.rho - 1.0).max() < 1e-6


def test_a_setting_added_later_keeps_the_identity_of_stored_runs():
    """kernel_eval = exact (what every run before the setting existed used) leaves the params
    hash as it was without the key; table makes another run."""
    from sphref import io
    p = {"dx": 0.01, "cfl": 0.25}
    assert io.params_hash({**p, "kernel_eval": "exact"}) == io.params_hash(p)
    assert io.params_hash({**p, "kernel_eval": "table"}) != io.params_hash(p)
    # a tuple setting at its old value, spelt as a list (as a study row's JSON reads back)
    for later in ({"refine_region": []}, {"refine_region": ()}, {"refine_motion": "fixed"},
                  {"probes": []}, {"stabilisation": "auto"}):
        assert io.identity({**p, **later}) == p
    assert io.identity({**p, "refine_region": [0.0, 1.0, 0.0, 1.0]}) != p


def test_row_pairs_keeps_the_pairs_within_the_support_in_the_order_of_the_list():
    """The pair passes read a row of the list with its skin dropped: the entries within the
    support, in the list's order, with x_ab and exp(-r^2/h^2); nothing beyond the support."""
    from sphref.passes import row_pairs, scratch_rows
    from sphref.kernels import make_kernel
    from sphref.neighbours import find_neighbours
    rng = np.random.default_rng(3)
    x, y = rng.random(400), rng.random(400)
    k = make_kernel("gaussian", 0.05, 3.0)
    box = periodic_box((0.0, 1.0), None)
    nb = find_neighbours(x, y, k.support + 0.5 * k.h, box)        # a wide skin
    scratch = scratch_rows(nb.start)
    skipped = 0
    for a in range(x.size):
        n0, n1 = nb.start[a], nb.start[a + 1]
        xs, ys, e, _, bs, J = row_pairs(k, x[a], y[a], x, y, nb.index, n0, n1, box, scratch)
        b = nb.index[n0:n1]
        dx = x[a] - x[b]
        dx -= np.round(dx)                                          # periodic in x
        dy = y[a] - y[b]
        inside = dx * dx + dy * dy <= k.support2
        skipped += int(np.count_nonzero(~inside))
        assert J == np.count_nonzero(inside)
        assert np.array_equal(bs[:J], b[inside])
        assert np.allclose(xs[:J], dx[inside], rtol=0, atol=1e-15)
        assert np.allclose(ys[:J], dy[inside], rtol=0, atol=1e-15)
        q2 = (dx[inside] ** 2 + dy[inside] ** 2) / k.h ** 2
        assert np.allclose(e[:J], np.exp(-q2), rtol=1e-14, atol=0)   # exp_minus: within 1 ulp
    assert skipped > 0                     # the skin held entries to drop


def test_a_jittered_column_comes_to_rest_under_the_defaults():
    """The resting column's stability requirement on the column of ``hydrostatic_jitter``
    (H = 0.5 m, H/dx = 40): a lattice jittered by 10 % of dx sets it moving at about 2 j of
    sqrt(g H) (the paper's inviscid scheme keeps 9-11 %); the defaults' ordered scheme damps it
    to at most 2 % of sqrt(g H) by 2 s, with no wall crossing and the mass exact."""
    sc = build_scene("hydrostatic_column", {"depth": 0.5, "width": 0.5, "dx": 0.0125,
                                            "t_end": 2.0, "lattice_jitter": 0.1, "seed": 1,
                                            "series_dt": 0.05})
    res = Runner(sc).run(progress=False)
    speed = np.hypot(res.fluid.u, res.fluid.v).max() / np.sqrt(9.81 * 0.5)
    assert res.series["max_speed"].max() / np.sqrt(9.81 * 0.5) > 0.02   # set moving past it
    assert speed <= 0.02
    assert res.series["wall_reflections"].iloc[-1] == 0
    assert res.fluid.m.sum() == sc.fluid.m.sum()
