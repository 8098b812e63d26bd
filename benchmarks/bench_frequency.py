"""Time the exact frequency response of the packaged DeLaurier case at 1000 frequencies.

Prints, per plane, the time of a full transfer matrix (all inputs to all outputs) on 1000
frequencies from 1e-3 to 1 rad/s, cold (first call: sections chosen per band of |s|, band
polynomials built) and warm (everything that does not depend on omega cached; target: 20 ms or
less), and the ratio to what a user would otherwise write with the chain of tethercs.cable: the
cable's top state at every frequency on the section count the accuracy check picks for the
whole range, then the same body solve. Run as a script:
``python benchmarks/bench_frequency.py [repeats]`` (the numbers also go to
``docs/_static/frequency_benchmark.txt``).
"""

import sys
import time

import numpy as np

import tethercs as tc
from timing import recorded, timings
from tethercs.exact import characteristic
from tethercs.frequency import transfer

BUDGET = 0.020  # s, for 1000 frequencies


def baseline(model, plane, omega, segments):
    """The body solve on the cable stiffness of a fixed chain, frequency by frequency array."""
    pm = model.plane(plane)
    f = characteristic(model, plane, segments=segments)
    s = 1j * omega
    stiffness = f.cable_stiffness(s)
    x = s[:, None, None]
    A = (pm.M * x + pm.C) * x + pm.K + 0j
    A[:, 0, 0] += stiffness
    rhs = np.broadcast_to(pm.J.T.astype(complex), (s.size,) + pm.J.T.shape)
    return np.linalg.solve(A, rhs)


def main(repeats=20):
    import control  # noqa: F401  (imported once, outside the timings)

    system = tc.load_case("delaurier1972")
    model = tc.linearize(system)
    omega = np.logspace(-3, 0, 1000)
    print(f"Exact frequency response of delaurier1972, {omega.size} frequencies "
          f"{omega[0]:g}..{omega[-1]:g} rad/s, all inputs to all outputs")
    for plane in tc.PLANES:
        start = time.perf_counter()
        G = transfer(model, plane)
        H = G.frequency_response(omega)
        cold = time.perf_counter() - start
        wall, cpu = timings(lambda: G.frequency_response(omega), repeats)
        bands = G._engine.bands
        top = max(n for n, _ in bands.values())
        base_wall, _ = timings(lambda: baseline(model, plane, omega, top), max(3, repeats // 4))
        print(f"\n{plane}: {H.noutputs} outputs x {H.ninputs} inputs")
        print(f"  cold (sections and band polynomials chosen): {cold * 1e3:8.1f} ms")
        print(f"  warm: median {np.median(wall) * 1e3:.2f} ms, min {wall.min() * 1e3:.2f} ms "
              f"(CPU median {np.median(cpu) * 1e3:.2f} ms); budget {BUDGET * 1e3:.0f} ms: "
              f"ratio {np.median(wall) / BUDGET:.2f}")
        print(f"  sections per band: {sorted(n for n, _ in bands.values())}, estimated "
              f"relative error {G.estimated_error:.1e} (tolerance {G.tolerance:.0e})")
        speedup = np.median(base_wall) / np.median(wall)
        print(f"  baseline, stiffness only from the plain chain on {top} sections: median "
              f"{np.median(base_wall) * 1e3:.2f} ms; speed-up {speedup:.1f}x")


if __name__ == "__main__":
    with recorded("frequency"):
        main(int(sys.argv[1]) if len(sys.argv) > 1 else 20)
