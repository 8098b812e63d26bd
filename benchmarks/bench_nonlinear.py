"""Benchmark: time simulation of the nonlinear lumped-mass model.

The packaged DeLaurier case with 200 links, released from its equilibrium swinging rigidly
about the anchor so that the attachment point moves at 1 m/s forward and 1 m/s sideways
(NonlinearModel.swinging_state), and under a 1 m/s side gust with a 20 s (1 - cos) rise.
The fast path (NonlinearModel.simulate: the compiled equations with CVODES) runs the full
600 s; the plain path a user would otherwise take (scipy BDF on the numpy right-hand side with
the banded Jacobian structure, NonlinearModel.solver_options) runs a shorter window, and both
are timed over that window for the ratio.

Usage: python benchmarks/bench_nonlinear.py [--elements 200] [--duration 600] [--window 20]
"""

import argparse
import time

import control  # noqa: F401  (imported before timing: python-control takes seconds to load)
import numpy as np
from scipy.integrate import solve_ivp

import tethercs as tc
from tethercs.nonlinear import NONLINEAR_INPUTS, NonlinearModel


def side_gust(timepts, rise=20.0):
    return {"v_gust": 0.5 * (1.0 - np.cos(np.pi * np.minimum(timepts, rise) / rise))}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--elements", type=int, default=200)
    parser.add_argument("--duration", type=float, default=600.0)
    parser.add_argument("--window", type=float, default=20.0,
                        help="simulated time of the plain scipy path [s]")
    parser.add_argument("--rtol", type=float, default=1e-5)
    args = parser.parse_args(argv)
    model = NonlinearModel(tc.load_case("delaurier1972"), args.elements)
    start = time.perf_counter()
    x0 = model.swinging_state(forward=1.0, sideways=1.0)
    model.compiled  # built once per model; timed with the statics
    setup = time.perf_counter() - start
    print(f"{args.elements} elements, {model.nstates} states, rtol {args.rtol:g}; statics and "
          f"compiled equations {setup:.2f} s")

    timepts = np.arange(0.0, args.duration + 0.5, 1.0)
    for label, inputs in (("release", None), ("side gust", side_gust(timepts))):
        start = time.perf_counter()
        resp = model.simulate(timepts, x0 if inputs is None else None, inputs, rtol=args.rtol)
        wall = time.perf_counter() - start
        y = resp.outputs[list(resp.output_labels).index("y_cm")]
        print(f"fast path, {label}: {args.duration:g} s simulated in {wall:.1f} s "
              f"(target 60 s); y_cm at the end {y[-1]:.2f} m")

    window = np.linspace(0.0, args.window, 5)
    start = time.perf_counter()
    model.simulate(window, x0, rtol=args.rtol)
    fast = time.perf_counter() - start
    u = np.zeros(len(NONLINEAR_INPUTS))
    start = time.perf_counter()
    run = solve_ivp(lambda t, x: model.derivative(x, u), (0.0, args.window), x0, method="BDF",
                    t_eval=window, **model.solver_options(rtol=args.rtol))
    plain = time.perf_counter() - start
    print(f"first {args.window:g} s of the release: fast {fast:.2f} s, scipy BDF {plain:.1f} s "
          f"({run.nfev} evaluations, status {run.status}): ratio {plain / fast:.0f}")
    projected = plain * args.duration / args.window
    print(f"scipy BDF projected to {args.duration:g} s: {projected:.0f} s")


if __name__ == "__main__":
    main()
