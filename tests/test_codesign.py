"""The closed-loop root condition co-design needs, built from the body's end condition.

For a loop from body coordinates to body forces and moments, the paper's chi is
``y det A(s)`` with ``A = M s^2 + C s + K + T0 (y'/y) e1 e1^T`` (the cable's terms enter the
first body row), and the plant is ``G = c^T A^-1 b``. By the matrix determinant lemma
``det A (1 + K G) = det A + K c^T adj(A) b``, so with ``K = n_K / d_K`` the closed-loop chi is
``y (d_K det A + n_K c^T adj(A) b)``, a polynomial in the same body matrices and cable state
the design problem differentiates (no plant G needed). These tests check that form against
:class:`tethercs.feedback.ClosedLoop`'s chi_cl, an independent formulation (the exact plant
from the transfer integration and the Schur complement of the controller's realisation).

The co-design (:func:`tethercs.design.optimize` with a :class:`~tethercs.design.Controller`)
is checked against the same independent loop: its CasADi closed-loop chi against ClosedLoop's,
its root gradients against central differences of ClosedLoop's roots, its result by a fresh
certified search of ``tc.feedback`` and the margins of :func:`tethercs.loop_margins`, and its
abscissa against fins alone and against :func:`tethercs.tune` on the controller alone.
"""

import json
import math
import tomllib

import control
import numpy as np
import pytest

import tethercs as tc
from cli_helpers import one_line_error, run

from tethercs.design import (
    Constraints,
    Controller,
    DesignProblem,
    Variable,
    _unmet_limits,
    design_system,
    load_spec,
    optimize,
)
from tethercs.fins import FinGeometry
from tethercs.tuning import static_gain_family

THETA = 1  # the paper's longitudinal body coordinates: (zeta, theta)


@pytest.fixture(scope="module")
def points():
    rng = np.random.default_rng(18)
    return 0.5 * (rng.normal(size=6) + 1j * rng.normal(size=6))


def _end_condition(loop, s):
    """det A and the theta cofactor (c^T adj(A) b with b = c = e_theta) at each s."""
    f = loop.characteristic().open
    y, yp, *_ = f.chain.top_state(s, derivative=False)
    M, C, K = (np.asarray(a, float) for a in (f._M, f._C, f._K))
    A = M * s[:, None, None] ** 2 + C * s[:, None, None] + K
    A = A.astype(complex)
    A[:, 0, 0] += f._T0 * yp / y
    keep = [i for i in range(M.shape[0]) if i != THETA]
    return np.linalg.det(A), np.linalg.det(A[:, keep][:, :, keep])


def _loop_determinant(loop, s):
    return loop._loop_determinant(s, False)[0]


# 1e-10 relative: the two sides integrate the cable separately, each to well below 1e-11
RTOL = 1e-10


def test_static_output_feedback_is_the_augmented_body_determinant(points):
    """A pitch stiffener and damper (theta, q -> M_y): chi_cl / chi = 1 + (kp + kd s) cof / det."""
    kp, kd = 2e6, 5e5
    K = control.ss([], [], [], [[kp, kd]], inputs=["theta", "q"], outputs="M_y")
    loop = tc.feedback(tc.load_case("delaurier1972"), K, tolerance=1e-10)
    det, cof = _end_condition(loop, points)
    expected = (det + (kp + kd * points) * cof) / det
    np.testing.assert_allclose(_loop_determinant(loop, points), expected, rtol=RTOL)


def test_dynamic_controller_keeps_its_denominator(points):
    """A filtered PD on theta: chi_cl / chi = (d_K det A + n_K cof) / det A, d_K monic."""
    num, den = np.array([2e6, 1e6]) / 0.5, np.array([0.5, 1.0]) / 0.5
    K = control.tf(num, den, inputs="theta", outputs="M_y")
    loop = tc.feedback(tc.load_case("delaurier1972"), K, tolerance=1e-10)
    det, cof = _end_condition(loop, points)
    expected = (np.polyval(den, points) * det + np.polyval(num, points) * cof) / det
    np.testing.assert_allclose(_loop_determinant(loop, points), expected, rtol=RTOL)


def test_augmented_determinant_is_the_matrix_determinant_lemma(points):
    """The same closed loop as one determinant, det(A + K b c^T): the form a design adds to
    its body matrices (a static gain on theta is a pitch stiffness, one on q a damping)."""
    kp, kd = 2e6, 5e5
    K = control.ss([], [], [], [[kp, kd]], inputs=["theta", "q"], outputs="M_y")
    case = tc.load_case("delaurier1972")
    loop = tc.feedback(case, K, tolerance=1e-10)
    f = loop.characteristic().open
    s = points
    y, yp, *_ = f.chain.top_state(s, derivative=False)
    M, C, Kb = (np.asarray(a, float) for a in (f._M, f._C, f._K))
    C_cl, K_cl = C.copy(), Kb.copy()
    C_cl[THETA, THETA] += kd
    K_cl[THETA, THETA] += kp
    def det_of(C_, K_):
        A = (M * s[:, None, None] ** 2 + C_ * s[:, None, None] + K_).astype(complex)
        A[:, 0, 0] += f._T0 * yp / y
        return np.linalg.det(A)
    np.testing.assert_allclose(_loop_determinant(loop, points),
                               det_of(C_cl, K_cl) / det_of(C, Kb), rtol=RTOL)


# ---------------------------------------------------------------- co-design (tc.design.optimize)
# The balloon with a pitch-damping derivative of the wrong sign (C_mq = +0.5, as in
# test_design): its pitch mode grows at 0.047/s at 4 m/s. Horizontal fins damp it, and so does
# a pitch damper (theta, q -> M_y); the bounds make neither enough alone.
FIN_BOUNDS = (0.0, 20.0)  # m^2 on a 20 m arm: the pitch mode still grows at +0.016/s
GAIN_MAX = 1e5  # N m per rad and per rad/s: the damper alone leaves it at about +0.004/s
GAIN_BOUNDS = (1e3, GAIN_MAX)


@pytest.fixture(scope="module")
def unstable():
    return tc.load_case("delaurier1972").replace({
        "analysis.in_plane": "delaurier", "environment.wind_speed": 4.0,
        "body.derivatives.C_mq": 0.5})


def _pitch_damper():
    return Controller("pd", ["theta", "q"], "M_y")


def _gain_variables():
    return [Variable("controller.kp", *GAIN_BOUNDS, initial=1e4),
            Variable("controller.kd", *GAIN_BOUNDS, initial=1e4)]


FINS = FinGeometry(horizontal_arm=20.0)


# the co-design's specification file (tethercs design --spec), units parsed to SI
SPEC = """
planes = ["longitudinal"]
tolerance = 1e-6
[fins]
horizontal_arm = 20.0
[[variables]]
name = "horizontal_fin_area"
lower = "0 m^2"
upper = "20 m^2"
[controller]
kind = "pd"
inputs = ["theta", "q"]
outputs = "M_y"
[controller.gains]
kp = {lower = "1 kN*m/rad", upper = "100 kN*m/rad", initial = "10 kN*m/rad"}
kd = {lower = 1e3, upper = "100 kN*m*s/rad", initial = 1e4}
[constraints]
gain_max = 1e5
stability_margin_min = 0.1
"""


@pytest.fixture(scope="module")
def codesigned(unstable):
    spec = load_spec(tomllib.loads(SPEC), unstable)
    assert spec["variables"] == [Variable("horizontal_fin_area", *FIN_BOUNDS)] + _gain_variables()
    assert spec["controller"] == _pitch_damper() and spec["fins"] == FINS
    return optimize(unstable, **spec)


def test_codesign_is_certified_afresh_and_meets_its_limits(codesigned):
    result = codesigned
    kp, kd = result.variables["controller.kp"], result.variables["controller.kd"]
    assert math.hypot(kp, kd) <= GAIN_MAX * (1 + 1e-6)  # the actuator-gain constraint
    K = control.ss([], [], [], [[kp, kd]], inputs=["theta", "q"], outputs="M_y")
    fresh = tc.feedback(result.system, K, tolerance=1e-6)
    rs = tc.roots(fresh)  # the closed loop's default region, widened to its lumped roots
    assert rs.certified and rs.covers and rs.stability == "stable"
    assert rs.spectral_abscissa == pytest.approx(result.final_abscissa, rel=1e-5)
    assert result.final_abscissa < 0 < result.initial_abscissa
    # the reported margin is margins.py's on the exact loop of the designed system
    exact = tc.loop_margins(fresh)
    assert result.margins[0].sm == pytest.approx(exact.sm, rel=1e-9)
    assert result.feasible and exact.sm >= 0.1  # measured 0.1466
    assert result.controller.D.tolist() == [[kp, kd]]


def test_codesign_beats_fins_alone_and_the_controller_alone(unstable, codesigned):
    fins_only = optimize(unstable, [Variable("horizontal_fin_area", *FIN_BOUNDS)],
                         planes=["longitudinal"], fins=FINS, tolerance=1e-6)
    # tc.tune's Nelder-Mead on the same gains and bounds (its check at tolerance 1e-6, as the
    # designs'); it ends at +0.0039/s, the damper at its gain limit
    tuned = tc.tune(unstable.replace("analysis.tolerance", 1e-6),
                    static_gain_family(["theta", "q"], "M_y"), [1e4, 1e4],
                    bounds=[GAIN_BOUNDS, GAIN_BOUNDS], max_gain=GAIN_MAX, maxiter=30)
    assert tuned.met and fins_only.certified
    # measured: -0.00996 (co-design, the pendulum mode's floor), +0.0159 (fins), +0.0039
    assert codesigned.final_abscissa < 0 < tuned.final_abscissa < fins_only.final_abscissa


def test_a_margin_or_gain_the_design_misses_is_not_feasible(unstable, codesigned):
    """The judgement after the solve, on the design's own margins: a limit above them, or a
    gain limit below its gains, is reported and not feasible."""
    sm = codesigned.margins[0].sm
    p = [codesigned.variables[v] for v in ("horizontal_fin_area", "controller.kp",
                                           "controller.kd")]
    for limits, words in ((Constraints(stability_margin_min=min(1.0, 1.5 * sm)),
                           "stability margin"),
                          (Constraints(gain_max=0.5 * math.hypot(*p[1:])), "M_y gain")):
        problem = DesignProblem(unstable, [Variable("horizontal_fin_area", *FIN_BOUNDS)]
                                + _gain_variables(), planes=["longitudinal"],
                                controller=_pitch_damper(), constraints=limits, fins=FINS)
        notes = _unmet_limits(problem, p, codesigned.margins)
        assert len(notes) == 1 and words in notes[0] and "not feasible" in notes[0]


def test_a_margin_limit_the_optimum_misses_is_imposed_by_the_exchange(unstable, codesigned):
    """The co-design of SPEC with a stability margin above its optimum's 0.1466: the exchange
    loop adds the exact loop's minimum frequency as a cut that follows the resonant dip of
    |1 + L|, and the design ends with the exact margin at the limit (the constraint active),
    a certified stable closed loop, and an abscissa no better than without the limit."""
    limit = 0.2
    assert codesigned.margins[0].sm < limit  # measured 0.1466: the limit cuts the optimum off
    spec = load_spec(tomllib.loads(SPEC.replace("stability_margin_min = 0.1",
                                                f"stability_margin_min = {limit}")), unstable)
    result = optimize(unstable, **spec)
    kp, kd = result.variables["controller.kp"], result.variables["controller.kd"]
    K = control.ss([], [], [], [[kp, kd]], inputs=["theta", "q"], outputs="M_y")
    fresh = tc.feedback(result.system, K, tolerance=1e-6)
    exact = tc.loop_margins(fresh)
    # measured 0.200020: the limit raised by the optimiser's slack of 1e-4
    assert limit <= exact.sm <= limit * 1.001 and result.feasible
    assert any(followed for _, _, followed in result.stats["margin_frequencies"])
    rs = tc.roots(fresh)
    assert rs.certified and rs.covers and rs.stability == "stable"
    # measured -0.0099605 against -0.0099635 without the limit: the price of the margin
    assert result.final_abscissa >= codesigned.final_abscissa


def test_a_margin_met_by_an_unstable_closed_loop_is_not_feasible(unstable):
    """A limit of 0.95 is met by the smallest gains, where the pitch mode still grows: a
    stability margin presumes a stable closed loop, so the design is not feasible."""
    spec = load_spec(tomllib.loads(SPEC.replace("stability_margin_min = 0.1",
                                                "stability_margin_min = 0.95")), unstable)
    result = optimize(unstable, **spec)
    assert result.margins[0].sm >= 0.95 and result.final_abscissa > 0  # measured +0.0154
    assert not result.feasible and any("closed loop is unstable" in n for n in result.notes)


def _closed_root(system, kp, kd, guess):
    """A closed-loop root by Newton's method on ClosedLoop's chi_cl (the exact plant's
    transfer, an independent formulation of the loop), from ``guess``."""
    K = control.ss([], [], [], [[kp, kd]], inputs=["theta", "q"], outputs="M_y")
    loop = tc.feedback(system, K, tolerance=1e-10)
    return tc.track_root(loop.characteristic(probes=[guess]), "longitudinal", guess)[0]


def test_closed_loop_root_gradient_against_central_differences(unstable):
    """d sigma/d p of the tracked closed-loop pitch root from CasADi (the implicit function
    theorem on the design's closed-loop chi) against central differences of the root of
    ClosedLoop's chi_cl, for the fin area (which moves the equilibrium) and both gains."""
    from tethercs.design import _pick_tracks
    from tethercs.fins import apply_fins

    variables = [Variable("horizontal_fin_area", *FIN_BOUNDS, initial=10.0)] + _gain_variables()
    problem = DesignProblem(unstable, variables, planes=["longitudinal"],
                            controller=_pitch_damper(), fins=FINS, tolerance=1e-6)
    before = problem.certified_roots(problem.initial)
    track = _pick_tracks(before, 1)[0]
    problem.prepare(before, [track])
    area, kp, kd = problem.initial
    system = apply_fins(unstable, FINS, horizontal_fin_area=area, horizontal_fin_arm=20.0)
    root = _closed_root(system, kp, kd, track.root)
    gradient = problem.root_gradient(track, problem.initial, root)
    systems = {0: lambda d: (apply_fins(unstable, FINS, horizontal_fin_area=area + d,
                                        horizontal_fin_arm=20.0), kp, kd),
               1: lambda d: (system, kp + d, kd), 2: lambda d: (system, kp, kd + d)}
    for i, x in enumerate(problem.initial):  # the fin area (moves the equilibrium), kp, kd
        h = 1e-3 * x
        fd = (_closed_root(*systems[i](h), root) - _closed_root(*systems[i](-h), root)) / (2 * h)
        # measured 3.0e-6 for each: the design's chain has the sections that meet 1e-6 at the
        # tracked root (the certified search's chain more); the differences' truncation and
        # the roots' rounding are below 1e-8
        assert abs(gradient[i] - fd) <= 2e-5 * abs(fd), problem.variables[i].name


@pytest.mark.parametrize("in_plane", ["delaurier", "coupled"])
@pytest.mark.parametrize("controller, gains", [
    (Controller("pid", ["theta", "q"], "M_y"),
     {"controller.kp": 2e5, "controller.kd": 5e5, "controller.ki": 3e4}),
    (Controller("static", ["x_cm", "theta", "q"], ["F_x", "M_y"]),
     {"controller.F_x.x_cm": 300.0, "controller.F_x.theta": 1e4, "controller.F_x.q": 1e3,
      "controller.M_y.x_cm": 2e3, "controller.M_y.theta": 1e5, "controller.M_y.q": 1e5}),
    (Controller("lead_lag", "q", "M_y"),
     {"controller.k": 4e5, "controller.zero": 0.2, "controller.pole": 2.0})])
def test_design_closed_loop_chi_is_closed_loops_chi(unstable, monkeypatch, in_plane, controller,
                                                   gains):
    """The optimiser's CasADi closed-loop chi over its open-loop chi (the gains zeroed) is
    ClosedLoop's det N = det(sI - A_K) det(I - sign K G) over det(sI - A_K) at zero gains (s for
    the PID, s + pole for the lead-lag), in both in-plane theories (the coupled one's body in
    (zeta_A, u_A, theta), its cable carrying the tension)."""
    import tethercs.design
    from tethercs.design import _pick_tracks

    tolerance = 1e-9
    monkeypatch.setattr(tethercs.design, "_DESIGN_TOLERANCE", tolerance)  # the analysis' chain
    system = unstable.replace("analysis.in_plane", in_plane)
    variables = [Variable("body.attachment.x", 0.0, 20.0)] + [
        Variable(name, -1e6, 1e6, initial=value) for name, value in gains.items()]
    problem = DesignProblem(system, variables, planes=["longitudinal"], controller=controller,
                            tolerance=tolerance)
    root_sets = {(0, "longitudinal"): tc.roots(system, "longitudinal", tolerance=tolerance)}
    problem.prepare(root_sets, _pick_tracks(root_sets, 1))  # the layout of the open loop's
    theta = problem.map.theta(problem.initial)
    f = problem._functions[0, "longitudinal"]
    rng = np.random.default_rng(4)
    s = 0.05 * (rng.normal(size=4) + 1j * rng.normal(size=4))

    def chi(p):
        block = problem._block(theta, 0, "longitudinal", p)
        return np.array([complex(*(float(v) for v in f(z.real, z.imag, block))) for z in s])

    open_loop = problem.physical(problem.initial)
    if controller.kind == "lead_lag":  # the pole stays: its state's own root at -pole
        open_loop[-1] = problem.initial[-1]
    ratio = chi(problem.initial) / chi(open_loop)
    if controller.kind != "static":  # the controller's pole, det(sI - A_K)
        ratio *= s + gains.get("controller.pole", 0.0)
    loop = tc.feedback(system, problem.controller_system(problem.initial), tolerance=tolerance)
    # both sides integrate the cable to 1e-9 (measured: 1e-11 .. 3e-10 relative)
    np.testing.assert_allclose(ratio, loop._loop_determinant(s, False)[0], rtol=1e-9)
    if len(controller.outputs) == 1:  # the margin constraint's |1 + L| = |chi_cl|/|d_K chi_ol|
        margin = problem.margin_function(0)
        omega = np.exp(rng.uniform(np.log(0.01), np.log(3.0), size=4))
        block = problem._block(theta, 0, "longitudinal", problem.initial)
        ours = np.sqrt([float(margin(w, block)) for w in omega])
        # margins.py's |1 + L| on the exact loop (measured: 3e-12 .. 5e-10 relative)
        np.testing.assert_allclose(ours, np.abs(1.0 + loop.loop_transfer(1j * omega)[:, 0, 0]),
                                   rtol=1e-9)


def _fin_and(*names):
    return [Variable("horizontal_fin_area", 0.0, 20.0)] + [Variable(n, 0.0, 1e5) for n in names]


@pytest.mark.parametrize("make, field", [
    (lambda: Controller("lqr", ["theta", "q"], "M_y"), "design.controller.kind"),
    (lambda: Controller("pd", ["theta"], "M_y"), "design.controller.inputs"),
    (lambda: Controller("static", ["theta"], ["M_z"]), "design.controller"),
    (lambda: Controller("static", [], ["M_y"]), "design.controller.inputs"),
    (lambda: Controller("lead_lag", ["theta", "q"], "M_y"), "design.controller.inputs"),
    (lambda: Controller("pd", ["theta", "q"], "M_y", sign=2), "design.controller.sign"),
    (lambda: Constraints(stability_margin_min=1.5), "design.constraints.stability_margin_min"),
    (lambda: Constraints(gain_max=-1.0), "design.constraints.gain_max"),
])
def test_bad_controllers_and_limits_name_the_field(make, field):
    with pytest.raises(tc.CaseError) as info:
        make()
    assert info.value.field == field


@pytest.mark.parametrize("variables, kwargs, field", [
    (_fin_and("controller.kp"), {}, "design.variables[1].name"),  # no controller
    (_fin_and("controller.kp"), {"controller": Controller("pd", ["theta", "q"], "M_y")},
     "design.variables"),  # kd missing
    (_fin_and("controller.kp", "controller.kd", "controller.ki"),
     {"controller": Controller("pd", ["theta", "q"], "M_y")}, "design.variables[3].name"),
    (_fin_and(), {"constraints": Constraints(gain_max=1e5)}, "design.constraints.gain_max"),
    (_fin_and("controller.kp", "controller.kd"),
     {"controller": Controller("pd", ["theta", "q"], "M_y"), "planes": ["lateral"]},
     "design.planes"),
    (_fin_and("controller.M_y.theta", "controller.F_x.theta"),
     {"controller": Controller("static", ["theta"], ["M_y", "F_x"]),
      "constraints": Constraints(stability_margin_min=0.5)},
     "design.constraints.stability_margin_min"),  # one loop's margin: one driven input
    (_fin_and("controller.winch_l.theta"),
     {"controller": Controller("static", ["theta"], ["winch_l"])},
     "design.controller.outputs"),  # the winch is not a body loop
    (_fin_and("controller.M_y.cable_angle_top"),
     {"controller": Controller("static", ["cable_angle_top"], ["M_y"])},
     "design.controller.inputs"),  # reads the cable
])
def test_bad_codesign_problems_name_the_field(unstable, variables, kwargs, field):
    with pytest.raises(tc.CaseError) as info:
        optimize(unstable, variables, **{"planes": ["longitudinal"], **kwargs})
    assert info.value.field == field


def test_design_json_reports_the_loops_margins_and_feasibility(codesigned):
    from tethercs.cli import _codesign_json, design_units

    data = json.loads(json.dumps(_codesign_json(codesigned)))
    assert data["feasible"] == codesigned.feasible
    assert data["margins"]["0"]["sm"] == codesigned.margins[0].sm
    units = design_units(codesigned)
    assert units["variables.controller.kd"] == "N m s/rad"
    assert units["margins.pm"] == "deg"
    # the text and the saved case's record name the gains (not a part of the case)
    assert "controller: feasible" in str(codesigned)
    assert f"controller.kp = {codesigned.variables['controller.kp']:.6g} N m/rad" in str(
        codesigned)
    record = [line for line in codesigned.provenance() if "controller (not a part" in line]
    assert len(record) == 1 and "controller.kd" in record[0]


CONTROLLER = '[controller]\nkind = "pd"\ninputs = ["theta", "q"]\noutputs = "M_y"\n'
KP = 'kp = {lower = 1e3, upper = 1e5}\n'


@pytest.mark.parametrize("text, needle", [
    ('[controller]\ninputs = "r"\noutputs = "M_z"\n', "design.controller.kind"),
    (CONTROLLER.replace('"pd"', '"lqr"'), "design.controller.kind"),
    (CONTROLLER + "gain = 3\n", "design.controller.gain"),
    (CONTROLLER + "[controller.gains]\n" + KP + "kx = {lower = 0, upper = 1}\n",
     "design.controller.gains.kx"),
    (CONTROLLER + "[controller.gains]\n" + KP + "kd = {lower = 0}\n",
     "design.controller.gains.kd.upper"),
    (CONTROLLER + "[controller.gains]\n" + KP, "design.controller.gains.kd"),
    (CONTROLLER + '[controller.gains]\nkp = {lower = "3 kg", upper = 1}\n'
     'kd = {lower = 0, upper = 1}\n', "design.controller.gains.kp.lower"),
    ('[controller]\nkind = "static"\ninputs = "theta"\noutputs = "M_y"\n'
     '[controller.gains]\nM_y.phi = {lower = 0, upper = 1}\n', "design.controller.gains.M_y"),
    ('[[variables]]\nname = "controller.kp"\nlower = 0\nupper = 1\n',
     "design.variables[0].name"),
    ('[controller]\nkind = "static"\ninputs = "theta"\noutputs = "winch_l"\n'
     '[controller.gains]\nwinch_l.theta = {lower = 0, upper = 1}\n',
     "design.controller.outputs"),
    (CONTROLLER + "[controller.gains]\n" + KP + "kd = {lower = 0, upper = 1}\n"
     "[constraints]\nstability_margin_min = 2\n", "design.constraints.stability_margin_min"),
])
def test_bad_controller_entries_in_the_design_file_give_one_line(capsys, tmp_path, text,
                                                                  needle):
    spec = tmp_path / "design.toml"
    spec.write_text('planes = ["longitudinal"]\n' + text)
    code, _, err = run(capsys, "design", "delaurier1972", "--set", "analysis.in_plane=delaurier",
                       "--spec", str(spec))
    assert needle in one_line_error(code, err)


def test_coupled_codesign_flies_bounded_on_the_nonlinear_model():
    # The coupled theory's co-design of examples/codesign_pitch_damper.py (40 m^2 of fin on a
    # 20 m arm, kp 77536 N m/rad, kd 167670 N m s/rad; its certified abscissa -0.00981/s),
    # flown on the nonlinear model through a 1 m/s gust for 10 s: an independent model of the
    # same loop. Measured: pitch at most 0.89 deg, 0.02 deg after 100 s; the fins alone grow.
    case = tc.load_case("delaurier1972").replace({
        "analysis.in_plane": "coupled", "environment.wind_speed": 4.0,
        "body.derivatives.C_mq": 0.5})
    system = design_system(case, [Variable("horizontal_fin_area", 0.0, 40.0)], [40.0],
                           fins=FinGeometry(horizontal_arm=20.0))
    K = control.ss([], [], [], [[77536.0, 167670.0]], inputs=["theta", "q"], outputs="M_y")
    loop = tc.feedback(system, K, tolerance=1e-6)
    lumped = loop.lumped_ss(elements=16)
    assert np.linalg.eigvals(lumped.A).real.max() < 0  # the lumped closed loop is stable too
    t = np.linspace(0.0, 120.0, 241)
    gust = np.where(t < 10.0, 1.0, 0.0)
    closed = loop.nonlinear_response(t, {"u_gust": gust}, elements=8)
    theta = np.abs(closed.outputs[list(closed.output_labels).index("theta")])
    assert np.degrees(theta.max()) < 1.5 and np.degrees(theta[t > 100.0].max()) < 0.1
    short = t <= 60.0
    opened = tc.NonlinearModel(system, 8).simulate(t[short], inputs={"u_gust": gust[short]})
    theta_open = np.abs(opened.outputs[list(opened.output_labels).index("theta")])
    assert theta_open[t[short] > 50.0].max() > 2.0 * theta_open[t[short] <= 10.0].max()
