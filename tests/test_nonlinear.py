"""The nonlinear lumped-mass model: its statics, its linearisation against the exact roots,
energy conservation, and the python-control interface."""

import math

import control
import numpy as np
import pytest
from systems import low_roots, taut_string_system, windy_balloon
from scipy.integrate import solve_ivp

import tethercs as tc
from tethercs.limit_cycles import limit_cycle
from tethercs.nonlinear import (NONLINEAR_INPUTS, NONLINEAR_OUTPUTS, NonlinearModel,
                                extrapolated_roots)


# --------------------------------------------------------------------------------------------
# Statics
# --------------------------------------------------------------------------------------------

def test_lumped_statics_converge_to_the_cable_ode_at_second_order(delaurier):
    # Independent reference: the cable ODE equilibrium (tethercs.equilibrium, DOP853 at 1e-11).
    # Stiff links (stretch 1e-8) keep the stretch (~1e-5 m) far below the discretisation error.
    ode = delaurier.equilibrium()
    errors = []
    for n in (8, 16, 32):
        eq = NonlinearModel(delaurier, n, stretch=1e-8).equilibrium()
        assert eq.residual < 1e-5  # round-off floor of links this stiff (~1e-6)
        errors.append(math.hypot(eq.height - ode.height, eq.offset - ode.offset))
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    # second order: halving the link length divides the error by 4 (+-10 %)
    assert np.all((ratios > 3.6) & (ratios < 4.4)), (errors, ratios)


def test_lumped_link_tensions_follow_the_ode_tension(delaurier):
    # The link tension is the ODE tension at the link's midpoint to O(h^2): with 32 links
    # (h = 38 m) the difference is below 0.1 N of 6100 N, with 8 links 16 times larger.
    ode = delaurier.equilibrium()
    for n, bound in ((8, 2.0), (32, 0.12)):
        eq = NonlinearModel(delaurier, n, stretch=1e-8).equilibrium()
        mid = (np.arange(n) + 0.5) * delaurier.cable.length / n
        assert np.max(np.abs(eq.tension - ode.profile.cable_state(mid)[0])) < bound


def test_equilibrium_state_is_a_fixed_point(delaurier):
    model = NonlinearModel(delaurier, 6)
    eq = model.equilibrium()
    rates = model.derivative(eq.state, eq.inputs)
    # accelerations left by the static residual (<= 1e-9 of the tension on a 0.3 kg node)
    assert np.max(np.abs(rates)) < 1e-5
    assert np.allclose(model.outputs(eq.state, eq.inputs), 0.0, atol=1e-9)


# --------------------------------------------------------------------------------------------
# Cross-validation against the exact roots
# --------------------------------------------------------------------------------------------

def test_lateral_roots_agree_with_the_exact_theory_after_extrapolation():
    # The lateral plane has no curvature coupling: the first-order theory is exact there, so the
    # linearised lumped model, extrapolated in N (O(N^-2)), must meet tc.roots to the links'
    # stretch (1e-6) and the extrapolation's remainder; measured 4e-7 to 3e-6.
    sys = windy_balloon(5.5)
    exact = low_roots(sys, "lateral")
    assert exact.size >= 3
    estimate, raw = extrapolated_roots(sys, "lateral", exact, elements=(32, 64))
    error = np.abs(estimate - exact) / np.abs(exact)
    assert np.all(error < 2e-5), error
    # and the extrapolation did the work: the raw lumped roots are much further off
    assert np.all(np.abs(raw[-1] - exact) / np.abs(exact) > 5 * error)


def _longitudinal_error(wind_speed):
    """Relative frequency error of the first-order theory's lowest longitudinal oscillation."""
    sys = windy_balloon(wind_speed)
    exact = low_roots(sys, "longitudinal", limit=1.5, in_plane="delaurier")
    exact = exact[exact.imag > 0]
    estimate, _ = extrapolated_roots(sys, "longitudinal", exact, elements=(32, 64))
    eq = sys.equilibrium()
    turn = math.degrees(eq.angle_top - eq.angle_anchor)
    return turn, float(abs(estimate[0].imag - exact[0].imag) / exact[0].imag)


def test_longitudinal_error_of_the_first_order_theory_grows_with_the_turn():
    # Documented in docs/nonlinear.rst (measured with N = 32, 64 extrapolated): the
    # pendulum-like mode's frequency is off by 1.0e-3 at a 2.6 deg turn and 4.0e-3 at 4.9 deg,
    # roughly as the square of the turn; the lateral plane on the same cable agrees to 1e-6.
    small_turn, small = _longitudinal_error(4.0)
    large_turn, large = _longitudinal_error(5.5)
    assert 2.4 < small_turn < 2.8 and 4.7 < large_turn < 5.1
    assert 5e-4 < small < 2e-3
    assert 2e-3 < large < 8e-3
    growth = (large / small) / (large_turn / small_turn) ** 2
    assert 0.6 < growth < 1.6  # quadratic in the turn within 40 %


# --------------------------------------------------------------------------------------------
# Energy
# --------------------------------------------------------------------------------------------

def test_energy_is_conserved_without_fluid_and_damping():
    # No fluid (density 0: no drag, no added mass, no aerodynamics), no axial damping: the
    # model is conservative. DOP853 at rtol 1e-10 keeps the energy to ~1e-10 of the
    # disturbance's energy; a wrong force term (e.g. a missing centripetal term at A) breaks it
    # by orders of magnitude.
    sys = taut_string_system(length=20.0, tension=100.0, mass=2.0, mass_per_length=0.2,
                             center_of_buoyancy=tc.Point(0.1, -0.3),
                             inertia=tc.Inertia(xx=0.5, yy=0.7, zz=0.6, xz=0.1))
    model = NonlinearModel(sys, 3, stretch=1e-2, axial_damping=0.0)
    eq = model.equilibrium()
    x0 = eq.state.copy()
    for name, value in (("cm_vx", 0.3), ("cm_vy", 0.5), ("p", 0.4), ("r", 0.2), ("vy_1", 0.3)):
        x0[model.state_names.index(name)] = value
    disturbance = model.energy(x0) - model.energy(eq.state)
    assert disturbance > 0.1
    u = np.zeros(len(NONLINEAR_INPUTS))
    run = solve_ivp(lambda t, x: model.derivative(x, u), (0.0, 0.5), x0, method="DOP853",
                    rtol=1e-10, atol=1e-12)
    drift = np.max(np.abs(model.energy(run.y.T) - model.energy(x0)))
    assert drift < 1e-8 * disturbance


def test_energy_decays_with_axial_damping():
    # The same disturbance with the links' damping on: energy can only fall.
    sys = taut_string_system(length=20.0, tension=100.0, mass=2.0, mass_per_length=0.2)
    model = NonlinearModel(sys, 3, stretch=1e-2, axial_damping=1.0)
    x0 = model.equilibrium().state.copy()
    x0[model.state_names.index("vz_1")] = 0.5  # along the cable: stretches the links
    u = np.zeros(len(NONLINEAR_INPUTS))
    run = solve_ivp(lambda t, x: model.derivative(x, u), (0.0, 0.2), x0, method="LSODA",
                    rtol=1e-9, atol=1e-12)
    energy = model.energy(run.y.T)
    assert energy[-1] < energy[0] - 1e-3 * (energy[0] - model.energy(model.equilibrium().state))


# --------------------------------------------------------------------------------------------
# python-control interface
# --------------------------------------------------------------------------------------------

def test_python_control_linearize_and_operating_point_agree(delaurier):
    model = NonlinearModel(delaurier, 4)
    nl = tc.nonlinear.nonlinear_system(delaurier, 4)
    assert isinstance(nl, control.NonlinearIOSystem)
    assert (nl.ninputs, nl.noutputs) == (len(NONLINEAR_INPUTS), len(NONLINEAR_OUTPUTS))
    assert nl.nstates == model.nstates
    eq = model.equilibrium()
    # find_operating_point from the ODE-based initial guess lands on the Newton solution
    op = control.find_operating_point(nl, model._initial_state(), eq.inputs)
    assert np.max(np.abs(op.states - eq.state)) < 1e-6
    # control.linearize (forward differences) against the central differences of linearize()
    ours = model.linearize()
    theirs = control.linearize(nl, eq.state, eq.inputs)
    lam_ours = np.sort_complex(np.linalg.eigvals(ours.A))
    lam_theirs = np.sort_complex(np.linalg.eigvals(theirs.A))
    slow = np.abs(lam_ours) < 1.0
    # control.linearize takes one-sided steps of 1e-6 in every state: its truncation error on
    # the drag terms is ~1e-3 of the rates (measured 2.5e-3 at most on these modes)
    assert np.allclose(lam_ours[slow], lam_theirs[slow], rtol=1e-2, atol=1e-4)


def test_linearisation_matches_the_linear_body_model_with_a_short_cable(delaurier):
    # With the aerodynamic derivatives of the packaged case, the planes must decouple at the
    # symmetric equilibrium: no lateral state moves a longitudinal one to first order.
    model = NonlinearModel(delaurier, 4)
    a = model.linearize().A
    lat, lon = model.plane_states("lateral"), model.plane_states("longitudinal")
    assert np.max(np.abs(a[np.ix_(lon, lat)])) < 1e-6 * np.max(np.abs(a))
    assert np.max(np.abs(a[np.ix_(lat, lon)])) < 1e-6 * np.max(np.abs(a))


def test_input_output_response_of_a_gust(delaurier):
    # A side gust pushes the balloon downwind of the gust (to starboard for v_gust > 0).
    model = NonlinearModel(delaurier, 4, stretch=1e-4)
    nl = model.io_system()
    eq = model.equilibrium()
    t = np.linspace(0.0, 5.0, 11)
    u = np.zeros((len(NONLINEAR_INPUTS), t.size))
    u[NONLINEAR_INPUTS.index("v_gust")] = 1.0
    resp = control.input_output_response(nl, t, u, eq.state, solve_ivp_method="BDF",
                                         solve_ivp_kwargs=model.solver_options(rtol=1e-5))
    y_cm = resp.outputs[list(resp.output_labels).index("y_cm")]
    assert y_cm[0] == pytest.approx(0.0, abs=1e-9)
    assert y_cm[-1] > 0.05


def test_bad_arguments_are_rejected(delaurier):
    with pytest.raises(tc.CaseError, match="elements"):
        NonlinearModel(delaurier, 1)
    with pytest.raises(tc.CaseError, match="stretch"):
        NonlinearModel(delaurier, 4, stretch=0.5)
    with pytest.raises(tc.CaseError, match="axial_damping"):
        NonlinearModel(delaurier, 4, axial_damping=-1.0)
    with pytest.raises(tc.CaseError, match="plane"):
        NonlinearModel(delaurier, 4).plane_states("vertical")
    with pytest.raises(tc.CaseError, match="elements"):
        extrapolated_roots(delaurier, "lateral", [0.1j], elements=(8,))


# --------------------------------------------------------------------------------------------
# Fast simulation (compiled right-hand side, CVODES)
# --------------------------------------------------------------------------------------------

def test_compiled_right_hand_side_equals_the_numpy_one(delaurier):
    # Second formulation: the CasADi expression against the numpy equations at a random,
    # strongly disturbed state with gusts, forces and anchor motion (ISA density, the static
    # curves, added mass, drag all active). Round-off only: 1e-13 of the largest rate.
    model = NonlinearModel(delaurier, 5)
    rng = np.random.default_rng(7)
    x = model.equilibrium().state + 0.05 * rng.standard_normal(model.nstates) \
        * model._state_scales()
    u = 0.5 * rng.standard_normal(len(NONLINEAR_INPUTS))
    fast = np.array(model.compiled(x, u)).ravel()
    slow = model.derivative(x, u)
    assert np.max(np.abs(fast - slow)) < 1e-13 * np.max(np.abs(slow))


def test_simulate_agrees_with_scipy_on_the_numpy_equations(delaurier):
    # Independent integration: LSODA at rtol 1e-11 on NonlinearModel.derivative, against
    # CVODES on the compiled equations at rtol 1e-9 (measured 9e-8 m on y_cm, which moves
    # ~2 m in these 4 s; the bound leaves a factor 10).
    model = NonlinearModel(delaurier, 3, stretch=1e-3)
    x0 = model.swinging_state(forward=1.0, sideways=1.0)
    t = np.linspace(0.0, 4.0, 9)
    u = np.zeros(len(NONLINEAR_INPUTS))
    ref = solve_ivp(lambda s, x: model.derivative(x, u), (0.0, 4.0), x0, method="LSODA",
                    t_eval=t, rtol=1e-11, atol=1e-11)
    resp = model.simulate(t, x0, rtol=1e-9)
    assert isinstance(resp, control.TimeResponseData)
    y_cm = list(resp.output_labels).index("y_cm")
    assert np.ptp(resp.outputs[y_cm]) > 1.0
    assert np.max(np.abs(resp.states - ref.y)) < 1e-5
    reference = model.outputs(ref.y.T, u).T
    assert np.max(np.abs(resp.outputs[y_cm] - reference[y_cm])) < 1e-6


def test_simulate_interpolates_inputs_as_input_output_response(delaurier):
    # A ramped side gust: the fast path against control.input_output_response on the
    # python-control system (both interpolate the inputs linearly between the time points);
    # scipy's BDF at rtol 1e-8 against CVODES at 1e-9: agreement to 1e-5 m.
    model = NonlinearModel(delaurier, 3, stretch=1e-3)
    t = np.linspace(0.0, 6.0, 13)
    gust = np.minimum(t / 3.0, 1.0)
    resp = model.simulate(t, inputs={"v_gust": gust}, rtol=1e-9)
    u = np.zeros((len(NONLINEAR_INPUTS), t.size))
    u[NONLINEAR_INPUTS.index("v_gust")] = gust
    ref = control.input_output_response(model.io_system(), t, u, model.equilibrium().state,
                                        solve_ivp_method="BDF",
                                        solve_ivp_kwargs=dict(rtol=1e-8, atol=1e-10))
    k = list(resp.output_labels).index("y_cm")
    assert resp.outputs[k, -1] > 0.05  # pushed to starboard by the gust
    assert np.max(np.abs(resp.outputs[k] - ref.outputs[k])) < 1e-5


def test_swinging_state_stretches_no_link(delaurier):
    model = NonlinearModel(delaurier, 6)
    x0 = model.swinging_state(forward=1.0, sideways=1.0)
    points, speeds, _ = model._kinematics(x0, np.zeros(len(NONLINEAR_INPUTS)))
    chord = np.diff(points, axis=0)
    rate = np.sum(np.diff(speeds, axis=0) * chord, axis=1)  # d(length^2)/dt / 2
    assert np.max(np.abs(rate)) < 1e-9 * np.max(np.abs(speeds))
    top = speeds[-1]
    assert top[1] == pytest.approx(1.0) and math.hypot(top[0], top[2]) == pytest.approx(1.0)


def test_bad_simulation_arguments_are_rejected(delaurier):
    model = NonlinearModel(delaurier, 3)
    with pytest.raises(tc.CaseError, match="timepts"):
        model.simulate([0.0, 0.0])
    with pytest.raises(tc.CaseError, match="inputs"):
        model.simulate([0.0, 1.0], inputs={"gust": 1.0})
    with pytest.raises(tc.CaseError, match="inputs"):
        model.simulate([0.0, 1.0], inputs=np.zeros(3))
    with pytest.raises(tc.CaseError, match="x0"):
        model.simulate([0.0, 1.0], x0=np.zeros(3))
    with pytest.raises(tc.CaseError, match="rtol"):
        model.simulate([0.0, 1.0], rtol=0.5)
    with pytest.raises(tc.CaseError, match="output"):
        limit_cycle(delaurier, output="height")


# --------------------------------------------------------------------------------------------
# Limit cycles
# --------------------------------------------------------------------------------------------

def test_lateral_instability_grows_at_the_linear_rate_then_settles_on_a_limit_cycle(delaurier):
    # C_Yv = +0.5 makes a lateral mode grow (exact theory: 0.0148/s at 4 m/s). The early,
    # small motion of the nonlinear simulation must grow at that rate: the lateral plane has
    # no curvature coupling, so the exact theory and the lumped model's linearisation agree
    # (to the O(N^-2) discretisation, 1e-3 here with 4 links); the fit of the simulated swing
    # is measured within 1 % of both. Then the envelope settles (a bounded limit cycle).
    unstable = delaurier.replace("body.derivatives.C_Yv", 0.5)
    study = limit_cycle(unstable, [4.0], output="y_cm", elements=4, duration=2500.0,
                        disturbance=1e-4,
                        step=1.0)
    run = study.runs[0]
    assert run.linear_root.real == pytest.approx(0.0148, abs=2e-4)
    assert run.lumped_root.real == pytest.approx(run.linear_root.real, rel=1e-2)
    assert run.growth_rate == pytest.approx(run.lumped_root.real, rel=2e-2)
    assert run.frequency == pytest.approx(run.lumped_root.imag, rel=2e-2)
    assert run.status == "limit cycle", run.reason
    assert 100.0 < run.amplitude < 500.0  # bounded: less than half the 1219 m cable
    assert "limit cycle" in str(study)

