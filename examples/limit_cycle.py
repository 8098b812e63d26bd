"""Limit cycles of linearly unstable variants of the DeLaurier balloon (nonlinear model).

C_Yv = +0.5 makes a lateral mode unstable; the nonlinear model, released from a small
disturbance, grows at the linear rate and settles on a bounded limit cycle whose amplitude is
printed against wind speed. C_mq = +0.5 makes the pitch mode unstable; there the motion keeps
growing until the balloon pitches past 80 deg.

Usage: python examples/limit_cycle.py [OUTPUT_DIR] [--elements N]
(the figure limit_cycle.png goes to OUTPUT_DIR, created if missing, or to a new temporary
directory; the numbers are printed).
"""

import argparse
import pathlib
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import tethercs as tc
from tethercs.limit_cycles import limit_cycle


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("directory", nargs="?", default=None,
                        help="output directory (default: a new temporary one)")
    parser.add_argument("--elements", type=int, default=20)
    args = parser.parse_args(argv)
    base = tc.load_case("delaurier1972")

    speeds = [1.0, 2.0, 3.0, 4.0, 5.0, 6.096]
    lateral = limit_cycle(base.replace("body.derivatives.C_Yv", 0.5), speeds,
                          output="y_cm", elements=args.elements, duration=6000.0)
    print("C_Yv = +0.5, lateral:")
    print(lateral)
    pitch = limit_cycle(base.replace("body.derivatives.C_mq", 0.5), [2.0, 3.0, 4.0, 5.0],
                        output="theta", elements=args.elements, duration=2000.0)
    print("\nC_mq = +0.5, pitch:")
    print(pitch)
    for run in pitch.runs:
        print(f"  {run.wind_speed:g} m/s: {run.reason}; lumped root {run.lumped_root:.4f}")

    fig = lateral.plot(plt.figure(figsize=(8.0, 6.5)))
    fig.suptitle("DeLaurier balloon with C_Yv = +0.5: lateral limit cycles "
                 f"({args.elements} links)", fontsize=10)
    fig.tight_layout()
    directory = pathlib.Path(args.directory or tempfile.mkdtemp(prefix="tethercs-limit-cycle-"))
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / "limit_cycle.png"
    fig.savefig(path, dpi=100)
    print(f"\nfigure written to {path}")


if __name__ == "__main__":
    main()
