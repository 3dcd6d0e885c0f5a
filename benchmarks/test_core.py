"""Benchmarks of the SPH core: neighbour search and one summation-density sweep.

Gaussian (eq. 13), h/dx = 1.3, R = 3, particles on a square lattice in the unit square.
``extra_info['particles']`` lets the summary turn times into particles per second.
"""
import math

import numpy as np
import pytest

from sphref.kernels import make_kernel
from sphref.lattice import square_lattice
from sphref.neighbours import build_cells, neighbour_list
from sphref.operators import summation_density

SIZES = [10_000, 100_000, 1_000_000]


def lattice(n):
    side = int(round(math.sqrt(n)))
    dx = 1.0 / side
    x, y = square_lattice((0, 1), (0, 1), dx)
    k = make_kernel("gaussian_normalised", 1.3 * dx, 3.0)
    return x, y, np.full(x.size, 1000.0 * dx * dx), k


@pytest.mark.parametrize("n", SIZES)
def test_cell_list_build(benchmark, n):
    x, y, m, k = lattice(n)
    benchmark.extra_info.update(particles=x.size, phase="cell list build")
    benchmark(build_cells, x, y, k.support)


@pytest.mark.parametrize("n", SIZES)
def test_neighbour_list_build(benchmark, n):
    x, y, m, k = lattice(n)
    benchmark.extra_info.update(particles=x.size, phase="neighbour search (cells + pair list)")
    nb = benchmark(lambda: neighbour_list(build_cells(x, y, k.support)))
    benchmark.extra_info["pairs_per_particle"] = nb.n_pairs / x.size


@pytest.mark.parametrize("n", SIZES)
def test_summation_density(benchmark, n):
    x, y, m, k = lattice(n)
    nb = neighbour_list(build_cells(x, y, k.support))
    benchmark.extra_info.update(particles=x.size, phase="summation density sweep (eq. 16)")
    rho = benchmark(summation_density, nb, x, y, m, k)
    assert abs(np.median(rho) / 1000.0 - 1.0) < 1e-3
