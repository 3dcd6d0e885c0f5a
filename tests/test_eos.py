import math

import numpy as np
import pytest

from sphref.eos import (local_sound_speed, reference_pressure, sound_speed, tait_density,
                        tait_pressure, tait_pressures)


def test_paper_preset_sound_speed():
    # Section 6: P0 = 1e3 Pa, rho0 = 1e3 kg/m^3, gamma = 7 gives c_s = sqrt(7) m/s
    assert sound_speed(1e3, 1e3, 7.0) == pytest.approx(math.sqrt(7.0), rel=1e-15)
    assert reference_pressure(sound_speed(1e3, 1e3), 1e3) == pytest.approx(1e3, rel=1e-14)


def test_round_trip_and_reference_state():
    rho = np.linspace(950.0, 1050.0, 101)
    p = tait_pressure(rho, 1000.0, 2.0e5, 7.0)
    assert np.allclose(tait_density(p, 1000.0, 2.0e5, 7.0), rho, rtol=1e-14)
    assert tait_pressure(1000.0, 1000.0, 2.0e5, 7.0) == 0.0
    # the parallel form: the same bits, element by element (against the scalar formula)
    assert np.array_equal(tait_pressures(rho, 1000.0, 2.0e5, 7.0),
                          np.array([tait_pressure(r, 1000.0, 2.0e5, 7.0) for r in rho]))


def test_local_sound_speed_is_dp_drho():
    P0, rho0 = 2.0e5, 1000.0
    rho = np.array([980.0, 1000.0, 1020.0])
    eps = 1e-4
    dpdrho = (tait_pressure(rho + eps, rho0, P0, 7.0) - tait_pressure(rho - eps, rho0, P0, 7.0)) / (2 * eps)
    assert np.allclose(local_sound_speed(rho, rho0, P0) ** 2, dpdrho, rtol=1e-7)
