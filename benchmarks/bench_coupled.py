"""Benchmark of the curvature-coupled in-plane model against the paper's theory.

Run as a script: ``python benchmarks/bench_coupled.py`` (the numbers also go to
``docs/_static/coupled_benchmark.txt``). For the packaged DeLaurier case and a
300 m windy balloon, both characteristic functions of the longitudinal plane are built to the
same tolerance (each chooses its own section count) and timed on

1. 10^4 points spread over the default root region (the root finder's maps);
2. one point, ``log_derivative_at`` (Newton steps and continuation);

and the ratio coupled / paper is printed (target: at most 1.5); where the coupled
function needs more sections for the tolerance, one point is also timed at the paper's count.
CPU times by default, with BLAS on one thread; ``--wall`` for wall-clock times.
"""

import os
import sys

import numpy as np

import tethercs as tc
from tethercs.coupled import coupled_characteristic
from tethercs.roots import default_region

sys.path.insert(0, os.path.dirname(__file__))
from timing import one_blas_thread, recorded, timings

TOLERANCE = 1e-8
CLOCK = 1  # 0: wall-clock, 1: CPU time (summed over threads: BLAS threads count twice)


def windy_balloon():
    """The packaged 300 m cable with a drag-only balloon in 5.5 m/s of wind (a 4.9 deg turn)."""
    return tc.load_case("windy300")


def region_points(pm, count, seed=0):
    """Points spread uniformly over the default region of the plane."""
    x0, x1, y0, y1 = default_region(pm)
    rng = np.random.default_rng(seed)
    return x0 + (x1 - x0) * rng.random(count) + 1j * (y0 + (y1 - y0) * rng.random(count))


def bench(name, system):
    lin = tc.linearize(system)
    paper = tc.characteristic(lin, "longitudinal", tolerance=TOLERANCE, in_plane="delaurier")
    coupled = coupled_characteristic(lin, tolerance=TOLERANCE)
    z = region_points(lin.longitudinal, 10_000)
    point = complex(z[0])
    print(f"{name}: {paper.segments} sections (paper), {coupled.segments} (coupled), "
          f"tolerance {TOLERANCE:.0e}")
    for label, run, repeats in (
            ("10^4 points, value and chi'/chi", lambda f: f.evaluate(z), 7),
            ("one point, log_derivative_at", lambda f: f.log_derivative_at(point), 200)):
        t_paper, t_coupled = alternated(paper, coupled, run, repeats)
        print(f"   {label:34s} paper {t_paper * 1e3:9.2f} ms   coupled "
              f"{t_coupled * 1e3:9.2f} ms   ratio {t_coupled / t_paper:6.1f} (target <= 1.5)")
    if coupled.segments != paper.segments:  # the part of the ratio the section count explains
        same = coupled.resized(paper.segments)
        t_paper, t_same = alternated(paper, same, lambda f: f.log_derivative_at(point), 200)
        print(f"   {'one point, same section count':34s} paper {t_paper * 1e3:9.2f} ms   coupled "
              f"{t_same * 1e3:9.2f} ms   ratio {t_same / t_paper:6.1f}")


def alternated(first, second, run, repeats):
    """Median times of ``run(first)`` and ``run(second)``, called in turn (a change of the
    machine's load between two series of calls would bias their ratio)."""
    t = np.array([[timings(lambda f=f: run(f), 1)[CLOCK][0] for f in (first, second)]
                  for _ in range(repeats)])
    return np.median(t, axis=0)


def main():
    global CLOCK
    if "--wall" in sys.argv:
        CLOCK = 0
    print("wall-clock times" if CLOCK == 0 else "CPU times")
    bench("windy balloon, 300 m", windy_balloon())
    bench("delaurier1972", tc.load_case("delaurier1972"))


if __name__ == "__main__":
    with recorded("coupled"), one_blas_thread():
        main()
