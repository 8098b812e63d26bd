"""The coupled model's cost as the root region grows: no cliff.

Reference: the work the search does in the default region of the same case. In 3x the region
(3x the roots, and sections for 3x the frequency) no evaluation may fall back to the
Python-level Taylor march (the cliff: sections too long for the sigma-series plan, 60x the
default region's time before it was removed), and the CPU time stays within 5x the default
region's. The issue's target is 4x: the benchmark (benchmarks/bench_roots.py, section 6)
measures 2.3-3.6x with numba on a loaded machine (the search's own share of a core varies), so
the test asserts the cliff's absence with a margin, not the target. Without numba the numpy
paths serve, measured 3.2x: 6x allowed there. The searches run with one BLAS thread: a
threaded BLAS counts its threads' waiting as CPU time, which grows with the machine's load
(7.2x measured under a load of 4) and says nothing about the algorithm.
"""

import time

import numpy as np
from threadpoolctl import threadpool_limits

import tethercs as tc
from tethercs.cable import compiled_kernels
from tethercs.coupled import CoupledChain
from tethercs.roots import default_region


def test_three_times_the_region_has_no_cliff(monkeypatch):
    system = tc.load_case("windy300")
    system.equilibrium()
    base = default_region(tc.linearize(system).longitudinal)

    def refuse(self, sigma, derivative):
        raise AssertionError(f"the Taylor march served {sigma.size} points on "
                             f"{self.segments} sections")

    monkeypatch.setattr(CoupledChain, "_top_state_long", refuse)
    cost = {}
    for k in (1, 3):
        region = tuple(k * v for v in base)
        times = []
        for _ in range(3):
            with threadpool_limits(1, "blas"):
                start = time.process_time()
                rs = tc.roots(tc.linearize(system), "longitudinal", region)  # fresh chains
                times.append(time.process_time() - start)
            assert rs.certified
        cost[k] = float(np.median(times))
    assert cost[3] < (5.0 if compiled_kernels() is not None else 6.0) * cost[1], cost
