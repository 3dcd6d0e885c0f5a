import os
import time

import numba
import numpy as np
import pytest

QUIET_LOAD = 0.5   # one-minute load average above which the machine is not quiet
STEADY = 0.15      # the calibration loop may differ by this fraction between start and end
TWO_CORES = 1.7    # the least speed-up of the loop on two threads for two-thread figures to count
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


@numba.njit(parallel=True)
def _gathers(x, index, width):
    """Rows of ``width`` gathered reads, like a pair pass's (its loads, not its arithmetic)."""
    out = np.empty(index.size // width)
    for a in numba.prange(out.size):
        s = 0.0
        for n in range(a * width, (a + 1) * width):
            s += x[index[n]]
        out[a] = s
    return out


def two_core_speedup(repeats: int = 7) -> float:
    """A gather loop shaped like the pair passes (400 000 rows of 48 reads within +-300 of the
    row, 3 MB of data, 77 MB of indices) on one thread and on two: the time ratio.

    About 2 when the code gets both virtual CPUs' full speed; less when the host shares their
    cores or their memory with another guest, which the guest does not see (CPU time over wall
    time stays 2).  A dependent chain of arithmetic is not a good probe: it scaled 2.0x at a
    time when the passes did not scale at all."""
    if numba.config.NUMBA_NUM_THREADS < 2:
        return float("nan")
    rng = np.random.default_rng(0)
    rows, width = 400_000, 48
    x = rng.random(rows)
    index = (np.repeat(np.arange(rows), width) + rng.integers(-300, 300, rows * width)).clip(
        0, rows - 1).astype(np.int32)
    before = numba.get_num_threads()
    best = {}
    for threads in (1, 2):
        numba.set_num_threads(threads)
        _gathers(x, index, width)
        best[threads] = float("inf")
        for _ in range(repeats):
            t0 = time.perf_counter()
            _gathers(x, index, width)
            best[threads] = min(best[threads], time.perf_counter() - t0)
    numba.set_num_threads(before)
    return best[1] / best[2]


def pytest_configure(config):
    _START.update(load=os.getloadavg()[0], calibration=calibration_ms(),
                  two_cores=two_core_speedup(), wall=time.perf_counter(),
                  cpu=time.process_time())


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
    two = two_core_speedup()
    machine_info["two_core_speedup_start"] = _START["two_cores"]
    machine_info["two_core_speedup_end"] = two
    machine_info["two_cores"] = bool(min(_START["two_cores"], two) >= TWO_CORES)


def pytest_collection_modifyitems(items):
    for item in items:
        item.add_marker(pytest.mark.benchmark(min_rounds=3, warmup=True, warmup_iterations=1))


@pytest.fixture(autouse=True)
def _threads(benchmark):
    """Record the numba thread count of every benchmark."""
    benchmark.extra_info["threads"] = numba.get_num_threads()
