"""Design variables on a point body along the cable (tethercs.design.optimize, both theories):
the CasADi chi through the junctions, each piece of cable on the design's sections.

References: a brute-force scan of certified root searches over the variable, and central
differences of accurate roots for the root gradient.
"""

import numpy as np
import pytest

import tethercs as tc
from tethercs.design import DesignProblem, Variable, _pick_tracks, optimize


@pytest.fixture(scope="module")
def payload():
    return tc.load_case("delaurier1972_payload").replace("analysis.in_plane", "delaurier")


def test_payload_position_optimum_matches_a_scan(payload):
    # the lateral pendulum mode is most damped with the pod near 426 m up the tether: a
    # parabola through a scan of certified searches (7.5 m grid) puts it at 426.20 m, the
    # optimiser at 426.12 m, abscissas 1e-7 apart
    name = "cable.bodies.payload.position"
    result = optimize(payload, [Variable(name, 150.0, 1000.0)], planes=["lateral"])
    assert result.certified and result.stats["success"]
    xs = np.linspace(400.0, 460.0, 9)
    values = [tc.roots(payload.replace(name, float(x)), "lateral").spectral_abscissa
              for x in xs]
    i = int(np.argmin(values))
    assert 0 < i < xs.size - 1
    fit = np.polyfit(xs[i - 2:i + 3], values[i - 2:i + 3], 2)
    best = -fit[1] / (2.0 * fit[0])
    assert result.variables[name] == pytest.approx(best, abs=0.5)
    assert result.final_abscissa <= min(values) + 1e-12  # no scan point is better
    assert result.final_abscissa == pytest.approx(np.polyval(fit, best), rel=1e-6)
    assert result.final_abscissa < result.initial_abscissa
    fresh = tc.roots(payload.replace(name, result.variables[name]), "lateral")
    assert fresh.certified and fresh.spectral_abscissa == pytest.approx(
        result.final_abscissa, rel=1e-7)


@pytest.mark.parametrize("in_plane, name, bound", [
    ("delaurier", "cable.bodies.payload.mass", 1e-4),
    ("coupled", "cable.bodies.payload.mass", 1e-4),
    ("coupled", "cable.bodies.payload.position", 1e-4)])
def test_root_gradient_through_the_junction(payload, in_plane, name, bound):
    # the implicit-function gradient of the dominant longitudinal root against a central
    # difference of roots accurate to 1e-11; measured 3e-7 .. 2e-6 (the design's sections
    # meet 1e-6 at the root)
    sys = payload.replace("analysis.in_plane", in_plane)
    x0 = sys.cable.bodies[0].position if name.endswith("position") else sys.cable.bodies[0].mass
    problem = DesignProblem(sys, [Variable(name, 0.5 * x0, 1.5 * x0)], planes=["longitudinal"])
    before = problem.certified_roots(problem.initial)
    tracks = _pick_tracks(before, 1)
    problem.prepare(before, tracks)
    track = tracks[0]
    gradient = problem.root_gradient(track, problem.initial, track.root)[0]
    h = 1e-3 * x0
    moved = [tc.track_root(sys.replace(name, x0 + d), "longitudinal", track.root,
                           tolerance=1e-11)[0] for d in (h, -h)]
    fd = (moved[0] - moved[1]) / (2.0 * h)
    assert abs(fd) > 0
    assert abs(gradient - fd) <= bound * abs(fd)


def test_coupled_theory_moves_the_pod_down_to_its_bound(payload):
    # in the coupled theory the plane's abscissa grows with the pod's height on this case (a
    # scan of certified searches): the optimum is the lower bound, certified afresh
    name = "cable.bodies.payload.position"
    sys = payload.replace("analysis.in_plane", "coupled")
    result = optimize(sys, [Variable(name, 150.0, 1000.0)], planes=["longitudinal"])
    scan = [tc.roots(sys.replace(name, x), "longitudinal").spectral_abscissa
            for x in (150.0, 300.0, 600.0, 900.0)]
    assert np.all(np.diff(scan) > 0)
    assert result.certified and result.variables[name] == pytest.approx(150.0, abs=1e-6)
    assert result.final_abscissa == pytest.approx(scan[0], rel=1e-7)


@pytest.mark.parametrize("plane, name", [
    ("lateral", "cable.bodies.lower.derivatives.C_nr"),
    ("longitudinal", "cable.bodies.lower.derivatives.C_mq"),
    ("longitudinal", "cable.bodies.lower.mass")])
def test_root_gradient_through_a_rigid_body(plane, name):
    # the tandem aerostat's lower hull: its transfer (Cramer determinants, degree 6 in sigma)
    # in the CasADi chi as the coefficients of its powers, both theories (the coupled one in
    # the plane); against central differences of accurate roots: 2e-8 .. 4e-6 measured
    sys = tc.load_case("tandem_aerostat")
    lower = sys.cable.bodies[0]
    x0 = lower.mass if name.endswith("mass") else getattr(lower.derivatives,
                                                          name.rsplit(".", 1)[1])
    problem = DesignProblem(sys, [Variable(name, x0 - abs(x0), x0 + abs(x0))], planes=[plane])
    before = problem.certified_roots(problem.initial)
    tracks = _pick_tracks(before, 1)
    problem.prepare(before, tracks)
    track = tracks[0]
    gradient = problem.root_gradient(track, problem.initial, track.root)[0]
    h = 1e-3 * abs(x0)
    moved = [tc.track_root(sys.replace(name, x0 + d), plane, track.root, tolerance=1e-11)[0]
             for d in (h, -h)]
    fd = (moved[0] - moved[1]) / (2.0 * h)
    assert abs(gradient - fd) <= 1e-4 * abs(fd)
