"""The tandem aerostat's lower hull in the lumped and nonlinear models.

Two results:

* ``tandem-hull-yaw.png``: the paper's lumped model (lateral, 40 elements) under a 100 N m
  yaw moment step on the lower hull (``lower_M_z``): the hull's yaw and side displacement and
  the top balloon's yaw, as python-control's ``step_response`` gives them;
* the nonlinear model (20 links, the hull a 6-DOF body between two links) released swinging
  at 0.5 m/s sideways: the hull's and the top balloon's largest side excursions, and the
  linearised model's slowest lateral root beside the exact one.

Usage::

    python examples/tandem_lumped.py [OUTPUT_DIR]

The figure goes to OUTPUT_DIR (created if missing), or to a new temporary directory.
"""

import sys
import tempfile
from pathlib import Path

import control as ct
import matplotlib

matplotlib.use("Agg")
from matplotlib.figure import Figure  # noqa: E402

import numpy as np  # noqa: E402

import tethercs as tc  # noqa: E402


def hull_yaw_step(sys, t):
    """Unit step response of the lateral lumped model to a yaw moment on the lower hull."""
    G = tc.lumped_ss(sys, "lateral", 40, inputs="lower_M_z",
                     outputs=["lower_psi", "lower_y_cm", "psi"])
    return ct.step_response(G, t)


def swing(sys, t):
    """The nonlinear model released swinging sideways: side excursions of both bodies."""
    model = tc.NonlinearModel(sys, 20)
    run = model.simulate(t, model.swinging_state(sideways=0.5))
    names = list(model.state_names)
    start = model.equilibrium().state
    side = {k: np.max(np.abs(run.states[names.index(k)] - start[names.index(k)]))
            for k in ("lower_cm_y", "cm_y")}
    return model, side


def main(directory=None):
    out = Path(directory) if directory else Path(tempfile.mkdtemp(prefix="tethercs-"))
    out.mkdir(parents=True, exist_ok=True)
    sys = tc.load_case("tandem_aerostat")
    t = np.linspace(0.0, 600.0, 601)
    step, moment = hull_yaw_step(sys, t), 100.0  # N m
    fig = Figure(figsize=(8.0, 6.0), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    for k, (ax, unit) in enumerate(zip(axes, ("rad", "m", "rad"))):
        ax.plot(step.time, moment * np.asarray(step.outputs).reshape(3, -1)[k])
        ax.set_ylabel(f"{step.output_labels[k]} [{unit}]")
        ax.grid(True, alpha=0.4)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle("tandem_aerostat: 100 N m yaw moment step on the lower hull")
    fig.savefig(out / "tandem-hull-yaw.png", dpi=110)
    model, side = swing(sys, np.linspace(0.0, 60.0, 121))
    exact = tc.roots(sys, "lateral").dominant
    eig = model.eigenvalues("lateral")
    nearest = eig[np.argmin(np.abs(eig - exact))]
    print(f"released at 0.5 m/s sideways: largest side excursions over 60 s, lower hull "
          f"{side['lower_cm_y']:.2f} m, top balloon {side['cm_y']:.2f} m")
    print(f"dominant lateral root: exact {exact:.5f} rad/s, nonlinear model linearised "
          f"(20 links) {nearest:.5f} rad/s")
    print(f"figure in {out}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else None)
