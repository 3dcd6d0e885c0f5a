import os
import time

import numba
import pytest

QUIET_LOAD = 0.5   # one-minute load average above which the machine is not quiet
STEADY = 0.15      # the calibration loop may differ by this fraction between start and end
_START = {}


@numba.njit     # not cached: pytest imports this file under another module name than python -c
def _arithmetic(n):
    s = 0.0
    for i in range(n):
        s = s * 0.999999 + (i & 7) * 1e-3
    return s


def calibration_ms(repeats: int = 5) -> float:
    """The best of ``repeats`` timings of a fixed loop of dependent arithmetic on one core [ms].

    A virtual machine's host can slow its cores (another guest on the same physical core, a
    lower clock) without any trace in the guest's load average; timed at the start and at the
    end of the session, this loop shows whether the machine kept its speed meanwhile.
    """
    _arithmetic(10)
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        _arithmetic(20_000_000)
        best = min(best, time.perf_counter() - t0)
    return best * 1e3


def pytest_configure(config):
    _START.update(load=os.getloadavg()[0], calibration=calibration_ms(),
                  wall=time.perf_counter(), cpu=time.process_time())


def pytest_benchmark_update_machine_info(config, machine_info):
    """The machine's state beside the results: was it quiet, did the code have the cores."""
    wall = time.perf_counter() - _START["wall"]
    machine_info["load_average_start"] = _START["load"]
    machine_info["load_average_end"] = os.getloadavg()[0]
    machine_info["cpu_over_wall"] = (time.process_time() - _START["cpu"]) / wall if wall else None
    machine_info["quiet"] = _START["load"] <= QUIET_LOAD
    end = calibration_ms()
    machine_info["calibration_ms_start"] = _START["calibration"]
    machine_info["calibration_ms_end"] = end
    machine_info["steady"] = abs(end / _START["calibration"] - 1.0) <= STEADY


def pytest_collection_modifyitems(items):
    for item in items:
        item.add_marker(pytest.mark.benchmark(min_rounds=3, warmup=True, warmup_iterations=1))


@pytest.fixture(autouse=True)
def _threads(benchmark):
    """Record the numba thread count of every benchmark."""
    benchmark.extra_info["threads"] = numba.get_num_threads()
