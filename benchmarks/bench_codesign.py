"""Benchmark: fins and a pitch damper designed together (CasADi co-design) against
derivative-free search on the certified closed loop.

The DeLaurier balloon with C_mq = +0.5 at 4 m/s (its pitch mode grows at 0.047/s), the paper's
theory: a horizontal fin (at most 20 m^2 on a 20 m arm) and a PD from (theta, q) to M_y
(gains 1e3..1e5, actuator gain at most 1e5). The co-design's wall and CPU time against scipy's
Nelder-Mead over the same three variables on the certified closed-loop spectral abscissa
(``tc.roots(tc.feedback(...))`` per candidate, the gain limit as a penalty), stopped at the
co-design's objective or after a budget of candidates, measured in the same run; and against
``tc.tune`` on the damper alone (the controller-only tool).

Usage: python benchmarks/bench_codesign.py [--quick]   (quick: 30 candidates, else 150)
"""

import math
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from timing import recorded  # noqa: E402

import tethercs as tc  # noqa: E402
from tethercs.design import Constraints, Controller, Variable, optimize  # noqa: E402
from tethercs.fins import FinGeometry, apply_fins  # noqa: E402
from tethercs.tuning import static_gain_family  # noqa: E402

FINS = FinGeometry(horizontal_arm=20.0)
GAIN_MAX = 1e5
VARIABLES = [Variable("horizontal_fin_area", 0.0, 20.0),
             Variable("controller.kp", 1e3, GAIN_MAX, initial=1e4),
             Variable("controller.kd", 1e3, GAIN_MAX, initial=1e4)]


def _case():
    return tc.load_case("delaurier1972").replace({
        "analysis.in_plane": "delaurier", "environment.wind_speed": 4.0,
        "body.derivatives.C_mq": 0.5, "analysis.tolerance": 1e-6})


def _timed(func):
    start, start_cpu = time.perf_counter(), time.process_time()
    out = func()
    return out, time.perf_counter() - start, time.process_time() - start_cpu


def nelder_mead(case, target, budget):
    """scipy's Nelder-Mead on the certified closed-loop abscissa over the unit box."""
    import control
    from scipy.optimize import minimize

    lower = np.array([v.lower for v in VARIABLES])
    width = np.array([v.upper for v in VARIABLES]) - lower
    calls, best = [0], [math.inf]

    def cost(u):
        calls[0] += 1
        area, kp, kd = lower + width * np.clip(u, 0.0, 1.0)
        penalty = 10.0 * float(np.sum(np.maximum(u - 1, 0) + np.maximum(-u, 0)))
        penalty += max(0.0, math.hypot(kp, kd) / GAIN_MAX - 1.0)
        system = apply_fins(case, FINS, horizontal_fin_area=area, horizontal_fin_arm=20.0)
        K = control.ss([], [], [], [[kp, kd]], inputs=["theta", "q"], outputs="M_y")
        value = tc.roots(tc.feedback(system, K)).spectral_abscissa + penalty
        best[0] = min(best[0], value)
        if best[0] <= target:
            raise StopIteration
        return value

    u0 = (np.array([0.0, 1e4, 1e4]) - lower) / width
    try:
        minimize(cost, u0, method="Nelder-Mead", options=dict(maxfev=budget, fatol=1e-7,
                                                              xatol=1e-4))
    except StopIteration:
        pass
    return best[0], calls[0]


def main(quick=False):
    case = _case()
    result, wall, cpu = _timed(lambda: optimize(
        case, VARIABLES, planes=["longitudinal"], controller=Controller("pd", ["theta", "q"],
                                                                        "M_y"),
        fins=FINS, constraints=Constraints(gain_max=GAIN_MAX), tolerance=1e-6))
    print(f"co-design (CasADi, fins + PD): abscissa {result.final_abscissa:.6g} 1/s "
          f"({'certified' if result.certified else 'NOT certified'}), {wall:.1f} s wall, "
          f"{cpu:.1f} s CPU")
    tuned, t_wall, t_cpu = _timed(lambda: tc.tune(
        case, static_gain_family(["theta", "q"], "M_y"), [1e4, 1e4],
        bounds=[(1e3, GAIN_MAX)] * 2, max_gain=GAIN_MAX, maxiter=30))
    print(f"tc.tune (damper alone, no fins): abscissa {tuned.final_abscissa:.6g} 1/s, "
          f"{t_wall:.1f} s wall, {t_cpu:.1f} s CPU ({t_cpu / cpu:.2f}x the co-design's CPU)")
    budget = 30 if quick else 150
    (value, calls), n_wall, n_cpu = _timed(
        lambda: nelder_mead(case, result.final_abscissa, budget))
    print(f"Nelder-Mead on the certified closed loop (fins + PD): abscissa {value:.6g} 1/s "
          f"after {calls} candidates (budget {budget}), {n_wall:.1f} s wall, {n_cpu:.1f} s CPU "
          f"({n_cpu / cpu:.1f}x the co-design's CPU)")


if __name__ == "__main__":
    with recorded("codesign"):
        main(quick="--quick" in sys.argv)
