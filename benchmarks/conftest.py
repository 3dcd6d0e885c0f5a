import os
import time

import numba
import pytest

QUIET_LOAD = 0.5   # one-minute load average above which the machine is not quiet
_START = {}


def pytest_configure(config):
    _START.update(load=os.getloadavg()[0], wall=time.perf_counter(), cpu=time.process_time())


def pytest_benchmark_update_machine_info(config, machine_info):
    """The machine's state beside the results: was it quiet, did the code have the cores."""
    wall = time.perf_counter() - _START["wall"]
    machine_info["load_average_start"] = _START["load"]
    machine_info["load_average_end"] = os.getloadavg()[0]
    machine_info["cpu_over_wall"] = (time.process_time() - _START["cpu"]) / wall if wall else None
    machine_info["quiet"] = _START["load"] <= QUIET_LOAD


def pytest_collection_modifyitems(items):
    for item in items:
        item.add_marker(pytest.mark.benchmark(min_rounds=3, warmup=True, warmup_iterations=1))


@pytest.fixture(autouse=True)
def _threads(benchmark):
    """Record the numba thread count of every benchmark."""
    benchmark.extra_info["threads"] = numba.get_num_threads()
