"""Mirror particles against hand-worked cases: one wall, a corner, a moving wall, no-slip."""
import numpy as np
import pytest

from sphref.particles import Fluid
from sphref.walls import Wall, ghost_state, make_ghosts, reflect_crossed


def one_particle(x, y, u, v):
    return Fluid.new([x], [y], 1000.0, 1.0, u=[u], v=[v])


def ghosts_as_set(g, f):
    gu, gv = g.map_vector(f.u, f.v)
    return {(round(a, 12), round(b, 12), round(c, 12), round(d, 12))
            for a, b, c, d in zip(g.x, g.y, gu, gv)}


@pytest.mark.parametrize("slip,expect", [
    ("free", {(-0.1, 0.2, -1.0, 2.0), (0.1, -0.2, 1.0, -2.0), (-0.1, -0.2, -1.0, -2.0)}),
    ("no", {(-0.1, 0.2, -1.0, -2.0), (0.1, -0.2, -1.0, -2.0), (-0.1, -0.2, 1.0, 2.0)}),
])
def test_corner_double_reflection(slip, expect):
    f = one_particle(0.1, 0.2, 1.0, 2.0)
    walls = [Wall.fixed("left", 0, 0.0, +1, slip), Wall.fixed("bottom", 1, 0.0, +1, slip)]
    g = make_ghosts(f, walls, 0.0, support=0.3)
    assert ghosts_as_set(g, f) == expect


def test_far_particles_have_no_mirror_and_right_wall_side():
    f = Fluid.new([0.5, 0.95], [0.5, 0.5], 1000.0, 1.0, u=[0.3, 0.3], v=[0.0, 0.0])
    g = make_ghosts(f, [Wall.fixed("right", 0, 1.0, -1)], 0.0, support=0.1)
    assert ghosts_as_set(g, f) == {(1.05, 0.5, -0.3, 0.0)}


def test_moving_wall_reflects_about_its_velocity():
    # a piston at x = 0.05 + 0.1 t moving at 0.1 m/s: u_g = 2 v_wall - u, x_g = 2 X(t) - x
    wall = Wall("piston", 0, lambda t: 0.05 + 0.1 * t, +1, "free", velocity=lambda t: 0.1)
    f = one_particle(0.2, 0.3, 0.25, -0.5)
    g = make_ghosts(f, [wall], 1.0, support=0.2)
    assert ghosts_as_set(g, f) == {(0.1, 0.3, -0.05, -0.5)}  # 2 * 0.15 - 0.2, 2 * 0.1 - 0.25


def test_moving_lid_no_slip_tangential_velocity():
    wall = Wall("lid", 1, lambda t: 1.0, -1, "no", tangential=lambda t: 2.0)
    f = one_particle(0.5, 0.9, 1.5, 0.0)
    g = make_ghosts(f, [wall], 0.0, support=0.2)
    # u_g = 2 U_lid - u: the mean of particle and mirror moves with the lid
    assert ghosts_as_set(g, f) == {(0.5, 1.1, 2.5, 0.0)}


def test_hydrostatic_and_copy_mirror_pressure():
    f = Fluid.new([0.5], [0.1], 1000.0, 1.0)
    g = make_ghosts(f, [Wall.fixed("bottom", 1, 0.0, +1)], 0.0, support=0.3)
    p = np.array([1000.0])
    rho_c, p_c = ghost_state(g, f, p, "copy", 9.81, 1000.0, 1e5, 7.0)
    rho_h, p_h = ghost_state(g, f, p, "hydrostatic", 9.81, 1000.0, 1e5, 7.0)
    assert p_c[0] == 1000.0 and rho_c[0] == 1000.0
    assert p_h[0] == pytest.approx(1000.0 + 1000.0 * 9.81 * 0.2)
    assert rho_h[0] == pytest.approx(1000.0 * (1 + p_h[0] / 1e5) ** (1 / 7))
    with pytest.raises(ValueError, match="mirror_pressure"):
        ghost_state(g, f, p, "odd", 9.81, 1000.0, 1e5, 7.0)


def test_reflect_crossed_particle():
    f = Fluid.new([0.5, 0.5], [-0.01, 0.2], 1000.0, 1.0, u=[1.0, 1.0], v=[-2.0, -2.0])
    n = reflect_crossed(f, [Wall.fixed("bottom", 1, 0.0, +1)], 0.0)
    assert n == 1
    assert f.y.tolist() == [0.01, 0.2] and f.v.tolist() == [2.0, -2.0] and f.u.tolist() == [1.0, 1.0]
