import numba
import pytest


def pytest_collection_modifyitems(items):
    for item in items:
        item.add_marker(pytest.mark.benchmark(min_rounds=3, warmup=True, warmup_iterations=1))


@pytest.fixture(autouse=True)
def _threads(benchmark):
    """Record the numba thread count of every benchmark."""
    benchmark.extra_info["threads"] = numba.get_num_threads()
