"""Benchmark: fin and attachment-point design of the DeLaurier balloon with CasADi.

Five variables (horizontal and vertical fin areas and arms, the attachment point's fore-aft
position), three low wind speeds (5, 10 and 15 ft/s), both planes, certified before and after.
Prints the wall time against the issue's 30 s target and against a derivative-free baseline a
user would otherwise reach for (scipy's Nelder-Mead on the certified spectral abscissa, stopped
at the same objective value or after a budget of analyses).

Usage: python benchmarks/bench_design.py [--baseline] [--coupled]

``--coupled`` runs the same design with the curvature-coupled in-plane model (the packaged case
asks for the paper's theory).
"""

import argparse
import time

import numpy as np

import tethercs as tc
from tethercs.design import Constraints, Variable, optimize

FT = 0.3048
VARIABLES = [
    Variable("horizontal_fin_area", 0.0, 60.0),
    Variable("horizontal_fin_arm", 15.0, 25.0, initial=20.0),
    Variable("vertical_fin_area", 0.0, 60.0),
    Variable("vertical_fin_arm", 15.0, 25.0, initial=20.0),
    Variable("body.attachment.x", 0.0, 15.0),
]
POINTS = [{"environment.wind_speed": u * FT} for u in (5.0, 10.0, 15.0)]
CONSTRAINTS = Constraints(angle_of_attack=(np.radians(-8.0), np.radians(12.0)),
                          fin_area_max=80.0)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", action="store_true",
                        help="also run the Nelder-Mead baseline (slow)")
    parser.add_argument("--coupled", action="store_true",
                        help="with the curvature-coupled in-plane model")
    args = parser.parse_args(argv)
    sys = tc.load_case("delaurier1972")
    if args.coupled:
        sys = sys.replace("analysis.in_plane", "coupled")
    start = time.perf_counter()
    result = optimize(sys, VARIABLES, operating_points=POINTS, constraints=CONSTRAINTS)
    wall = time.perf_counter() - start
    print(result)
    print(f"design with {len(VARIABLES)} variables x {len(POINTS)} operating points x 2 planes: "
          f"{wall:.1f} s wall (target 30 s)")
    if args.baseline:
        baseline(sys, result.final_abscissa, wall)


def baseline(sys, target, wall):
    """Nelder-Mead on the certified abscissa, with the constraints as penalties."""
    from scipy.optimize import minimize

    from tethercs.design import DesignProblem

    problem = DesignProblem(sys, VARIABLES, POINTS, constraints=CONSTRAINTS)
    width = problem.upper - problem.lower
    calls = [0]

    def cost(u):
        calls[0] += 1
        p = problem.lower + width * np.clip(u, 0, 1)
        penalty = 10.0 * (np.sum(np.maximum(u - 1, 0)) + np.sum(np.maximum(-u, 0)))
        penalty += max(0.0, p[0] + p[2] - CONSTRAINTS.fin_area_max)
        try:
            sets = problem.certified_roots(p)
        except tc.TethercsError:
            return 1.0
        return max(rs.spectral_abscissa for rs in sets.values()) + penalty

    start = time.perf_counter()
    u0 = (problem.initial - problem.lower) / width
    best = minimize(cost, u0, method="Nelder-Mead",
                    options=dict(maxfev=300, fatol=1e-7, xatol=1e-4))
    spent = time.perf_counter() - start
    print(f"Nelder-Mead: abscissa {best.fun:.6g} (CasADi {target:.6g}) after {calls[0]} "
          f"certified analyses in {spent:.0f} s: {spent / wall:.0f}x the CasADi design")


if __name__ == "__main__":
    main()
