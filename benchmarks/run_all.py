"""Run every benchmark and write its numbers into the documentation.

Usage: ``python benchmarks/run_all.py [--full] [name ...]``. Each ``benchmarks/bench_<name>.py``
runs as its own process (in quick mode unless ``--full``: fewer rounds or a shorter
simulation, the same cases and the same baselines); what it prints goes to
``docs/_static/<name>_benchmark.txt``, which the docs' performance page includes (a benchmark
run alone writes the same file where it prints through ``timing.recorded``). The quick run
of all of them takes under 10 minutes on a 2-core machine. A benchmark that fails keeps its
previous file and the run ends with exit status 1.
"""

import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
STATIC = os.path.join(os.path.dirname(HERE), "docs", "_static")
# quick-mode arguments: each benchmark's own fewer rounds / shorter runs
QUICK = {
    "atmosphere": ["--quick"],
    "bodies": ["--quick"],
    "codesign": ["--quick"],
    "equilibrium": ["10"],
    "frequency": ["5"],
    "lumped": ["3"],
    "nonlinear": ["--duration", "60", "--window", "5"],
    "roots": ["--skip-cxroots"],  # the peer library's search takes minutes: --full
    "turbulence": ["1"],
}


def names():
    """The benchmarks' names: bench_<name>.py in this directory, sorted."""
    return sorted(f[len("bench_"):-len(".py")] for f in os.listdir(HERE)
                  if f.startswith("bench_") and f.endswith(".py"))


def run(name, full=False):
    """Run one benchmark; returns (seconds of wall time, output or None on failure)."""
    command = [sys.executable, os.path.join(HERE, f"bench_{name}.py")]
    command += [] if full else QUICK.get(name, [])
    start = time.perf_counter()
    done = subprocess.run(command, cwd=HERE, capture_output=True, text=True)
    seconds = time.perf_counter() - start
    if done.returncode != 0:
        sys.stderr.write(done.stdout + done.stderr)
        return seconds, None
    return seconds, done.stdout


def main(argv):
    full = "--full" in argv
    chosen = [a for a in argv if not a.startswith("--")] or names()
    unknown = sorted(set(chosen) - set(names()))
    if unknown:
        raise SystemExit(f"unknown benchmarks {unknown}; known: {', '.join(names())}")
    failed, total = [], 0.0
    for name in chosen:
        seconds, output = run(name, full)
        total += seconds
        if output is None:
            failed.append(name)
            print(f"{name:12s} FAILED after {seconds:6.1f} s")
            continue
        with open(os.path.join(STATIC, f"{name}_benchmark.txt"), "w") as f:
            f.write(output)
        print(f"{name:12s} {seconds:6.1f} s -> docs/_static/{name}_benchmark.txt")
    print(f"total {total:.1f} s ({'full' if full else 'quick'} mode)")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
