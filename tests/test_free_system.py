"""Free systems: two bodies on a cable in steady flight, no anchor (lower_end.kind = "free").

References: hand force balances (the terminal speed in closed form), the Lagrangian of two
point masses on a massless string derived by sympy here, the anchored end as the limit of a
free lower body of infinite mass, and the closed form of a body on an anchored massless string.
"""

import json
import math

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import quad

import tethercs as tc
from cli_helpers import one_line_error, run
from tethercs.case import case_from_dict, case_to_dict

G = 9.80665


def free_pair(*, m1=50.0, lift1=2000.0, area1=2.0, cd1=0.5, m2=80.0, buoyancy2=0.0,
              drag2=1.5, added2=0.0, length=40.0, mass_per_length=0.3, diameter=0.01,
              friction=0.02, density=1.2, attachment=0.0, centre=-1.0, inertia=(20.0, 30.0),
              altitude=0.0, fluid="constant"):
    """A drag-only top body and a free point body below it on a line."""
    env = (tc.Environment(fluid="constant", density=density) if fluid == "constant"
           else tc.Environment())
    aero = tc.StaticAerodynamics(drag=tc.Curve(coefficients=(cd1,))) if cd1 else None
    return tc.TetheredSystem(
        cable=tc.Cable(length=length, diameter=diameter, mass_per_length=mass_per_length,
                       tangential_drag_coefficient=friction),
        body=tc.Body(mass=m1, buoyancy=lift1, inertia=tc.Inertia(inertia[0], inertia[1], 10.0),
                     attachment=tc.Point(0.0, attachment),
                     center_of_buoyancy=tc.Point(0.0, centre), reference_length=2.0,
                     reference_area=area1, aerodynamics=aero),
        environment=env,
        lower_end=tc.LowerEnd(kind="free", altitude=altitude, body=tc.FreePointBody(
            mass=m2, buoyancy=buoyancy2, drag_area=drag2, added_mass=added2, name="pod")))


# -- model and case files ------------------------------------------------------------------

def test_the_packaged_flight_train_reads_and_writes_back(tmp_path):
    sys = tc.load_case("balloon_flight_train")
    assert sys.is_free and sys.lower_end.body.name == "gondola"
    again = tc.load_case(tc.save_case(sys, tmp_path / "train.toml"))
    assert case_to_dict(again) == case_to_dict(sys)


def _balloon_dict():
    return case_to_dict(tc.load_case("balloon_flight_train"))


def _edit(data, path, value):
    *parents, key = path.split(".")
    table = data
    for name in parents:
        table = table.setdefault(name, {})
    if value is None:
        table.pop(key)
    else:
        table[key] = value
    return data


@pytest.mark.parametrize("path, value, field, words", [
    ("lower_end.body.mass", None, "lower_end.body.mass", "required"),
    ("lower_end.body.mass", 0.0, "lower_end.body.mass", "> 0"),
    ("environment.wind_speed", 5.0, "environment.wind_speed", "force balance"),
    ("lower_end.body.masss", 3.0, "lower_end.body.masss", "did you mean"),
    ("lower_end.colour", "red", "lower_end.colour", "a key allowed at [lower_end]"),
    ("lower_end.body", None, "lower_end.body", "required when lower_end.kind = 'free'"),
    ("lower_end.kind", "floating", "lower_end.kind", "'anchor', 'free'"),
    ("lower_end.altitude", 3e4, "lower_end.altitude", "20000"),
])
def test_bad_free_cases_name_the_field(path, value, field, words):
    with pytest.raises(tc.CaseError) as err:
        case_from_dict(_edit(_balloon_dict(), path, value))
    assert err.value.field == field
    assert words.lower() in str(err.value).lower()


def test_an_anchor_carries_no_body_and_a_free_system_no_bodies_along_it():
    data = _edit(_balloon_dict(), "lower_end.kind", "anchor")
    with pytest.raises(tc.CaseError, match="an anchor carries no body") as err:
        case_from_dict(data)
    assert err.value.field == "lower_end.body"
    data = _balloon_dict()
    data["cable"]["bodies"] = [dict(name="sensor", position=10.0, mass=1.0)]
    with pytest.raises(tc.CaseError) as err:
        case_from_dict(data)
    assert err.value.field == "cable.bodies"


@pytest.mark.parametrize("analysis", [
    lambda s: tc.linearize(s),
    lambda s: tc.nonlinear_system(s, elements=8), lambda s: tc.transfer(s, "lateral"),
])
def test_the_anchored_analyses_refuse_a_free_system(analysis):
    with pytest.raises(tc.CaseError) as err:
        analysis(tc.load_case("balloon_flight_train"))
    assert err.value.field == "lower_end.kind"


# -- statics --------------------------------------------------------------------------------

def _hand_balance(sys, sign):
    """Terminal speed and tensions of a constant-density system by hand."""
    rho, cable, top, low = (sys.environment.density, sys.cable, sys.body,
                            sys.lower_end.body)
    w = (cable.mass_per_length - rho * math.pi * cable.diameter**2 / 4) * G
    L = cable.length
    net = top.buoyancy + low.buoyancy - (top.mass + low.mass) * G - w * L
    area1 = top.reference_area * top.aerodynamics.drag.coefficients[0]
    per_q = area1 + low.drag_area + cable.diameter * cable.tangential_drag_coefficient * L
    speed = math.sqrt(2 * abs(net) / (rho * per_q))
    q = 0.5 * rho * speed**2
    bottom = low.mass * G - low.buoyancy + sign * q * low.drag_area
    top_tension = bottom + (w + sign * q * cable.diameter * cable.tangential_drag_coefficient) * L
    return speed, bottom, top_tension


@pytest.mark.parametrize("lift1, sign", [(2000.0, 1.0), (500.0, -1.0)])
def test_terminal_speed_and_tensions_against_the_hand_balance(lift1, sign):
    sys = free_pair(lift1=lift1)
    eq = sys.equilibrium()
    speed, bottom, top = _hand_balance(sys, sign)
    assert eq.stream_speed == pytest.approx(speed, rel=1e-12)
    assert eq.path_angle == pytest.approx(sign * math.pi / 2, rel=1e-15)
    assert eq.tension_bottom == pytest.approx(bottom, rel=1e-10)
    assert eq.tension_top == pytest.approx(top, rel=1e-10)
    # the top body's own balance closes: buoyancy - weight -/+ drag = cable pull
    body = eq.bodies[0]
    assert body.buoyancy - body.weight - sign * body.drag == pytest.approx(eq.tension_top,
                                                                         rel=1e-10)


def test_terminal_speed_in_the_standard_atmosphere_against_quadrature():
    sys = free_pair(fluid="isa", altitude=8000.0, length=300.0, lift1=3000.0)
    eq = sys.equilibrium()
    env, cable, L = sys.environment, sys.cable, sys.cable.length
    rho = lambda z: float(env.density_at(z))  # noqa: E731
    w = quad(lambda s: cable.weight_per_length(rho(8000.0 + s), G), 0, L, epsabs=0,
             epsrel=1e-13)[0]
    friction = quad(lambda s: 0.5 * rho(8000.0 + s) * cable.diameter * 0.02, 0, L,
                    epsabs=0, epsrel=1e-13)[0]
    net = 3000.0 - 130.0 * G - w
    per_u2 = 0.5 * rho(8000.0 + L) * 2.0 * 0.5 + 0.5 * rho(8000.0) * 1.5 + friction
    assert eq.stream_speed == pytest.approx(math.sqrt(net / per_u2), rel=1e-10)
    assert eq.bodies[0].density == pytest.approx(rho(8300.0), rel=1e-14)


def test_no_steady_flight_reasons():
    with pytest.raises(tc.EquilibriumError, match="slack"):  # the pod outruns the balloon
        free_pair(buoyancy2=3000.0).equilibrium()
    with pytest.raises(tc.EquilibriumError, match="not balanced by any drag"):
        free_pair(cd1=0.0, drag2=0.0, friction=0.0).equilibrium()
    with pytest.raises(tc.CaseError, match="glide path") as err:  # its statics, exact roots
        sys = free_pair()  # and longitudinal lumped model are built, not its lateral one
        aero = tc.StaticAerodynamics(lift=tc.Curve(coefficients=(0.3,)),
                                     drag=tc.Curve(coefficients=(0.5,)))
        tc.lumped_ss(sys.replace("body.aerodynamics", aero), "lateral")
    assert err.value.field == "plane"


# -- linear model and exact theory ------------------------------------------------------------

def _two_masses_roots(m1, m2, c2, k):
    """Roots of two point masses on a massless string of stiffness k, the lower one damped:
    the Lagrangian with Rayleigh dissipation, by sympy."""
    t, s = sp.symbols("t s")
    x1, x2 = sp.Function("x1")(t), sp.Function("x2")(t)
    lagrangian = (sp.Rational(1, 2) * m1 * x1.diff(t)**2 + sp.Rational(1, 2) * m2
                  * x2.diff(t)**2 - sp.Rational(1, 2) * k * (x1 - x2)**2)
    rayleigh = sp.Rational(1, 2) * c2 * x2.diff(t)**2
    eqs = [sp.diff(lagrangian.diff(q.diff(t)), t) - lagrangian.diff(q)
           + rayleigh.diff(q.diff(t)) for q in (x1, x2)]
    X1, X2 = sp.symbols("X1 X2")
    laplace = {x1.diff(t, 2): s**2 * X1, x2.diff(t, 2): s**2 * X2, x1.diff(t): s * X1,
               x2.diff(t): s * X2, x1: X1, x2: X2}
    matrix = sp.Matrix([[sp.expand(e.subs(laplace)).coeff(X) for X in (X1, X2)] for e in eqs])
    poly = sp.Poly(sp.expand(matrix.det()), s)
    return np.roots([float(c) for c in poly.all_coeffs()])


def _massless_pair(**kw):
    """Two point-like bodies on a (nearly) massless string: the top body hangs at its
    attachment, its buoyancy 1 m above (a rotation of its own, decoupled)."""
    kw.setdefault("cd1", 0.0)
    return free_pair(mass_per_length=1e-12, diameter=1e-6, friction=0.0, **kw)


@pytest.mark.parametrize("plane", ["longitudinal", "lateral"])
def test_two_point_bodies_on_a_massless_string_against_the_closed_form(plane):
    sys = _massless_pair()
    eq = sys.equilibrium()
    k = eq.tension_top / sys.cable.length
    c2 = 0.5 * 1.2 * 1.5 * eq.stream_speed  # D/U of the pod
    expected = _two_masses_roots(50.0, 80.0, c2, k)
    inertia = 30.0 if plane == "longitudinal" else 20.0
    pitch = math.sqrt(2000.0 * 1.0 / inertia)  # buoyancy 1 m above the mass centre
    expected = np.concatenate([expected, [1j * pitch, -1j * pitch]])
    rs = tc.roots(sys, plane)
    assert rs.certified and rs.count == 6
    assert 0j in rs.roots  # the position: exactly zero, inside the region
    for root in expected:
        error = np.min(np.abs(rs.roots - root)) / max(abs(root), 1.0)
        assert error < 1e-8, (root, rs.roots)
    damped = expected[np.isclose(expected.imag, 0) & (expected.real < -1e-9)]
    assert damped.size == 1  # the drag-damped translation
    # The position is the one rigid-body root; the verdict is on the motions: neutral for the
    # top body's undamped rocking (no drag on it), not for the position.
    assert rs.rigid_body_roots.tolist() == [0j] and rs.errors[rs.rigid_body].tolist() == [0.0]
    assert abs(rs.dominant - 1j * pitch) < 1e-8 * pitch and rs.stability == "neutral"


@pytest.mark.parametrize("case", ["balloon_flight_train", "capsule_drogue"])
def test_the_verdict_is_on_the_motions_and_the_position_root_exactly_zero(case):
    """chi(0) = 0 exactly (the translation invariance): the position root is 0 by
    construction and named; the others decide. A second formulation agrees: the lumped
    model (20 links) has one eigenvalue at 0 (to 1e-10 of the pendulum rate: its matrix
    rounding) and every other left of the axis."""
    sys = tc.load_case(case)
    rs = tc.roots(sys, "longitudinal")
    assert rs.function(np.array([0j]))[0] == 0
    assert rs.rigid_body_roots.tolist() == [0j] and rs.multiplicity[rs.rigid_body].tolist() == [1]
    motions = rs.roots[~rs.rigid_body]
    assert np.all(motions.real + rs.errors[~rs.rigid_body] < 0) and rs.stability == "stable"
    assert rs.dominant == motions[(motions.imag >= 0)][np.argmax(motions[motions.imag >= 0].real)]
    assert "position (rigid-body)" in str(rs) and rs.to_dict()["rigid_body"][0] is True
    # The cable modes above the region approach the axis from the left (the asymptote 0 is
    # a decay tending to zero, not a neutral mode): four times higher, all still left.
    x0, x1, _, top = rs.region
    beyond = tc.roots(sys, "longitudinal", region=(0.2 * x0, x1, 0.98 * top, 4 * top))
    assert beyond.certified and len(beyond) >= 8 and np.all(beyond.roots.real < 0)
    order = np.argsort(beyond.roots.imag)
    assert np.all(np.diff(beyond.roots.real[order][1:]) > 0)  # decaying ever more slowly
    eigs = np.linalg.eigvals(tc.lumped_ss(sys, "longitudinal", 20).A)
    near = np.argmin(np.abs(eigs))
    assert abs(eigs[near]) < 1e-10 * rs.function.scales["pendulum"]
    assert np.all(np.delete(eigs, near).real < 0)


def _newton(f, z, steps=30):
    for _ in range(steps):
        d = f.log_derivative_at(z)
        if not np.isfinite(d) or abs(1.0 / d) < 1e-15 * abs(z):
            break  # on the root to rounding
        z = z - 1.0 / d
    return z


def test_a_very_heavy_free_lower_body_is_the_anchor():
    """Z(sigma) y = T y' with Z -> infinity is y(0) = 0: the free roots approach the held
    end's as T/|Z| ~ 1/m2 (the statics kept: the pod's buoyancy carries its extra weight).
    The pendulum k (1/m1 + 1/m2) moves by m1/(2 m2) relative: 2.5e-8 at the largest mass."""
    held = None
    errors = []
    for m2 in (1e5, 1e7, 1e9):
        sys = _massless_pair(m2=m2, buoyancy2=(m2 - 80.0) * G)
        free = tc.free_characteristic(sys, "lateral")
        if held is None:
            held = tc.free_characteristic(sys, "lateral", end=tc.FixedEnd())
            eq = sys.equilibrium()
            k = eq.tension_top / sys.cable.length  # anchored massless string
            root = complex(np.roots([50.0, 0.0, k])[0])
            assert _newton(held, root * 1.01) == pytest.approx(root, rel=1e-10)
        root = complex(np.roots([50.0, 0.0, eq.tension_top / sys.cable.length])[0])
        errors.append(abs(_newton(free, root) - root) / abs(root))
    assert errors[2] == pytest.approx(50.0 / (2 * 1e9), rel=1e-3)
    assert errors[0] / errors[1] == pytest.approx(100.0, rel=0.05)  # 1/m2
    assert errors[1] / errors[2] == pytest.approx(100.0, rel=0.05)


@pytest.mark.parametrize("case, ascending", [("balloon_flight_train", True),
                                             ("capsule_drogue", False)])
def test_the_packaged_free_cases_have_certified_roots_in_both_planes(case, ascending):
    sys = tc.load_case(case)
    assert sys.equilibrium().ascending == ascending
    lon, lat = tc.roots(sys, "longitudinal"), tc.roots(sys, "lateral")
    assert lon.certified and lat.certified and lon.covers
    assert 0j in lon.roots and np.all(lon.roots.real <= 0)
    assert lon.stability == "stable"
    if sys.body.inertia.xx == sys.body.inertia.yy:  # the two planes alike
        np.testing.assert_allclose(np.sort_complex(lon.roots), np.sort_complex(lat.roots),
                                   rtol=0, atol=1e-9)


# -- a heavy line against an independent lumped model ------------------------------------------

class _LumpedTrain:
    """Both ends free, N links: a nonlinear lumped-mass model of the flight train written here
    (the hand force balance for the link tensions and the speed; Hoerner's loads on each link
    in its relative velocity; the top body rigid, its drag at the centre of buoyancy), with
    the horizontal coordinates (x_0 .. x_{N-1}, X_1, theta) about the straight vertical line."""

    def __init__(self, sys, links, sign):
        self.sys, self.n, self.sign = sys, links, sign
        self.speed, self.t_bottom, _ = _hand_balance(sys, sign)
        cable, self.rho = sys.cable, sys.environment.density
        self.h = cable.length / links
        self.w = (cable.mass_per_length - self.rho * cable.area) * G
        self.q_t = 0.5 * self.rho * cable.diameter * cable.tangential_drag_coefficient
        self.tension = self.t_bottom + (self.w + sign * self.q_t * self.speed**2) \
            * (np.arange(links) + 0.5) * self.h
        self.z = np.arange(links) * self.h  # node heights; node N is the attachment

    def _points(self, X1, theta, p):
        a_z = p[1]  # body point (0, z) from the mass centre, z down
        Z1 = self.sys.cable.length + self.sys.body.attachment.z
        return np.array([X1 + a_z * math.sin(theta), Z1 - a_z * math.cos(theta)]), \
            np.array([a_z * math.cos(theta), a_z * math.sin(theta)])

    def forces(self, q, v):
        """Generalised forces on (x_0 .. x_{N-1}, X_1, theta) at positions q, velocities v."""
        sys, n, sign, U, rho = self.sys, self.n, self.sign, self.speed, self.rho
        body, low, cable = sys.body, sys.lower_end.body, sys.cable
        A, dA = self._points(q[n], q[n + 1], (0.0, body.attachment.z))
        B, dB = self._points(q[n], q[n + 1], (0.0, body.center_of_buoyancy.z))
        pos = np.vstack([np.column_stack([q[:n], self.z]), A])
        vel = np.vstack([np.column_stack([v[:n], np.zeros(n)]),
                         dA * v[n + 1] + np.array([v[n], 0.0])])
        link = np.diff(pos, axis=0)
        length = np.linalg.norm(link, axis=1)
        t = link / length[:, None]
        rel = np.array([0.0, -sign * U]) - 0.5 * (vel[1:] + vel[:-1])
        along = np.sum(rel * t, axis=1)
        normal = rel - along[:, None] * t
        load = (0.5 * rho * cable.diameter * cable.normal_drag_coefficient
                * np.linalg.norm(normal, axis=1)[:, None] * normal
                + self.q_t * np.abs(along)[:, None] * along[:, None] * t) * self.h
        load[:, 1] -= self.w * self.h
        node = np.zeros((n + 1, 2))
        node[:-1] += self.tension[:, None] * t + 0.5 * load
        node[1:] += -self.tension[:, None] * t + 0.5 * load
        low_rel = np.array([0.0, -sign * U]) - vel[0]
        node[0] += 0.5 * rho * low.drag_area * np.linalg.norm(low_rel) * low_rel
        node[0, 1] += low.buoyancy - low.mass * G
        top_rel = np.array([0.0, -sign * U]) - (dB * v[n + 1] + np.array([v[n], 0.0]))
        area = body.reference_area * body.aerodynamics.drag.coefficients[0]
        at_b = 0.5 * rho * area * np.linalg.norm(top_rel) * top_rel + np.array(
            [0.0, body.buoyancy])
        Q = np.empty(n + 2)
        Q[:n] = node[:n, 0]
        Q[n] = node[n, 0] + at_b[0]
        Q[n + 1] = node[n] @ dA + at_b @ dB  # virtual work of the forces at A and B
        return Q

    def roots(self):
        n, sys = self.n, self.sys
        cable, body, low = sys.cable, sys.body, sys.lower_end.body
        mv = cable.virtual_mass_per_length(self.rho) * self.h
        a = body.attachment.z
        M = np.zeros((n + 2, n + 2))
        M[np.arange(n), np.arange(n)] = mv
        M[0, 0] = low.mass + low.added_mass + 0.5 * mv
        M[n:, n:] = [[body.mass + 0.5 * mv, 0.5 * mv * a],
                     [0.5 * mv * a, body.inertia.yy + 0.5 * mv * a * a]]
        K, C = np.zeros_like(M), np.zeros_like(M)
        zero = np.zeros(n + 2)
        for j in range(n + 2):
            e = np.zeros(n + 2)
            e[j] = 1e-6
            K[:, j] = -(self.forces(e, zero) - self.forces(-e, zero)) / 2e-6
            C[:, j] = -(self.forces(zero, e) - self.forces(zero, -e)) / 2e-6
        A = np.block([[np.zeros_like(M), np.eye(n + 2)],
                      [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
        return np.linalg.eigvals(A)


def test_a_heavy_flight_train_against_an_independent_lumped_model():
    """Friction turning with the line, the tension gradient, the rigid top body: the lumped
    model's roots converge as N^-2 to the exact theory's; 40 and 80 links extrapolated agree
    to about 1e-8 (80 links alone: 1e-7 to 1e-4); the bound 1e-6 leaves room for the
    extrapolation's N^-4 remainder."""
    sys = free_pair(attachment=1.5, centre=-0.8, friction=0.05, mass_per_length=0.5,
                    drag2=3.0)
    exact = tc.roots(sys, "longitudinal")
    wanted = exact.roots[(np.abs(exact.roots) < 12.0) & (exact.roots.imag >= 0)]
    assert wanted.size >= 5 and 0j in wanted
    coarse, fine = (_LumpedTrain(sys, n, 1.0).roots() for n in (40, 80))
    worst = 0.0
    for root in wanted[wanted != 0]:
        r1, r2 = (z[np.argmin(np.abs(z - root))] for z in (coarse, fine))
        extrapolated = (4.0 * r2 - r1) / 3.0
        assert abs(extrapolated - root) / abs(root) < 1e-6, (root, r1, r2)
        worst = max(worst, abs(r2 - root) / abs(root))
    assert worst > 1e-5  # 80 links alone are not that close: the extrapolation is needed


# -- exact frequency response ---------------------------------------------------------------

def test_each_bodys_response_on_a_massless_string_against_the_closed_form():
    """x1, x2 of two masses on a string k (the pod damped) forced at either; the top body's
    rotation decoupled (attachment at its mass centre); the line's angle (x1 - x2)/L."""
    sys = _massless_pair()
    eq = sys.equilibrium()
    k, c2 = eq.tension_top / sys.cable.length, 0.5 * 1.2 * 1.5 * eq.stream_speed
    omega = np.array([0.05, 0.7, 1.3, 4.0])
    H = tc.frequency_response(sys, omega, "lateral")
    assert H.input_labels == ["F_y", "M_x", "pod_F_y"]
    assert H.output_labels == ["y_cm", "phi", "y_A", "pod_y_cm", "pod_slope"]
    for w, s in zip(omega, 1j * omega):
        A = np.array([[50.0 * s**2 + k, -k], [-k, 80.0 * s**2 + c2 * s + k]])
        for col, force in ((0, [1.0, 0.0]), (2, [0.0, 1.0])):
            x1, x2 = np.linalg.solve(A, force)
            got = H.frdata[:, col, list(omega).index(w)]
            expected = [x1, 0.0, x1, x2, (x1 - x2) / sys.cable.length]
            np.testing.assert_allclose(got, expected, rtol=1e-8, atol=1e-8 * abs(x1))
        phi = H.frdata[1, 1, list(omega).index(w)]
        assert phi == pytest.approx(1.0 / (20.0 * s**2 + 2000.0), rel=1e-8)


def test_a_free_system_has_no_static_response():
    with pytest.raises(tc.CaseError, match="root at zero") as err:
        tc.frequency_response(tc.load_case("balloon_flight_train"), [0.0, 0.1], "lateral")
    assert err.value.field == "omega"


def test_the_response_is_reciprocal_without_friction():
    """No skin friction: the line's operator is self-adjoint, so the force on one body to the
    other's displacement equals the converse (with friction it is not)."""
    omega = np.array([0.1, 0.9, 3.0])
    for friction, holds in ((0.0, True), (0.05, False)):
        sys = free_pair(attachment=1.5, centre=-0.8, friction=friction, mass_per_length=0.5)
        H = tc.frequency_response(sys, omega, "longitudinal", inputs=["F_x", "pod_F_x"],
                                  outputs=["x_cm", "pod_x_cm"])
        gap = np.abs(H.frdata[1, 0] - H.frdata[0, 1]) / np.abs(H.frdata[1, 0])
        assert (gap.max() < 1e-9) == holds, gap


# -- lumped model -------------------------------------------------------------------------

def test_the_lumped_model_converges_to_the_exact_roots_and_responses():
    """Second order in 1/N: 40 and 80 links extrapolated meet the certified roots (measured
    1e-8 and below) and the exact responses (below 7e-8 of each response's largest value,
    but the line's angle at the gondola per moment on it, 2.1e-6: its one-sided difference;
    80 links alone 1e-4)."""
    import control

    sys = tc.load_case("balloon_flight_train")
    exact = tc.roots(sys, "longitudinal").roots
    wanted = exact[(exact.imag >= 0) & (np.abs(exact) < 6.0)]
    models = [tc.lumped_ss(sys, "longitudinal", n) for n in (40, 80)]
    assert models[1].input_labels == ["F_x", "M_y", "gondola_F_x", "gondola_M_y"]
    eigs = [np.linalg.eigvals(G.A) for G in models]
    for root in wanted:
        r1, r2 = (e[np.argmin(np.abs(e - root))] for e in eigs)
        assert abs((4 * r2 - r1) / 3 - root) < 1e-7 * max(abs(root), 0.1), root
    omega = np.array([0.05, 0.4, 1.0, 3.0])
    H = tc.frequency_response(sys, omega, "longitudinal").frdata
    L1, L2 = (control.frequency_response(G, omega).frdata for G in models)
    size = np.abs(H).max(axis=2, keepdims=True)
    assert np.max(np.abs((4 * L2 - L1) / 3 - H) / size) < 1e-5
    assert np.max(np.abs(L2 - H) / size) > 1e-4  # the extrapolation is needed


# -- command line ---------------------------------------------------------------------------

def test_the_command_line_takes_a_free_system(capsys, tmp_path):
    code, out, _ = run(capsys, "equilibrium", "balloon_flight_train", "--json")
    assert code == 0
    assert json.loads(out)["stream_speed"] == pytest.approx(
        tc.load_case("balloon_flight_train").equilibrium().stream_speed, rel=1e-12)
    code, out, _ = run(capsys, "roots", "balloon_flight_train", "--plane", "lateral")
    assert code == 0 and "certified" in out and "position (rigid-body)" in out
    assert "(stable); the rigid-body position root at 0" in out
    code, out, _ = run(capsys, "roots", "capsule_drogue", "--json")
    data = json.loads(out)
    assert code == 0 and data["axial"]["heave_root"] == pytest.approx(
        tc.free_axial_motion(tc.load_case("capsule_drogue")).heave_root, rel=1e-12)
    assert data["lateral"]["rigid_body"].count(True) == 1
    code, out, _ = run(capsys, "report", "balloon_flight_train")  # a rigid lower body
    assert code == 0 and "'gondola' drag area    4.2 m^2" in out
    assert "axial         stable, heave root -0.2377 1/s" in out
    code, out, _ = run(capsys, "bode", "balloon_flight_train", "--plane", "lateral",
                       "--input", "gondola_F_y", "--output", "gondola_slope", "-o",
                       str(tmp_path / "b.csv"))
    assert code == 0 and "rad per N" in out
    line = one_line_error(*run(capsys, "simulate", "balloon_flight_train", "-o",
                               str(tmp_path / "x.csv"))[::2])
    assert "lower_end.kind" in line


# -- nonlinear model in the moving frame --------------------------------------------------------

def test_the_nonlinear_model_rests_in_the_steady_flight_and_linearises_to_the_exact_roots():
    """Both ends free, 20 and 40 stiff links (strain 1e-7), linearised by central differences
    and extrapolated as N^-2: the exact roots to 2e-5 (the issue's bound; measured below
    2e-6)."""
    sys = tc.load_case("balloon_flight_train").replace(
        "lower_end.body", tc.FreePointBody(mass=2000.0, drag_area=4.2, name="gondola"))
    exact = tc.roots(sys, "longitudinal").roots
    wanted = exact[(exact.imag >= 0) & (np.abs(exact) < 6.0) & (exact != 0)]
    eigs = []
    for n in (20, 40):
        nl = tc.free_nonlinear_system(sys, n, stretch=1e-7)
        rest = nl.model.accelerations(nl.x_eq, nl.u_eq)
        assert np.abs(rest).max() < 1e-5 * G  # at rest, to the stiff links' rounding
        eigs.append(np.linalg.eigvals(nl.model.jacobian()))
    for root in wanted:
        r1, r2 = (e[np.argmin(np.abs(e - root))] for e in eigs)
        assert abs((4 * r2 - r1) / 3 - root) / abs(root) < 2e-5, (root, r1, r2)
    assert nl.input_labels[3:] == ["gondola_F_x", "gondola_F_z"]


# -- maps -------------------------------------------------------------------------------------

def test_the_pendulum_map_against_the_closed_form_and_its_best_point():
    """Over the string's length: the pendulum pair of the two-mass closed form at each length
    (1e-8); the best point is the largest damping ratio of the grid."""
    sys = _massless_pair()
    lengths = [20.0, 40.0, 80.0]
    m = tc.free_map(sys, {"cable.length": lengths}, "lateral")
    assert m.certified.all() and m.roots.shape == (3,)
    for k, length in enumerate(lengths):
        eq = sys.replace("cable.length", length).equilibrium()
        c2 = 0.5 * 1.2 * 1.5 * eq.stream_speed
        closed = _two_masses_roots(50.0, 80.0, c2, eq.tension_top / length)
        pair = closed[closed.imag > 1e-9]
        assert abs(m.roots[k] - pair[0]) < 1e-8 * abs(pair[0])
    best, root = m.best()
    assert m.damping_ratio.max() == pytest.approx(-root.real / abs(root))
    assert best["cable.length"] == lengths[int(np.argmax(m.damping_ratio))]
    with pytest.raises(tc.CaseError) as err:
        tc.free_map(tc.load_case("delaurier1972"), {"cable.length": [100.0]})
    assert err.value.field == "lower_end.kind"


# -- a rigid lower body (the payload's pointing) ------------------------------------------------

def _rigid_pair():
    sys = _massless_pair(attachment=0.8, cd1=0.5)
    gondola = tc.FreeRigidBody(mass=80.0, inertia=tc.Inertia(15.0, 25.0, 10.0),
                               attachment=tc.Point(0.0, -0.6),
                               center_of_buoyancy=tc.Point(0.0, -0.2), buoyancy=100.0,
                               reference_length=1.0, reference_area=1.0, name="pod",
                               aerodynamics=tc.StaticAerodynamics(
                                   drag=tc.Curve(coefficients=(1.5,))))
    return sys.replace("lower_end", tc.LowerEnd(kind="free", body=gondola))


def _two_rigid_bodies(sys):
    """M, C, K on (x1, theta1, x2, theta2), the mass centres' displacements and pitches, of
    two rigid bodies on a massless string of constant tension T: V = T |A1 - A2| plus the
    vertical loads' sum F z cos(theta) (buoyancy, drag through the centres of buoyancy),
    Rayleigh's function of the drags; by sympy."""
    eq = sys.equilibrium()
    x1, t1, x2, t2 = q = sp.symbols("x1 t1 x2 t2")
    v = sp.symbols("v1:5")
    top, low = sys.body, sys.lower_end.body
    a1, b1, a2, b2 = (top.attachment.z, top.center_of_buoyancy.z, low.attachment.z,
                      low.center_of_buoyancy.z)
    (s1, s2), L, T = eq.bodies, sys.cable.length, eq.tension_top
    dz = L + a1 * (1 - sp.cos(t1)) - a2 * (1 - sp.cos(t2))  # A1 above A2
    dx = (x1 + a1 * sp.sin(t1)) - (x2 + a2 * sp.sin(t2))
    V = T * sp.sqrt(dz**2 + dx**2)
    for (state, b, t) in ((s1, b1, t1), (s2, b2, t2)):
        V += (state.buoyancy - state.drag) * b * sp.cos(t)  # up forces F at depth b: F b cos
    K = sp.hessian(V, q).subs({s: 0 for s in q})
    M = sp.diag(top.mass, top.inertia.yy, low.mass, low.inertia.yy)
    U = eq.stream_speed
    R = sum(sp.Rational(1, 2) * (st.drag / U) * (vx + b * vt)**2
            for st, b, vx, vt in ((s1, b1, v[0], v[1]), (s2, b2, v[2], v[3])))
    C = sp.hessian(R, v)
    return (np.array(m.evalf(), dtype=float) for m in (M, C, K))


def test_a_rigid_lower_body_on_a_massless_string_against_its_lagrangian():
    """Two rigid bodies, each with its drag through its centre of buoyancy: the roots (1e-8)
    and the lower body's rotation (its pointing) forced by a moment on it (1e-7)."""
    sys = _rigid_pair()
    M, C, K = _two_rigid_bodies(sys)
    A = np.block([[np.zeros((4, 4)), np.eye(4)], [-np.linalg.solve(M, K),
                                                  -np.linalg.solve(M, C)]])
    expected = np.linalg.eigvals(A)
    rs = tc.roots(sys, "longitudinal")
    assert rs.certified and rs.count == 8 and 0j in rs.roots
    for root in expected:
        assert np.min(np.abs(rs.roots - root)) < 1e-8 * max(abs(root), 1.0), root
    omega = np.array([0.3, 2.0, 7.0])
    H = tc.frequency_response(sys, omega, "longitudinal", inputs=["pod_M_y"],
                              outputs=["pod_theta", "theta"])
    for w, s in zip(range(3), 1j * omega):
        X = np.linalg.solve(M * s**2 + C * s + K, [0.0, 0.0, 0.0, 1.0])
        np.testing.assert_allclose(H.frdata[:, 0, w], [X[3], X[1]], rtol=1e-7,
                                   atol=1e-7 * abs(X[3]))
    heavy = sys.replace({"cable.mass_per_length": 0.5, "cable.diameter": 0.01})
    exact = tc.roots(heavy, "longitudinal").roots
    models = [tc.lumped_ss(heavy, "longitudinal", n) for n in (40, 80)]
    assert "pod_theta" in models[0].output_labels and "pod_M_y" in models[0].input_labels
    eigs = [np.linalg.eigvals(G.A) for G in models]
    for root in exact[(exact.imag >= 0) & (np.abs(exact) < 8.0) & (exact != 0)]:
        r1, r2 = (e[np.argmin(np.abs(e - root))] for e in eigs)
        assert abs((4 * r2 - r1) / 3 - root) < 1e-6 * abs(root), root  # the lumped model


# -- the axial motion -----------------------------------------------------------------------------

@pytest.mark.parametrize("lift1, sign", [(2000.0, 1.0), (500.0, -1.0)])
def test_the_axial_motion_is_the_drag_damped_heave_of_the_whole_train(lift1, sign):
    """Closed form: M w_t = -c w with M both bodies, the pod's added mass and the line, and
    c = d(drags)/dV = rho U (A1 + A2 + d C_t L) at the hand balance's speed (1e-10: the
    balance's rounding)."""
    sys = free_pair(lift1=lift1, added2=30.0)
    speed = _hand_balance(sys, sign)[0]
    per_q = 2.0 * 0.5 + 1.5 + sys.cable.diameter * 0.02 * 40.0
    heave = -1.2 * speed * per_q / (50.0 + 80.0 + 30.0 + 0.3 * 40.0)
    axial = tc.free_axial_motion(sys)
    assert axial.heave_root == pytest.approx(heave, rel=1e-10)
    assert axial.roots[0] == 0 and axial.rigid_body_roots.tolist() == [0j]
    assert axial.stability == "stable" and "position (rigid-body)" in str(axial)
    G_ = axial.ss()
    np.testing.assert_allclose(np.sort(G_.poles().real), [heave, 0.0], rtol=1e-12, atol=0)
    assert G_.input_labels == ["F_z"] and G_.output_labels == ["z", "w"]


@pytest.mark.parametrize("case", ["balloon_flight_train", "capsule_drogue"])
def test_the_heave_damping_is_the_statics_speed_change_per_force(case):
    """A second formulation, in the standard atmosphere: a steady force F on the system
    changes the terminal speed by F/c (the steady state of the heave); the statics with the
    lower body's weight changed by -+h g give it by central differences (their error
    (h g/N)^2/8 for U ~ sqrt(N): 1e-9 here, rounding 1e-11)."""
    sys = tc.load_case(case)
    axial = tc.free_axial_motion(sys)
    m, h = sys.lower_end.body.mass, 1e-5 * sys.lower_end.body.mass
    climb = [sys.replace("lower_end.body.mass", m + d).equilibrium().climb_rate
             for d in (-h, h)]
    per_force = (climb[0] - climb[1]) / (2 * h * sys.environment.gravity)
    gain = axial.ss()(1e-9j)[1, 0].real  # w per F_z at rest (z integrates: not steady)
    assert gain == pytest.approx(per_force, rel=1e-8)
    assert gain == pytest.approx(1.0 / axial.damping, rel=1e-12)

