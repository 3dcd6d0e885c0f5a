"""The Pareto front and the fastest run to an accuracy, against the O(N^2) definitions."""
import numpy as np
import pandas as pd

from sphref.pareto import fastest_to, pareto_front


def dominated(i, e, c):
    """Brute force: some other run is as accurate and as cheap, and better in one."""
    return any(e[j] <= e[i] and c[j] <= c[i] and (e[j] < e[i] or c[j] < c[i])
               for j in range(len(e)) if j != i)


def test_pareto_front_is_the_set_of_non_dominated_runs():
    rng = np.random.default_rng(3)
    for trial in range(20):
        n = 40
        e = rng.choice([0.1, 0.2, 0.3, 0.5], n) * rng.choice([1, -1], n)   # ties and signs
        c = rng.choice([1.0, 2.0, 4.0, 8.0, 16.0], n)
        e[rng.integers(n)] = np.nan                                       # an unstable run
        t = pd.DataFrame({"err": e, "cost": c, "run": range(n)})
        front = pareto_front(t, "err", "cost")
        ae = np.abs(e)
        want = {i for i in range(n) if np.isfinite(ae[i]) and not dominated(i, ae, c)}
        # runs equal in both are one point of the front: keep one of each such group
        got = set(front["run"])
        assert {(ae[i], c[i]) for i in got} == {(ae[i], c[i]) for i in want}
        assert got <= want and len(got) == len({(ae[i], c[i]) for i in want})
        assert list(front["cost"]) == sorted(front["cost"])


def test_fastest_to_each_accuracy_is_the_cheapest_run_that_reaches_it():
    t = pd.DataFrame({"err": [0.3, -0.15, 0.12, 0.2, np.nan], "cost": [1.0, 5.0, 9.0, 2.0, 0.1],
                      "run": [0, 1, 2, 3, 4]})
    f = fastest_to(t, "err", "cost", [0.35, 0.2, 0.15, 0.1])
    assert list(f["reached"]) == [True, True, True, False]
    assert list(f["run"][:3]) == [0, 3, 1]
