"""Benchmark of the real atmosphere: wind profiles and the altitude terms against the uniform wind.

Run as a script: ``python benchmarks/bench_atmosphere.py [--quick]``. On the packaged 300 m case
in the ISA (1000 m ground, the winch 2 m above it), each wind profile is timed against the
uniform wind of the same reference speed:

1. the equilibrium (the issue's target: within 1.5x of the uniform wind; 15 rounds of 10
   solutions, cheap next to the rest);
2. the certified roots and the exact frequency response (200 frequencies) of both planes
   (target: within 1.2x);

and, for the paper's case, the consistent atmosphere against the homogeneous stream (the cost
of the altitude terms alone); then where the responses' time goes: the evaluation without the
setup, the responses with the same sections for every profile, and each band's sections.
Median CPU times (robust to a busy machine); each ratio is taken within one round, the
profiles interleaved, each task in rounds of its own.
"""

import dataclasses
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from timing import recorded, timings  # noqa: E402

import tethercs as tc  # noqa: E402
from tethercs.equilibrium import solve_equilibrium  # noqa: E402

PROFILES = {
    "uniform": {},
    "power": dict(wind_profile="power", power_exponent=0.2),
    "logarithmic": dict(wind_profile="logarithmic", roughness_length=0.05),
    "table": dict(wind_profile="table", wind_heights=(0.0, 20.0, 80.0, 200.0, 400.0),
                  wind_speeds=(2.0, 5.0, 7.0, 8.5, 9.0)),
}


def case(profile):
    base = tc.load_case("windy300")
    env = dataclasses.replace(base.environment, fluid="isa", density=None,
                              ground_altitude=1000.0, anchor_height=2.0, **PROFILES[profile])
    return dataclasses.replace(base, environment=env)


def median_cpu(func, repeats):
    return float(np.median(timings(func, repeats)[1]))


TASKS = ("equilibrium", "roots lon", "roots lat", "FRD lon", "FRD lat")


def _tasks(sys_, omega):
    return (lambda: solve_equilibrium(sys_), lambda: tc.roots(sys_, "longitudinal"),
            lambda: tc.roots(sys_, "lateral"),
            lambda: tc.frequency_response(sys_, omega, "longitudinal"),
            lambda: tc.frequency_response(sys_, omega, "lateral"))


EQUILIBRIUM_ROUNDS, EQUILIBRIUM_SOLUTIONS = 15, 10  # the equilibrium is short: many rounds
RESPONSE_ROUNDS = 9  # the response: its ratio is the noisiest (~0.1 s a call)


def same_run_ratios(omega, repeats):
    """CPU times per profile and task, and their ratios to the uniform wind measured in the
    same round: medians over the rounds. Each task is timed in rounds of its own (not
    between the others, whose caches and load would shift it), the profiles interleaved in
    each round, so that a change of the machine's load between rounds cancels."""
    systems = {name: case(name) for name in PROFILES}
    tasks = {name: _tasks(sys_, omega) for name, sys_ in systems.items()}
    rounds = (max(repeats, EQUILIBRIUM_ROUNDS), repeats, repeats) + (max(repeats,
                                                                        RESPONSE_ROUNDS),) * 2
    times = {name: [[] for _ in TASKS] for name in PROFILES}
    for k, count in enumerate(rounds):
        solutions = EQUILIBRIUM_SOLUTIONS if k == 0 else 1
        for _ in range(count):
            for name in PROFILES:
                times[name][k].append(float(np.sum(timings(tasks[name][k], solutions)[1]))
                                      / solutions)
    base = times["uniform"]
    return rounds, {name: [(float(np.median(t)), float(np.median(np.divide(t, b))))
                           for t, b in zip(rows, base)] for name, rows in times.items()}


def main(quick=False):
    repeats = 3 if quick else 7
    omega = np.logspace(-2, 0.5, 200)
    rounds, results = same_run_ratios(omega, repeats)
    print("CPU time and its ratio to the uniform wind in the same round (medians over the "
          f"rounds: equilibrium {rounds[0]} rounds of {EQUILIBRIUM_SOLUTIONS} solutions, roots "
          f"{rounds[1]}, response {rounds[3]}; each task in rounds of its own)")
    print(f"{'profile':12s} " + " ".join(f"{t:>18s}" for t in TASKS))
    for name, row in results.items():
        print(f"{name:12s} " + " ".join(f"{t * 1e3:9.1f} ms x{r:5.2f}" for t, r in row))
    paper = tc.load_case("delaurier1972").replace("analysis.in_plane", "coupled")
    consistent = paper.replace("analysis.stratification", "consistent")
    for label, s in (("paper case, homogeneous", paper), ("paper case, consistent", consistent)):
        s.equilibrium()
        t = median_cpu(lambda: tc.roots(s, "longitudinal"), repeats)
        f = median_cpu(lambda: tc.frequency_response(s, omega, "longitudinal"), repeats)
        print(f"{label:26s} roots {t * 1e3:8.1f} ms  FRD {f * 1e3:8.1f} ms")
    print_evaluation_floor(omega, repeats)
    print_equal_sections(omega, repeats)
    print_sections(omega)


def print_evaluation_floor(omega, repeats):
    """The response's cost without its setup (sections searched per band, band polynomials
    built): a second call on the same transfer, against the uniform wind in the same round.
    The setup's share is what a cheaper section search can remove; this ratio is the floor
    the section counts themselves set."""
    for plane in ("longitudinal", "lateral"):
        transfers = {name: tc.transfer(case(name), plane) for name in PROFILES}
        for G in transfers.values():
            G.frequency_response(omega)
        times = {name: [] for name in PROFILES}
        for _ in range(max(repeats, RESPONSE_ROUNDS)):
            for name, G in transfers.items():
                times[name].append(float(timings(lambda: G.frequency_response(omega), 1)[1][0]))
        print(f"{plane} response without its setup (second call, medians): " + "  ".join(
            f"{name} {np.median(t) * 1e3:.1f} ms x{np.median(np.divide(t, times['uniform'])):.2f}"
            for name, t in times.items()))


EQUAL_SECTIONS = 64


def print_equal_sections(omega, repeats):
    """The response with the same sections in every band and for every profile (the
    ``segments`` option): what a profile costs beyond its section counts (its coefficients,
    its knots), against the uniform wind in the same round."""
    for plane in ("longitudinal", "lateral"):
        systems = {name: case(name) for name in PROFILES}
        times = {name: [] for name in PROFILES}
        for _ in range(max(repeats, RESPONSE_ROUNDS)):
            for name, s in systems.items():
                times[name].append(float(timings(lambda: tc.frequency_response(
                    s, omega, plane, segments=EQUAL_SECTIONS), 1)[1][0]))
        print(f"{plane} response with {EQUAL_SECTIONS} sections in every band (medians): "
              + "  ".join(f"{name} {np.median(t) * 1e3:.1f} ms "
                          f"x{np.median(np.divide(t, times['uniform'])):.2f}"
                          for name, t in times.items()))


def print_sections(omega):
    """The responses' cost: the cable sections of each band of |s| (from the first cable
    mode down), the fewest that meet the tolerance. The profiles' coefficients vary on the
    scale of the height above the ground near the anchor (a power or logarithmic shear
    growing as 1/z, a table's steep first interval), which the low bands resolve."""
    for plane in ("longitudinal", "lateral"):
        print(f"cable sections per band of |s| of the {plane} response (band: sections; "
              "work: the sum of points x sections, and its ratio to the uniform wind's)")
        work = {}
        for name in PROFILES:
            G = tc.transfer(case(name), plane)
            G.frequency_response(omega)
            bands = sorted(G._engine.bands.items())
            points = np.bincount(G._engine.band_of(omega) - bands[0][0])
            work[name] = int(sum(p * n for p, (_, (n, _)) in zip(points, bands)))
            print(f"{name:12s} " + "  ".join(f"{k}: {n}" for k, (n, _) in bands)
                  + f"   (points per band: {' '.join(str(p) for p in points)})"
                  + f"  work {work[name]} x{work[name] / work['uniform']:.2f}")


if __name__ == "__main__":
    with recorded("atmosphere"):
        main(quick="--quick" in sys.argv)
