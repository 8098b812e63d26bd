"""Fins and a pitch damper designed together on the exact model, then flown on the nonlinear
model.

The DeLaurier balloon with a pitch-damping derivative of the wrong sign (C_mq = +0.5) has a
pitch mode that grows at 4 m/s. The specification examples/design_codesign.toml sizes a
horizontal fin (at most 40 m^2 on a 20 m arm) and the gains of a pitch damper (theta, q ->
M_y, actuator gain at most 3e5) together, on the curvature-coupled in-plane theory (the
nonlinear lumped-mass model's linearisation); the script compares the fins alone, prints the
exact loop's margins, and flies the designed loop (300 s) and the fins alone (60 s) on the
nonlinear model through a 1 m/s gust for 10 s, drawing ``codesign-gust.png``. It takes a few minutes: the
certified searches of the coupled closed loop are the slow part.

Usage::

    python examples/codesign_pitch_damper.py [OUTPUT_DIR]

The figure goes to OUTPUT_DIR (created if missing), or to a new temporary directory.
"""

import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
from matplotlib.figure import Figure  # noqa: E402

import numpy as np  # noqa: E402

import tethercs as tc  # noqa: E402
from tethercs.design import load_spec, optimize  # noqa: E402

HERE = Path(__file__).parent


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    out = Path(argv[0]) if argv else Path(tempfile.mkdtemp(prefix="tethercs-"))
    out.mkdir(parents=True, exist_ok=True)
    case = tc.load_case("delaurier1972").replace({
        "analysis.in_plane": "coupled", "environment.wind_speed": 4.0,
        "body.derivatives.C_mq": 0.5})
    spec = load_spec(HERE / "design_codesign.toml", case)
    result = optimize(case, **spec)
    print(result)
    fins = [v for v in spec["variables"] if v.name == "horizontal_fin_area"]
    alone = optimize(case, fins, planes=spec["planes"], fins=spec["fins"],
                     tolerance=spec["tolerance"])
    print(f"fins alone: spectral abscissa {alone.final_abscissa:.6g} 1/s "
          f"({alone.variables['horizontal_fin_area']:.4g} m^2)")

    t = np.linspace(0.0, 300.0, 601)
    gust = {"u_gust": np.where(t < 10.0, 1.0, 0.0)}  # 1 m/s less wind for 10 s
    closed = result.loops[0].nonlinear_response(t, gust, elements=8)
    # the fins alone leave the pitch mode growing: 60 s show it (a longer run is a large,
    # slow one for the integrator)
    t_open = t[t <= 60.0]
    opened = tc.NonlinearModel(alone.system, 8).simulate(
        t_open, inputs={"u_gust": gust["u_gust"][t <= 60.0]})
    theta_closed = closed.outputs[list(closed.output_labels).index("theta")]
    theta_open = opened.outputs[list(opened.output_labels).index("theta")]
    moment = closed.outputs[list(closed.output_labels).index("M_y_command")]
    late = t > 200.0
    print(f"pitch with the damper: at most {np.degrees(abs(theta_closed).max()):.3g} deg "
          f"(moment at most {abs(moment).max():.4g} N m), "
          f"{np.degrees(abs(theta_closed[late]).max()):.2g} deg in the last 100 s; with the "
          f"fins alone {np.degrees(abs(theta_open[t_open <= 10.0]).max()):.3g} deg in the gust, "
          f"{np.degrees(abs(theta_open[-20:]).max()):.3g} deg at 60 s")

    fig = Figure(figsize=(7.0, 5.0), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    top.plot(t_open, np.degrees(theta_open), label="fins alone")
    top.plot(t, np.degrees(theta_closed), label="fins and pitch damper")
    top.set_ylabel("theta [deg]")
    top.legend()
    bottom.plot(t, moment)
    bottom.set_ylabel("M_y command [N m]")
    bottom.set_xlabel("time [s]")
    fig.savefig(out / "codesign-gust.png", dpi=120)
    print(f"figure written to {out / 'codesign-gust.png'}")


if __name__ == "__main__":
    main()
