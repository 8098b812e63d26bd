"""The linear model and exact roots of a free system on a glide path (both planes).

References: an independent nonlinear model written here (a rigid lifting body over a point
body, or a rigid drag-only one, on a massless rigid string with its skin friction, Newton-Euler
in a Z-up Cartesian frame with the string's tension a Lagrange multiplier, its steady glide
solved here and linearised by central differences: roots and responses); the statics' own
change of the steady glide under a steady force (the responses as omega -> 0); the vertical
path's roots and axial motion (continuity as the lift goes to zero); physical estimates of
the packaged parafoil's modes.
"""

import math

import numpy as np
import pytest
from scipy.optimize import fsolve

import tethercs as tc
from cli_helpers import run
from convergence import nearest

G = 9.80665
RHO = 1.2


def curves(cl=(), cd=(), cm=()):
    return tc.StaticAerodynamics(lift=tc.Curve(coefficients=cl), drag=tc.Curve(coefficients=cd),
                                 pitching_moment=tc.Curve(coefficients=cm))


AERO = dict(cl=(0.5, 2.0), cd=(0.2, 0.0, 1.0), cm=(0.02, -0.4))


def glider(*, aero=AERO, attachment=(0.3, 1.5), centre=(0.0, -0.2), inertia=(20.0, 30.0, 10.0),
           length=40.0, diameter=1e-4, normal=0.0, friction=0.0, mass_per_length=None,
           lower_area=1.5, in_plane="delaurier", **cable):
    """A lifting rigid body over a point body on a line (massless by default: neutrally
    buoyant, no drag, a tenth of a millimetre thick)."""
    mass_per_length = RHO * math.pi * diameter**2 / 4 if mass_per_length is None \
        else mass_per_length
    return tc.TetheredSystem(
        cable=tc.Cable(length=length, diameter=diameter, mass_per_length=mass_per_length,
                       normal_drag_coefficient=normal, tangential_drag_coefficient=friction,
                       **cable),
        body=tc.Body(mass=50.0, buoyancy=300.0, inertia=tc.Inertia(*inertia),
                     attachment=tc.Point(*attachment), center_of_buoyancy=tc.Point(*centre),
                     reference_length=2.0, reference_area=2.0, aerodynamics=curves(**aero)),
        environment=tc.Environment(fluid="constant", density=RHO),
        analysis=tc.Analysis(in_plane=in_plane),
        lower_end=tc.LowerEnd(kind="free", altitude=1000.0, body=tc.FreePointBody(
            mass=80.0, drag_area=lower_area, name="pod")))


# -- the independent reference: two bodies on a massless rigid string -----------------------

def _rodrigues(eta):
    angle = np.linalg.norm(eta)
    K = np.array([[0, -eta[2], eta[1]], [eta[2], 0, -eta[0]], [-eta[1], eta[0], 0]])
    if angle < 1e-300:
        return np.eye(3) + K
    return np.eye(3) + np.sin(angle) / angle * K + (1 - np.cos(angle)) / angle**2 * K @ K


def _jl_inverse(eta):
    """Inverse left Jacobian of SO(3): eta_t = J^-1 omega (world-frame rates)."""
    angle = np.linalg.norm(eta)
    K = np.array([[0, -eta[2], eta[1]], [eta[2], 0, -eta[0]], [-eta[1], eta[0], 0]])
    if angle < 1e-8:
        return np.eye(3) - 0.5 * K + K @ K / 12.0
    c = 1.0 / angle**2 - (1 + np.cos(angle)) / (2 * angle * np.sin(angle))
    return np.eye(3) - 0.5 * K + c * K @ K


class StringPair:
    """A rigid body (curves C_L, C_D, C_m of its angle of attack, lift normal to its velocity
    in its plane of symmetry) over a point body with drag, on a massless string of length
    L: the string's tension a Lagrange multiplier. World axes X forward, Y left, Z up; body
    axes x forward, y right, z down; the fluid streams at -V (cos g, 0, sin g)."""

    def __init__(self, sys):
        b, low = sys.body, sys.lower_end.body
        self.m1, self.m2, self.L = b.mass, low.mass, sys.cable.length
        self.B1 = b.buoyancy or 0.0
        aero = b.aerodynamics
        self.cl, self.cd, self.cm = (np.polynomial.Polynomial(c.coefficients or (0.0,)) for c in (
            aero.lift, aero.drag, aero.pitching_moment))
        self.S, self.c = b.reference_area, b.reference_length
        i = b.inertia
        self.Ib = np.array([[i.xx, 0, -i.xz], [0, i.yy, 0], [-i.xz, 0, i.zz]])
        flip = np.diag([1.0, -1.0, -1.0])  # body axes at zero rotation in world axes
        self.Ib = flip @ self.Ib @ flip  # in the axes the rotation R turns
        self.a = flip @ np.array([b.attachment.x, 0, b.attachment.z])
        self.cb = flip @ np.array([b.center_of_buoyancy.x, 0, b.center_of_buoyancy.z])
        self.flip, self.CDA = flip, getattr(low, "drag_area", None)
        c = sys.cable  # its skin friction on the straight string (no other load on it)
        self.friction = 0.5 * RHO * c.friction_length * c.tangential_drag_coefficient * c.length
        self.V = self.gamma = self.R0 = None

    def string_friction(self, e, v2):
        """The skin friction on the whole string along e (its tangential velocity is the
        pod's, the string being rigid)."""
        vt = e @ (-self.V * np.array([np.cos(self.gamma), 0, np.sin(self.gamma)]) - v2)
        return self.friction * abs(vt) * vt

    def top_loads(self, v, R):
        """Force and moment about the mass centre of the top body's own loads."""
        air = v + self.V * np.array([np.cos(self.gamma), 0, np.sin(self.gamma)])
        vb = (R @ self.flip).T @ air
        alpha = np.arctan2(vb[2], vb[0])
        q = 0.5 * RHO * air @ air
        lift = np.array([vb[2], 0, -vb[0]]) / np.hypot(vb[0], vb[2])
        fb = q * self.S * (self.cl(alpha) * lift - self.cd(alpha) * vb / np.linalg.norm(vb))
        F = R @ self.flip @ fb + np.array([0, 0, self.B1 - self.m1 * G])
        Mo = R @ self.flip @ np.array([0, q * self.S * self.c * self.cm(alpha), 0]) \
            + np.cross(R @ self.cb, [0, 0, self.B1])
        return F, Mo

    def lower_loads(self, v):
        air = v + self.V * np.array([np.cos(self.gamma), 0, np.sin(self.gamma)])
        return -0.5 * RHO * self.CDA * np.linalg.norm(air) * air + np.array(
            [0, 0, -self.m2 * G])

    def rhs(self, x, forcing=np.zeros(9)):
        """The state's rate; ``forcing``: a force on the top body's mass centre, a moment on
        it and a force on the lower body (world axes)."""
        r1, eta, r2, v1, w, v2 = x[:3], x[3:6], x[6:9], x[9:12], x[12:15], x[15:]
        R = _rodrigues(eta) @ self.R0
        arm = R @ self.a
        Iw = R @ self.Ib @ R.T
        F1, M1 = self.top_loads(v1, R)
        F2 = self.lower_loads(v2)
        F1, M1, F2 = F1 + forcing[:3], M1 + forcing[3:6], F2 + forcing[6:]
        d = r1 + arm - r2
        e = d / np.linalg.norm(d)
        friction = self.string_friction(e, v2)  # T(L) = T(0) - friction

        def accelerations(tension):
            a1 = (F1 - (tension - friction) * e) / self.m1
            dw = np.linalg.solve(Iw, M1 + np.cross(arm, -(tension - friction) * e)
                                 - np.cross(w, Iw @ w))
            a2 = (F2 + tension * e) / self.m2
            return a1, dw, a2

        def constraint(tension):  # the second derivative of |d|^2 / 2
            a1, dw, a2 = accelerations(tension)
            rel = v1 + np.cross(w, arm) - v2
            acc = a1 + np.cross(dw, arm) + np.cross(w, np.cross(w, arm)) - a2
            return d @ acc + rel @ rel

        c0, c1 = constraint(0.0), constraint(1.0)
        a1, dw, a2 = accelerations(-c0 / (c1 - c0))
        return np.concatenate([v1, _jl_inverse(eta) @ w, v2, a1, dw, a2])

    def trim(self, guess):
        """The steady glide: (V, gamma, pitch, the string's angle, tension) with every load
        balanced, from a guess."""

        def residual(p):
            self.V, self.gamma, pitch, angle, tension = p
            R = _rodrigues(np.array([0, -pitch, 0]))  # nose up: about -Y (the right wing)
            F1, M1 = self.top_loads(np.zeros(3), R)
            e = np.array([np.cos(angle), 0, np.sin(angle)])
            F2 = self.lower_loads(np.zeros(3))
            pull = tension - self.string_friction(e, np.zeros(3))  # at the top; tension below
            top = F1 - pull * e
            moment = M1 + np.cross(R @ self.a, -pull * e)
            return [*(top[[0, 2]] / 1e3), moment[1] / 1e3, *((F2 + tension * e)[[0, 2]] / 1e3)]

        p = fsolve(residual, guess, xtol=1e-14)
        assert np.max(np.abs(residual(p))) < 1e-12
        self.V, self.gamma, pitch, angle, tension = p
        self.R0 = _rodrigues(np.array([0, -pitch, 0]))
        r1 = np.zeros(3)
        r2 = r1 + self.R0 @ self.a - self.L * np.array([np.cos(angle), 0, np.sin(angle)])
        return np.concatenate([r1, np.zeros(3), r2, np.zeros(9)]), p

    def jacobians(self, x0, step=1e-5):
        """d rhs / d state and d rhs / d forcing by central differences."""
        J, B = np.empty((18, 18)), np.empty((18, 9))
        for k in range(18):
            e = np.zeros(18)
            e[k] = step
            J[:, k] = (self.rhs(x0 + e) - self.rhs(x0 - e)) / (2 * step)
        for k in range(9):
            e = np.zeros(9)
            e[k] = 1.0  # the rate is affine in the forcing
            B[:, k] = self.rhs(x0, e) - self.rhs(x0, -e)
        return J, B / 2.0

    def eigenvalues(self, x0, step=1e-5):
        return np.linalg.eigvals(self.jacobians(x0, step)[0])


class RigidPair(StringPair):
    """The same with a rigid drag-only lower body (a constant drag coefficient at its mass
    centre, hung from its attachment): 24 states, its rotation and rates after the top
    body's."""

    def __init__(self, sys):
        super().__init__(sys)
        low = sys.lower_end.body
        i = low.inertia
        self.I2 = self.flip @ np.array([[i.xx, 0, -i.xz], [0, i.yy, 0], [-i.xz, 0, i.zz]]) \
            @ self.flip
        self.a2 = self.flip @ np.array([low.attachment.x, 0, low.attachment.z])
        self.CDA = low.reference_area * float(low.aerodynamics.drag(0.0))
        self.R02 = None

    def rhs(self, x):
        r1, eta, r2, eta2, v1, w, v2, w2 = (x[3 * k:3 * k + 3] for k in range(8))
        R, R2 = _rodrigues(eta) @ self.R0, _rodrigues(eta2) @ self.R02
        arm, arm2 = R @ self.a, R2 @ self.a2
        Iw, I2w = R @ self.Ib @ R.T, R2 @ self.I2 @ R2.T
        F1, M1 = self.top_loads(v1, R)
        F2 = self.lower_loads(v2)
        d = r1 + arm - r2 - arm2
        e = d / np.linalg.norm(d)

        def accelerations(tension):
            a1 = (F1 - tension * e) / self.m1
            dw = np.linalg.solve(Iw, M1 + np.cross(arm, -tension * e) - np.cross(w, Iw @ w))
            a2 = (F2 + tension * e) / self.m2
            dw2 = np.linalg.solve(I2w, np.cross(arm2, tension * e) - np.cross(w2, I2w @ w2))
            return a1, dw, a2, dw2

        def constraint(tension):
            a1, dw, a2, dw2 = accelerations(tension)
            rel = v1 + np.cross(w, arm) - v2 - np.cross(w2, arm2)
            acc = (a1 + np.cross(dw, arm) + np.cross(w, np.cross(w, arm))
                   - a2 - np.cross(dw2, arm2) - np.cross(w2, np.cross(w2, arm2)))
            return d @ acc + rel @ rel

        c0, c1 = constraint(0.0), constraint(1.0)
        a1, dw, a2, dw2 = accelerations(-c0 / (c1 - c0))
        return np.concatenate([v1, _jl_inverse(eta) @ w, v2, _jl_inverse(eta2) @ w2, a1, dw,
                               a2, dw2])

    def trim(self, guess):
        """(V, gamma, the top's pitch, the lower body's pitch, the string's angle, tension)."""

        def residual(p):
            self.V, self.gamma, pitch, pitch2, angle, tension = p
            R, R2 = (_rodrigues(np.array([0, -t, 0])) for t in (pitch, pitch2))
            F1, M1 = self.top_loads(np.zeros(3), R)
            e = np.array([np.cos(angle), 0, np.sin(angle)])
            F2 = self.lower_loads(np.zeros(3))
            top, bottom = F1 - tension * e, F2 + tension * e
            moments = M1 + np.cross(R @ self.a, -tension * e), np.cross(R2 @ self.a2,
                                                                       tension * e)
            return [*(top[[0, 2]] / 1e3), moments[0][1] / 1e3, *(bottom[[0, 2]] / 1e3),
                    moments[1][1] / 1e3]

        p = fsolve(residual, guess, xtol=1e-14)
        assert np.max(np.abs(residual(p))) < 1e-12
        self.V, self.gamma, pitch, pitch2, angle, _ = p
        self.R0, self.R02 = (_rodrigues(np.array([0, -t, 0])) for t in (pitch, pitch2))
        r2 = self.R0 @ self.a - self.L * np.array([np.cos(angle), 0, np.sin(angle)]) \
            - self.R02 @ self.a2
        return np.concatenate([np.zeros(6), r2, np.zeros(15)])

    def eigenvalues(self, x0, step=1e-5):
        J = np.empty((24, 24))
        for k in range(24):
            e = np.zeros(24)
            e[k] = step
            J[:, k] = (self.rhs(x0 + e) - self.rhs(x0 - e)) / (2 * step)
        return np.linalg.eigvals(J)


@pytest.fixture(scope="module")
def pair():
    sys = glider()
    eq = sys.equilibrium()
    ref = StringPair(sys)
    angle = float(eq.profile.cable_state(sys.cable.length)[1])
    x0, p = ref.trim([eq.stream_speed, eq.path_angle, eq.bodies[0].trim_pitch, angle,
                      eq.tension_bottom])
    return sys, eq, ref, x0, p


def _exact_motions(sys):
    """The exact roots of both planes but the rigid-body ones, with multiplicity."""
    exact = []
    for plane in ("longitudinal", "lateral"):
        rs = tc.roots(sys, plane)
        assert rs.certified and rs.rigid_body_roots.tolist() == [0j, 0j]
        assert rs.multiplicity[rs.rigid_body].tolist() == [2]
        exact += [r for r, m, rigid in zip(rs.roots, rs.multiplicity, rs.rigid_body)
                  if not rigid for _ in range(m)]
    return np.array(exact)


def test_the_glide_statics_meet_the_reference_balance(pair):
    sys, eq, ref, x0, (V, gamma, pitch, angle, tension) = pair
    assert eq.stream_speed == pytest.approx(V, rel=1e-9)
    assert eq.path_angle == pytest.approx(gamma, abs=1e-9)
    assert eq.bodies[0].trim_pitch == pytest.approx(pitch, abs=1e-9)
    assert eq.tension_bottom == pytest.approx(tension, rel=1e-9)
    lin = tc.free_linearize(sys)
    for end in lin.ends:  # each body in balance with the line's pull at its trim
        assert np.max(np.abs(end.residual)) < 1e-7 * eq.tension_top


def _nonzero(values, count):
    """The values but the ``count`` nearest zero."""
    values = np.asarray(values)
    return values[np.argsort(np.abs(values))[count:]]


def _assert_same_roots(exact, reference, bound):
    """Each exact root against the reference's nearest, one to one, within ``bound`` of the
    largest root."""
    assert len(exact) == len(reference)
    matched = nearest(reference, exact)
    assert len(set(matched.tolist())) == len(reference)
    np.testing.assert_allclose(exact, matched, rtol=0, atol=bound * np.abs(reference).max())


def test_both_planes_meet_the_independent_two_body_model(pair):
    """The reference's 18 eigenvalues: 6 at zero (the two translations in the plane, the
    lateral translation and the heading, and the string's constraint g, g_t), the others the
    exact roots of both planes (2 + 2 rigid-body roots there). Central differences of
    step 1e-5 (measured: 1e-8 relative, rounding and truncation alike); the line
    weighs 1e-8 of the bodies. Bound 1e-6 relative."""
    sys, eq, ref, x0, _ = pair
    reference = _nonzero(ref.eigenvalues(x0), 6)
    exact = _exact_motions(sys)
    assert len(exact) == 12
    _assert_same_roots(exact, reference, 1e-6)
    assert np.abs(reference).min() > 1e-3 * np.abs(reference).max()  # no zero among them


def test_a_product_of_inertia_meets_the_independent_model(pair):
    """I_xz turned into the flight frame by the trim pitch (-62 deg of path): roll and yaw
    coupled by inertia, against the reference's world-frame Euler equations (bound 1e-6)."""
    sys = glider(inertia=(20.0, 30.0, 10.0, 6.0))
    eq = sys.equilibrium()
    ref = StringPair(sys)
    angle = float(eq.profile.cable_state(sys.cable.length)[1])
    x0, _ = ref.trim([eq.stream_speed, eq.path_angle, eq.bodies[0].trim_pitch, angle,
                      eq.tension_bottom])
    exact = _exact_motions(sys)
    _assert_same_roots(exact, _nonzero(ref.eigenvalues(x0), 6), 1e-6)
    plain = _nonzero(pair[2].eigenvalues(pair[3]), 6)  # without I_xz
    assert np.abs(nearest(plain, exact) - exact).max() > 1e-2


def test_the_lines_skin_friction_meets_the_independent_model():
    """A straight line with skin friction only (weightless in the fluid, no cross-flow drag,
    no added mass): the friction's speed derivative along the line, its turn with the line
    (the mean h exact on it) and the tension's growth along it, against the reference with
    the string's friction (its tangential velocity the pod's). The friction is 7 % of the
    tension; the line's own mass 3e-6 of the bodies': bound 2e-5 of the largest root."""
    sys = glider(aero=dict(AERO, cl=(0.1, 2.0)), lower_area=0.1, diameter=2e-3, friction=1.0,
                 tangential_drag_reference="circumference", added_mass_coefficient=0.0)
    eq = sys.equilibrium()  # the line 63 deg off the stream, which runs up along it
    assert 0.03 < 1 - eq.tension_top / eq.tension_bottom < 0.2
    ref = StringPair(sys)
    angle = float(eq.profile.cable_state(sys.cable.length)[1])
    x0, _ = ref.trim([eq.stream_speed, eq.path_angle, eq.bodies[0].trim_pitch, angle,
                      eq.tension_bottom])
    _assert_same_roots(_exact_motions(sys), _nonzero(ref.eigenvalues(x0), 6), 2e-5)


def _with_pod_buoyancy(sys, buoyancy):
    return sys.replace("lower_end.body", tc.FreePointBody(mass=80.0, buoyancy=buoyancy,
                                                          drag_area=sys.lower_end.body.drag_area,
                                                          name="pod"))


@pytest.mark.parametrize("line", [
    dict(),  # massless
    dict(aero=dict(AERO, cl=(0.1, 2.0)), lower_area=0.1, diameter=2e-3, friction=1.0,
         tangential_drag_reference="circumference", added_mass_coefficient=0.0)])
def test_the_steady_response_is_the_change_of_the_steady_glide(line):
    """A steady force up on the pod (its buoyancy) moves the system to a new steady glide:
    the responses of the line's angle at the pod and of the top body's pitch as omega -> 0
    (their real parts at 1e-4 of the pendulum rate: O(omega^2)) are the statics' changes by
    central differences (+-1 N of 785 N). On a straight line (massless; friction only) the
    paper's theory drops nothing: 1e-4 (measured 3e-6). The speed's change enters through
    every velocity derivative."""
    sys = _with_pod_buoyancy(glider(**line), 10.0)

    def shape(extra):
        eq = _with_pod_buoyancy(sys, 10.0 + extra).equilibrium()
        assert max(np.ptp(eq.profile.angle), 0.0) < 1e-9  # straight
        return np.array([float(eq.profile.cable_state(0.0)[1]), eq.bodies[0].trim_pitch])

    statics = (shape(1.0) - shape(-1.0)) / 2.0
    rate = 1e-4 * tc.free_characteristic(sys, "longitudinal").scales["pendulum"]
    H = tc.frequency_response(sys, [rate], "longitudinal", inputs=["pod_F_z"],
                              outputs=["pod_slope", "theta"])
    np.testing.assert_allclose(H.frdata[:, 0, 0].real, statics, rtol=1e-4)


# Signals in tethercs' axes (y to starboard, rotations about x forward, y starboard, z down)
# from the reference's state and forcing (Y left, Z up): (index, sign).
_STATE = {"x_cm": (0, 1), "y_cm": (1, -1), "z_cm": (2, 1), "phi": (3, 1), "theta": (4, -1),
          "psi": (5, -1), "pod_x_cm": (6, 1), "pod_y_cm": (7, -1), "pod_z_cm": (8, 1)}
_FORCING = {"F_x": (0, 1), "F_y": (1, -1), "F_z": (2, 1), "M_x": (3, 1), "M_y": (4, -1),
            "M_z": (5, -1), "pod_F_x": (6, 1), "pod_F_y": (7, -1), "pod_F_z": (8, 1)}


def _output_rows(ref, x0, names):
    """Rows of C over the reference's state for tethercs' signals: the mass centres and
    rotations, the attachment (the mass centre and the arm turned) and the string's turn
    towards its normal at the pod (its direction's change, relative to its length)."""
    arm = ref.R0 @ ref.a
    e = (x0[:3] + arm - x0[6:9]) / ref.L
    flip = np.diag([1.0, -1.0, 1.0])  # Y left to starboard
    attach = np.hstack([np.eye(3), -np.array([[0, -arm[2], arm[1]], [arm[2], 0, -arm[0]],
                                              [-arm[1], arm[0], 0]]), np.zeros((3, 3))])
    turn = (np.eye(3) - np.outer(e, e)) @ (attach - np.hstack([np.zeros((3, 6)), np.eye(3)])
                                           ) / ref.L  # d e over (r1, eta, r2)
    normal = np.array([-e[2], 0.0, e[0]])  # the profile's n: (-sin phi, cos phi) in (x, Z)
    rows = []
    for name in names:
        row = np.zeros(18)
        if name in _STATE:
            row[_STATE[name][0]] = _STATE[name][1]
        elif name.endswith("_A"):
            row[:9] = (flip @ attach)["xyz".index(name[0])]
        else:  # pod_slope
            row[:9] = (normal if "z_cm" in names else flip @ np.eye(3)[1]) @ turn
        rows.append(row)
    return np.array(rows)


def test_the_responses_meet_the_independent_two_body_model(pair):
    """Every signal of both planes at 0.3, 1 and 5 rad/s against C (i omega - J)^-1 B of
    the reference: within 1e-6 of each output's largest response (central differences;
    measured 5e-9 to 5e-7)."""
    sys, eq, ref, x0, _ = pair
    J, B = ref.jacobians(x0)
    omega = np.array([0.3, 1.0, 5.0])
    for plane in ("longitudinal", "lateral"):
        H = tc.frequency_response(sys, omega, plane)
        C = _output_rows(ref, x0, H.output_labels)
        Bs = np.stack([B[:, _FORCING[n][0]] * _FORCING[n][1] for n in H.input_labels], axis=1)
        for k, w in enumerate(omega):
            want = C @ np.linalg.solve(1j * w * np.eye(18) - J, Bs)
            scale = np.abs(want).max(axis=1, keepdims=True)
            assert np.all(scale > 0)
            error = np.abs(H.frdata[:, :, k] - want) / scale
            assert error.max() < 1e-6, (plane, w, error.max(axis=1))


# -- continuity: as the lift goes to zero, the vertical path -------------------------------

def _point_like(lift, **kw):
    """A body whose lift is a constant (zero: the vertical path), its drag at its mass
    centre, hung from an attachment on the vertical below it: a heavy line with drag."""
    return glider(aero=dict(cl=(lift,) if lift else (), cd=(0.8,), cm=()), centre=(0.0, 0.0),
                  attachment=(0.0, 1.5), diameter=0.004, mass_per_length=0.05, normal=1.2,
                  friction=0.01, length=30.0, **kw)


def _distance(a, b):
    """The largest distance from a root of ``a`` to the nearest root of ``b``."""
    a, b = np.atleast_1d(a), np.atleast_1d(b)
    return float(np.max(np.min(np.abs(a[:, None] - b[None, :]), axis=1)))


def test_a_vanishing_lift_tends_to_the_vertical_path():
    """The glide model with a lift coefficient 1e-3 and 1e-4 against the vertical path's
    planes and axial motion: every vertical root (bar its zero) has a glide root within a
    distance falling in proportion to the lift (0.1 and 0.01 of the largest root's size are
    allowed; measured some 1e-3 and 1e-4)."""
    vertical = _point_like(0.0)
    assert not vertical.equilibrium().is_glide
    heave = tc.free_axial_motion(vertical).heave_root
    gaps = []
    for lift in (1e-3, 1e-4):
        sys = _point_like(lift)
        assert sys.equilibrium().is_glide
        gap = 0.0
        for plane in ("longitudinal", "lateral"):
            ref = tc.roots(vertical, plane)
            want = ref.roots[~ref.rigid_body]
            if plane == "longitudinal":
                want = np.append(want, heave)
            rs = tc.roots(sys, plane)
            assert rs.certified
            gap = max(gap, _distance(want, rs.roots) / np.abs(want).max())
        gaps.append(gap)
    assert gaps[0] < 0.1 and gaps[1] < 0.01 and gaps[1] < 0.3 * gaps[0]


# -- the rigid-body roots ------------------------------------------------------------------

def test_the_double_zero_root_is_certified_and_rigid():
    """On a heavy line with drag (curved): in the plane both translations; across it the
    translation and the heading, whose double root holds only where the line's coefficients
    agree with the statics (integrated apart, in tension and angle): a wrong sign of the
    cross-flow term of G leaves a simple root there and fails this test."""
    sys = glider(diameter=0.004, mass_per_length=0.05, normal=1.2, friction=0.01)
    for plane in ("longitudinal", "lateral"):
        rs = tc.roots(sys, plane)
        assert rs.certified, rs.notes
        assert rs.rigid_body.sum() == 1 and rs.roots[rs.rigid_body] == 0
        assert rs.multiplicity[rs.rigid_body] == 2 and rs.errors[rs.rigid_body] == 0
        assert rs.dominant != 0 and rs.count == rs.multiplicity.sum()
        f = rs.function
        assert abs(f(np.array([0j]))[0]) < 1e-12 * np.abs(f(np.array([0.1j]))[0])


GONDOLA = dict(mass=80.0, inertia=tc.Inertia(6.0, 8.0, 7.0), attachment=tc.Point(0.0, -0.6),
               reference_length=1.0, reference_area=1.0, name="gondola")


def test_a_rigid_lower_body_meets_the_independent_model():
    """A rigid drag-only gondola hung from its attachment 0.6 m above its mass centre: its
    pitch, roll and yaw on the line. The reference's 24 eigenvalues: 8 at zero (the string's
    constraint, the translations, the heading, the gondola's free yaw about its attachment,
    a double root), the others the exact roots of both planes (bound 1e-6)."""
    sys = glider().replace("lower_end.body", tc.FreeRigidBody(
        aerodynamics=curves(cd=(0.8,)), **GONDOLA))
    eq = sys.equilibrium()
    ref = RigidPair(sys)
    angle = float(eq.profile.cable_state(sys.cable.length)[1])
    x0 = ref.trim([eq.stream_speed, eq.path_angle, eq.bodies[0].trim_pitch,
                   eq.bodies[1].trim_pitch, angle, eq.tension_bottom])
    exact = []
    for plane in ("longitudinal", "lateral"):
        rs = tc.roots(sys, plane)
        assert rs.certified
        exact += [r for r, m in zip(rs.roots, rs.multiplicity) if r != 0 for _ in range(m)]
    _assert_same_roots(np.array(exact), _nonzero(ref.eigenvalues(x0), 8), 1e-6)


def test_a_neutral_yaw_beside_the_rigid_body_roots_is_counted_not_marked():
    """A drag-only gondola hung on its axis has no stiffness in yaw about its attachment:
    two more roots at zero across the path, a zero of multiplicity 4, counted on a small
    square's boundary (beyond the map's resolution) and certified, none marked rigid."""
    gondola = tc.FreeRigidBody(aerodynamics=curves(cd=(0.8,)), **GONDOLA)
    rs = tc.roots(glider().replace("lower_end.body", gondola), "lateral")
    assert rs.certified and rs.count == rs.multiplicity.sum()
    assert rs.multiplicity[rs.roots == 0].tolist() == [4] and not rs.rigid_body.any()
    assert any("4 roots at 0" in n and "neutral motion" in n for n in rs.notes)


# -- the packaged parafoil -----------------------------------------------------------------

@pytest.fixture(scope="module")
def parafoil():
    sys = tc.load_case("parafoil_payload")
    return sys, {plane: tc.roots(sys, plane) for plane in ("longitudinal", "lateral")}


def _canopy_arm(sys, eq):
    """The payload to the canopy's mass centre [m] (the riser, then the rigging)."""
    _, _, x, z = (float(v) for v in eq.profile.cable_state(sys.cable.length))
    pitch, a = eq.bodies[0].trim_pitch, sys.body.attachment
    down = (a.x * math.cos(pitch) + a.z * math.sin(pitch),  # the arm in (x, up)
            a.x * math.sin(pitch) - a.z * math.cos(pitch))
    return math.hypot(x - down[0], z - down[1])


def test_the_parafoils_modes_make_physical_sense(parafoil):
    """Independent estimates of each mode (bounds say how rough each is)."""
    sys, sets = parafoil
    eq = sys.equilibrium()
    lon, lat = sets["longitudinal"], sets["lateral"]
    assert lon.certified and lat.certified
    assert lon.stability == "stable" and lon.roots[lon.rigid_body] == 0
    motions = lon.roots[~lon.rigid_body & (lon.roots.imag > 0)]
    # Lanchester's phugoid: the exchange of speed and height at sqrt(2) g / V, damped by
    # the glide's drag, damping ratio (D/L)/sqrt(2) (a point mass; here within 25 %)
    glide_ratio = -1.0 / math.tan(eq.path_angle)
    phugoid = motions[np.argmin(np.abs(motions))]
    assert abs(phugoid) == pytest.approx(math.sqrt(2) * G / eq.stream_speed, rel=0.25)
    assert -phugoid.real / abs(phugoid) == pytest.approx(1 / (math.sqrt(2) * glide_ratio),
                                                         rel=0.25)
    # the canopy and riser swinging about the heavy payload under the line's pull T l, its
    # inertia I_yy + m l^2 (the canopy's angle-of-attack stiffness adds up to as much
    # again: within [1, 2.5] of that estimate), well damped by its lift slope
    arm = _canopy_arm(sys, eq)
    estimate = math.sqrt(eq.tension_top * arm / (sys.body.inertia.yy + sys.body.mass * arm**2))
    swing = motions[(np.abs(motions) > estimate) & (np.abs(motions) < 2.5 * estimate)]
    assert len(swing) == 1 and 0.2 < -swing[0].real / abs(swing[0]) < 0.8
    # the riser's first mode in each plane: a taut string between heavy ends
    string = math.pi * math.sqrt(eq.tension_top / sys.cable.virtual_mass_per_length(
        eq.bodies[0].density)) / sys.cable.length
    for rs in (lon, lat):
        first = rs.roots[np.argmin(np.abs(rs.roots - 1j * string))]
        assert first.imag == pytest.approx(string, rel=0.05) and first.real < 0
    # across the path the payload swings sideways under the canopy, a pendulum of the arm;
    # a canopy without lateral derivatives (no side force, weathercock or dihedral effect)
    # leaves it undamped (a slow growth) and adds a neutral motion to the rigid-body roots
    sideways = lat.roots[np.argmin(np.abs(lat.roots - 1j * math.sqrt(G / arm)))]
    assert sideways.imag == pytest.approx(math.sqrt(G / arm), rel=0.1)
    assert abs(sideways.real) < 0.1 * sideways.imag
    near = np.abs(lat.roots) < 1e-3
    assert lat.multiplicity[near].sum() == 3 and not lat.rigid_body.any()
    assert any("a neutral motion besides them" in n for n in lat.notes)


def test_the_command_line_prints_the_glide_paths_roots_and_responses(capsys, tmp_path):
    code, out, err = run(capsys, "roots", "parafoil_payload")
    assert code == 0, err
    assert "rigid" in out and "longitudinal" in out and "lateral" in out
    assert "axial" not in out  # the motion along the path is in the longitudinal plane
    code, out, err = run(capsys, "bode", "parafoil_payload", "--plane", "lateral", "--input",
                         "payload_F_y", "--output", "payload_y_cm", "--omega", "0.1:10:20",
                         "-o", str(tmp_path / "b.png"))
    assert code == 0 and (tmp_path / "b.png").exists(), err


# -- what is not built yet -----------------------------------------------------------------

def test_what_the_glide_path_does_not_take_yet_is_refused_by_field():
    sys = glider()
    with pytest.raises(tc.CaseError) as err:
        tc.roots(glider(in_plane="coupled"), "longitudinal")
    assert err.value.field == "analysis.in_plane"
    with pytest.raises(tc.CaseError) as err:
        tc.roots(sys, "longitudinal", in_plane="coupled")
    assert err.value.field == "in_plane"
    assert tc.roots(glider(in_plane="coupled"), "lateral").certified  # the paper's anyway
    with pytest.raises(tc.CaseError, match="glide path") as err:
        tc.free_axial_motion(sys)
    assert err.value.field == "body.aerodynamics.lift"
    with pytest.raises(tc.CaseError, match="glide path") as err:  # the longitudinal is built
        tc.lumped_ss(sys, "lateral")
    assert err.value.field == "plane"
