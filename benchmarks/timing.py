"""Timing helper shared by the benchmark scripts (run them from any directory)."""

import time

import numpy as np


def timings(func, repeats):
    """Wall-clock and CPU times [s] of ``repeats`` calls (CPU time is robust to a busy machine)."""
    wall, cpu = [], []
    for _ in range(repeats):
        start, start_cpu = time.perf_counter(), time.process_time()
        func()
        cpu.append(time.process_time() - start_cpu)
        wall.append(time.perf_counter() - start)
    return np.array(wall), np.array(cpu)


def one_blas_thread():
    """A context in which BLAS runs on one thread (threadpoolctl, from the test extra; else
    the environment's ``OMP_NUM_THREADS`` decides): a threaded BLAS counts its threads'
    waiting as CPU time, which grows with the machine's load."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover
        import contextlib

        return contextlib.nullcontext()
    return threadpool_limits(1, "blas")


class recorded:
    """Print to the terminal and to ``docs/_static/<name>_benchmark.txt`` (the numbers the
    performance page includes): ``with recorded("roots"): main()``."""

    def __init__(self, name):
        import pathlib

        self.path = (pathlib.Path(__file__).resolve().parent.parent / "docs" / "_static"
                     / f"{name}_benchmark.txt")

    def __enter__(self):
        import sys

        self.file, self.stdout = open(self.path, "w"), sys.stdout
        sys.stdout = self
        return self

    def write(self, text):
        self.stdout.write(text)
        self.file.write(text)

    def flush(self):
        self.stdout.flush()
        self.file.flush()

    def __exit__(self, *exc):
        import sys

        sys.stdout = self.stdout
        self.file.close()
