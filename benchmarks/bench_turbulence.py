"""Time the turbulence statistics of the packaged DeLaurier case: every output, both planes.

Prints the wall-clock and CPU time of ``tc.turbulence_response`` in MIL-F-8785C moderate Dryden
turbulence from a fresh system (linearisation, the two certified root searches, the exact
transfer on the quadrature nodes; target 1 s), the number of frequencies evaluated and the
largest stated relative error, and the ratio to what a user would otherwise write: the
Lyapunov equation of a 60-element lumped model in series with the Dryden shaping filters,
with its RMS error against the exact result. Run as a script:
``python benchmarks/bench_turbulence.py [repeats]``.
"""

import sys

import control
import numpy as np
import scipy.linalg as sl

import tethercs as tc
from timing import timings

BUDGET = 1.0  # s, all RMS values of one case


def lumped_rms(system, spectrum, elements):
    """RMS of every output of both planes from the lumped model and the Lyapunov equation."""
    out = {}
    for plane, comps in (("longitudinal", "uw"), ("lateral", "v")):
        G = tc.lumped_ss(system, plane, elements, inputs=[c + "_gust" for c in comps])
        S = control.series(spectrum.shaping_filter(list(comps)), G)
        P = sl.solve_continuous_lyapunov(S.A, -S.B @ S.B.T)
        out.update({(plane, n): v for n, v in zip(G.output_labels,
                                                   np.sqrt(np.diag(S.C @ P @ S.C.T)))})
    return out


def main(repeats=3):
    case = "delaurier1972"
    spectrum = tc.gust_spectrum(tc.load_case(case), "moderate")
    results = []

    def run():
        results.append(tc.turbulence_response(tc.load_case(case), spectrum))

    wall, cpu = timings(run, repeats)
    r = results[-1]
    worst = max(s.error / s.rms for s in r.statistics if s.rms > 0)
    print(f"turbulence_response({case}, Dryden moderate): {len(r.statistics)} outputs, "
          f"{r.nevaluations} frequencies")
    print(f"  wall {np.median(wall):.3f} s (min {wall.min():.3f}), CPU {np.median(cpu):.3f} s "
          f"(min {cpu.min():.3f}); budget {BUDGET:.1f} s: "
          f"{'met' if cpu.min() <= BUDGET else 'NOT met'} on CPU time")
    print(f"  largest stated relative RMS error {worst:.1e}")
    system = tc.load_case(case)
    lumped = {}
    lw, lc = timings(lambda: lumped.update(lumped_rms(system, spectrum, 60)), repeats)
    dev = max(abs(lumped[s.plane, s.name] / s.rms - 1) for s in r.statistics if s.rms > 0)
    print(f"lumped N = 60 + Lyapunov: wall {np.median(lw):.3f} s, CPU {np.median(lc):.3f} s, "
          f"largest RMS deviation from the exact {dev:.1e}; exact/lumped CPU ratio "
          f"{np.median(cpu) / np.median(lc):.2f}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 3)
