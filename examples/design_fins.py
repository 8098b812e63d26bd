"""Fin and confluence-point design of the DeLaurier balloon for light winds.

Runs the specification examples/design_fins.toml (both fin sets' areas and arms and the
attachment point, for 5, 10 and 15 ft/s), prints the result and draws the roots before and
after. With --docs it also writes the text and figure that the documentation includes.

Usage: python examples/design_fins.py [--docs]
"""

import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")

import tethercs as tc  # noqa: E402
from tethercs.design import load_spec, optimize  # noqa: E402

HERE = pathlib.Path(__file__).parent
STATIC = HERE.parent / "docs" / "_static"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--docs", action="store_true", help="write docs/_static files")
    args = parser.parse_args(argv)
    sys = tc.load_case("delaurier1972")
    result = optimize(sys, **load_spec(HERE / "design_fins.toml", sys))
    print(result)
    axes = result.plot()
    figure = axes[0].figure
    figure.tight_layout()
    if args.docs:
        (STATIC / "design_example.txt").write_text(str(result) + "\n")
        figure.savefig(STATIC / "design_roots.png", dpi=110)
    else:
        figure.savefig("design_roots.png", dpi=110)


if __name__ == "__main__":
    main()
