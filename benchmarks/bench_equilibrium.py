"""Time the static equilibrium of the packaged DeLaurier case.

Prints the median and minimum time of ``solve_equilibrium`` (target: a median of 20 ms or less),
its shooting iterations, and the ratio to a direct implementation that a user would otherwise
write: the density model called at every integrator stage and fixed-point shooting at the full
tolerance. Run as a script: ``python benchmarks/bench_equilibrium.py [repeats]``.
"""

import math
import sys

import numpy as np

import tethercs as tc
from timing import recorded, timings
from tethercs import equilibrium as eqm


def direct_equilibrium(system, rtol=1e-11):
    """Baseline: exact density per stage, Z_L <- Z_L - Z(0) at full tolerance."""
    env, length = system.environment, system.cable.length
    trim = eqm._Trim(system)

    def density(z):
        return float(env.density_at(env.altitude_of(z)))

    def body_at(z):
        return trim(density(z), env.wind_speed, float(env.altitude_of(z)))

    body = body_at(0.0)
    top = length * math.sin(math.atan2(body.net_lift, body.drag))
    for iteration in range(1, 50):
        body = body_at(top)
        run = eqm._integrate_cable(system, body, top, density, rtol, dense=True)
        if abs(run.y[3, -1]) < 1e-9 * length:
            return run.y[0, 0], iteration
        top -= run.y[3, -1]
    raise RuntimeError("baseline shooting did not converge")


def summary(wall, cpu):
    return (f"median {np.median(wall) * 1e3:.2f} ms, min {np.min(wall) * 1e3:.2f} ms "
            f"(CPU median {np.median(cpu) * 1e3:.2f} ms)")


def main(repeats=50):
    system = tc.load_case("delaurier1972")
    eq = tc.solve_equilibrium(system)  # warm up imports and caches
    fast = timings(lambda: tc.solve_equilibrium(system), repeats)
    tension, base_iterations = direct_equilibrium(system)
    base = timings(lambda: direct_equilibrium(system), max(5, repeats // 5))
    print(f"DeLaurier equilibrium (L = 4000 ft, U = 20 ft/s), {repeats} runs")
    print(f"  solve_equilibrium: {summary(*fast)}, {eq.iterations} shooting iterations "
          f"(target: median <= 20 ms)")
    print(f"  direct baseline:   {summary(*base)}, {base_iterations} shooting iterations")
    print(f"  speed-up (median): {np.median(base[0]) / np.median(fast[0]):.1f}x wall, "
          f"{np.median(base[1]) / np.median(fast[1]):.1f}x CPU; top tensions agree to "
          f"{abs(tension / eq.tension_top - 1):.1e}")

if __name__ == "__main__":
    with recorded("equilibrium"):
        main(int(sys.argv[1]) if len(sys.argv) > 1 else 50)
