"""The scheme record (sphref.scheme): built once from the resolved settings, "off" is None
(never a zero coefficient), the solver runs what it describes, scene.toml prints it."""
import tomllib

import pytest

from sphref.integrator import Solver
from sphref.run import Runner
from sphref.scenes import build_scene
from sphref.scheme import Diffusion, Reinit, scheme_of


def test_off_is_none_never_a_zero_coefficient():
    sch = scheme_of(build_scene("dam_break", {"xsph_eps": 0.0, "reinit_every": 0}))
    assert sch.xsph is None and sch.viscous is None and sch.density is None
    assert sch.shifting is None and sch.cylinder is None and sch.nu == 0.0
    assert sch.body is not None and sch.body.gravity and sch.body_at(1.0) == (0.0, -9.81)
    couette = scheme_of(build_scene("couette", {}))
    assert couette.body is None and couette.body_at(0.3) == (0.0, 0.0)
    assert couette.viscous.name == "morris1997" and couette.viscous.nu == pytest.approx(1e-6)
    assert scheme_of(build_scene("taylor_green", {})).walls is None


def test_the_defaults_resolved_per_scene():
    column = scheme_of(build_scene("hydrostatic_column", {}))
    assert column.density == Reinit(30, "shepard") and column.shifting is None
    stream = scheme_of(build_scene("cylinder_stream", {"d_over_dx": 10}))
    assert isinstance(stream.density, Diffusion) and stream.density.renormalised
    assert stream.density.coef == pytest.approx(0.1 * stream.c0 * 1.3 * 0.01)
    assert stream.shifting is not None and stream.body.ramp is not None
    assert stream.body_at(0.0) == (0.0, 0.0) and stream.body_at(10.0) == (1.0, 0.0)
    # monaghan1992 with alpha = 0 derives alpha from mu (sphref.viscosity.monaghan_alpha)
    mon = scheme_of(build_scene("couette", {"viscosity": "monaghan1992"})).viscous
    assert mon.alpha > 0.0


def test_the_solver_takes_the_scheme_and_scene_toml_prints_it(tmp_path):
    sc = build_scene("cylinder_stream", {"d_over_dx": 8, "t_end": 0.002})
    solver = Solver(sc)
    assert solver.scheme == scheme_of(sc)
    run = Runner(sc, tmp_path / "r")
    run.start()
    run.run(progress=False)
    written = tomllib.loads((tmp_path / "r" / "scene.toml").read_text())
    terms = written["resolved"]["active_terms"]
    assert terms == solver.scheme.terms()
    assert any(t.startswith("cylinder marrone2011 (D = 0.1 m at (0.4, 0.4)") for t in terms)
    assert "body force ramped by sin^2 over" in terms[-1]
