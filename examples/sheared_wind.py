"""A balloon in the real atmosphere: ISA density and a sheared wind.

The packaged 300 m case flown from a winch on a 2 m truck at 1000 m altitude, in a power-law
wind (5.5 m/s at 10 m, exponent 0.2: about 10.7 m/s at the balloon). Prints the equilibrium and
the dominant longitudinal root with the altitude terms of the linearisation ("consistent") and
without them (the paper's homogeneous stream), then with a measured wind table. (The lateral
plane has no first-order vertical motion: the altitude terms do not change it.)
Draws ``sheared-wind.png``: density and wind along the cable.

Usage::

    python examples/sheared_wind.py [OUTPUT_DIR]
"""

import dataclasses
import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
from matplotlib.figure import Figure  # noqa: E402

import tethercs as tc  # noqa: E402


def main(directory):
    base = tc.load_case("windy300")
    environment = dataclasses.replace(base.environment, fluid="isa", density=None,
                                      ground_altitude=1000.0, anchor_height=2.0,
                                      wind_profile="power", power_exponent=0.2)
    sheared = dataclasses.replace(base, environment=environment)
    eq = sheared.equilibrium()
    print(eq)
    for stratification in ("consistent", "homogeneous"):
        case = sheared.replace("analysis.stratification", stratification)
        print(f"{stratification:11s} longitudinal dominant root "
              f"{tc.roots(case, 'longitudinal').dominant:.6f} rad/s")

    table = dataclasses.replace(environment, wind_profile="table",
                                wind_heights=(0.0, 20.0, 80.0, 200.0, 400.0),
                                wind_speeds=(2.0, 5.0, 7.0, 8.5, 9.0), wind_speed=0.0)
    measured = dataclasses.replace(base, environment=table)
    print(f"table: wind {measured.equilibrium().wind_at_body:.3f} m/s at the balloon, "
          f"longitudinal dominant {tc.roots(measured, 'longitudinal').dominant:.6f} rad/s")

    profile = eq.profile
    fig = Figure(figsize=(8, 4), layout="constrained")
    left, right = fig.subplots(1, 2, sharey=True)
    left.plot(profile.density_along(profile.s), profile.z)
    left.set_xlabel("density [kg/m^3]")
    left.set_ylabel("height above the anchor [m]")
    right.plot(profile.wind_along(profile.s), profile.z)
    right.set_xlabel("wind speed [m/s]")
    path = Path(directory) / "sheared-wind.png"
    fig.savefig(path, dpi=100)
    print(f"written {path}")


if __name__ == "__main__":
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp())
    out.mkdir(parents=True, exist_ok=True)
    main(out)
