"""The exact frequency response with bodies along the cable: the coupled theory in the plane,
the paper's laterally (exact there), every input (gusts and the anchor's motion included).

References: the linearised nonlinear lumped-mass model (tethercs.NonlinearModel, validated on
its own against MoorDyn and the closed forms), forced and read at the body's node,
extrapolated in N; a body of nothing against the plain cable's response; reciprocity in calm
vacuum. (The rigid body's own signals: tests/test_bodies_exact.py, against the double
pendulum's Lagrangian.)
"""

import dataclasses

import numpy as np
import pytest

import tethercs as tc
from tethercs.signals import NONLINEAR_INPUTS, NONLINEAR_OUTPUTS

from systems import vacuum_system

OMEGA = np.array([0.05, 0.2, 0.6])
SIGNALS = {  # the drogue's force columns first, the drogue's displacements first
    "longitudinal": (["drogue_F_x", "drogue_F_z", "F_x", "u_gust", "w_gust", "x_anchor"],
                     ["drogue_x_cm", "drogue_z_cm", "x_cm", "theta"]),
    "lateral": (["drogue_F_y", "F_y", "v_gust", "y_anchor"], ["drogue_y_cm", "y_cm", "psi"]),
}


def windy_payload():
    """A drag body halfway up the windy 300 m cable, kinking it (as test_bodies_nonlinear)."""
    s = tc.load_case("windy300").replace("environment.wind_speed", 5.5)
    body = tc.PointBody(name="drogue", position=150.0, mass=5.0, drag_area=3.0,
                        added_mass=2.0, buoyancy=10.0)
    return s.replace("cable.bodies", (body,))


class _Pushed(tc.NonlinearModel):
    """The nonlinear model with an external force on the point body along the cable."""

    push = np.zeros(3)

    def _point_loads(self, depth, velocity, u):
        return super()._point_loads(depth, velocity, u) + self.push


def _lumped_response(sys, N, plane):
    """SIGNALS of the linearised nonlinear model (links stretching 1e-7) at 1j OMEGA: the
    body's force columns by central differences of the state derivative (exact: it is
    linear in the force), the others from the linearisation."""
    inputs, outputs = SIGNALS[plane]
    model = _Pushed(sys, N, stretch=1e-7)
    ss, eq = model.linearize(), model.equilibrium()
    keep = model.plane_states(plane)
    pushes = [n for n in inputs if n.startswith("drogue_")]
    columns = []
    for name in pushes:
        model.push = np.eye(3)["xyz".index(name[-1])]
        plus = model.derivative(eq.state, eq.inputs)
        model.push = -model.push
        columns.append(0.5 * (plus - model.derivative(eq.state, eq.inputs))[keep])
    model.push = np.zeros(3)
    B = np.column_stack(columns + [np.asarray(ss.B)[keep, NONLINEAR_INPUTS.index(n)]
                                   for n in inputs[len(pushes):]])
    names = [model.state_names[i] for i in keep]
    node = model.body_nodes[0] + 1
    reads = [n for n in outputs if n.startswith("drogue_")]
    C = np.zeros((len(outputs), keep.size))
    for row, name in enumerate(reads):
        C[row, names.index(f"{name[-4]}_{node}")] = 1.0
    C[len(reads):] = np.asarray(ss.C)[[NONLINEAR_OUTPUTS.index(n)
                                       for n in outputs[len(reads):]]][:, keep]
    A = np.asarray(ss.A)[np.ix_(keep, keep)]
    return np.array([C @ np.linalg.solve(1j * w * np.eye(keep.size) - A, B) for w in OMEGA])


@pytest.mark.parametrize("plane", tc.PLANES)
def test_response_meets_the_linearised_nonlinear_model_at_the_body(plane):
    # 32 and 64 links extrapolated as N^-2. In the plane (the coupled theory) 3e-7 on most
    # entries, 7e-6 at most (the body's vertical response to its vertical force and to
    # w_gust: the links' stretch, ten times larger with stretch 1e-6); laterally (the
    # paper's theory, exact there) 7e-7. 64 links alone 1e-6..1e-4. The gusts load the
    # cable, the drogue's drag and the top body; the anchor's motion the cable's foot.
    sys = windy_payload()
    inputs, outputs = SIGNALS[plane]
    G = tc.transfer(sys, plane, inputs=inputs, outputs=outputs, in_plane="coupled")
    exact = np.moveaxis(G(1j * OMEGA), -1, 0)
    coarse, fine = (_lumped_response(sys, N, plane) for N in (32, 64))
    error = np.abs((4.0 * fine - coarse) / 3.0 / exact - 1.0)
    assert error.max() < 2e-5, error.max()
    assert np.median(error) < 1e-6
    assert np.abs(fine / exact - 1.0).max() > 10 * error.max()  # the extrapolation matters


def test_body_of_nothing_reproduces_the_plain_response():
    # the same tension profile, a junction that transfers the state unchanged: every top
    # signal (gusts and the anchor's motion included) to 1e-9 (measured 2e-10: the cut moves
    # the sections' Magnus points)
    sys = tc.load_case("windy300")
    ghost = sys.replace("cable.bodies", (tc.PointBody(name="ghost", position=120.0),))
    s = np.array([0.05j, 0.3j, 0.1 + 0.8j, 2j])
    plain = tc.transfer(sys, "longitudinal", in_plane="coupled")
    # the winch has no response through bodies along the cable yet
    plain = plain.select([n for n in plain.input_labels if n != "winch_l"],
                         [n for n in plain.output_labels if n != "tension_anchor"])
    G = tc.transfer(ghost, "longitudinal", in_plane="coupled", inputs=plain.input_labels,
                    outputs=plain.output_labels)
    H0, H1 = plain(s), G(s)
    scale = np.abs(H0).max(axis=-1, keepdims=True)
    assert np.all(np.abs(H1 - H0) <= 1e-9 * scale)


def _vacuum_with_bodies(*bodies):
    sys = vacuum_system(500.0, 2000.0, 50.0, 0.2, inertia=(1e3, 1e3, 1e3, 0.0))
    return dataclasses.replace(sys, cable=dataclasses.replace(sys.cable, bodies=bodies))


def test_reciprocity_in_calm_vacuum():
    # conservative: each force to the other's conjugate displacement, both ways, to 1e-9
    # (a heavy cable in vacuum, straight, with a point body and a rigid one along it)
    rigid = tc.RigidBody(name="hull", position=380.0, mass=8.0, buoyancy=30.0,
                         inertia=tc.Inertia(4.0, 6.0, 5.0, 0.0),
                         lower_attachment=tc.Point(0.1, 0.6),
                         upper_attachment=tc.Point(0.0, -0.5),
                         center_of_buoyancy=tc.Point(0.0, -0.2))
    sys = _vacuum_with_bodies(tc.PointBody(name="pod", position=150.0, mass=5.0), rigid)
    pairs = [("pod_F_x", "pod_x_cm"), ("pod_F_z", "pod_z_cm"), ("hull_F_x", "hull_x_cm"),
             ("hull_M_y", "hull_theta"), ("F_z", "z_cm"), ("M_y", "theta")]
    G = tc.transfer(sys, "longitudinal", inputs=[p[0] for p in pairs],
                    outputs=[p[1] for p in pairs], in_plane="coupled")
    H = G(np.array([0.03j, 0.4j, 0.2 + 0.7j]))
    np.testing.assert_allclose(H, np.swapaxes(H, 0, 1), rtol=1e-9, atol=1e-9 * np.abs(H).max())


def test_the_windy_case_is_not_reciprocal():
    # the wind's loads on the cable are not symmetric: the two differ by 2e-3, far above the
    # 1e-9 the reciprocity above is held to
    G = tc.transfer(windy_payload(), "longitudinal", inputs=["F_x", "drogue_F_x"],
                    outputs=["x_cm", "drogue_x_cm"], in_plane="coupled")
    H = G(0.2j)
    assert abs(H[0, 1] / H[1, 0] - 1.0) > 1e-3


def test_signals_and_selection():
    sys = tc.load_case("tandem_aerostat")
    rigid = next(b.name for b in sys.cable.bodies if b.is_rigid)
    G = tc.transfer(sys, "longitudinal")
    assert G.input_labels[:7] == ["u_gust", "w_gust", "F_x", "F_z", "M_y", "x_anchor",
                                  "delta_e"]
    assert [f"{rigid}_F_x", f"{rigid}_F_z", f"{rigid}_M_y"] == G.input_labels[-3:]
    assert G.output_labels[-3:] == [f"{rigid}_x_cm", f"{rigid}_z_cm", f"{rigid}_theta"]
    H = G(np.array([0.1j, 0.05 + 0.3j]))
    sub = G.select([f"{rigid}_M_y", "u_gust"], ["theta", f"{rigid}_z_cm"])
    assert sub.input_labels == [f"{rigid}_M_y", "u_gust"]
    i, o = G.input_labels, G.output_labels
    want = H[np.ix_([o.index("theta"), o.index(f"{rigid}_z_cm")],
                    [i.index(f"{rigid}_M_y"), i.index("u_gust")])]
    np.testing.assert_allclose(sub(np.array([0.1j, 0.05 + 0.3j])), want, rtol=1e-12)
    frd = tc.frequency_response(sys, OMEGA, "longitudinal", inputs=f"{rigid}_F_x",
                                outputs=[f"{rigid}_x_cm", "x_cm"])
    assert frd.input_labels == [f"{rigid}_F_x"] and frd.output_labels[0] == f"{rigid}_x_cm"
    with pytest.raises(tc.CaseError, match=f"{rigid}_M_y"):
        tc.transfer(sys, "longitudinal", inputs="nobody_F_x")


def test_papers_theory_meets_the_coupled_one_on_a_nearly_straight_cable():
    # the paper's in-plane response with a body (its forces, the gust on it, the anchor) has
    # no independent lumped model here; where the cable turns by 0.18 deg and the body kinks
    # it by 0.01 deg the two theories differ by the turn's square: 1e-5 measured (4x the turn
    # at 2 m/s: 1.6e-4). Only the normal motions: a force along the cable, and the vertical
    # gust on a nearly vertical cable, load the tangential motion the paper's theory leaves
    # out (there the two differ by tens of percent)
    sys = tc.load_case("windy300").replace("environment.wind_speed", 1.0)
    sys = sys.replace("cable.bodies", (tc.PointBody(name="drogue", position=150.0, mass=0.5,
                                                    drag_area=0.3, buoyancy=3.0),))
    inputs = ["drogue_F_x", "F_x", "u_gust", "x_anchor"]
    outputs = ["drogue_x_cm", "drogue_zeta", "x_cm", "theta"]
    s = np.array([0.05j, 0.2j, 0.6j])
    paper, coupled = (tc.transfer(sys, "longitudinal", inputs=inputs, outputs=outputs,
                                  in_plane=theory)(s) for theory in ("delaurier", "coupled"))
    np.testing.assert_allclose(paper, coupled, rtol=1e-4)


def test_bode_of_a_body_signal_names_its_units(capsys, tmp_path):
    from cli_helpers import run

    path = tmp_path / "bode.png"
    code, out, _ = run(capsys, "bode", "tandem_aerostat", "--plane", "longitudinal", "--input",
                       "lower_M_y", "--output", "lower_theta", "--omega", "1e-2:1:20", "-o",
                       str(path))
    assert code == 0 and "rad per N m" in out
    line = next(line for line in out.splitlines() if line.startswith("gain at 0.01 rad/s"))
    gain = abs(tc.transfer(tc.load_case("tandem_aerostat"), "longitudinal",
                           inputs="lower_M_y", outputs="lower_theta")(0.01j))
    assert float(line.split(":")[1].split()[0]) == pytest.approx(gain, rel=1e-5)


def test_turbulence_with_bodies_has_the_top_tension_only():
    # a body's loads along the cable change the fluctuating tension below it: the anchor's is
    # not the top's, so it is not reported (the gust responses take the body)
    r = tc.turbulence_response(tc.load_case("delaurier1972_payload"),
                               tc.gust_spectrum(tc.load_case("delaurier1972_payload")),
                               outputs=["tension_A", "psi"])
    assert set(r.tension) == {"top"} and r.tension["top"]["rms"] > 0
