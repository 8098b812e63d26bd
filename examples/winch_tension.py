"""A winch tension controller for DeLaurier's balloon, designed on the exact model.

The winch at the anchor pays cable out when the tension rises: a speed command proportional
to the tension at the winch, through a drive of 0.5 rad/s bandwidth. The script prints the
margins of the exact loop and its certified closed-loop roots, then flies the loop on the
nonlinear model through 1 m/s more wind for 20 s, and draws ``winch-gust.png``: the tension at
the winch with and without the controller, and the cable paid out.

Usage::

    python examples/winch_tension.py [OUTPUT_DIR]

The figure goes to OUTPUT_DIR (created if missing), or to a new temporary directory.
"""

import sys
import tempfile
from pathlib import Path

import control
import matplotlib

matplotlib.use("Agg")
from matplotlib.figure import Figure  # noqa: E402

import numpy as np  # noqa: E402

import tethercs as tc  # noqa: E402
from tethercs.signals import NONLINEAR_OUTPUTS  # noqa: E402


def main(out_dir):
    case = tc.load_case("delaurier1972").replace("analysis.stratification", "consistent")
    k, ww, zw = 1e-3, 0.5, 0.7  # m/(N s), rad/s, drive damping
    K = control.tf([-k * ww**2], [1.0, 2 * zw * ww, ww**2, 0.0],
                   inputs="tension_anchor", outputs="winch_l", name="winch")
    cl = tc.feedback(case, K, in_plane="coupled", tolerance=1e-6)
    print(cl.margins())
    print(tc.roots(cl))

    t = np.linspace(0.0, 600.0, 601)
    gust = {"u_gust": np.where(t < 20.0, -1.0, 0.0)}  # u_gust = -dU: 1 m/s more wind
    closed = np.asarray(cl.nonlinear_response(t, gust, elements=8).outputs)
    opened = np.asarray(tc.NonlinearModel(case, 8).simulate(t, inputs=gust).outputs)
    tension = NONLINEAR_OUTPUTS.index("tension_anchor")

    fig = Figure(figsize=(7.0, 5.0))
    top, bottom = fig.subplots(2, 1, sharex=True)
    top.plot(t, opened[tension], label="winch held")
    top.plot(t, closed[tension], label="tension controller")
    top.set_ylabel("tension at the winch [N]")
    top.legend()
    bottom.plot(t, closed[-1])
    bottom.set_ylabel("cable paid out [m]")
    bottom.set_xlabel("time [s]")
    path = Path(out_dir) / "winch-gust.png"
    fig.savefig(path, dpi=120)
    print(f"tension varies by {np.abs(closed[tension]).max():.0f} N instead of "
          f"{np.abs(opened[tension]).max():.0f} N; figure: {path}")


if __name__ == "__main__":
    target = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp())
    target.mkdir(parents=True, exist_ok=True)
    main(target)
