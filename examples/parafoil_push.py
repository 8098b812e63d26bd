"""The gliding parafoil's in-plane modes and a push on its payload, in the moving frame.

Two results:

* the longitudinal roots of ``parafoil_payload``'s lumped model (the nonlinear lumped-mass
  model linearised at its steady glide), 20 and 40 links extrapolated as N^-2: the two
  translations at zero, the phugoid, the canopy's swing above the payload, its rocking on
  the riser;
* ``parafoil-push.png``: 2 kN forward on the payload for half a second, flown by the
  nonlinear model (2 links, soft enough to integrate in about a minute) beside its
  linearisation: the riser's slope and the canopy's pitch swing and the glide recovers.

Usage::

    python examples/parafoil_push.py [OUTPUT_DIR]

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


def glide_roots(case):
    """The longitudinal roots in the upper half plane below 30 rad/s, 20/40 links
    extrapolated."""
    coarse, fine = (tc.FreeFlightModel(case, n, stretch=1e-7).eigenvalues() for n in (20, 40))
    slow = fine[(fine.imag >= 0) & (np.abs(fine) < 30.0)]
    return np.array([(4 * r - coarse[np.argmin(np.abs(coarse - r))]) / 3 for r in slow])


def push(case, t):
    """The nonlinear and the linearised responses to the push on the payload."""
    model = tc.free_nonlinear_system(case, 2, stretch=1e-3).model
    force = np.where(t <= 0.5, 2000.0, 0.0)
    nonlinear = model.simulate(t, inputs={"payload_F_x": force}, rtol=1e-4)
    k = model.input_names.index("payload_F_x")
    linear = ct.forced_response(model.linearize()[:, k], t, force)
    steady = model.outputs(model.steady_state())
    return model, nonlinear, linear, steady


def main(out):
    case = tc.load_case("parafoil_payload")
    for root in glide_roots(case):
        if abs(root) < 1e-6:
            print(f"root {abs(root):.1e} 1/s: a translation in the plane (rigid-body)")
        else:
            print(f"root {root.real:+.6f} {root.imag:+.6f}j 1/s   damping ratio "
                  f"{-root.real / abs(root):.3f}")
    t = np.linspace(0.0, 40.0, 161)
    model, nonlinear, linear, steady = push(case, t)
    fig = Figure(figsize=(7, 4.5))
    ax = fig.subplots()
    for name in ("payload_slope", "theta"):
        j = model.output_names.index(name)
        ax.plot(t, nonlinear.outputs[j] - steady[j], label=f"{name}, nonlinear")
        ax.plot(t, linear.outputs[j], "--", label=f"{name}, linearised")
        swing = np.abs(nonlinear.outputs[j] - steady[j])
        print(f"{name}: largest {swing.max():.4f} rad, after 35 s {swing[t > 35].max():.2e}")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("change [rad]")
    ax.set_title("parafoil_payload: 2 kN on the payload for 0.5 s")
    ax.legend()
    path = Path(out) / "parafoil-push.png"
    fig.savefig(path, dpi=110)
    print(f"figure: {path}")


if __name__ == "__main__":
    target = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp())
    target.mkdir(parents=True, exist_ok=True)
    main(target)
