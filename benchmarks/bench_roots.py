"""Benchmarks of the exact model: certified roots, continuation, bulk evaluation.

Run as a script: ``python benchmarks/bench_roots.py [--skip-cxroots]``; the numbers also go to
``docs/_static/roots_benchmark.txt``. Prints, for the packaged DeLaurier case:

1. all roots in the default region with the argument-principle certificate, against cxroots
   (the peer library) finding the roots of the same function in the same region: time ratio
   and the largest difference between the two root sets;
2. refreshing the dominant root by continuation to a neighbouring wind speed (target <= 1 ms);
3. the characteristic function on 10^5 points at the default tolerance (target <= 0.2 s), and
   the ratio against DeLaurier's piecewise-constant segments (order 2) at equal root accuracy;
4. the chain recurrence per point and section, compiled (``tethercs[fast]``) against numpy,
   and against the arithmetic lower bound (the fewest flops of a section step at this core's
   peak); the coupled chain's series march per point and group of sections;
5. the crossover that sets the paper's numpy paths' threshold (re-measured here);
6. the windy300 coupled roots in 1x, 2x and 3x the default region (CPU time ratios).
"""

import os
import sys
import time

import numpy as np

import tethercs as tc

sys.path.insert(0, os.path.dirname(__file__))
from timing import one_blas_thread, recorded, timings  # noqa: E402

PEAK = 2.445 * 16  # Gflop/s of one core here: 2.445 GHz, AVX2 with two FMA units
# The fewest flops one section step of the paper's recurrence can take (docs/performance.rst
# counts them): the exponent alpha, gamma and D = alpha^2 + beta gamma (23), cosh and sinhc of
# sqrt(D) by their 8-term series in D (90), the propagator (18) and its product with (y, y')
# (28); the derivative adds d alpha, d gamma, dD (22), d sinhc/dD (45), the propagator's
# derivative (50) and its products (60).
FLOPS = {False: 159, True: 336}


def best_of(fn, repeats):
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return min(times), out


def bench_certified_roots(system, with_cxroots):
    print("1. all roots in the default region, certified")
    for plane in tc.PLANES:
        lin = tc.linearize(system)
        t_ours, rs = best_of(lambda: tc.roots(lin, plane), 3)
        line = (f"   {plane:12s} {rs.count:2d} roots, certified={rs.certified}, "
                f"{rs.convergence.segments} sections: {t_ours * 1e3:7.1f} ms")
        if with_cxroots:
            import cxroots

            f, region = rs.function, rs.region
            norm = float(np.median(np.abs(f(np.linspace(region[0], region[1], 7) + 1j * 0.5
                                            * region[3]))))

            def df(z):
                value, logd, _ = f.evaluate(z)
                return value * logd / norm

            rect = cxroots.Rectangle([region[0], region[1]], [region[2], region[3]])
            t = time.perf_counter()
            found = rect.roots(lambda z: f(z) / norm, df, verbose=False)
            t_cx = time.perf_counter() - t
            theirs = np.array(found.roots, dtype=complex)
            diff = max((np.min(np.abs(theirs - r)) / max(abs(r), 1e-2) for r in rs.roots),
                       default=np.nan) if len(theirs) else np.nan
            line += (f" | cxroots {len(theirs):2d} roots: {t_cx:7.2f} s, ratio "
                     f"{t_cx / t_ours:6.0f}x, largest relative difference {diff:.1e}")
        print(line)


def bench_continuation(system):
    print("2. continuation of the dominant root to U + 0.1 ft/s (Newton on the exact function)")
    for plane in tc.PLANES:
        start = tc.roots(system, plane).dominant
        # The cable integrated to the tolerance at the root's own frequency, as track_root
        # does when given a system.
        f = tc.characteristic(system.replace("environment.wind_speed", "20.1 ft/s"), plane,
                              probes=[start])
        t, (root, ok) = best_of(lambda: tc.track_root(f, plane, start), 20)
        print(f"   {plane:12s} {t * 1e3:6.3f} ms, converged={ok}, moved {abs(root - start):.2e}"
              f" rad/s ({f.segments} sections)")


def bench_bulk(system):
    print("3. characteristic function on 10^5 points (value only)")
    z = (np.linspace(-0.3, 0.05, 316)[None, :] + 1j * np.linspace(-1.0, 1.0, 317)[:, None])
    for plane in tc.PLANES:
        for tol in (1e-8, 1e-6):
            f = tc.characteristic(system, plane, tolerance=tol)
            t, _ = best_of(lambda: f(z), 3)
            # DeLaurier's segments converge at second order: the count that reaches the same
            # estimated root accuracy, timed on the same points.
            n2 = f.segments
            while tc.characteristic(system, plane, segments=n2, order=2).convergence \
                    .estimated_error > f.convergence.estimated_error and n2 < 65536:
                n2 *= 2
            g = tc.characteristic(system, plane, segments=n2, order=2)
            t2, _ = best_of(lambda: g(z), 1)
            print(f"   {plane:12s} tolerance {tol:.0e}: {f.segments:4d} sections, "
                  f"{t:6.3f} s | order-2 segments at equal accuracy: {n2} sections, {t2:6.2f} s,"
                  f" ratio {t2 / t:5.1f}x")


def cpu(func, repeats=5):
    """Median CPU time [s] of ``repeats`` calls."""
    return float(np.median(timings(func, repeats)[1]))


def region_points(pm, count, stretch=1.0, seed=0):
    from tethercs.roots import default_region

    x0, x1, y0, y1 = default_region(pm)
    rng = np.random.default_rng(seed)
    return stretch * (x0 + (x1 - x0) * rng.random(count)
                      + 1j * (y0 + (y1 - y0) * rng.random(count)))


def bench_kernels():
    from tethercs.cable import compiled_kernels

    print("4. chain recurrence per point and section (10^4 points over the default region; "
          "CPU medians)")
    kernels = compiled_kernels()
    if kernels is None:
        print("   numba not installed: numpy paths only (pip install tethercs[fast])")
        return
    for case in ("delaurier1972", "windy300"):
        lin = tc.linearize(tc.load_case(case))
        chain = tc.characteristic(lin, "longitudinal", in_plane="delaurier").chain
        z = region_points(lin.longitudinal, 10_000)
        unit = 1e9 / (z.size * chain.segments)
        for derivative in (False, True):
            t_numpy = cpu(lambda: chain._top_state_long(z, derivative)) * unit
            t_kernel = cpu(lambda: kernels.paper_top_state(chain, z, derivative)) * unit
            bound = FLOPS[derivative] / PEAK
            print(f"   {case:14s} {chain.segments:4d} sections, "
                  f"{'value + derivative' if derivative else 'value':18s}: numpy "
                  f"{t_numpy:5.1f} ns, compiled {t_kernel:5.1f} ns ({t_numpy / t_kernel:4.1f}x); "
                  f"lower bound {bound:4.1f} ns ({FLOPS[derivative]} flops at peak): "
                  f"{t_kernel / bound:4.1f}x")
        coupled_bulk(lin, z)
        point = complex(z[0])
        t_python = cpu(lambda: [chain._top_state_python(point) for _ in range(50)]) / 50
        t_point = cpu(lambda: [kernels.paper_point(chain, point) for _ in range(50)]) / 50
        print(f"   {case:14s} one point: Python loop {t_python * 1e6:6.1f} us, compiled "
              f"{t_point * 1e6:5.1f} us ({t_python / t_point:4.0f}x)")


def coupled_bulk(lin, z):
    """The coupled chain's many-point series march, compiled against numpy, per point and
    group of sections (the same plan, the same points)."""
    from tethercs.chain_kernels import coupled_series
    from tethercs.chain_numerics import _SERIES_GROWTH
    from tethercs.coupled import coupled_characteristic

    chain = coupled_characteristic(lin, tolerance=1e-8).chain
    w = z[:2048][np.argsort(np.abs(z[:2048]))]  # the plan of the largest |sigma|
    split, plan, weight = chain._series_for(w, bucketed=False)
    unit = 1e9 / (w.size * plan[2].shape[0])
    t_numpy = cpu(lambda: split._top_state_series(w, True, *plan)) * unit
    t_kernel = cpu(lambda: coupled_series(split, w, True, plan, weight, _SERIES_GROWTH)) * unit
    print(f"   {'':14s} coupled ({chain.segments} sections), value + derivative, per point and "
          f"group of {plan[0]} sections (degree {plan[1]}): numpy {t_numpy:5.0f} ns, compiled "
          f"{t_kernel:5.0f} ns ({t_numpy / t_kernel:4.1f}x)")


def bench_thresholds():
    print("5. crossover of the paper's numpy paths (time ratio; < 1: the first is faster; the "
          "compiled coupled march serves every count, see 4)")
    for case in ("delaurier1972", "windy300"):
        lin = tc.linearize(tc.load_case(case))
        z = region_points(lin.longitudinal, 512)
        for n in (64, 128):
            chain = tc.characteristic(lin, "longitudinal", in_plane="delaurier",
                                      segments=n).chain
            wide = []
            for P in (32, 64, 128, 256, 512):
                w, reps = z[:P], max(1, 256 // P)
                wide.append(cpu(lambda: [chain._top_state_wide(w) for _ in range(reps)])
                            / cpu(lambda: [chain._top_state_long(w, True) for _ in range(reps)]))
            print(f"   {case:14s} {n:4d} sections, points 32..512: paper all-sections/march "
                  + " ".join(f"{r:4.2f}" for r in wide))


def bench_region_scaling(rounds=3):
    from tethercs.roots import default_region

    print("6. windy300 longitudinal (coupled) roots in k x the default region (CPU, one BLAS "
          f"thread, median of {rounds}; target at 3x: at most 4x the time at 1x)")
    system = tc.load_case("windy300")
    system.equilibrium()
    base = default_region(tc.linearize(system).longitudinal)
    times = {}
    for k in (1, 2, 3):
        region = tuple(k * v for v in base)
        # a fresh linear model each time: its chains and their series caches start empty
        with one_blas_thread():
            times[k] = cpu(lambda: tc.roots(tc.linearize(system), "longitudinal", region),
                           rounds)
        with counted_points() as points:
            rs = tc.roots(tc.linearize(system), "longitudinal", region)
        print(f"   {k}x: {times[k]:6.2f} s, {len(rs.roots):3d} roots, certified={rs.certified}, "
              f"{points[0]:6d} points evaluated, ratio to 1x {times[k] / times[1]:4.2f}")


class counted_points:
    """Count the points the coupled characteristic functions are evaluated at (a conjugate
    pair once: the root finder folds them)."""

    def __enter__(self):
        from tethercs.coupled import CoupledCharacteristicFunction as F

        self.evaluate, self.points = F.evaluate, [0]

        def evaluate(f, s, derivative=True):
            self.points[0] += np.size(s)
            return self.evaluate(f, s, derivative)

        F.evaluate = evaluate
        return self.points

    def __exit__(self, *exc):
        from tethercs.coupled import CoupledCharacteristicFunction as F

        F.evaluate = self.evaluate


def main(argv):
    system = tc.load_case("delaurier1972")
    system.equilibrium()
    bench_certified_roots(system, "--skip-cxroots" not in argv)
    bench_continuation(system)
    bench_bulk(system)
    bench_kernels()
    bench_thresholds()
    bench_region_scaling()


if __name__ == "__main__":
    with recorded("roots"):
        main(sys.argv[1:])
