"""Exact characteristic roots against closed forms (MODEL.md 7), cxroots, and their certificate."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.special import j0, j1, y0, y1

import tethercs as tc
from systems import vacuum_system
from tethercs.roots import winding_number

G0 = 9.80665
LBF, FT, SLUG = 4.4482216152605, 0.3048, 14.593902937206364


def positive_frequencies(rs):
    return np.sort(rs.roots.imag[rs.roots.imag > 0])


# ------------------------------------------------------------------ closed forms, MODEL.md 7

@pytest.mark.parametrize("plane", tc.PLANES)
def test_taut_string_with_end_mass(plane):
    # 7(a): x tan x = beta, x = omega L/c, beta = rho_c L/m = 1 -> x = 0.860334, 3.425618,
    # 6.437298 (c = 100 m/s, L = 100 m: omega = x rad/s). Gravity 1e-9 keeps the tension
    # uniform (T varies by rho_c g L / T ~ 1e-11). The attachment at the mass centre decouples
    # the rotations: pitch (stiffness B * 1 m, Iyy 1e3) at omega = 1 rad/s; roll (Ixx 1) at
    # 31.6 rad/s, outside the region; yaw is free (a double root at 0, outside too).
    sys = vacuum_system(100.0, 1000.0, 10.0, 0.1, gravity=1e-9, inertia=(1.0, 1000.0, 1.0, 0))
    rs = tc.roots(sys, plane, region=(-0.3, 0.3, 0.2, 7.0))
    x = np.array([brentq(lambda x: x * math.tan(x) - 1.0, a, b)
                  for a, b in ((0.1, 1.5), (3.2, 4.6), (6.3, 7.8))])
    np.testing.assert_allclose(x, [0.860334, 3.425618, 6.437298], atol=1e-6)
    expected = np.sort(np.append(x, 1.0) if plane == "longitudinal" else x)
    assert rs.certified and rs.count == len(expected)
    # The cable is uniform, so the integration is exact: roots to the Newton tolerance.
    np.testing.assert_allclose(positive_frequencies(rs), expected, rtol=1e-10)
    np.testing.assert_allclose(rs.roots.real, 0.0, atol=1e-10)


@pytest.mark.parametrize("plane", tc.PLANES)
def test_massless_string_pendulum(plane):
    # 7(b): omega = sqrt(T/(m L)) when the cable's mass vanishes (rho_c L/m = 1e-8); the
    # rotations (stiffness B * 1 m) sit at sqrt(520/1e6) and sqrt(520), outside the region.
    T, m, L = 500.0, 20.0, 50.0
    sys = vacuum_system(L, T, m, m * 1e-8 / L, gravity=1e-9, inertia=(1.0, 1e6, 1.0, 0))
    rs = tc.roots(sys, plane, region=(-0.1, 0.1, 0.5, 1.5))
    assert rs.certified and rs.count == 1
    # First-order correction of a light string: omega^2 = T/(mL) (1 - beta/3), beta = 1e-8.
    assert abs(rs.roots[0].imag / math.sqrt(T / (m * L)) - 1) < 1e-8


def heavy_cable_frequencies(T0, w, L, m, count):
    """7(d): Y = A J0(2 omega sqrt(r/g)) + B Y0(...), Y(ground) = 0, -m omega^2 Y + T0 Y' = 0."""
    r0, r1 = (T0 - w * L) / w, T0 / w

    def z(r, omega):
        return 2 * omega * math.sqrt(r / G0)

    def top_condition(omega):
        a, b = y0(z(r0, omega)), -j0(z(r0, omega))  # Y(r0) = 0
        Y = a * j0(z(r1, omega)) + b * y0(z(r1, omega))
        dz = omega / math.sqrt(G0 * r1)
        dY = -(a * j1(z(r1, omega)) + b * y1(z(r1, omega))) * dz
        return -m * omega**2 * Y + T0 * dY

    grid = np.linspace(1e-3, 1.2, 4000)
    vals = np.array([top_condition(o) for o in grid])
    brackets = np.nonzero(np.sign(vals[:-1]) != np.sign(vals[1:]))[0][:count]
    return np.array([brentq(top_condition, grid[i], grid[i + 1], xtol=1e-15) for i in brackets])


@pytest.mark.parametrize("plane", tc.PLANES)
def test_vertical_heavy_cable_with_balloon(plane):
    # 7(d): T0 = 1378 lbf, w = 0.199801 lbf/ft, L = 4000 ft, m = 386.5 slug. The Bessel-function
    # solution (computed here with scipy) reproduces MODEL.md's 0.024098, 0.306557, 0.610585,
    # 0.915179 rad/s; the library's roots must match it to the default tolerance (1e-8).
    T0, w, L, m = 1378 * LBF, 0.199801 * LBF / FT, 4000 * FT, 386.5 * SLUG
    expected = heavy_cable_frequencies(T0, w, L, m, 4)
    np.testing.assert_allclose(expected, [0.024098, 0.306557, 0.610585, 0.915179], atol=2e-6)
    # The pitch and roll modes (buoyancy 1 m above the attachment, inertia 1e3:
    # sqrt(B/I) = 7.8 rad/s) are far above the region, yaw (free) at 0 below it.
    sys = vacuum_system(L, T0, m, w / G0, inertia=(1e3, 1e3, 1e3, 0.0))
    rs = tc.roots(sys, plane, region=(-0.05, 0.05, 0.01, 1.0))
    assert rs.certified and rs.count == 4
    np.testing.assert_allclose(positive_frequencies(rs), expected, rtol=1e-8)
    assert rs.convergence.estimated_error <= 1e-8


def test_body_on_massless_string_both_planes():
    # 7(e): m = 3, B = 50, W = 30 (g = 10), a = (0.7, 1.9), b = (0.28, -0.8), Ixx 2, Iyy 3.5,
    # Izz 3.1, Ixz 0.4, L = 7: longitudinal omega^2 = 0.835663, 17.886192; lateral 0 (yaw is
    # free: a double root at the origin), 1.249299, 44.990215.
    sys = tc.TetheredSystem(
        cable=tc.Cable(length=7.0, diameter=1e-3, mass_per_length=1e-9),
        body=tc.Body(mass=3.0, buoyancy=50.0, inertia=tc.Inertia(2.0, 3.5, 3.1, 0.4),
                     attachment=tc.Point(0.7, 1.9), center_of_buoyancy=tc.Point(0.28, -0.8)),
        environment=tc.Environment(fluid="constant", density=0.0, gravity=10.0))
    lon = tc.roots(sys, "longitudinal", region=(-0.5, 0.5, 0.1, 5.0))
    lat = tc.roots(sys, "lateral", region=(-0.5, 0.5, -7.5, 7.5))
    assert lon.certified and lat.certified
    np.testing.assert_allclose(positive_frequencies(lon) ** 2, [0.835663, 17.886192], rtol=2e-6)
    np.testing.assert_allclose(positive_frequencies(lat) ** 2, [1.249299, 44.990215], rtol=2e-6)
    origin = np.abs(lat.roots) < 1e-6
    assert origin.sum() == 1 and lat.multiplicity[origin][0] == 2
    assert lat.count == 6 and any("multiplicity 2" in n for n in lat.notes)


def test_segmentation_invariance_of_a_uniform_cable():
    # 7(f): a uniform cable cut into k segments has the roots of one segment (exactly, because
    # a constant-coefficient section is integrated exactly whatever its length).
    region = (-0.3, 0.3, 0.2, 7.0)
    base = vacuum_system(100.0, 1000.0, 10.0, 0.1, gravity=1e-9, inertia=(1, 1000, 1, 0))
    reference = tc.roots(base.replace("analysis.segments", 1).replace("analysis.order", 2),
                         "longitudinal", region=region).roots
    for k, order in ((7, 2), (32, 2), (5, 4)):
        sys = base.replace({"analysis.segments": k, "analysis.order": order})
        np.testing.assert_allclose(tc.roots(sys, "longitudinal", region=region).roots,
                                   reference, rtol=1e-12, atol=1e-12)


# ------------------------------------------------------------------ the DeLaurier case

@pytest.fixture(scope="module")
def delaurier_roots(delaurier):
    return {p: tc.roots(delaurier, p) for p in tc.PLANES}


def test_delaurier_dominant_mode_near_the_pendulum_frequency(delaurier, delaurier_roots):
    eq = delaurier.equilibrium()
    pendulum = math.sqrt(eq.tension_top / (delaurier.body.mass * delaurier.cable.length))
    for rs in delaurier_roots.values():
        assert rs.certified
        assert 0.3 * pendulum <= abs(rs.dominant.imag) <= 1.2 * pendulum
    # MODEL.md 8's indications (20 segments): -0.0149 +- 0.0175i and -0.0052 +- 0.0173i.
    lon, lat = delaurier_roots["longitudinal"].dominant, delaurier_roots["lateral"].dominant
    assert abs(lon - (-0.0149 + 0.0175j)) < 2e-4
    assert abs(lat - (-0.0052 + 0.0173j)) < 2e-4


def test_conjugate_symmetry_residuals_and_count(delaurier_roots):
    for rs in delaurier_roots.values():
        assert rs.count == int(rs.multiplicity.sum()) == len(rs.roots)
        for r in rs.roots:  # a real characteristic equation: roots in conjugate pairs
            assert np.min(np.abs(rs.roots - np.conj(r))) < 1e-9 * max(abs(r), 1e-2)
        step = np.abs(rs.function.newton_step(rs.roots))
        assert np.all(step < 1e-11 * np.maximum(np.abs(rs.roots), 1e-2))
        assert np.all(rs.errors < 1e-8 * np.maximum(np.abs(rs.roots), 0.03))


def test_chain_asymptote_and_spectral_abscissa(delaurier_roots):
    for plane, rs in delaurier_roots.items():
        # The cable modes line up toward the asymptote; the dominant root is to its right.
        cable_modes = rs.roots[np.abs(rs.roots.real - rs.asymptote) < 0.05 * abs(rs.asymptote)]
        assert len(cable_modes) >= 4, plane
        assert rs.spectral_abscissa == pytest.approx(rs.dominant.real)
        assert rs.stability == "stable" and rs.stable


def test_roots_table_and_dict(delaurier_roots):
    rs = delaurier_roots["lateral"]
    text = str(rs)
    assert "certified" in text and "±0.0173391" in text and "dominant" in text
    d = rs.to_dict()
    assert d["count"] == rs.count and d["certified"] is True and d["units"]["roots"] == "rad/s"
    assert rs.sigma_hat is not None
    np.testing.assert_allclose(rs.sigma_hat, rs.roots * rs.time_scale)
    np.testing.assert_allclose(rs.period[rs.frequency > 0], 2 * np.pi / rs.frequency[
        rs.frequency > 0])


def test_root_locus_plot(delaurier_roots):
    import matplotlib

    matplotlib.use("Agg")
    ax = delaurier_roots["longitudinal"].plot(grid=60)
    assert ax.get_xlabel().startswith("Re") and len(ax.collections) >= 2
    assert "certified" in ax.get_title()


def test_continuation_follows_the_dominant_root(delaurier, delaurier_roots):
    start = delaurier_roots["longitudinal"].dominant
    windier = delaurier.replace("environment.wind_speed", "21 ft/s")
    tracked, ok = tc.track_root(windier, "longitudinal", start)
    assert ok
    certified = tc.roots(windier, "longitudinal").dominant
    # Each is within the default tolerance (1e-8) of the exact root.
    assert abs(tracked - certified) < 2e-8 * abs(certified)


# ------------------------------------------------------------------ cxroots

def test_agrees_with_cxroots_on_the_same_function():
    cxroots = pytest.importorskip("cxroots")
    # A short windy cable in water, so that cxroots' adaptive quadrature finishes quickly.
    sys = tc.TetheredSystem(
        cable=tc.Cable(length=30.0, diameter=0.01, mass_per_length=0.2),
        body=tc.Body(mass=50.0, buoyancy=900.0, inertia=tc.Inertia(5.0, 8.0, 8.0, 0.0),
                     attachment=tc.Point(0.1, 0.3), center_of_buoyancy=tc.Point(0.0, -0.2)),
        environment=tc.Environment(wind_speed=0.5, fluid="constant", density=1025.0))
    f = tc.characteristic(sys, "lateral", tolerance=1e-6)
    region = (-1.2, -0.2, -0.8, 0.8)  # three simple roots, one of them real
    rs = tc.roots(f, "lateral", region=region)
    # cxroots judges convergence by |f| in absolute terms: give it f of order one.
    norm = abs(f(np.array([-0.7 + 0j]))[0])

    def df(z):
        value, logd, _ = f.evaluate(z)
        return value * logd / norm

    rect = cxroots.Rectangle([region[0], region[1]], [region[2], region[3]])
    found = rect.roots(lambda z: f(z) / norm, df, verbose=False)
    theirs = np.array(found.roots, dtype=complex)
    assert len(theirs) == len(rs.roots) == rs.count == 3
    # Same roots of the same function, to 1e-10 relative (both polish with Newton's method).
    nearest = np.array([theirs[np.argmin(np.abs(theirs - r))] for r in rs.roots])
    np.testing.assert_allclose(rs.roots, nearest, rtol=1e-10)
    assert len(set(np.round(nearest, 6))) == 3


# ------------------------------------------------------------------ robustness

def test_long_cable_and_high_frequency_do_not_overflow():
    sys = tc.TetheredSystem(
        cable=tc.Cable(length=20000.0, diameter=0.02, mass_per_length=1.0),
        body=tc.Body(mass=500.0, buoyancy=4.0e5, inertia=tc.Inertia(50.0, 80.0, 80.0),
                     attachment=tc.Point(0.0, 0.5), center_of_buoyancy=tc.Point(0.0, -0.2)),
        environment=tc.Environment(wind_speed=1.0, fluid="constant", density=1025.0))
    f = tc.characteristic(sys, "longitudinal", segments=256)
    s = np.array([500j, -20 + 2000j, 300.0, -300.0 + 1j])
    value, logd, log_scale = f.evaluate(s)
    assert np.all(np.isfinite(value)) and np.all(np.abs(value) > 0)
    assert np.all(np.isfinite(logd)) and np.all(np.isfinite(f.log_abs(s)))
    assert log_scale.max() > 800  # chi itself would overflow a double


def test_root_on_the_boundary_is_reported(delaurier):
    # A given characteristic function is used as it is, so its root can be put on the edge.
    f = tc.characteristic(delaurier, "lateral", tolerance=1e-6)
    dom = tc.roots(f, "lateral", region=(-0.05, 0.02, 0.005, 0.05)).dominant
    for region in ((dom.real, 0.01, 0.0, 0.05), (-0.05, 0.01, dom.imag, 0.05)):
        count, notes = winding_number(f, region)
        assert count is None and any("boundary" in n for n in notes)
        # roots() moves the edge off the root, says so, and certifies the moved region
        rs = tc.roots(f, "lateral", region=region)
        assert rs.region != region and any("edge ran through a root" in n for n in rs.notes)
        assert rs.certified and abs(rs.dominant - dom) < 1e-12
    # A hair inside, it is found and certified.
    rs = tc.roots(f, "lateral", region=(dom.real - 1e-7, 0.01, 0.0, 0.05))
    assert rs.certified and rs.count == 1 and abs(rs.roots[0] - dom) < 1e-12


def test_conjugate_points_are_evaluated_once(delaurier):
    # chi has real coefficients, so the root finder evaluates each conjugate pair of points
    # once; reference: the plain evaluation at every point (the same numbers to rounding).
    # A region symmetric about the real axis is sampled at exact conjugates (its boundary's
    # 4 x 64 points: 129 distinct after folding, the real axis' two crossings unpaired).
    from tethercs.roots import _boundary_points, default_region

    lin = tc.linearize(delaurier)
    for plane in tc.PLANES:
        f = tc.characteristic(lin, plane, tolerance=1e-6)
        region = default_region(lin.plane(plane))
        z, _ = _boundary_points(region, 64)
        z = np.concatenate([z, z[:7] + 0.3 * (z[7:14] - z[:7])])  # and points that do not pair
        value, logd, scale = f.evaluate_pairs(z)
        plain, plain_logd, plain_scale = f.evaluate(z)
        assert np.allclose(value * np.exp(scale - plain_scale), plain, rtol=1e-12, atol=0)
        assert np.allclose(logd, plain_logd, rtol=1e-12, atol=0)
        sizes = []
        evaluate = f.evaluate
        f.evaluate = lambda s, derivative=True: sizes.append(np.size(s)) or evaluate(s,
                                                                                   derivative)
        assert winding_number(f, region)[0] == tc.roots(f, plane).count
        assert sizes[0] == 4 * 64 // 2 + 1


@pytest.mark.parametrize("region", [(0.1, -0.1, 0.0, 1.0), (0.0, 0.0, 0.0, 1.0),
                                    (-1, 1, 2, 1), (-1, 1, 0), (-1, 1, 0, float("nan")),
                                    "abcd"])
def test_bad_region(delaurier, region):
    with pytest.raises(tc.RootFindingError, match="region"):
        tc.roots(delaurier, "lateral", region=region)


@pytest.mark.parametrize("plane", ["vertical", "Lateral", "", None])
def test_bad_plane(delaurier, plane):
    with pytest.raises(tc.CaseError, match="plane"):
        tc.roots(delaurier, plane)
    with pytest.raises(tc.CaseError, match="plane"):
        tc.characteristic(delaurier, plane)


@pytest.mark.parametrize("tolerance", [0.0, -1e-8, 1e-16, 0.5, "small", True])
def test_bad_tolerance(delaurier, tolerance):
    with pytest.raises(tc.RootFindingError, match="tolerance"):
        tc.roots(delaurier, "lateral", tolerance=tolerance)


def test_fast_body_mode_default_region_refused_at_once():
    """Issue 20: C_mw = -1000 (valid) puts a pitch mode at ~200 rad/s; mapping the default
    region that reaches it took minutes (614 roots). It is refused at once, naming the mode
    and a region to give instead."""
    import time

    sys_ = tc.load_case("windy300").replace("body.derivatives.C_mw", -1000.0)
    start = time.perf_counter()
    with pytest.raises(tc.RootFindingError, match=r"body's fastest mode.*region=\("):
        tc.roots(sys_, "longitudinal")
    assert time.perf_counter() - start < 30.0
