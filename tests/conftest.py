import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))


@pytest.fixture
def rng():
    return np.random.default_rng(2014)


@pytest.fixture
def cloud(rng):
    """A disordered particle cloud: a 20x20 lattice, 30 % perturbed, uneven masses and densities."""
    from sphref.lattice import perturb, square_lattice
    dx = 0.05
    x, y = square_lattice((0.0, 1.0), (0.0, 1.0), dx)
    x, y = perturb(x, y, dx, 0.3, seed=3)
    m = 1000.0 * dx * dx * rng.uniform(0.8, 1.2, x.size)
    rho = 1000.0 * rng.uniform(0.95, 1.05, x.size)
    return dict(x=x, y=y, m=m, rho=rho, dx=dx, h=1.3 * dx)
