"""Fin and confluence-point design of the DeLaurier balloon for light winds.

Runs the specification examples/design_fins.toml (both fin sets' areas and arms and the
attachment point, for 5, 10 and 15 ft/s), prints the result and draws the roots before and
after. A sweep over wind speed then checks the design between and beyond its operating points.
The figures (design_roots.png, design_sweep.png) go to OUTPUT_DIR (created if missing), or to
a new temporary directory; with --docs to docs/_static, with the texts the documentation
includes.

Note: the objective is the least-damped mode over both planes and all points. The binding mode
is the lateral pendulum mode at 5 ft/s, whose real part improves from -0.00197 to -0.00229 1/s;
the longitudinal mode pays for it at every wind speed (-0.0040 -> -0.0024 1/s at 5 ft/s,
-0.0077 -> -0.0052 at 10, -0.0113 -> -0.0091 at 15) until the two are balanced. The script
prints these numbers after the result. To improve one plane without giving up the other,
design that plane alone (``planes = ["lateral"]``) and check the other afterwards.

Usage: python examples/design_fins.py [OUTPUT_DIR] [--docs]
"""

import argparse
import pathlib
import tempfile

import matplotlib
import numpy as np

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

import tethercs as tc  # noqa: E402
from tethercs.design import load_spec, optimize  # noqa: E402

HERE = pathlib.Path(__file__).parent
STATIC = HERE.parent / "docs" / "_static"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("directory", nargs="?", default=None,
                        help="output directory (default: a new temporary one)")
    parser.add_argument("--docs", action="store_true", help="write docs/_static files")
    args = parser.parse_args(argv)
    case = tc.load_case("delaurier1972")
    result = optimize(case, **load_spec(HERE / "design_fins.toml", case))
    print(result)
    print(trade_off(result))
    axes = result.plot()
    figure = axes[0].figure
    figure.tight_layout()
    check = sweep_figure(case, result.system)
    if args.docs:
        target = STATIC
        (STATIC / "design_example.txt").write_text(str(result) + "\n")
    else:
        target = pathlib.Path(args.directory or tempfile.mkdtemp(prefix="tethercs-design-"))
        target.mkdir(parents=True, exist_ok=True)
    figure.savefig(target / "design_roots.png", dpi=110)
    check.savefig(target / "design_sweep.png", dpi=110)
    print(f"figures in {target}")


def trade_off(result):
    """What each plane's dominant mode gained or lost, point by point (the minimax objective
    improves the binding mode and lets the others worsen until they bind too)."""
    lines = ["Re of the dominant root before -> after [1/s]:"]
    for (k, plane), after in result.roots_after.items():
        before = result.roots_before[k, plane].dominant.real
        wind = result.operating_points[k].get("environment.wind_speed", "case")
        verdict = "better" if after.dominant.real < before else "WORSE"
        lines.append(f"  {plane:12s} at {wind}: {before:.4g} -> {after.dominant.real:.4g} "
                     f"({verdict})")
    return "\n".join(lines)


def sweep_figure(original, designed):
    """Dominant real parts against wind speed, before and after the design (L = 4000 ft)."""
    winds = np.arange(3.0, 31.0, 1.0) * 0.3048
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    for case, style, label in ((original, "--", "paper's balloon"), (designed, "-", "designed")):
        result = tc.sweep(case, {"environment.wind_speed": winds}, progress=False)
        for ax, plane in zip(axes, tc.PLANES):
            ax.plot(winds / 0.3048, result[plane].root.real.ravel(), style, label=label)
    for ax, plane in zip(axes, tc.PLANES):
        ax.axvspan(5, 15, color="0.9", label="design points")
        ax.set(xlabel="wind speed [ft/s]", title=plane)
        ax.legend(fontsize="small")
    axes[0].set_ylabel("Re of the dominant root [1/s]")
    fig.tight_layout()
    return fig


if __name__ == "__main__":
    main()
