"""Time the 50 x 50 DeLaurier stability map (2,500 points, both planes) on two processes.

Prints the two targets of the map, each against its baseline measured in the same run:

1. the CPU time of a map point (all its phases: equilibrium, linear model, continuation,
   certified searches) against a fresh certified search of both planes at a point
   (``tc.roots``, what a user would otherwise call), on a sample of the map's points; target:
   at most 1/10;
2. the wall time of the whole map on two processes (target: 15 s or less; on a shared machine
   the CPU time is the steadier number, also printed, with each process's: on free cores the
   wall time is the busiest process's CPU time and the pool's start).

It also prints each phase's CPU time per point and the batched equilibrium of a line against
the scalar solver. Run as a script: ``python benchmarks/bench_sweep.py [workers]``.
"""

import concurrent.futures
import os
import sys
import time

import numpy as np

import tethercs as tc
from tethercs.equilibrium import solve_equilibria
from timing import recorded
from tethercs.sweep import stability_map

FT = 0.3048


def cpu(func):
    start = time.process_time()
    func()
    return time.process_time() - start


def process_cpu(pid):
    """CPU time [s] of a live process (Linux /proc; None elsewhere)."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError):
        return None


def the_map(case, workers):
    """The map on ``workers`` processes: the result, its wall time and each worker's CPU
    time (start-up included), read before the pool shuts down."""
    wind = np.linspace(0.0, 60.0, 50) * FT
    length = np.linspace(1000.0, 8000.0, 50) * FT
    start = time.perf_counter()
    with concurrent.futures.ProcessPoolExecutor(workers) as pool:
        m = stability_map(case, wind_speed=wind, cable_length=length, executor=pool,
                          progress=False)
        busy = sorted((process_cpu(pid) for pid in pool._processes), reverse=True)
    return m, time.perf_counter() - start, busy


def main(argv):
    workers = int(argv[0]) if argv else 2
    case = tc.load_case("delaurier1972")
    m, wall, busy = the_map(case, workers)
    points = m.status.size
    solved = int(np.sum(m.status != "failed"))
    total = sum(m.seconds.values())
    # the baseline on a sample of solved points spread over the map
    solved_at = np.argwhere(m.status != "failed")
    sample = solved_at[np.linspace(0, len(solved_at) - 1, 8).astype(int)]
    systems = [case.replace({"environment.wind_speed": float(m.coordinate(
        "environment.wind_speed")[i]), "cable.length": float(m.coordinate("cable.length")[j])})
        for i, j in sample]
    for s in systems:
        s.equilibrium()
    search = cpu(lambda: [tc.roots(s, p) for s in systems for p in tc.PLANES]) / len(systems)
    per_point = total / points
    print(f"50 x 50 DeLaurier map, both planes: {solved} points with a root, "
          f"{points - solved} without an equilibrium")
    print(f"  map point: {per_point * 1e3:.1f} ms CPU (all phases, {total:.1f} s over {points} "
          f"points); fresh certified search of both planes: {search * 1e3:.0f} ms CPU a point "
          f"({len(systems)} points): ratio 1/{search / per_point:.1f} (target 1/10 or less)")
    print(f"  whole map on {workers} processes: {wall:.1f} s wall (target <= 15 s), "
          f"{total:.1f} s CPU ({total / workers:.1f} s a process)")
    if None not in busy:  # on free cores the wall time is the busiest process's CPU time
        print(f"  the processes' CPU times (start-up included): "
              f"{', '.join(f'{b:.1f}' for b in busy)} s; the wall time less the busiest: "
              f"{wall - busy[0]:.1f} s (the machine's load, the pool's start)")
    print("  CPU per point by phase:")
    for phase, seconds in m.seconds.items():
        print(f"    {phase:<17} {seconds / points * 1e3:7.2f} ms  ({seconds / total:5.1%})")
    for plane in m.planes:
        methods = {k: int(np.sum(m[plane].method == k))
                   for k in ("search", "checked", "continuation")}
        print(f"  {plane}: {methods['continuation']} points by continuation, "
              f"{methods['checked']} confirmed and {methods['search']} found by a certified "
              "search")
    wind = m.coordinate("environment.wind_speed")
    line = [case.replace({"environment.wind_speed": float(u), "cable.length": 4000 * FT})
            for u in wind]
    scalar = cpu(lambda: [tc.solve_equilibrium(s) for s in line]) / len(line)
    batch = cpu(lambda: solve_equilibria(line)) / len(line)
    print(f"  equilibrium on a line of {len(line)} points: scalar solver {scalar * 1e3:.1f} ms a "
          f"point, batched {batch * 1e3:.1f} ms ({scalar / batch:.1f}x)")


if __name__ == "__main__":
    with recorded("sweep"):
        main(sys.argv[1:])
