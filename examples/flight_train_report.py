"""The report of a free system: a balloon flight train's ascent, pendulum and pointing.

Writes the HTML report of the packaged ``balloon_flight_train`` (a zero-pressure balloon with
a rigid 2 t gondola on an 80 m line, ascending through 10 km), with a map over the line's
length (40 to 200 m) and the gondola's mass (1 to 3 t), and prints what a pointing engineer
reads in it: the pendulum mode and the gondola's pointing per newton on it at that frequency.

Usage::

    python examples/flight_train_report.py [OUTPUT_DIR]

The report goes to OUTPUT_DIR (created if missing), or to a new temporary directory.
"""

import math
import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import tethercs as tc  # noqa: E402
from tethercs.free_linear import free_linearize  # noqa: E402
from tethercs.free_sweep import pendulum_root  # noqa: E402
from tethercs.units import ARCSECOND  # noqa: E402


def main(directory):
    train = tc.load_case("balloon_flight_train")
    eq = train.equilibrium()
    print(f"ascent at {eq.stream_speed:.4g} m/s, line tension {eq.tension_top:.6g} N at the "
          f"balloon, {eq.tension_bottom:.6g} N at the gondola")
    rs = tc.roots(train, "longitudinal")
    root = pendulum_root(rs.function, free_linearize(train).longitudinal)
    print(f"pendulum {root:.4g} rad/s: period {2 * math.pi / root.imag:.4g} s, damping ratio "
          f"{-root.real / abs(root):.3g}")
    H = tc.frequency_response(train, [abs(root)], "longitudinal", inputs=["gondola_F_x"],
                              outputs=["gondola_theta"])
    turn = abs(H.frdata[0, 0, 0])
    print(f"a newton on the gondola at that frequency turns its pointing by {turn:.3g} rad "
          f"({turn / ARCSECOND:.3g} arcsec)")
    path = tc.report(train, directory, cable_length=[40.0, 80.0, 120.0, 160.0, 200.0],
                     mass=["1 t", "2 t", "3 t"])
    print(f"report: {path}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp()) / "train")
