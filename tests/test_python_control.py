"""python-control on tethercs objects: control.linearize and input_output_response on the
nonlinear system, against independent linearisations."""

import dataclasses

import control
import numpy as np
import pytest

import tethercs as tc
from tethercs.nonlinear import NONLINEAR_OUTPUTS


def calm_density_coupled(sys):
    """The case in air of constant density, with the curvature-coupled in-plane theory: the
    linear theory then models what the nonlinear model does (no density gradient)."""
    return dataclasses.replace(
        sys, environment=dataclasses.replace(sys.environment, fluid="constant", density=1.1),
        analysis=dataclasses.replace(sys.analysis, in_plane="coupled"))


def slow_eigenvalues(a, keep, limit=1.0):
    lam = np.linalg.eigvals(a[np.ix_(keep, keep)])
    return np.sort_complex(lam[(np.abs(lam) < limit) & (lam.imag > 1e-6)])


@pytest.fixture(scope="module")
def nl20(delaurier):
    return tc.nonlinear_system(delaurier, elements=20)


def test_the_system_carries_its_equilibrium(nl20):
    assert isinstance(nl20, control.NonlinearIOSystem)
    assert nl20.x_eq.shape == (nl20.nstates,) and np.all(nl20.u_eq == 0.0)
    # x_eq is a static equilibrium: the rates left are Newton's stopping force (the round-off
    # floor of the stiff links, ~1e-5 N here) over node masses of ~17 kg (measured 1.0e-6
    # m/s^2); against g, a millionth
    assert np.max(np.abs(nl20.dynamics(0.0, nl20.x_eq, nl20.u_eq))) < 1e-5
    assert np.max(np.abs(nl20.output(0.0, nl20.x_eq, nl20.u_eq))) < 1e-9


def test_control_linearize_is_the_exact_jacobian(nl20):
    # Independent formulation: central differences on the numpy equations with steps sized to
    # the links' stretch (NonlinearModel.linearize), against the CasADi Jacobian of the
    # compiled equations that control.linearize now reaches. They agree to the differences'
    # round-off, 1e-6 of each matrix's largest entry (measured 1.2e-6 on A, 1.2e-6 on C
    # whose tension row is the links' axial stiffness), and on the slow roots to 1e-5
    # (measured 2.6e-6 on the pendulum mode, whose small geometric stiffness the differences'
    # round-off on the axial stiffness disturbs most).
    ours = control.linearize(nl20, nl20.x_eq, nl20.u_eq)
    reference = nl20.model.linearize()
    for name in "ABCD":
        exact, differences = getattr(ours, name), getattr(reference, name)
        assert np.max(np.abs(exact - differences)) <= 1e-5 * np.max(np.abs(differences))
    assert list(ours.state_labels) == list(nl20.state_labels)
    assert list(ours.output_labels) == list(NONLINEAR_OUTPUTS)
    for plane in ("longitudinal", "lateral"):
        keep = nl20.model.plane_states(plane)
        exact, differences = slow_eigenvalues(ours.A, keep), slow_eigenvalues(reference.A, keep)
        assert exact.size == differences.size > 0
        assert np.max(np.abs(exact - differences) / np.abs(differences)) < 1e-5


def test_the_pendulum_mode_survives_any_eps(nl20):
    # The failure: python-control's forward differences moved the 20-link pendulum
    # root to -0.016717+0.017000j (eps 1e-6) or lost it (eps 1e-4); the model's own root is
    # -0.016458+0.018551j. eps is now ignored: no differences are taken.
    keep = nl20.model.plane_states("longitudinal")
    for eps in (1e-6, 1e-4):
        lam = slow_eigenvalues(control.linearize(nl20, nl20.x_eq, nl20.u_eq, eps=eps).A, keep)
        pendulum = lam[np.argmin(np.abs(lam - (-0.016458 + 0.018551j)))]
        assert pendulum == pytest.approx(-0.016458 + 0.018551j, abs=2e-6)


def test_linearize_accepts_an_operating_point_and_defaults_to_the_equilibrium(nl20):
    op = control.find_operating_point(nl20, nl20.x_eq, nl20.u_eq)
    a_op = control.linearize(nl20, op).A
    a_default = nl20.linearize().A
    assert np.max(np.abs(a_op - a_default)) < 1e-6 * np.max(np.abs(a_default))
    named = control.linearize(nl20, nl20.x_eq, name="plant", copy_names=False)
    assert named.name == "plant"
    copied = control.linearize(nl20, nl20.x_eq, copy_names=True)
    assert copied.name == nl20.name + "$linearized"


def test_linearised_roots_converge_to_the_exact_roots(delaurier):
    # Second reference: the exact linear theory (tc.roots). In constant-density air, with the
    # curvature-coupled in-plane theory, the lumped model's roots converge to it as N^-2
    # (measured errors 8.1e-4 and 2.0e-4 at N = 16 and 32 on the pendulum mode); the Richardson
    # extrapolation of N = 16, 32 must land within 2e-5 (relative).
    case = calm_density_coupled(delaurier)
    for plane in ("longitudinal", "lateral"):
        exact = tc.roots(case, plane).dominant
        found = []
        for n in (16, 32):
            nl = tc.nonlinear_system(case, elements=n)
            lam = np.linalg.eigvals(control.linearize(nl, nl.x_eq, nl.u_eq).A)
            found.append(lam[np.argmin(np.abs(lam - exact))])
        extrapolated = (4.0 * found[1] - found[0]) / 3.0
        assert abs(found[1] - exact) < abs(found[0] - exact)
        assert abs(extrapolated - exact) < 2e-5 * abs(exact)


def test_the_lateral_roots_agree_with_the_lumped_state_space(delaurier):
    # Third reference: tc.lumped_ss, the lumped form of the linear theory (not derived from the
    # nonlinear model). Same N, two discretisations of one continuum: both within their O(N^-2)
    # error of each other (measured 2.6e-4 relative at N = 16).
    case = calm_density_coupled(delaurier)
    nl = tc.nonlinear_system(case, elements=16)
    keep = nl.model.plane_states("lateral")
    lam = slow_eigenvalues(control.linearize(nl, nl.x_eq).A, keep)
    lumped = np.linalg.eigvals(tc.lumped_ss(case, "lateral", elements=16).A)
    dominant = lumped[np.argmax(lumped.real + 1e-9 * lumped.imag)]
    nearest = lam[np.argmin(np.abs(lam - dominant))]
    assert abs(nearest - dominant) < 1e-3 * abs(dominant)


def test_a_state_far_from_physical_is_a_clear_error(nl20):
    # python-control's default X0 = 0 puts every node at the anchor
    t = np.linspace(0.0, 1.0, 3)
    with pytest.raises(tc.TethercsError, match=r"zero length.*X0=nl\.x_eq"):
        control.input_output_response(nl20, t, 0.0)
    with pytest.raises(tc.TethercsError, match="not finite"):
        nl20.dynamics(0.0, np.full(nl20.nstates, np.nan), nl20.u_eq)
    stretched = nl20.x_eq.copy()
    stretched[nl20.state_labels.index("z_1")] -= 1.0  # 1 m in a 61 m link: strain 1.6e-2
    with pytest.raises(tc.TethercsError, match="stretched"):
        control.linearize(nl20, stretched, nl20.u_eq)
    tumbled = nl20.x_eq.copy()
    tumbled[nl20.state_labels.index("theta")] = np.pi / 2
    with pytest.raises(tc.TethercsError, match="pitch"):
        nl20.output(0.0, tumbled, nl20.u_eq)


def test_input_output_response_from_the_equilibrium_stays_there(nl20):
    t = np.linspace(0.0, 2.0, 5)
    resp = control.input_output_response(nl20, t, 0.0, X0=nl20.x_eq, solve_ivp_method="BDF",
                                         solve_ivp_kwargs=nl20.model.solver_options())
    k = list(resp.output_labels).index("tension_A")
    # the static residual left by Newton (1e-9 of the top tension) drives a drift of
    # well under a newton in 2 s
    assert np.max(np.abs(resp.outputs[k])) < 1.0


def test_margins_of_a_pid_loop_around_the_lumped_model(delaurier):
    # python-control's stability_margins on a StateSpace loop goes through a transfer function
    # of degree ~85 here, which overflows (measured gm 0.922, pm 5.6 deg, sm 0.992 for this
    # loop); the documented remedies must agree with the exact FRD: the lumped model's own
    # FRD, and a 10-state balanced truncation. Exact loop: gm inf, pm 26.344 deg, sm 0.4151;
    # the 40-element model's discretisation error is 2e-4 of the phase margin.
    import control as ct

    s = ct.tf("s")
    pid = 1e6 * (1 + 1 / (50 * s) + 10 * s / (1 + s))
    omega = np.logspace(-3, 1, 1000)
    exact = ct.stability_margins(ct.series(tc.frequency_response(
        delaurier, omega, "longitudinal", inputs="M_y", outputs="theta"), pid))
    G = tc.lumped_ss(delaurier, "longitudinal", elements=40, inputs="M_y", outputs="theta")
    lumped_frd = ct.stability_margins(ct.series(ct.frequency_response(G, omega), pid))
    reduced = tc.balanced_truncation(G, 10)
    truncated = ct.stability_margins(ct.series(reduced.system, ct.ss(pid)))
    assert exact[0] == np.inf and exact[1] == pytest.approx(26.344, abs=0.01)
    for margins in (lumped_frd, truncated):
        assert margins[1] == pytest.approx(exact[1], rel=1e-3)  # phase margin
        assert margins[2] == pytest.approx(exact[2], rel=1e-3)  # stability margin
        assert margins[4] == pytest.approx(exact[4], rel=1e-3)  # crossover frequency
    # the truncation's phase crossover is beyond the grid, with a gain margin above 1000
    assert lumped_frd[0] == np.inf and truncated[0] > 1e3


def test_frequency_response_takes_the_plane_in_either_place(delaurier):
    omega = np.logspace(-3, 0, 7)
    usual = tc.frequency_response(delaurier, omega, "lateral", inputs="F_y", outputs="y_A")
    plane_first = tc.frequency_response(delaurier, "lateral", omega, inputs="F_y",
                                        outputs="y_A")
    assert np.array_equal(usual.frdata, plane_first.frdata)
    assert np.array_equal(usual.omega, plane_first.omega)
    # the plane where the frequencies belong, without frequencies: the error says so (it said
    # "plane = None" before)
    with pytest.raises(tc.CaseError, match=r"omega = None: frequencies.*'lateral'"):
        tc.frequency_response(delaurier, "lateral")
    with pytest.raises(tc.CaseError, match="omega = 'vertical'"):
        tc.frequency_response(delaurier, "vertical", omega)
    with pytest.raises(tc.CaseError, match="omega = 'longitudinal'"):
        tc.frequency_response(delaurier, "lateral", "longitudinal")
