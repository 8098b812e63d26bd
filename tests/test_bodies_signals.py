"""Each point body's own signals in the exact frequency response (paper's theory).

References: the paper's lumped model with the body's node (tethercs' string lumped model),
loaded and read at that node, extrapolated in N; and reciprocity where the system is
reciprocal (calm vacuum, attachment at the mass centre).
"""

import dataclasses
import math

import numpy as np
import pytest

import tethercs as tc
from tethercs.junctions import _normal

from systems import G0, vacuum_system

OMEGA = np.array([0.05, 0.2, 0.6])


def _lumped(model, plane, N, top_input):
    """(body -> body, body -> zeta_A or y_A, top force -> body) per unit normal force, from
    the paper's lumped model with the body's own signals at its node."""
    body, top_output = (("payload_F_y", "payload_y_cm"), "y_A") if plane == "lateral" else (
        ("payload_F_x", "payload_zeta"), "zeta_A")
    G = tc.lumped_ss(model, plane, N, inputs=[body[0], top_input],
                     outputs=[body[1], top_output], in_plane="delaurier")
    H = G(1j * OMEGA)
    scale = 1.0
    if plane == "longitudinal":  # payload_F_x loads the node by its normal component
        scale = math.sin(_normal(model.plane(plane).cable.equilibrium.bodies[0])[0])
    return np.array([H[0, 0] / scale, H[1, 0] / scale, H[0, 1]])


@pytest.mark.parametrize("plane, bound", [("lateral", 5e-8), ("longitudinal", 3e-7)])
def test_body_signals_meet_the_lumped_model_at_the_body_node(plane, bound):
    # 40, 80, 160 elements extrapolated twice (h^2, h^4): 6e-9 lateral, 5e-8 in the plane;
    # 160 elements alone 1e-4..5e-4
    sys = tc.load_case("delaurier1972_payload")
    model = tc.linearize(sys)
    if plane == "lateral":
        G = tc.transfer(model, plane, inputs=["payload_F_y", "F_y"],
                        outputs=["payload_y_cm", "y_A"])
        H = G(1j * OMEGA)
        exact, top = np.array([H[0, 0], H[1, 0], H[0, 1]]), "F_y"
    else:
        G = tc.transfer(model, plane, inputs=["payload_F_x", "F_x"],
                        outputs=["payload_zeta", "zeta_A"])
        nx = math.sin(_normal(model.plane(plane).cable.equilibrium.bodies[0])[0])
        H = G(1j * OMEGA)  # the lumped node is forced along its normal: F_n = F_x / n_x
        exact, top = np.array([H[0, 0] / nx, H[1, 0] / nx, H[0, 1]]), "F_x"
    lumped = [_lumped(model, plane, N, top) for N in (40, 80, 160)]
    once = [(4.0 * b - a) / 3.0 for a, b in zip(lumped[:-1], lumped[1:])]
    twice = (16.0 * once[1] - once[0]) / 15.0
    np.testing.assert_array_less(np.abs(twice / exact - 1.0), bound)


def test_components_and_order_of_the_body_signals():
    sys = tc.load_case("delaurier1972_payload")
    G = tc.transfer(sys, "longitudinal")
    assert G.input_labels[-2:] == ["payload_F_x", "payload_F_z"]
    assert G.output_labels[-3:] == ["payload_x_cm", "payload_z_cm", "payload_zeta"]
    assert G.output_labels[:2] == ["x_cm", "z_cm"]  # the top body's names unchanged
    angle = _normal(tc.linearize(sys).plane("longitudinal").cable.equilibrium.bodies[0])[0]
    n = np.array([math.sin(angle), -math.cos(angle)])
    H = G(0.1j)
    zeta = H[-1, -2:]
    np.testing.assert_allclose(H[-3, -2:], n[0] * zeta, rtol=1e-14)
    np.testing.assert_allclose(H[-2, -2:], n[1] * zeta, rtol=1e-14)
    np.testing.assert_allclose(zeta / n, zeta[0] / n[0], rtol=1e-12)  # the normal component
    # the order asked for is kept, and select shares the transfer
    G2 = tc.transfer(sys, "longitudinal", inputs=["payload_F_z", "M_y"],
                     outputs=["payload_zeta", "theta"])
    assert G2.input_labels == ["payload_F_z", "M_y"]
    assert G2.output_labels == ["payload_zeta", "theta"]
    i, o = G.input_labels, G.output_labels
    want = H[np.ix_([o.index("payload_zeta"), o.index("theta")],
                    [i.index("payload_F_z"), i.index("M_y")])]
    np.testing.assert_allclose(G2(0.1j), want, rtol=1e-12)
    np.testing.assert_allclose(G.select("payload_F_z", "theta")(0.1j),
                               want[1, 0], rtol=1e-12)
    H = tc.frequency_response(sys, OMEGA, "lateral", inputs="payload_F_y",
                              outputs=["y_A", "payload_y_cm"])
    assert H.input_labels == ["payload_F_y"] and H.output_labels == ["y_A", "payload_y_cm"]


def test_reciprocity_in_calm_vacuum():
    # calm vacuum, attachment at the mass centre: the system is conservative and reciprocal,
    # force at the body -> top displacement = force at the top -> body displacement
    sys = vacuum_system(500.0, 2000.0, 50.0, 0.2, inertia=(1e3, 1e3, 1e3, 0.0),
                         in_plane="delaurier")
    sys = dataclasses.replace(sys, cable=dataclasses.replace(
        sys.cable, bodies=(tc.PointBody(name="pod", position=200.0, mass=5.0),)))
    s = np.array([0.03j, 0.4j, 0.2 + 0.7j])
    # the cable integrated to 1e-10 (at the default 1e-8 the two sides differ by 8e-9)
    G = tc.transfer(sys, "lateral", inputs=["F_y", "pod_F_y"], outputs=["y_cm", "pod_y_cm"],
                    tolerance=1e-10)
    H = G(s)
    np.testing.assert_allclose(H[0, 1], H[1, 0], rtol=1e-9)
    G = tc.transfer(sys, "longitudinal", inputs=["F_x", "pod_F_x"],
                    outputs=["x_cm", "pod_x_cm"], tolerance=1e-10)
    H = G(s)
    np.testing.assert_allclose(H[0, 1], H[1, 0], rtol=1e-9)


def test_the_windy_case_is_not_reciprocal():
    # the top body's aerodynamic derivatives are not symmetric: no reciprocity to assert
    G = tc.transfer(tc.load_case("delaurier1972_payload"), "lateral",
                    inputs=["F_y", "payload_F_y"], outputs=["y_cm", "payload_y_cm"])
    H = G(0.2j)
    assert abs(H[0, 1] / H[1, 0] - 1.0) > 1e-2


def test_an_unknown_body_signal_lists_the_available_ones():
    sys = tc.load_case("delaurier1972_payload")
    with pytest.raises(tc.CaseError, match="payload_F_x, payload_F_z"):
        tc.transfer(sys, "longitudinal", inputs="pod_F_x")
    with pytest.raises(tc.CaseError, match="payload_y_cm"):
        tc.frequency_response(sys, OMEGA, "lateral", outputs="payload_z_cm")


def test_reciprocity_between_two_bodies_in_calm_vacuum():
    # the particular solution of the lower body reaches the upper one (a u + w), the upper
    # body's reaches the lower one only through the top (a u): both paths, one number
    sys = vacuum_system(500.0, 2000.0, 50.0, 0.2, inertia=(1e3, 1e3, 1e3, 0.0),
                        in_plane="delaurier")
    sys = dataclasses.replace(sys, cable=dataclasses.replace(
        sys.cable, bodies=(tc.PointBody(name="low", position=150.0, mass=5.0),
                           tc.PointBody(name="high", position=380.0, mass=8.0))))
    s = np.array([0.03j, 0.4j, 0.2 + 0.7j])
    for plane, f, y in (("lateral", "F_y", "y_cm"), ("longitudinal", "F_x", "x_cm")):
        G = tc.transfer(sys, plane, inputs=[f"low_{f}", f"high_{f}", f],
                        outputs=[f"low_{y}", f"high_{y}", y], tolerance=1e-10)
        H = G(s)
        for i, j in ((0, 1), (0, 2), (1, 2)):
            np.testing.assert_allclose(H[i, j], H[j, i], rtol=1e-9)


def test_point_and_rigid_bodies_together_laterally():
    # calm vacuum: every force or moment to its conjugate displacement or rotation and back,
    # through a point body and a rigid one (the paper's lateral theory), to 1e-9
    rigid = tc.RigidBody(name="hull", position=380.0, mass=8.0, buoyancy=30.0,
                         inertia=tc.Inertia(4.0, 6.0, 5.0, 0.5),
                         lower_attachment=tc.Point(0.1, 0.6),
                         upper_attachment=tc.Point(0.0, -0.5),
                         center_of_buoyancy=tc.Point(0.0, -0.2))
    sys = vacuum_system(500.0, 2000.0, 50.0, 0.2, inertia=(1e3, 1e3, 1e3, 0.0))
    sys = dataclasses.replace(sys, cable=dataclasses.replace(
        sys.cable, bodies=(tc.PointBody(name="pod", position=150.0, mass=5.0), rigid)))
    pairs = [("pod_F_y", "pod_y_cm"), ("hull_F_y", "hull_y_cm"), ("hull_M_x", "hull_phi"),
             ("hull_M_z", "hull_psi"), ("F_y", "y_cm"), ("M_z", "psi")]
    G = tc.transfer(sys, "lateral", inputs=[p[0] for p in pairs],
                    outputs=[p[1] for p in pairs], tolerance=1e-10)
    assert G.input_labels == [p[0] for p in pairs]
    H = G(np.array([0.03j, 0.4j, 0.2 + 0.7j]))
    np.testing.assert_allclose(H, np.swapaxes(H, 0, 1), rtol=1e-9, atol=1e-9 * np.abs(H).max())
    assert np.abs(H[1, 0]).min() > 1e-6 * np.abs(H).max()  # the bodies do move each other
