"""The coupled theory's junction on a windy curved cable against an independent nonlinear
lumped-mass model written here, linearised by central differences and extrapolated in N.

A drag body at mid-cable kinks the cable by 2.9 deg (the whole cable turns by 7.2 deg): there
the paper's theory is off by some 6e-3, while the coupled theory's junction is exact to first
order. The lumped model converges as N^-2 (Richardson on N = 40, 80); its links' strain
(1e-8) and the extrapolation leave some 5e-6: the bound is 2e-5.
"""

import math

import numpy as np
import pytest

import tethercs as tc
from convergence import assert_extrapolates_to, nearest, slowest_oscillatory

RHO, U, G = 1.225, 5.5, 9.80665
L, D, RC, K, CA0, CA = 300.0, 0.01, 0.1, 1.2, 0.01, 1.0
MT, BT = 20.0, 1500.0
SP, MP, CDA, BP = 150.0, 5.0, 3.0, 10.0
AREA = math.pi * D**2 / 4


def system(in_plane="coupled"):
    """A point balloon (its mass centre, buoyancy and attachment at one point, no
    aerodynamics) on 300 m of cable in wind, a drag body halfway."""
    body = tc.Body(mass=MT, buoyancy=BT, inertia=tc.Inertia(2.0, 2.0, 2.0), attachment=tc.Point())
    cable = tc.Cable(length=L, diameter=D, mass_per_length=RC, normal_drag_coefficient=K,
                     tangential_drag_coefficient=CA0,
                     bodies=(tc.PointBody(name="drogue", position=SP, mass=MP, drag_area=CDA,
                                          buoyancy=BP),))
    return tc.TetheredSystem(cable=cable, body=body, environment=tc.Environment(
        fluid="constant", density=RHO, wind_speed=U), analysis=tc.Analysis(in_plane=in_plane))


class Lumped:
    """N stiff links (strain 1e-8 at the largest tension) between the anchor and the top
    node; Hoerner drag and the added mass normal to each link at its midpoint, half to each
    end; the point body and the top body are nodes with their own mass and loads."""

    def __init__(self, n, eq, strain=1e-8):
        self.n, self.h = n, L / n
        self.j = int(round(SP / self.h))
        assert abs(self.j * self.h - SP) < 1e-9
        self.EA = max(eq.profile.tension) / strain
        m = np.full(n, RC * self.h); m[-1] = RC * self.h / 2 + MT
        m[self.j - 1] += MP
        self.m = m
        ext = np.zeros((n, 3)); ext[:, 2] -= m * G
        ext[-1, 2] += BT; ext[self.j - 1, 2] += BP
        self.ext = ext
        # initial positions from the equilibrium profile (cable frame X downwind, Z up)
        s = self.h * np.arange(1, n + 1)
        _, _, x, z = eq.profile.cable_state(s)
        self.r0 = np.column_stack([x, np.zeros(n), z])
    def forces(self, r, v):
        n, h = self.n, self.h
        p = np.vstack([np.zeros(3), r]); w = np.vstack([np.zeros(3), v])
        d = p[1:] - p[:-1]; l = np.linalg.norm(d, axis=1); e = d / l[:, None]
        T = self.EA * (l / h - 1.0)
        F = self.ext.copy()
        F -= T[:, None] * e          # link k pulls node k toward node k-1
        F[:-1] += T[1:, None] * e[1:]
        vm = 0.5 * (w[1:] + w[:-1])
        rel = np.array([U, 0, 0]) - vm
        vt = (rel * e).sum(1)[:, None] * e; vn = rel - vt
        fl = 0.5 * RHO * D * K * np.linalg.norm(vn, axis=1)[:, None] * vn * h \
            + 0.5 * RHO * D * CA0 * np.linalg.norm(vt, axis=1)[:, None] * vt * h
        fl[:, 2] += RHO * AREA * G * h          # the cable's buoyancy
        F += 0.5 * fl; F[:-1] += 0.5 * fl[1:]
        relp = np.array([U, 0, 0]) - v[self.j - 1]
        F[self.j - 1] += 0.5 * RHO * CDA * np.linalg.norm(relp) * relp
        # masses: node mass plus added mass normal to the adjacent links
        Madd = CA * RHO * AREA * h * 0.5 * (np.eye(3) - e[:, :, None] * e[:, None, :])
        M = self.m[:, None, None] * np.eye(3) + Madd
        M[:-1] += Madd[1:]
        return F, M
    def rhs(self, x):
        n = self.n
        r, v = x[:3 * n].reshape(n, 3), x[3 * n:].reshape(n, 3)
        F, M = self.forces(r, v)
        a = np.linalg.solve(M, F[..., None])[..., 0]
        return np.concatenate([v.ravel(), a.ravel()])
    def link_loads(self, e):
        """Static drag and buoyancy-corrected loads of one link of direction e (no weight)."""
        rel = np.array([U, 0.0, 0.0])
        vt = (rel @ e) * e; vn = rel - vt
        f = 0.5 * RHO * D * K * np.linalg.norm(vn) * vn * self.h \
            + 0.5 * RHO * D * CA0 * np.linalg.norm(vt) * vt * self.h
        f[2] += RHO * AREA * G * self.h
        return f
    def statics(self):
        """March down from the top: each link's force balances everything above it."""
        n = self.n
        ext = self.ext.copy()
        ext[self.j - 1] += 0.5 * RHO * CDA * U * np.array([U, 0.0, 0.0])
        pos = np.zeros((n + 1, 3))
        above = np.zeros(3)  # force the link above a node exerts on it (pull upward)
        carried = np.zeros(3)  # half loads of the link above, on this node
        for k in range(n, 0, -1):  # link k joins nodes k-1 and k; node k's balance
            e = np.array([0.0, 0.0, 1.0]) if k == n else e
            for _ in range(60):
                force = ext[k - 1] + above + carried + 0.5 * self.link_loads(e)
                T = np.linalg.norm(force)
                e_new = force / T
                if np.linalg.norm(e_new - e) < 1e-16:
                    break
                e = e_new
            pos[k - 1] = pos[k] - self.h * (1.0 + T / self.EA) * e
            above, carried = T * e, 0.5 * self.link_loads(e)  # on node k-1
        r = pos[1:] - pos[0]
        return r
    def roots(self):
        n = self.n
        r = self.statics()
        x0 = np.concatenate([r.ravel(), np.zeros(3 * n)])
        J = np.zeros((6 * n, 6 * n))
        steps = np.concatenate([np.full(3 * n, 1e-6), np.full(3 * n, 1e-6)])
        for k in range(6 * n):
            dx = np.zeros(6 * n); dx[k] = steps[k]
            J[:, k] = (self.rhs(x0 + dx) - self.rhs(x0 - dx)) / (2 * steps[k])
        idx = np.arange(6 * n).reshape(2, n, 3)
        out = {}
        for plane, comps in (("longitudinal", [0, 2]), ("lateral", [1])):
            sel = np.concatenate([idx[0][:, comps].ravel(), idx[1][:, comps].ravel()])
            ev = np.linalg.eigvals(J[np.ix_(sel, sel)])
            out[plane] = ev
        return out


@pytest.fixture(scope="module")
def lumped_roots():
    eq = system().equilibrium()
    assert math.degrees(eq.bodies[0].angle_above - eq.bodies[0].angle_below) > 2.5  # a kink
    return {n: Lumped(n, eq).roots() for n in (40, 80)}


@pytest.mark.parametrize("plane", tc.PLANES)
def test_coupled_junction_against_the_lumped_model(lumped_roots, plane):
    rs = tc.roots(system(), plane)
    exact = slowest_oscillatory(rs)
    assert_extrapolates_to(lumped_roots[40][plane], lumped_roots[80][plane], exact)
    if plane == "longitudinal":  # the paper's theory neglects the kink: it is far off
        paper = tc.roots(system("delaurier"), plane).roots
        assert np.max(np.abs(nearest(paper, exact) / exact - 1.0)) > 1e-3
