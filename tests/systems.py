"""Test systems and checks shared by several test modules (closed-form cases of MODEL.md
section 7, small cases in wind and in a current, the design-gradient check).

Test modules import these from here, never from one another or from conftest.
"""

import math

import control
import numpy as np

import tethercs as tc

G0 = 9.80665
GRAVITY = G0


def vacuum_system(length, tension, mass, mass_per_length, *, gravity=G0, attachment=(0.0, 0.0),
                  buoyancy_centre=(0.0, -1.0), inertia=(1.0, 1.0, 1.0, 0.0), **analysis):
    """A body on a vertical cable in vacuum; buoyancy set so that the top tension is given."""
    return tc.TetheredSystem(
        cable=tc.Cable(length=length, diameter=0.01, mass_per_length=mass_per_length),
        body=tc.Body(mass=mass, buoyancy=tension + mass * gravity,
                     inertia=tc.Inertia(*inertia), attachment=tc.Point(*attachment),
                     center_of_buoyancy=tc.Point(*buoyancy_centre)),
        environment=tc.Environment(fluid="constant", density=0.0, gravity=gravity),
        analysis=tc.Analysis(**analysis),
    )


def taut_string_system(length=100.0, tension=1000.0, mass=10.0, mass_per_length=0.1,
                       density=0.0, wind_speed=0.0, **body):
    """A point-like body on a vertical cable in a fluid of given density (0: vacuum checks).

    The buoyancy is chosen so that the tension at the top is ``tension``; the attachment is
    directly below the mass centre, so the body hangs level.
    """
    g = 9.80665
    body.setdefault("inertia", tc.Inertia(xx=1.0, yy=1.0, zz=1.0))
    body.setdefault("attachment", tc.Point(0.0, 0.5))
    return tc.TetheredSystem(
        cable=tc.Cable(length=length, diameter=0.005, mass_per_length=mass_per_length),
        body=tc.Body(mass=mass, buoyancy=tension + mass * g, **body),
        environment=tc.Environment(wind_speed=wind_speed, fluid="constant", density=density),
    )


def windy_balloon(wind_speed):
    """A point-mass-like balloon (drag only, no lift or moment) on 300 m of cable in wind.

    The wind curves the cable: the turn phi_top - phi_anchor is 2.6 deg at 4 m/s and 4.9 deg at
    5.5 m/s.
    """
    return tc.load_case("windy300").replace("environment.wind_speed", wind_speed)


WIND_PROFILES = {
    "uniform": {},
    "power": dict(wind_profile="power", power_exponent=0.2),
    "logarithmic": dict(wind_profile="logarithmic", roughness_length=0.05),
    "table": dict(wind_profile="table", wind_heights=(0.0, 20.0, 80.0, 200.0, 400.0),
                  wind_speeds=(2.0, 5.0, 7.0, 8.5, 9.0)),
}


def sheared_windy300(profile):
    """The packaged 300 m case in the ISA, 1000 m up, the winch 2 m above the ground, in a wind
    profile of :data:`WIND_PROFILES` (the atmosphere benchmark's cases)."""
    import dataclasses

    base = tc.load_case("windy300")
    env = dataclasses.replace(base.environment, fluid="isa", density=None,
                              ground_altitude=1000.0, anchor_height=2.0,
                              **WIND_PROFILES[profile])
    return dataclasses.replace(base, environment=env)


def low_roots(sys, plane, limit=3.0, in_plane=None):
    """Exact roots of the upper half plane below ``limit`` rad/s, without the neutral yaw
    (``in_plane``: the longitudinal cable theory, default the case's)."""
    r = tc.roots(sys, plane, in_plane=in_plane).roots
    return r[(np.abs(r) < limit) & (r.imag >= 0) & (np.abs(r) > 1e-6)]


def straight_current_cable():
    """A buoyant cable in a water current, straight at 72.6 deg although loaded by drag.

    Its weight in the water is negative and chosen so that ``w cos(phi) + q d K sin^2(phi) = 0``
    at the top angle the body sets: the curvature vanishes there, hence everywhere (the
    equation for phi' does not involve T), while the tension varies (31 N at the top, 206 N at
    the anchor) and the drag terms of the normal equation are all present.
    """
    rho, d, K, U = 1000.0, 0.02, 1.2, 0.25
    drag_coefficient, area, net_lift = 0.6, 0.5, 30.0
    body = tc.Body(mass=50.0, buoyancy=50.0 * GRAVITY + net_lift,
                   inertia=tc.Inertia(xx=2.0, yy=3.0, zz=3.0),
                   attachment=tc.Point(0.2, 0.4), center_of_buoyancy=tc.Point(0.0, -0.2),
                   reference_length=1.0, reference_area=area,
                   aerodynamics=tc.StaticAerodynamics(drag=tc.Curve(
                       coefficients=(drag_coefficient,))))
    phi = math.atan2(net_lift, 0.5 * rho * U**2 * area * drag_coefficient)
    weight = -0.5 * rho * d * K * U**2 * math.sin(phi) ** 2 / math.cos(phi)
    cable = tc.Cable(length=80.0, diameter=d, normal_drag_coefficient=K,
                     mass_per_length=weight / GRAVITY + rho * math.pi * d * d / 4,
                     tangential_drag_coefficient=0.01)
    return tc.TetheredSystem(cable=cable, body=body, environment=tc.Environment(
        wind_speed=U, fluid="constant", density=rho))


# -- checks shared by several test modules ----------------------------------------------------

def root_with_sections(sys, plane, root, segments, in_plane=None):
    """Newton's method to rounding on the characteristic function of ``segments`` sections:
    the root the optimiser's chain of that many sections has (an independent numpy path)."""
    f = tc.characteristic(sys, plane, segments=segments, in_plane=in_plane)
    z = complex(root)
    for _ in range(30):
        step = 1.0 / f.log_derivative_at(z)
        z -= step
        if abs(step) < 1e-15 * abs(z):
            break
    return z


def check_design_gradient(sys, problem, track, name, x0, in_plane=None):
    """The optimiser's root gradient against a central difference of the root of a chain of
    the optimiser's own sections; that chain's root against the fully accurate one."""
    n = problem.layouts[track.point].sections[track.plane]
    root = root_with_sections(sys, track.plane, track.root, n, in_plane)
    gradient = problem.root_gradient(track, problem.initial, root)[0]
    h = 1e-4
    moved = [root_with_sections(sys.replace(name, x0 + d), track.plane, root, n, in_plane)
             for d in (h, -h)]
    fd = (moved[0] - moved[1]) / (2 * h)
    # Roots to rounding (1e-14 relative) give the central difference to ~1e-9 relative of the
    # root over h; theta's central difference inside the gradient measured 3e-9 .. 3e-8.
    assert abs(gradient - fd) <= 1e-6 * abs(fd), track.plane
    # The optimiser's sections meet its tolerance (1e-6) at the tracked root
    accurate = tc.track_root(sys, track.plane, track.root, tolerance=1e-11, in_plane=in_plane)[0]
    assert abs(root - accurate) <= 1e-6 * abs(accurate)
    return fd


# ---------------------------------------------------------------- closed loops (feedback)

# A body hanging level on a light string in vacuum (MODEL.md 7(e) without the offsets that
# tilt it): m, B, g, attachment a_z below and centre of buoyancy b_z above the mass centre.
M_BODY, BUOYANCY, G, A_Z, B_Z, I_YY, LENGTH, RHO_C = 3.0, 50.0, 10.0, 1.9, -0.8, 3.5, 7.0, 1e-9
KP, KD, TAU = 4.0, 3.0, 0.2  # PD with a first-order derivative filter, on x_cm through F_x


def hanging_body():
    return tc.TetheredSystem(
        cable=tc.Cable(length=LENGTH, diameter=1e-3, mass_per_length=RHO_C),
        body=tc.Body(mass=M_BODY, buoyancy=BUOYANCY, inertia=tc.Inertia(2.0, I_YY, 3.1, 0.0),
                     attachment=tc.Point(0.0, A_Z), center_of_buoyancy=tc.Point(0.0, B_Z)),
        environment=tc.Environment(fluid="constant", density=0.0, gravity=G))


def pd():
    return control.tf([KP * TAU + KD, KP], [TAU, 1.0], inputs="x_cm", outputs="F_x")


def hand_closed_loop():
    """Coordinates (x_A, theta): kinetic energy m (x_A' - a_z theta')^2/2 + I theta'^2/2, the
    string's T0 x_A^2/(2L) with its mass rho_c L/3 at the top (T0 gamma coth(gamma L) to
    first order; its weight lowers the stiffness by w L/(2 T0)), the buoyancy-weight couple
    theta^2 (B (a_z - b_z) - W a_z)/2; the thruster
    pushes x_cm = x_A - a_z theta. K(s) = kp + kd/tau - (kd/tau^2)/(s + 1/tau)."""
    T0 = BUOYANCY - M_BODY * G
    M = np.array([[M_BODY + RHO_C * LENGTH / 3, -M_BODY * A_Z],
                  [-M_BODY * A_Z, I_YY + M_BODY * A_Z**2]])
    # the string's weight w makes the tension T0 - w (L - s): stiffness 1 / int ds/T
    w = RHO_C * G
    K = np.diag([w / np.log1p(w * LENGTH / (T0 - w * LENGTH)),
                 BUOYANCY * (A_Z - B_Z) - M_BODY * G * A_Z])
    c = np.array([1.0, -A_Z])  # x_cm, and the generalised force of F_x
    d0, c0 = KP + KD / TAU, KD / TAU**2
    Minv = np.linalg.inv(M)
    A = np.zeros((5, 5))
    A[:2, 2:4] = np.eye(2)
    A[2:4, :2] = -Minv @ K - d0 * Minv @ np.outer(c, c)
    A[2:4, 4] = c0 * Minv @ c
    A[4, :2], A[4, 4] = c, -1.0 / TAU
    return A, M, K, c


def hand_loop():
    """The rational loop K(s) c^T (M s^2 + K)^-1 c of the hanging body with the PD."""
    _, M, K, c = hand_closed_loop()
    plant = control.ss(np.block([[np.zeros((2, 2)), np.eye(2)],
                                 [-np.linalg.solve(M, K), np.zeros((2, 2))]]),
                       np.concatenate([np.zeros(2), np.linalg.solve(M, c)])[:, None],
                       np.concatenate([c, np.zeros(2)])[None, :], 0.0)
    return control.ss(control.tf([KP * TAU + KD, KP], [TAU, 1.0])) * plant


# ------------------------------------------------------------ the double pendulum
# anchor - string - rigid body - string - rigid body, in calm vacuum: its exact Lagrangian

PENDULUM_G = 10.0
PENDULUM_LOWER = dict(mass=2.0, buoyancy=40.0, inertia=(1.5, 2.5, 2.2, 0.3), lower=(0.3, 1.2),
             upper=(-0.2, -1.1), cb=(0.25, -0.4), length=4.0)
PENDULUM_TOP = dict(mass=3.0, buoyancy=50.0, inertia=(2.0, 3.5, 3.1, 0.4), attachment=(0.7, 1.9),
           cb=(0.4, -0.8), length=3.0)


def _rotation(phi, theta, psi):
    """Body axes to the world (X downwind, Y, Z up): the flight frame (x = -X, y = Y,
    z = -Z) times the yaw-pitch-roll rotation."""
    import sympy as sp

    c, s = sp.cos, sp.sin
    Rz = sp.Matrix([[c(psi), -s(psi), 0], [s(psi), c(psi), 0], [0, 0, 1]])
    Ry = sp.Matrix([[c(theta), 0, s(theta)], [0, 1, 0], [-s(theta), 0, c(theta)]])
    Rx = sp.Matrix([[1, 0, 0], [0, c(phi), -s(phi)], [0, s(phi), c(phi)]])
    return sp.diag(-1, 1, -1) * Rz * Ry * Rx


def _body_rates(phi, theta, rates):
    """Body angular velocity from the yaw-pitch-roll rates (dphi, dtheta, dpsi)."""
    import sympy as sp

    dphi, dtheta, dpsi = rates
    c, s = sp.cos, sp.sin
    return sp.Matrix([dphi - dpsi * s(theta), dtheta * c(phi) + dpsi * s(phi) * c(theta),
                      -dtheta * s(phi) + dpsi * c(phi) * c(theta)])


def _inertia(xx, yy, zz, xz):
    import sympy as sp

    return sp.Matrix([[xx, 0, -xz], [0, yy, 0], [-xz, 0, zz]])


def _point(xz):
    import sympy as sp

    return sp.Matrix([xz[0], 0, xz[1]])


PENDULUM_PLANES = {"longitudinal": [0, 3, 5, 8], "lateral": [1, 2, 4, 6, 7, 9]}


def double_pendulum_lagrangian(LOWER=PENDULUM_LOWER, TOP=PENDULUM_TOP):  # noqa: N803
    """Exact kinematics of anchor - string - rigid body - string - rigid body, linearised.

    Coordinates: each string's direction (a, b) -> (sin a cos b, sin b, cos a cos b), each
    body's roll, pitch, yaw (sympy, a test extra). Returns the equilibrium pitches, the
    squared frequencies of both planes (the stiffness is the Hessian of the potential, the
    mass matrix the kinetic energy's, both at the equilibrium), and ``(M, K, maps)``: the
    matrices on all ten coordinates and, for each body ("lower", "top"), its mass centre's
    displacement (world frame X downwind, Y, Z up) and its rotation (body axes) per change of
    the coordinates."""
    import sympy as sp
    from scipy.optimize import fsolve

    q = sp.symbols("a1 b1 r1 p1 y1 a2 b2 r2 p2 y2")
    dq = sp.symbols("da1 db1 dr1 dp1 dy1 da2 db2 dr2 dp2 dy2")
    a1, b1, r1, p1, y1, a2, b2, r2, p2, y2 = q

    def direction(a, b):
        return sp.Matrix([sp.sin(a) * sp.cos(b), sp.sin(b), sp.cos(a) * sp.cos(b)])

    R1, R2 = _rotation(r1, p1, y1), _rotation(r2, p2, y2)
    lower_point = LOWER["length"] * direction(a1, b1)
    cm1 = lower_point - R1 * _point(LOWER["lower"])
    upper_point = cm1 + R1 * _point(LOWER["upper"])
    cm2 = upper_point + TOP["length"] * direction(a2, b2) - R2 * _point(TOP["attachment"])
    cb1, cb2 = cm1 + R1 * _point(LOWER["cb"]), cm2 + R2 * _point(TOP["cb"])
    V = sum(body["mass"] * PENDULUM_G * cm[2] - body["buoyancy"] * cb[2]
            for body, cm, cb in ((LOWER, cm1, cb1), (TOP, cm2, cb2)))
    gradient = sp.lambdify([q], [sp.diff(V, x) for x in q])
    hessian = sp.lambdify([q], sp.hessian(V, q))
    parts = [(LOWER, cm1, (r1, p1), dq[2:5]), (TOP, cm2, (r2, p2), dq[7:10])]
    jacobians = [(body["mass"], sp.lambdify([q], cm.jacobian(q)),
                  _inertia(*body["inertia"]),
                  sp.lambdify([q], _body_rates(*angles, rates).jacobian(dq)))
                 for body, cm, angles, rates in parts]
    plane = PENDULUM_PLANES["longitudinal"]  # a1, p1, a2, p2
    x0 = fsolve(lambda x: np.array(gradient(_full(x, plane)), float)[plane], np.zeros(4),
                xtol=1e-14)
    q0 = _full(x0, plane)
    K = np.array(hessian(q0), float)
    Mq = sum(m * np.array(Jc(q0), float).T @ np.array(Jc(q0), float)
             + np.array(Jw(q0), float).T @ np.array(I, float) @ np.array(Jw(q0), float)
             for m, Jc, I, Jw in jacobians)
    frequencies = {name: np.sort(np.linalg.eigvals(np.linalg.solve(Mq[np.ix_(i, i)],
                                                                   K[np.ix_(i, i)])).real)
                   for name, i in PENDULUM_PLANES.items()}
    maps = {name: (np.array(Jc(q0), float), np.array(Jw(q0), float))
            for name, (_, Jc, _, Jw) in zip(("lower", "top"), jacobians)}
    return (x0[1], x0[3]), frequencies, (Mq, K, maps)


def _full(x, plane):
    q = np.zeros(10)
    q[plane] = x
    return q


def double_pendulum_system(LOWER=PENDULUM_LOWER, TOP=PENDULUM_TOP):  # noqa: N803
    top = tc.Body(mass=TOP["mass"], buoyancy=TOP["buoyancy"],
                  inertia=tc.Inertia(*TOP["inertia"]), attachment=tc.Point(*TOP["attachment"]),
                  center_of_buoyancy=tc.Point(*TOP["cb"]))
    lower = tc.RigidBody(name="lower", position=LOWER["length"], mass=LOWER["mass"],
                         buoyancy=LOWER["buoyancy"], inertia=tc.Inertia(*LOWER["inertia"]),
                         lower_attachment=tc.Point(*LOWER["lower"]),
                         upper_attachment=tc.Point(*LOWER["upper"]),
                         center_of_buoyancy=tc.Point(*LOWER["cb"]))
    cable = tc.Cable(length=LOWER["length"] + TOP["length"], diameter=1e-3,
                     mass_per_length=1e-14, bodies=(lower,))
    return tc.TetheredSystem(cable=cable, body=top, environment=tc.Environment(
        fluid="constant", density=0.0, gravity=PENDULUM_G))


# -- free systems on a glide path ----------------------------------------------------------

def curves(cl=(), cd=(), cm=()):
    return tc.StaticAerodynamics(lift=tc.Curve(coefficients=cl), drag=tc.Curve(coefficients=cd),
                                 pitching_moment=tc.Curve(coefficients=cm))


def glider(*, aero=None, m1=50.0, buoyancy1=300.0, attachment=(0.0, 0.0), centre=(0.0, 0.0),
           lower=None, length=40.0, mass_per_length=0.3, diameter=0.01, normal=1.2,
           friction=0.02, fluid="constant", altitude=1000.0):
    """A lifting top body and a free lower body on a line."""
    env = (tc.Environment(fluid="constant", density=1.2) if fluid == "constant"
           else tc.Environment())
    aero = curves(cl=(0.5, 2.0), cd=(0.2, 0.0, 1.0), cm=(0.02, -0.4)) if aero is None else aero
    lower = tc.FreePointBody(mass=80.0, drag_area=1.5, name="pod") if lower is None else lower
    return tc.TetheredSystem(
        cable=tc.Cable(length=length, diameter=diameter, mass_per_length=mass_per_length,
                       normal_drag_coefficient=normal, tangential_drag_coefficient=friction),
        body=tc.Body(mass=m1, buoyancy=buoyancy1, inertia=tc.Inertia(20.0, 30.0, 10.0),
                     attachment=tc.Point(*attachment), center_of_buoyancy=tc.Point(*centre),
                     reference_length=2.0, reference_area=2.0, aerodynamics=aero),
        environment=env, lower_end=tc.LowerEnd(kind="free", altitude=altitude, body=lower))


def capsule(**kw):
    """A rigid lifting lower body hung from its apex, behind and above its mass centre."""
    return tc.FreeRigidBody(
        mass=400.0, inertia=tc.Inertia(60.0, 80.0, 70.0), attachment=tc.Point(-1.2, -0.3),
        reference_length=2.0, reference_area=3.0, name="capsule",
        aerodynamics=curves(cl=(0.1, 1.5), cd=(0.9, 0.0, 0.8), cm=(-0.02, -0.3)), **kw)


def heavy_glide():
    """A 150 m heavy line in the ISA between a lifting top body and the capsule."""
    return glider(fluid="isa", altitude=3000.0, length=150.0, mass_per_length=0.6,
                  diameter=0.02, friction=0.03, attachment=(0.4, 0.6), centre=(0.1, -0.5),
                  buoyancy1=500.0, lower=capsule()).replace("body.reference_area", 12.0)
