"""Benchmark of bodies along the cable: the cost of k junctions against the single-body case.

Run as a script: ``python benchmarks/bench_bodies.py [--quick]``. On the packaged DeLaurier case
(both planes; the plane in the paper's theory and in the curvature-coupled one) with k = 1 and
3 point bodies of no mass spread along the cable (the same tension profile, so the same
sections), against the plain cable:

1. one characteristic evaluation on 400 points at 64 sections (vectorised),
2. one Newton step (a single point, plain complex arithmetic),
3. a certified root search of the default region.

The issue's target: at most (1 + 0.2 k) times the single-body case. Median CPU times (robust to
a busy machine), each ratio within one round.
"""

import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from timing import recorded, timings  # noqa: E402

import tethercs as tc  # noqa: E402
from tethercs.theories import theory_for  # noqa: E402

POINTS = (np.linspace(-0.1, 0.1, 20)[:, None] + 1j * np.linspace(0, 1, 20)[None, :]).ravel()


def _with_bodies(base, k):
    length = base.cable.length
    return base.replace("cable.bodies", tuple(
        tc.PointBody(name=f"b{i}", position=length * (i + 1) / (k + 1)) for i in range(k)))


def _costs(sys, plane, repeats):
    lin = tc.linearize(sys)
    f = theory_for(lin, plane).function(lin.plane(plane), 64, 4)
    f.evaluate(POINTS)
    vector = np.median(timings(lambda: f.evaluate(POINTS), repeats)[1])
    newton = np.median(timings(lambda: [f.log_derivative_at(0.01 + 0.02j) for _ in range(20)],
                               repeats)[1]) / 20
    search = np.median(timings(lambda: tc.roots(lin, plane), max(1, repeats // 2))[1])
    return np.array([vector, newton, search])


def main(quick=False):
    repeats = 3 if quick else 7
    print(f"{'case':<28}{'k':>3}{'evaluation':>12}{'newton':>10}{'roots':>10}  target")
    for in_plane, plane in (("delaurier", "lateral"), ("delaurier", "longitudinal"),
                            ("coupled", "longitudinal")):
        base = tc.load_case("delaurier1972").replace("analysis.in_plane", in_plane)
        reference = _costs(base, plane, repeats)
        for k in (1, 3):
            ratio = _costs(_with_bodies(base, k), plane, repeats) / reference
            print(f"{in_plane + ' ' + plane:<28}{k:>3}" + "".join(f"{r:>10.2f}x" for r in ratio)
                  + f"  {1 + 0.2 * k:.1f}x")


if __name__ == "__main__":
    with recorded("bodies"):
        main(quick="--quick" in sys.argv)
