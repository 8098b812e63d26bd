"""The counterparts of DeLaurier's (1972) Figs 7-11 for the packaged case.

Fig. 7: the equilibrium configuration at L = 4000 ft for several wind speeds; Figs 8-9: the
frequency of the dominant longitudinal and lateral mode against the wind speed, one line per cable
length; Figs 10-11: the longitudinal and lateral stability maps over (U, L) with the neutral
boundary. The missing data of the paper are completed as documented in the case file (site at sea
level, ISA, centre of buoyancy, confluence point, static curves); see the paper-comparison page.

Usage: ``python examples/delaurier1972.py [OUTPUT_DIRECTORY] [--workers N] [--case NAME]
[--coarse]``; the figures (PNG) and the map's data (``map.npz``) go into the directory (a new
temporary one by default). ``--case delaurier1972_ballonet`` maps the balloon whose helium and
ballonet follow the altitude; ``--coarse`` a 13 x 8 grid instead of 31 x 15.
"""

import argparse
import concurrent.futures
import tempfile
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

import tethercs as tc
from tethercs.sweep import stability_map

FT = 0.3048


def figure_7(case, directory):
    """Cable profiles at L = 4000 ft for U = 10, 20, 40 and 60 ft/s."""
    fig = Figure(figsize=(7, 6), layout="constrained")
    ax = fig.add_subplot()
    for k, wind in enumerate((10, 20, 40, 60)):
        eq = case.replace("environment.wind_speed", f"{wind} ft/s").equilibrium()
        p = eq.profile
        ax.plot(p.x / FT, p.z / FT, color=f"C{k}",
                label=f"U = {wind} ft/s: T0 = {eq.tension_top / 4.4482216152605:.0f} lbf, "
                f"anchor {eq.tension_anchor / 4.4482216152605:.0f} lbf")
    ax.set(xlabel="downwind distance [ft]", ylabel="height [ft]", aspect="equal",
           title="Fig. 7: equilibrium configuration, L = 4000 ft")
    ax.legend(fontsize="small")
    fig.savefig(directory / "fig7_equilibrium.png", dpi=110)


def maps(case, directory, workers, coarse=False):
    """Figs 8-11 from one stability map."""
    wind = np.linspace(0.0, 60.0, 13 if coarse else 31) * FT
    length = np.linspace(1000.0, 8000.0, 8 if coarse else 15) * FT
    with concurrent.futures.ProcessPoolExecutor(workers) as pool:
        m = stability_map(case, wind_speed=wind, cable_length=length, executor=pool)
    m.save(directory / "map.npz")
    for number, kind, plane in ((8, "frequency", "longitudinal"), (9, "frequency", "lateral"),
                                (10, "stability", "longitudinal"), (11, "stability", "lateral")):
        fig = Figure(figsize=(7, 5), layout="constrained")
        m.plot(kind, plane, ax=fig.add_subplot(), lines=8)
        fig.savefig(directory / f"fig{number}_{plane}_{kind}.png", dpi=110)
    if case.body.gas is not None:
        for name in ("mass", "ballonet_fill"):
            fig = Figure(figsize=(7, 5), layout="constrained")
            m.plot_equilibrium(name, ax=fig.add_subplot(), lines=8)
            fig.savefig(directory / f"{name}.png", dpi=110)
    return m


def summary(m):
    """The numbers the paper-comparison page quotes."""
    ok = m.status != "failed"
    print(f"{m!r}")
    print(f"points with an equilibrium: {ok.sum()} of {ok.size}")
    for plane in m.planes:
        pm = m[plane]
        print(f"{plane}: spectral abscissa from {np.nanmin(pm.spectral_abscissa):.4g} to "
              f"{np.nanmax(pm.spectral_abscissa):.4g} 1/s; "
              + ", ".join(f"{v} {int(np.sum(pm.stability == v))}"
                          for v in ("stable", "neutral", "unstable")))
        for length in (2000, 4000, 6000):
            j = int(np.argmin(np.abs(m.coordinate("cable.length") - length * FT)))
            f = pm.frequency[:, j]
            u = m.coordinate("environment.wind_speed") / FT
            shown = ", ".join(f"{ui:.0f}: {fi:.4f}" for ui, fi in zip(u[::5], f[::5]))
            print(f"  L = {m.coordinate('cable.length')[j] / FT:.0f} ft, U [ft/s]: "
                  f"frequency [rad/s] {shown}")
    failures = m.failures()
    kinds = sorted({r.split(" at ")[0].split(":")[-1].strip() for _, r in failures})
    print("reasons without a result:", "; ".join(kinds))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("directory", nargs="?", help="output directory (default: a new "
                        "temporary directory)")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--case", default="delaurier1972", help="packaged case or file")
    parser.add_argument("--coarse", action="store_true", help="a 13 x 8 grid")
    args = parser.parse_args()
    directory = Path(args.directory or tempfile.mkdtemp(prefix="delaurier1972-"))
    directory.mkdir(parents=True, exist_ok=True)
    case = tc.load_case(args.case)
    figure_7(case, directory)
    summary(maps(case, directory, args.workers, args.coarse))
    print(f"figures written to {directory}")


if __name__ == "__main__":
    main()
