"""Large motions of the nonlinear lumped-mass model.

The packaged DeLaurier balloon released from a disturbed equilibrium, and under a side gust.

Usage: python examples/large_motions.py [OUTPUT_DIRECTORY] [--elements N] [--duration T]
(the figures go to a temporary directory by default; the numbers are printed).
"""

import argparse
import pathlib
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import tethercs as tc  # noqa: E402
from tethercs.nonlinear import NONLINEAR_INPUTS, NONLINEAR_OUTPUTS, NonlinearModel  # noqa: E402


def simulate(model, x0, duration, gust=None, points=600):
    """Outputs of ``model`` from ``x0`` over ``duration`` s; ``gust(t)`` gives the inputs.

    CVODES on the compiled equations, with the tolerances the model chooses by the links'
    stiffness (scipy's BDF on the absolute state, at rtol 1e-4, took 18 s for the release
    against 2.6 s, and its tolerance on the node positions was far looser than the links'
    stretch).
    """
    t = np.linspace(0.0, duration, points)
    inputs = None if gust is None else np.array([gust(s) for s in t]).T
    response = model.simulate(t, x0, inputs)
    return response.time, response.outputs.T


def disturbed(model, **velocities):
    x0 = model.equilibrium().state.copy()
    for name, value in velocities.items():
        x0[model.state_names.index(name)] = value
    return x0


def side_gust(amplitude=1.0, rise=20.0):
    index = NONLINEAR_INPUTS.index("v_gust")

    def inputs(t):
        u = np.zeros(len(NONLINEAR_INPUTS))
        u[index] = amplitude * 0.5 * (1.0 - np.cos(np.pi * min(t, rise) / rise))
        return u

    return inputs


def plot(t, outputs, names, title, path):
    fig, axes = plt.subplots(len(names), 1, sharex=True, figsize=(7, 2 * len(names)))
    for ax, name in zip(np.atleast_1d(axes), names):
        ax.plot(t, outputs[:, NONLINEAR_OUTPUTS.index(name)])
        ax.set_ylabel(name)
        ax.grid(True)
    np.atleast_1d(axes)[-1].set_xlabel("t [s]")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("directory", nargs="?", default=None)
    parser.add_argument("--elements", type=int, default=10)
    parser.add_argument("--duration", type=float, default=200.0)
    args = parser.parse_args(argv)
    out = pathlib.Path(args.directory or tempfile.mkdtemp(prefix="tethercs-large-motions-"))
    out.mkdir(parents=True, exist_ok=True)

    base = tc.load_case("delaurier1972")
    model = NonlinearModel(base, args.elements)
    t, y = simulate(model, disturbed(model, cm_vx=1.0, cm_vy=1.0), args.duration)
    plot(t, y, ["x_cm", "y_cm", "theta", "tension_A"], "DeLaurier balloon, released with "
         "1 m/s forward and sideways", out / "released.png")
    t, y = simulate(model, model.equilibrium().state, args.duration, side_gust())
    plot(t, y, ["y_cm", "psi", "phi", "cable_side_angle_top"], "DeLaurier balloon, 1 m/s "
         "side gust (20 s rise)", out / "side_gust.png")
    print(f"side gust: y_cm at {args.duration:g} s = "
          f"{y[-1, NONLINEAR_OUTPUTS.index('y_cm')]:.2f} m")

    print(f"figures in {out}")


if __name__ == "__main__":
    main()
