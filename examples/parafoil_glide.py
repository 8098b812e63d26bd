"""A cargo parafoil and its payload gliding: the exact roots and responses of both planes.

The packaged ``parafoil_payload`` case flies a glide path (the canopy's lift inclines the
steady stream). This prints its steady glide and the certified roots of the plane of the
path and of the plane across it, names the modes (the phugoid, the canopy and riser swinging
about the heavy payload, the riser's string mode, the payload's sideways pendulum), and draws
``parafoil-bode.png``: the payload's fore-aft and sideways motion under a force on it.

Usage::

    python examples/parafoil_glide.py [OUTPUT_DIR]

The figure goes to OUTPUT_DIR (created if missing), or to a new temporary directory.
"""

import math
import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
from matplotlib.figure import Figure  # noqa: E402

import numpy as np  # noqa: E402

import tethercs as tc  # noqa: E402


def main(out):
    sys_ = tc.load_case("parafoil_payload")
    eq = sys_.equilibrium()
    print(eq, "\n")
    print(f"glide ratio {-1 / math.tan(eq.path_angle):.2f}; Lanchester's phugoid "
          f"sqrt(2) g/V = {math.sqrt(2) * 9.80665 / eq.stream_speed:.3f} rad/s\n")
    for plane in ("longitudinal", "lateral"):
        rs = tc.roots(sys_, plane)
        print(rs, "\n")
    omega = np.logspace(-1.5, 2.5, 400)
    fig = Figure(figsize=(7, 6))
    gain, phase = fig.subplots(2, 1, sharex=True)
    for plane, signal in (("longitudinal", "x"), ("lateral", "y")):
        H = tc.frequency_response(sys_, omega, plane, inputs=[f"payload_F_{signal}"],
                                  outputs=[f"payload_{signal}_cm"])
        response = H.frdata[0, 0]
        gain.loglog(omega, np.abs(response), label=f"payload_{signal}_cm / payload_F_{signal}")
        phase.semilogx(omega, np.degrees(np.unwrap(np.angle(response))))
    gain.set_ylabel("gain [m/N]")
    gain.legend()
    phase.set_ylabel("phase [deg]")
    phase.set_xlabel("omega [rad/s]")
    fig.suptitle("parafoil_payload: the payload under a force on it (exact)")
    path = out / "parafoil-bode.png"
    fig.savefig(path)
    print(f"written {path}")


if __name__ == "__main__":
    target = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp())
    target.mkdir(parents=True, exist_ok=True)
    main(target)
