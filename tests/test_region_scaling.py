"""The coupled model's cost as the root region grows: no cliff.

Reference: the work the search does in the default region of the same case. In 3x the region
(3x the roots, and sections for 3x the frequency) no evaluation may fall back to the
Python-level Taylor march (the cliff: sections too long for the sigma-series plan), and the CPU
time stays within a small multiple of the default region's (the benchmark's target is 4x,
measured 4.4-4.8x on a busy 2-core machine; 8x allowed here for the noise of a shared one).
"""

import time

import tethercs as tc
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
        start = time.process_time()
        rs = tc.roots(tc.linearize(system), "longitudinal", tuple(k * v for v in base))
        cost[k] = time.process_time() - start
        assert rs.certified
    assert cost[3] < 8.0 * cost[1], cost
