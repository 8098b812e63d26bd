"""Design optimisation: fins, the CasADi characteristic function and the optimiser.

References are independent of the optimiser: a dense scan of the exact model followed by root
continuation, finite differences of the numpy root tracker, a strip computation of a fin's
force from its local flow, and the numpy characteristic function itself.
"""

import numpy as np
import pytest
from systems import check_design_gradient

import tethercs as tc
from tethercs.cable import squarings_for
from tethercs.design import (
    Constraints,
    DesignError,
    DesignProblem,
    Variable,
    _pick_tracks,
    optimize,
)
from tethercs.exact import polynomial_characteristic
from tethercs.fins import FinGeometry, apply_fins, fin_increments, lift_slope
from tethercs.realpair import RealPair


@pytest.fixture(scope="module")
def light_wind(delaurier):
    return delaurier.replace("environment.wind_speed", 3.0)


def test_helmbold_slope_limits():
    # Slender-wing theory (pi A / 2) for small A, thin-airfoil 2 pi for large A.
    assert lift_slope(0.01) == pytest.approx(np.pi * 0.01 / 2, rel=1e-4)
    assert lift_slope(1e4) == pytest.approx(2 * np.pi, rel=1e-3)


@pytest.mark.parametrize("time_scale, rate", [("half_length", 2.0), ("length", 1.0)])
def test_fin_increments_match_a_strip_computation(delaurier, time_scale, rate):
    """Force and moment of a fin from the flow at its own position, differentiated numerically."""
    body, fins = delaurier.body, FinGeometry(aspect_ratio=1.8, efficiency=0.9)
    S, b, U = body.reference_area, body.reference_length, 6.0
    area, arm = 20.0, 18.0
    a = lift_slope(1.8) * 0.9
    t_star = b / (rate * U)
    r_fin = np.array([-arm, 0.0, 0.0])

    def fin_load(w, v, q, r):
        """Force and moment (X, Y, Z, L, M, N) of horizontal and vertical fins, unit density."""
        velocity = np.array([U, v, w]) + np.cross([0.0, q, r], r_fin)  # body axes
        dyn = 0.5 * U**2
        lift_h = -dyn * area * a * velocity[2] / U  # along z: opposes the local w
        side_v = -dyn * area * a * velocity[1] / U  # along y: opposes the local v
        force = np.array([0.0, side_v, lift_h])
        return force, np.cross(r_fin, force), dyn

    inc, d_lift, d_moment, _ = fin_increments(
        body, time_scale, fins, horizontal_fin_area=area, horizontal_fin_arm=arm,
        vertical_fin_area=area, vertical_fin_arm=arm)
    h = 1e-6
    for name, kwargs, scale in (("w", dict(w=h), U), ("v", dict(v=h), U),
                                ("q", dict(q=h), 1 / t_star), ("r", dict(r=h), 1 / t_star)):
        full = dict(w=0.0, v=0.0, q=0.0, r=0.0) | kwargs
        force, moment, dyn = fin_load(**full)
        per = scale / h  # derivative with respect to the nondimensional variable
        coefficient = dict(Y=force[1] / (dyn * S), z=force[2] / (dyn * S),
                           m=moment[1] / (dyn * S * b), n=moment[2] / (dyn * S * b))
        for axis, value in coefficient.items():
            key = f"C_{axis}{name}"
            expected = inc.get(key, 0.0)
            # The fin load is linear in the perturbation: only rounding differs.
            assert value * per == pytest.approx(expected, abs=1e-9), key
    assert d_lift == pytest.approx(-inc["C_zw"])
    assert d_moment == pytest.approx(inc["C_mw"])


def test_apply_fins_adds_to_curves_and_derivatives(delaurier):
    sized = apply_fins(delaurier, horizontal_fin_area=30.0, horizontal_fin_arm=20.0,
                       vertical_fin_area=10.0, vertical_fin_arm=20.0)
    inc, d_lift, d_moment, d_drag = fin_increments(
        delaurier.body, "half_length", FinGeometry(), horizontal_fin_area=30.0,
        horizontal_fin_arm=20.0, vertical_fin_area=10.0, vertical_fin_arm=20.0)
    old, new = delaurier.body, sized.body
    assert new.derivatives.C_mq == pytest.approx(old.derivatives.C_mq + inc["C_mq"])
    assert new.derivatives.C_nr == pytest.approx(old.derivatives.C_nr + inc["C_nr"])
    alpha = np.radians([-3.0, 2.0, 7.0])
    aero_old, aero_new = old.aerodynamics, new.aerodynamics
    np.testing.assert_allclose(aero_new.lift(alpha), aero_old.lift(alpha) + d_lift * alpha)
    np.testing.assert_allclose(aero_new.pitching_moment(alpha),
                               aero_old.pitching_moment(alpha) + d_moment * alpha)
    np.testing.assert_allclose(aero_new.drag(alpha), aero_old.drag(alpha) + d_drag)
    assert d_drag == pytest.approx(0.01 * 40.0 / old.reference_area)


@pytest.mark.parametrize("plane", ["longitudinal", "lateral"])
def test_polynomial_path_equals_the_analysis(delaurier, plane):
    """chi on RealPair numbers (the CasADi path) against the numpy CharacteristicFunction."""
    f = tc.characteristic(delaurier, plane)
    s = np.array([-0.005 + 0.017j, 0.3j, -0.1 + 1j, -2.0 + 0.5j])
    k = squarings_for(f.chain, s)
    value, _, log_scale = f.evaluate(s, derivative=False)
    mats = [a.tolist() for a in (f._M, f._C, f._K)]
    pair = polynomial_characteristic(f.chain, *mats, f._T0, RealPair(s.real, s.imag), k)
    chi = (pair.re + 1j * pair.im) * np.exp(f.chain.half_trace.sum())
    reference = value * np.exp(log_scale)
    # Two evaluation orders of the same products over 64-128 sections: rounding level.
    np.testing.assert_allclose(chi, reference, rtol=1e-12)


def test_optimum_matches_a_dense_scan(light_wind):
    """Fore-aft attachment: the longitudinal and lateral pendulum modes pull opposite ways."""
    result = optimize(light_wind, [Variable("body.attachment.x", 0.0, 20.0)])
    xs = np.linspace(10.0, 14.0, 81)
    z = tc.roots(light_wind.replace("body.attachment.x", 10.0), "lateral").dominant
    values = []
    for x in xs:
        z, ok = tc.track_root(light_wind.replace("body.attachment.x", x), "lateral", z)
        assert ok
        values.append(z.real)
    i = int(np.argmin(values))
    fit = np.polyfit(xs[i - 3:i + 4], values[i - 3:i + 4], 2)
    x_scan = -fit[1] / (2 * fit[0])
    # The scan's parabola is accurate to ~1e-4 m on a 0.05 m grid; the optimum's flatness makes
    # the optimiser's x good to ~sqrt(1e-6) relative of the objective curvature.
    assert result.variables["body.attachment.x"] == pytest.approx(x_scan, abs=5e-3)
    assert result.final_abscissa == pytest.approx(min(values), rel=1e-6)
    assert result.certified and result.stats["success"]
    assert result.final_abscissa < result.initial_abscissa
    # The dominant lateral root is the objective there; longitudinal stays below it.
    lon = result.roots_after[0, "longitudinal"].dominant.real
    assert lon < result.final_abscissa


@pytest.mark.parametrize("name, plane", [("body.derivatives.C_nr", "lateral"),
                                         ("body.attachment.x", "longitudinal")])
def test_root_gradients_against_finite_differences(light_wind, name, plane):
    x0 = light_wind.body.derivatives.C_nr if name.endswith("C_nr") else \
        light_wind.body.attachment.x
    problem = DesignProblem(light_wind, [Variable(name, x0 - 1.0, x0 + 1.0)], planes=[plane])
    before = problem.certified_roots(problem.initial)
    tracks = _pick_tracks(before, 1)
    problem.prepare(before, tracks)
    assert problem.layouts[0].sections[plane] < before[0, plane].convergence.segments
    check_design_gradient(light_wind, problem, tracks[0], name, x0)


def test_certificate_adds_an_untracked_dominant_root(light_wind):
    lateral = tc.roots(light_wind, "lateral")
    upper = sorted((r for r in lateral.roots if r.imag > 0), key=lambda r: -r.real)
    longitudinal = tc.roots(light_wind, "longitudinal").dominant
    # Leave the dominant lateral root out: the optimiser then moves x freely towards the
    # longitudinal optimum until the certificate finds the lateral root far right of it.
    track = [(0, "longitudinal", longitudinal), (0, "lateral", upper[1])]
    result = optimize(light_wind, [Variable("body.attachment.x", 0.0, 20.0)], track=track)
    assert result.stats["rounds"] >= 2
    tracked = [r for _, plane, r in result.stats["tracked"] if plane == "lateral"]
    dominant = result.roots_after[0, "lateral"].dominant
    assert min(abs(np.array(tracked) - dominant)) < 1e-8
    assert result.certified
    assert result.variables["body.attachment.x"] == pytest.approx(11.695, abs=5e-3)


@pytest.mark.parametrize("kwargs, field", [
    (dict(variables=[Variable("body.attachment.x", 5.0, 4.0)]), "design.variables[0].upper"),
    (dict(variables=[Variable("body.attachment.q", 0.0, 1.0)]), "design.variables[0].name"),
    (dict(variables=[Variable("body.attachment.x", 0.0, 1.0, initial=3.0)]),
     "design.variables[0].initial"),
    (dict(variables=[Variable("body.attachment.x", 0.0, 1.0)], objective="fast"),
     "design.objective"),
    (dict(variables=[Variable("body.attachment.x", 0.0, 1.0)], planes=["sideways"]),
     "design.planes"),
    (dict(variables=[Variable("horizontal_fin_area", 10.0, 20.0)],
          constraints=Constraints(fin_area_max=5.0)), "design.constraints.fin_area_max"),
])
def test_bad_specifications_name_the_field(light_wind, kwargs, field):
    variables = kwargs.pop("variables")
    with pytest.raises(tc.CaseError) as info:
        optimize(light_wind, variables, **kwargs)
    assert info.value.field == field


def test_empty_angle_range_is_rejected():
    with pytest.raises(tc.CaseError, match="empty"):
        Constraints(angle_of_attack=(0.2, 0.1))


def test_contradictory_limits_are_infeasible(light_wind):
    # The trim angle of attack stays within -6..+13 deg for x in [0, 12] m: 20-30 deg is
    # out of reach.
    with pytest.raises(DesignError, match="infeasible"):
        optimize(light_wind, [Variable("body.attachment.x", 0.0, 12.0)], planes=["lateral"],
                 constraints=Constraints(angle_of_attack=(np.radians(20), np.radians(30))))


def test_damping_ratio_objective_and_plot(light_wind):
    """Maximise the least damping ratio: it must beat the initial design and every point of a
    coarse scan of the exact model (the scan is a feasible set of designs)."""
    import matplotlib

    matplotlib.use("Agg")
    # The lateral pendulum mode's ratio peaks near x = 6.5 m; start well away from it.
    result = optimize(light_wind, [Variable("body.attachment.x", 3.0, 16.0, initial=12.0)],
                      objective="damping_ratio")

    def least_ratio(rs_by_plane):
        return min(-rs.dominant.real / abs(rs.dominant) for rs in rs_by_plane)

    best = least_ratio(result.roots_after.values())
    assert best > least_ratio(result.roots_before.values())
    for x in (3.0, 5.0, 6.0, 6.5, 7.0, 8.0):
        moved = light_wind.replace("body.attachment.x", x)
        scan = least_ratio([tc.roots(moved, plane) for plane in tc.PLANES])
        assert scan <= best + 1e-7  # the optimiser's tolerance on the ratio
    axes = result.plot()
    assert len(axes) == 2 and axes[0].get_title().startswith("longitudinal")


def test_a_dominant_cable_mode_chain_joins_the_problem(light_wind):
    """Little cable drag: the chain of cable modes (its asymptote) is right of every root."""
    slick = light_wind.replace("cable.normal_drag_coefficient", 0.02)
    lateral = tc.roots(slick, "lateral")
    assert lateral.asymptote > lateral.roots.real.max()  # the premise of the test
    result = optimize(slick, [Variable("body.attachment.x", 0.0, 20.0)], planes=["lateral"])
    assert result.stats["chains"] == [(0, "lateral")]
    assert any("asymptote" in note for note in result.notes)
    assert result.final_abscissa == pytest.approx(result.roots_after[0, "lateral"].asymptote)
    assert result.final_abscissa <= result.initial_abscissa  # never worse than the start
    assert result.certified


def test_least_fin_area_that_stabilises_an_unstable_balloon(delaurier):
    """A pitch-damping derivative of the wrong sign (C_mq = +0.5) makes a pitch mode grow at
    0.047/s; horizontal fins on a 20 m arm damp it. The least area that brings the spectral
    abscissa to -0.005 1/s, against a bisection of the exact model."""
    from tethercs.fins import apply_fins

    unstable = delaurier.replace({"environment.wind_speed": 4.0, "body.derivatives.C_mq": 0.5})
    fins = FinGeometry(horizontal_arm=20.0)
    target = -0.005
    result = optimize(unstable, [Variable("horizontal_fin_area", 0.0, 80.0, initial=60.0)],
                      planes=["longitudinal"], objective="fin_area", fins=fins,
                      constraints=Constraints(abscissa_max=target))
    lo, hi = 20.0, 40.0  # abscissa +0.016 and -0.0099 there
    pitch = tc.roots(apply_fins(unstable, fins, horizontal_fin_area=30.0,
                                horizontal_fin_arm=20.0), "longitudinal").dominant
    while hi - lo > 1e-4:
        mid = 0.5 * (lo + hi)
        moved = apply_fins(unstable, fins, horizontal_fin_area=mid, horizontal_fin_arm=20.0)
        pitch, ok = tc.track_root(moved, "longitudinal", pitch)
        lo, hi = (mid, hi) if pitch.real > target else (lo, mid)
    assert result.initial_abscissa < target  # the start (60 m^2) is stable already
    assert result.variables["horizontal_fin_area"] == pytest.approx(0.5 * (lo + hi), abs=1e-2)
    assert result.final_abscissa == pytest.approx(target, abs=1e-6)
    assert result.certified


def test_a_design_that_runs_off_the_equilibrium_keeps_the_best_one(light_wind, capfd):
    """A longer cable damps the lateral mode until the heavy cable reaches the ground near the
    anchor (no equilibrium beyond about 1400 m here): the optimiser steps past the frontier,
    and the result keeps the best certified design and says why, without noise on stderr."""
    result = optimize(light_wind, [Variable("cable.length", 800.0, 1600.0, initial=1219.2)],
                      planes=["lateral"])
    assert not result.stats["success"]
    assert "without equilibrium" in result.stats["status"] and result.notes
    assert result.certified
    assert result.final_abscissa <= result.initial_abscissa
    assert result.system.equilibrium() is not None
    assert "NaN" not in capfd.readouterr().err
