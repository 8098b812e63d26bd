"""Verdicts the roots support: neutral multiple roots, region-only verdicts, certified
multiplicities, each root's own error, continued points with errors, exit status 3.

References are independent of the root finder: the structure of the body matrices (a yaw
without stiffness or damping makes s^2 a factor of chi), winding numbers computed here by the
trapezoidal rule on circles, and the verdict of the default region.
"""

import dataclasses
import sys

import numpy as np
import pytest
from cli_helpers import run
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import tethercs as tc
from tethercs.linear import linearize


def winding_on_circle(f, centre, radius, points=512):
    """(1/2 pi i) times the integral of chi'/chi on a circle, by the trapezoidal rule
    (exponentially accurate for a periodic integrand): an independent count of roots."""
    theta = 2 * np.pi * np.arange(points) / points
    z = centre + radius * np.exp(1j * theta)
    logd = f.log_derivative(z)
    return float((np.mean(logd * (z - centre))).real)


@pytest.fixture(scope="module")
def windy():
    return tc.load_case("windy300")


@pytest.fixture(scope="module")
def unstable_pitch(delaurier):
    # the issue's reproducer (--set "body.aerodynamics.drag.alpha_ref=3 rad"): +0.0909 1/s
    return delaurier.replace("body.aerodynamics.drag.alpha_ref", 3.0)


def test_yaw_without_stiffness_is_a_double_root_at_the_origin(windy):
    # Independent reference: with no yaw stiffness or damping (C = 0, the yaw column of K
    # zero below its first entry) every term of chi has the factor s^2.
    system = windy.replace("environment.wind_speed", 60.0)
    pm = linearize(system).plane("lateral")
    K = np.asarray(pm.K)
    assert np.all(np.asarray(pm.C) == 0) and np.all(K[:, 0] == 0)
    assert np.all(np.abs(K[1:, 2]) < 1e-14 * np.abs(K).max())  # zero up to rounding
    f = tc.characteristic(system, "lateral")
    assert round(winding_on_circle(f, 0.0, 1e-4)) == 2
    rs = tc.roots(system, "lateral")
    k = int(np.argmin(np.abs(rs.roots)))
    assert rs.multiplicity[k] == 2 and rs.certified
    assert abs(rs.roots[k]) <= rs.errors[k] < 1e-4  # the disc holds the rounding split
    # the error is the certifying disc's radius, not a Newton step on chi'/chi (meaningless
    # at the merged root): an independent winding number on that disc counts both roots
    assert round(winding_on_circle(rs.function, rs.roots[k], rs.errors[k])) == 2
    assert rs.stability == "neutral" and not rs.stable
    assert rs.damping_ratio[k] == 0.0  # not -1 or 1 by the sign of the rounding
    assert "unstable" not in str(rs)


def test_issue_map_is_neutral_at_every_point(windy):
    # The issue's map: a bad search at 65 m/s made every continued point 'unstable'.
    m = tc.stability_map(windy, wind_speed=[45, 50, 55, 60, 65], cable_length=[300],
                         planes=("lateral",), progress=False)
    lateral = m["lateral"]
    assert "continuation" in set(lateral.method.ravel())
    assert np.all(lateral.stability == "neutral"), lateral.stability
    assert np.all(np.isfinite(lateral.error))
    assert np.all(np.abs(lateral.spectral_abscissa) <= lateral.error)


@settings(max_examples=4, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                 HealthCheck.function_scoped_fixture])
@given(st.lists(st.floats(2.0, 70.0), min_size=3, max_size=5, unique=True),
       st.floats(150.0, 450.0))
def test_property_a_neutral_double_root_is_neutral_at_every_wind_speed(windy, winds, length):
    m = tc.stability_map(windy, wind_speed=sorted(winds), cable_length=[length],
                         planes=("lateral",), progress=False)
    lateral = m["lateral"]
    assert np.all(lateral.status == "ok"), lateral.reason
    assert np.all(lateral.stability == "neutral"), (winds, lateral.root, lateral.error)


def test_region_that_excludes_the_unstable_root_gives_no_system_verdict(unstable_pitch):
    full = tc.roots(unstable_pitch, "longitudinal")
    assert full.stability == "unstable" and full.dominant.real > 0.05
    part = tc.roots(unstable_pitch, "longitudinal", region=(-0.6, -0.1, 0.01, 1.0))
    assert not part.covers and part.stability == "stable in this region"
    assert not part.stable
    assert "no verdict on the system" in str(part) and "(stable)" not in str(part)
    # a region holding the unstable root proves instability, covering or not
    around = tc.roots(unstable_pitch, "longitudinal", region=(0.05, 0.2, -0.013, 0.011))
    assert not around.covers and around.stability == "unstable"


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                 HealthCheck.function_scoped_fixture])
@given(st.floats(-0.6, -0.02), st.floats(-0.3, 0.15), st.floats(-0.4, 0.3),
       st.floats(0.02, 1.0))
def test_property_a_custom_region_never_gives_an_unsupported_verdict(unstable_pitch, x0, dx,
                                                                     y0, dy):
    x1 = max(x0 + 0.01, dx)
    region = (x0, x1, y0, y0 + dy)
    rs = tc.roots(unstable_pitch, "longitudinal", region=region)
    truth = 0.0909  # the certified unstable root of the default region (issue 21)
    holds_it = x0 < truth < x1 and y0 < 0.0 < y0 + dy
    if rs.stability in ("stable", "neutral"):
        pytest.fail(f"system verdict {rs.stability!r} from region {region}")
    if holds_it and rs.certified:
        assert rs.stability == "unstable"
    if rs.stability == "unstable":
        assert rs.dominant.real - rs.errors.max() > 0


def test_a_region_covering_the_right_half_plane_gives_the_system_verdict(delaurier):
    default = tc.roots(delaurier, "lateral")
    x0, x1, y0, y1 = default.region
    rs = tc.roots(delaurier, "lateral", region=(x0, 1.2 * x1, -0.0137, 1.1 * y1))
    assert rs.covers and rs.certified and rs.stability == default.stability == "stable"


def test_high_frequency_region_has_distinct_certified_roots(delaurier):
    # Issue: 166 counted, 164 found, ten roots 'of multiplicity 2 or 4'. The map's sections
    # were chosen for the body modes only; probed at the region's frequencies, all are
    # simple (trapezoidal winding numbers on discs of radius 1e-2 give 1) and the set is
    # complete. The cable modes are spaced by about pi over the travel time.
    # The issue's region is Im [0, 50] (tethercs roots delaurier1972 --plane longitudinal
    # --region -1 0.1 0 50: 166 simple roots, certified); its band Im [25, 35] held six of
    # the 'multiple' roots and keeps this test short.
    paper = delaurier.replace("analysis.in_plane", "delaurier")
    rs = tc.roots(paper, "longitudinal", region=(-1.0, 0.1, 25.0, 35.0))
    assert rs.certified and rs.count == len(rs.roots) and np.all(rs.multiplicity == 1)
    tau = linearize(paper).plane("longitudinal").cable.travel_time
    assert abs(len(rs.roots) - 10.0 * tau / np.pi) < 3
    f = rs.function
    for im in (26.19, 27.10, 29.54, 32.88, 33.19, 33.49):  # where multiple roots were reported
        root = rs.roots[np.argmin(np.abs(rs.roots.imag - im))]
        assert round(winding_on_circle(f, root, 1e-2)) == 1


def test_verdict_margin_is_the_dominant_roots_own_error(delaurier):
    rs = tc.roots(delaurier, "longitudinal")
    assert rs.stability == "stable"
    # a far, badly resolved root (error larger than the dominant root's distance from the
    # axis) does not make the verdict 'neutral'
    errors = rs.errors.copy()
    far = int(np.argmax(np.abs(rs.roots)))
    errors[far] = 10 * abs(rs.dominant.real)
    assert rs.roots[far].real + errors[far] < 0  # still left of the axis within its error
    assert dataclasses.replace(rs, errors=errors).stability == "stable"
    # the dominant root's own error does
    k = int(np.argmin(np.abs(rs.roots - rs.dominant)))
    errors[k] = 2 * abs(rs.dominant.real)
    assert dataclasses.replace(rs, errors=errors).stability == "neutral"


def test_work_bound_refuses_a_region_with_too_many_modes(windy):
    with pytest.raises(tc.RootFindingError, match="make the region smaller"):
        tc.roots(windy, "lateral", region=(-1.0, 0.1, 0.013, 3500.0))


def test_calm_air_dominant_root_is_the_pendulum_mode(delaurier):
    # In calm air every mode is on the imaginary axis within its error; the dominant one is
    # the slowest (the pendulum mode, MODEL.md 8: about 0.02 rad/s), not a fast cable mode
    # whose real part rounding made the largest.
    rs = tc.roots(delaurier.replace("environment.wind_speed", 0.0), "longitudinal")
    assert rs.stability == "neutral"
    assert 0.01 < abs(rs.dominant) < 0.03


def test_continued_points_have_their_own_errors(delaurier):
    m = tc.stability_map(delaurier, wind_speed=["10 ft/s", "14 ft/s", "18 ft/s", "22 ft/s"],
                         cable_length=["4000 ft"], planes=("lateral",), progress=False)
    lateral = m["lateral"]
    continued = lateral.method == "continuation"
    assert continued.any()
    tolerance = m.options["tolerance"]
    assert np.all(lateral.error[continued] >= tolerance * np.abs(lateral.root[continued]))
    assert np.all(np.isfinite(lateral.error))


def test_cli_exits_3_when_the_result_is_not_certified(capsys, monkeypatch):
    real = tc.roots

    def uncertified(*args, **kwargs):
        return dataclasses.replace(real(*args, **kwargs), certified=False)

    finder = sys.modules["tethercs.roots"]  # the module the command imports the finder from
    monkeypatch.setattr(finder, "roots", uncertified)
    code, out, _ = run(capsys, "roots", "windy300", "--plane", "lateral")
    assert code == 3 and "not certified" in out
    monkeypatch.setattr(finder, "roots", real)
    code, out, _ = run(capsys, "roots", "windy300", "--plane", "lateral")
    assert code == 0 and "(neutral)" in out


def test_map_summary_says_how_each_point_was_obtained(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # the map's default figure, map.png, is written to the cwd
    code, out, _ = run(capsys, "map", "windy300", "--wind", "45:65:5", "--length", "300:300:1")
    assert code == 0
    lateral = [line for line in out.splitlines()[out.splitlines().index(next(
        line for line in out.splitlines() if line.startswith("lateral"))):]]
    points = lateral[1]
    assert "by a certified search" in points and "continued from a neighbour" in points
    counts = [int(part.split()[0]) for part in points.split(":", 1)[1].split(";")]
    assert sum(counts) == 5  # every point accounted for
    assert "error up to" in points and "nan" not in points


def _legend_texts(ax):
    legend = ax.get_legend()
    return [] if legend is None else [t.get_text() for t in legend.get_texts()]


def test_all_neutral_map_is_drawn_neutral_without_islands(windy):
    # Rounding leaves the neutral yaw's abscissa at +-1e-7..1e-22; drawn as it is, a
    # diverging scale painted it as red and blue islands.
    m = tc.stability_map(windy, wind_speed=[3.0, 6.0, 9.0], cable_length=[200.0, 300.0],
                         planes=("lateral",), progress=False)
    assert np.all(m["lateral"].stability == "neutral")
    ax = m.plot("stability", "lateral")
    assert len(ax.figure.axes) == 1  # no colour scale for a field that is zero
    assert "neutral within the roots' errors" in _legend_texts(ax)
    colours = {tuple(np.round(c, 3)) for coll in ax.collections
               for c in np.atleast_2d(coll.get_facecolor())}
    assert colours == {(1.0, 1.0, 1.0, 1.0)}


def test_missing_points_are_marked_and_in_the_legend(delaurier):
    # A 7000 ft cable in calm air has no equilibrium (the cable is too heavy).
    m = tc.stability_map(delaurier, wind_speed=["0 ft/s", "30 ft/s", "60 ft/s"],
                         cable_length=["3000 ft", "7000 ft"], planes=("lateral",),
                         progress=False)
    assert (m.status == "failed").any() and (m.status == "ok").any()
    ax = m.plot("stability", "lateral")
    assert "no result (see the reasons)" in _legend_texts(ax)
    assert ax.patch.get_facecolor()[:3] != (1.0, 1.0, 1.0)  # missing is never white
    assert ax.patch.get_hatch()
    ax = m.plot("frequency", "lateral")
    assert "no result (see the reasons)" in _legend_texts(ax)
    crosses = [line for line in ax.get_lines() if line.get_marker() == "x" and
               len(line.get_xdata())]
    assert crosses and all(line.get_transform() != ax.transData for line in crosses)
    # legends below the axes, off the data
    ax.figure.draw_without_rendering()
    assert ax.get_legend().get_window_extent().y1 <= ax.get_window_extent().y0


def test_calm_air_frequency_map_follows_the_certified_dominant_root(windy):
    # Reproducer of the ~140 rad/s calm-air 'dominant' modes: a re-ranking paired a real root
    # with a cable mode, and the linear extrapolation walked up the chain of cable modes by a
    # mode spacing per point. Each point now agrees with a certified search of its own.
    winds = np.linspace(0.0, 8.25, 7)
    short = windy.replace("cable.length", 75.0)
    m = tc.stability_map(short, wind_speed=winds, planes=("longitudinal",), progress=False)
    root = m["longitudinal"].root[:, 0]
    assert np.all(np.abs(root.imag) < 30.0), root
    for i in (0, 3):
        truth = tc.roots(short.replace("environment.wind_speed", float(winds[i])),
                         "longitudinal").dominant
        assert abs(root[i] - truth) < 1e-6 * max(abs(truth), 1.0), (winds[i], root[i], truth)


def test_an_uncertified_search_says_what_would_certify_it(capsys, monkeypatch):
    # A work bound reached (here made tiny) leaves roots unmapped: the result is not
    # certified, its notes say why and what to change, and the command exits with 3.
    import sys

    monkeypatch.setattr(sys.modules["tethercs.roots"], "_MAX_MAPS", 1)
    code, out, err = run(capsys, "roots", "windy300", "--plane", "lateral")
    assert code == 3 and not err
    assert "NOT certified" in out and "mapping stopped" in out
    assert "to certify: split the region" in out
    assert "(neutral)" not in out  # no system verdict from an incomplete set


def test_an_uncertified_map_point_gets_no_stable_verdict(windy, monkeypatch):
    import sys

    monkeypatch.setattr(sys.modules["tethercs.roots"], "_MAX_MAPS", 1)
    m = tc.sweep(windy, {"environment.wind_speed": [5.0]}, planes=["lateral"], progress=False)
    lateral = m["lateral"]
    assert lateral.status[0] == "uncertified"
    assert lateral.stability[0].endswith("(not certified)")
