"""The in-plane model option: case files, keywords, and consumers that support only the paper's
theory so far. The coupled model itself is checked in tests/test_coupled.py."""

import numpy as np
import pytest

import tethercs as tc
from tethercs.coupled import CoupledCharacteristicFunction


def test_case_files_accept_the_coupled_model(delaurier, tmp_path):
    coupled = delaurier.replace("analysis.in_plane", "coupled")
    path = tmp_path / "coupled.toml"
    tc.save_case(coupled, path)
    assert tc.load_case(path).analysis.in_plane == "coupled"
    with pytest.raises(tc.CaseError, match="analysis.in_plane"):
        delaurier.replace("analysis.in_plane", "curved")


def test_keyword_and_case_option_select_the_same_function(delaurier):
    by_case = tc.characteristic(delaurier.replace("analysis.in_plane", "coupled"),
                                "longitudinal", tolerance=1e-6)
    by_keyword = tc.characteristic(delaurier, "longitudinal", tolerance=1e-6,
                                   in_plane="coupled")
    assert isinstance(by_case, CoupledCharacteristicFunction)
    assert isinstance(by_keyword, CoupledCharacteristicFunction)
    s = np.array([-0.01 + 0.02j, 0.3j])
    np.testing.assert_array_equal(by_case(s), by_keyword(s))
    # The lateral plane has no curvature coupling: the same function either way.
    lateral = tc.characteristic(delaurier, "lateral", in_plane="coupled")
    assert type(lateral) is tc.CharacteristicFunction
    with pytest.raises(tc.CaseError, match="in_plane"):
        tc.characteristic(delaurier, "longitudinal", in_plane="straight")


def test_roots_of_the_coupled_model_are_certified_and_move(delaurier):
    paper = tc.roots(delaurier, "longitudinal").dominant
    coupled = tc.roots(delaurier, "longitudinal", in_plane="coupled")
    assert coupled.certified and coupled.convergence.met
    assert isinstance(coupled.function, CoupledCharacteristicFunction)
    # The paper's case turns 18 deg: the coupling changes the pendulum mode's damping by
    # about 13 % (tests/test_coupled.py checks the coupled model against the nonlinear one).
    assert abs(coupled.dominant - paper) > 1e-3 * abs(paper)
    assert coupled.dominant.real < paper.real
    tracked, ok = tc.track_root(delaurier, "longitudinal", coupled.dominant, in_plane="coupled")
    assert ok and abs(tracked - coupled.dominant) < 1e-8 * abs(tracked)


def test_lateral_consumers_still_work_with_the_coupled_option(delaurier):
    coupled = delaurier.replace("analysis.in_plane", "coupled")
    H = tc.frequency_response(coupled, [0.01, 0.1], "lateral")
    reference = tc.frequency_response(delaurier, [0.01, 0.1], "lateral")
    np.testing.assert_array_equal(H.frdata, reference.frdata)


def test_coupled_roots_outside_the_paper_region_are_found(delaurier):
    """C_mq = +0.5 at 4 m/s: the paper's theory has its pitch mode growing at 0.047/s, the
    coupled model (and the independent nonlinear model) at twice that, beyond the default
    region sized from the paper's body modes. The region is widened to hold it."""
    from tethercs.nonlinear import extrapolated_roots

    unstable = delaurier.replace({"environment.wind_speed": 4.0, "body.derivatives.C_mq": 0.5})
    paper = tc.roots(unstable, "longitudinal")
    coupled = tc.roots(unstable, "longitudinal", in_plane="coupled")
    assert coupled.certified and coupled.region[1] > paper.region[1]
    pitch = coupled.dominant
    assert pitch.real > paper.region[1]  # outside the paper's default region
    nonlinear, _ = extrapolated_roots(unstable, "longitudinal", [pitch], elements=(16, 32))
    # Richardson from 16 and 32 links is good to a few 1e-4 here (the links' second-order
    # error on a 4000 ft cable); the paper's theory is off by a factor of two.
    assert abs(nonlinear[0] - pitch) < 5e-4 * abs(pitch)
    assert abs(paper.dominant - pitch) > 0.1 * abs(pitch)


def test_coupled_frequency_response_has_every_longitudinal_signal(delaurier):
    coupled = delaurier.replace("analysis.in_plane", "coupled")
    H = tc.frequency_response(coupled, [0.01, 0.1], "longitudinal")
    paper = tc.frequency_response(delaurier, [0.01, 0.1], "longitudinal")
    assert H.input_labels == paper.input_labels and H.output_labels == paper.output_labels
    # the coupling moves the responses on this 18 deg turn (tests/test_coupled_response.py
    # checks them against the nonlinear model)
    assert np.abs(H.frdata - paper.frdata).max() > 1e-3 * np.abs(paper.frdata).max()


@pytest.mark.parametrize("wind_speed", [5.5, 9.2])
def test_coupled_frequency_response_agrees_with_the_nonlinear_model(wind_speed):
    """Body loads to body motion on the curved 300 m cable (4.9 and 12.4 deg turns), against
    the linearised nonlinear lumped-mass model extrapolated from 16 and 32 links."""
    import control as ct
    from systems import windy_balloon

    from tethercs.nonlinear import NonlinearModel

    sys = windy_balloon(wind_speed)
    omega = np.array([0.05, 0.3, 1.0, 2.0])
    pairs = [("F_z", "theta"), ("F_x", "x_cm"), ("M_y", "zeta_A")]
    lumped = {n: NonlinearModel(sys, n).linearize() for n in (16, 32)}
    coupled = tc.frequency_response(sys.replace("analysis.in_plane", "coupled"), omega,
                                    "longitudinal", inputs=[p[0] for p in pairs],
                                    outputs=[p[1] for p in pairs])
    paper = tc.frequency_response(sys.replace("analysis.in_plane", "delaurier"), omega,
                                  "longitudinal", inputs=[p[0] for p in pairs],
                                  outputs=[p[1] for p in pairs])
    for k, (u, y) in enumerate(pairs):
        h16, h32 = (ct.frequency_response(lumped[n][y, u], omega).complex.ravel()
                    for n in (16, 32))
        reference = (4 * h32 - h16) / 3  # the links' error is second order
        error = np.abs(coupled.complex[k, k] - reference) / np.abs(reference)
        # Measured 7e-7 .. 1.1e-4, the residual of the extrapolation (h32 itself differs by
        # up to 4e-3 at 2 rad/s); the paper's theory misses by 1e-3 .. 0.86.
        assert error.max() < 3e-4, (u, y, error)
        paper_error = np.abs(paper.complex[k, k] - reference) / np.abs(reference)
        assert paper_error.max() > 5 * error.max()


def test_coupled_lumped_model_converges_to_the_exact_coupled_response():
    """lumped_ss with the coupled model (the linearised nonlinear model's longitudinal plane):
    second-order convergence to the exact coupled transfer, and the plane's signal names."""
    import control as ct
    from systems import windy_balloon

    sys = windy_balloon(5.5).replace("analysis.in_plane", "coupled")
    omega = np.array([0.05, 0.3, 1.0])
    exact = tc.frequency_response(sys, omega, "longitudinal", inputs="F_z",
                                  outputs="theta").complex.ravel()
    models = {n: tc.lumped_ss(sys, "longitudinal", elements=n) for n in (8, 16, 32)}
    assert models[16].input_labels == ["u_gust", "w_gust", "F_x", "F_z", "M_y", "x_anchor",
                                          "delta_e", "winch_l"]
    assert {"tension_A", "tension_anchor"} <= set(models[16].output_labels)
    errors = [np.abs(ct.frequency_response(models[n]["theta", "F_z"], omega).complex.ravel()
                     - exact) / np.abs(exact) for n in (8, 16, 32)]
    ratios = errors[1] / errors[2]
    assert np.all((3.5 < ratios) & (ratios < 4.5)), ratios  # second order in 1/N
    assert errors[2].max() < 1e-3


def test_coupled_lumped_model_is_laid_out_as_the_papers():
    # positions, then their rates named <position>_dot, so static_state reads it: released from
    # rest with the body pitched, no cable node accelerates (to rounding of link stiffnesses
    # about 1e5 times the slow ones)
    from tethercs.lumped import static_state

    sys = tc.load_case("windy300").replace("analysis.in_plane", "coupled")
    G = tc.lumped_ss(sys, "longitudinal", elements=10)
    size = G.nstates // 2
    assert G.state_labels[size:] == [f"{n}_dot" for n in G.state_labels[:size]]
    assert G.state_labels[:2] == ["x_1", "z_1"] and G.state_labels[size - 1] == "theta"
    x = static_state(G, theta=0.01)
    acceleration = (G.A @ x)[size:]
    assert np.abs(acceleration[:18]).max() < 1e-9 * np.abs(G.A).max()
    assert abs(acceleration[-1]) > 1e-3  # the pitched body itself is not at rest
    with pytest.raises(tc.CaseError, match="theta"):
        static_state(G, zeta_A=1.0)
