"""Gust spectra and turbulence response statistics, against independent references."""

import math

import control
import numpy as np
import pytest
import scipy.integrate as si
import scipy.linalg as sl

import tethercs as tc
from tethercs.spectra import Dryden, VonKarman, gust_spectrum, mil_turbulence
from tethercs.turbulence import NODES, GAUSS, KRONROD, davenport_peak_factor, turbulence_response

SPECTRA = [Dryden((1.3, 1.1, 0.7), (300.0, 200.0, 100.0), 7.0),
           VonKarman((1.3, 1.1, 0.7), (300.0, 200.0, 100.0), 7.0)]


@pytest.mark.parametrize("spectrum", SPECTRA, ids=["dryden", "karman"])
@pytest.mark.parametrize("component", "uvw")
def test_variance_integrals_equal_sigma_squared(spectrum, component):
    # scipy's QUADPACK on [0, inf) to 1e-13: the one-sided PSD integrates to sigma^2 to 1e-10,
    # and the closed-form tail integral agrees with the numerical one.
    value = si.quad(lambda w: spectrum.psd(component, w), 0, np.inf, epsabs=0, epsrel=1e-13,
                    limit=500)[0]
    assert value == pytest.approx(spectrum.variance(component), rel=1e-10)
    tail = si.quad(lambda w: spectrum.psd(component, w), 0.05, np.inf, epsabs=0, epsrel=1e-13,
                   limit=500)[0]
    assert spectrum.tail(component, 0.05) == pytest.approx(tail, rel=1e-10)


def test_dryden_shaping_filter_realises_the_spectrum():
    S = SPECTRA[0]
    F = S.shaping_filter()
    assert F.input_labels == ["noise_u", "noise_v", "noise_w"]
    assert F.output_labels == ["u_gust", "v_gust", "w_gust"]
    w = np.geomspace(1e-4, 10, 50)
    H = F(1j * w)
    for i, c in enumerate("uvw"):
        np.testing.assert_allclose(np.abs(H[i, i]) ** 2 / np.pi, S.psd(c, w), rtol=1e-12)
    P = control.lyap(F.A, F.B @ F.B.T)
    np.testing.assert_allclose(np.diag(F.C @ P @ F.C.T), [1.3**2, 1.1**2, 0.7**2], rtol=1e-12)


def test_mil_low_altitude_formulas():
    # MIL-F-8785C low altitude at h = 300 ft, moderate (W20 = 30 kt): sigma_w = 0.1 W20,
    # L_w = h, L_u = h / (0.177 + 0.000823 h)^1.2, sigma_u = sigma_w / (...)^0.4.
    h = 300.0 * 0.3048
    sigma, scale = mil_turbulence(h, "moderate")
    f = 0.177 + 0.000823 * 300.0
    sw = 0.1 * 30 * 1852 / 3600
    np.testing.assert_allclose(sigma, [sw / f**0.4, sw / f**0.4, sw], rtol=1e-14)
    np.testing.assert_allclose(scale, [h / f**1.2, h / f**1.2, h], rtol=1e-14)
    # above 2000 ft: isotropic, L = 1750 ft (Dryden) / 2500 ft (von Karman), figure 7's sigma
    sigma, scale = mil_turbulence(3750 * 0.3048, "severe", spectrum="karman")
    np.testing.assert_allclose(sigma, [23.0 * 0.3048] * 3)
    np.testing.assert_allclose(scale, [2500 * 0.3048] * 3)
    # continuous through the 1000-2000 ft blend
    lo = mil_turbulence(1000 * 0.3048 * (1 - 1e-12), "light")
    mid = mil_turbulence(1000 * 0.3048 * (1 + 1e-12), "light")
    np.testing.assert_allclose(lo, mid, rtol=1e-9)


@pytest.mark.parametrize("call, field", [
    (lambda: mil_turbulence(100.0, "extreme"), "intensity"),
    (lambda: mil_turbulence(1.0, "light"), "height"),
    (lambda: mil_turbulence(-5.0, "light"), "height"),
    (lambda: Dryden((1.0, -1.0, 1.0), (10, 10, 10), 5.0), "sigma_v"),
    (lambda: Dryden((1.0, 1.0, 1.0), (10, 0.0, 10), 5.0), "scale_v"),
    (lambda: Dryden((1.0, 1.0, 1.0), (10, 10, float("nan")), 5.0), "scale_w"),
    (lambda: VonKarman((1.0, 1.0, 1.0), (10, 10, 10), 0.0), "airspeed"),
    (lambda: gust_spectrum(None, "light", spectrum="kaimal", airspeed=5, height=100), "spectrum"),
])
def test_bad_spectrum_input_is_a_case_error(call, field):
    with pytest.raises(tc.CaseError) as info:
        call()
    assert info.value.field == field


def test_calm_case_has_no_turbulence_spectrum():
    system = tc.load_case("delaurier1972")
    calm = tc.TetheredSystem(cable=system.cable, body=system.body,
                             environment=tc.Environment(wind_speed=0.0))
    with pytest.raises(tc.CaseError, match="wind_speed"):
        gust_spectrum(calm, "light")


def test_gauss_kronrod_rule_is_exact_for_polynomials():
    # K15 integrates degree 22 exactly, G7 degree 13, on [-1, 1]
    for k in range(23):
        exact = 2.0 / (k + 1) if k % 2 == 0 else 0.0
        assert KRONROD @ NODES**k == pytest.approx(exact, abs=1e-14)
        if k <= 13:
            assert GAUSS @ NODES**k == pytest.approx(exact, abs=1e-14)


def test_davenport_peak_factor():
    # g = sqrt(2 ln(nu T)) + 0.5772/sqrt(2 ln(nu T)): nu T = 1e4 gives 4.2919 + 0.1345
    g = davenport_peak_factor(1.0, 1e4)
    r = math.sqrt(2 * math.log(1e4))
    assert g == pytest.approx(r + 0.5772156649 / r, rel=1e-12)


def _single_dof(C_xu=-0.8):
    g, m, T, L, U, rho, S = 9.80665, 10.0, 1000.0, 100.0, 5.0, 1.2, 10.0
    body = tc.Body(mass=m, buoyancy=T + m * g, inertia=tc.Inertia(xx=1.0, yy=1.0, zz=1.0),
                   attachment=tc.Point(0.0, 0.0), center_of_buoyancy=tc.Point(0.0, -0.5),
                   reference_length=3.0, reference_area=S,
                   derivatives=tc.Derivatives(u_reading="as_given", C_xu=C_xu))
    cable = tc.Cable(length=L, diameter=1e-3, mass_per_length=1e-9,
                     normal_drag_coefficient=0.0, tangential_drag_coefficient=0.0)
    env = tc.Environment(wind_speed=U, fluid="constant", density=rho)
    return tc.TetheredSystem(cable=cable, body=body, environment=env), dict(
        m=m, k=T / L, c=-0.5 * rho * U * S * C_xu)


def _third_order_integral(a1, a2, a3, b1, b2):
    """(1/2pi) int |(b1 s + b2)/(s^3 + a1 s^2 + a2 s + a3)|^2 d omega (James, Nichols and
    Phillips' table of I_3)."""
    return (b1**2 * a3 + b2**2 * a1) / (2.0 * a3 * (a1 * a2 - a3))


def test_single_dof_body_on_light_string_matches_closed_form():
    # m x'' + c x' + k x = c u_g with c = -X_u (linear drag damping), k = T/L (massless
    # string), u_g Dryden: exponentially correlated, beta = V/L_u. The variance and the second
    # moment follow from the table integral I_3; the exact-model RMS agrees to 2e-6 (the
    # 1e-9 kg/m string and the 1e-8 cable integration), the upcrossing rate to 1e-5.
    system, p = _single_dof()
    spectrum = Dryden((1.5, 1.0, 1.0), (40.0, 40.0, 20.0), 5.0)
    r = turbulence_response(system, spectrum, outputs=["x_cm"], planes="longitudinal",
                            tolerance=1e-8)
    a, b, beta, s = p["c"] / p["m"], p["k"] / p["m"], 5.0 / 40.0, 1.5
    gain = (p["c"] / p["m"]) ** 2 * 2 * s**2 * beta  # the u filter is s sqrt(2 beta)/(s + beta)
    coefficients = (a + beta, b + a * beta, b * beta)
    m0 = gain * _third_order_integral(*coefficients, 0.0, 1.0)
    m2 = gain * _third_order_integral(*coefficients, 1.0, 0.0)
    x = r["x_cm"]
    assert x.rms == pytest.approx(math.sqrt(m0), rel=2e-6)
    assert x.error / x.rms < 1e-5
    assert x.upcrossing_rate == pytest.approx(math.sqrt(m2 / m0) / (2 * math.pi), rel=1e-5)
    assert x.peak == pytest.approx(davenport_peak_factor(x.upcrossing_rate, 3600) * x.rms)


@pytest.fixture(scope="module")
def delaurier_exact():
    system = tc.load_case("delaurier1972")
    spectrum = Dryden((2.0, 2.0, 1.5), (300.0, 300.0, 150.0), system.environment.wind_speed)
    return system, spectrum, turbulence_response(system, spectrum, tolerance=1e-8,
                                                 omega_max=12.0)


@pytest.mark.parametrize("plane, comps", [("longitudinal", "uw"), ("lateral", "v")])
def test_exact_rms_equals_lyapunov_rms_of_lumped_model_with_shaping_filter(delaurier_exact,
                                                                          plane, comps):
    # The lumped model (N and 2N elements) in series with the Dryden filters; the stationary
    # covariance from the Lyapunov equation A P + P A^T + B B^T = 0; Richardson on the
    # O(N^-2) convergence. Measured agreement 1e-9 to 1e-5 (the cable angles, which the lumped
    # model forms by one-sided differences); asserted 1e-4 for every output.
    system, spectrum, exact = delaurier_exact
    F = spectrum.shaping_filter(list(comps))
    rms = []
    for N in (30, 60):
        G = tc.lumped_ss(system, plane, N, inputs=[c + "_gust" for c in comps])
        S = control.series(F, G)
        P = sl.solve_continuous_lyapunov(S.A, -S.B @ S.B.T)
        rms.append(np.sqrt(np.diag(S.C @ P @ S.C.T)))
    extrapolated = (4 * rms[1] - rms[0]) / 3
    for name, value in zip(G.output_labels, extrapolated):
        assert exact[plane, name].rms == pytest.approx(value, rel=1e-4), name


def test_tensions_at_both_ends(delaurier_exact):
    system, spectrum, exact = delaurier_exact
    eq = system.equilibrium()
    t = exact["tension_A"]
    assert exact.tension["top"]["mean"] == eq.tension_top
    assert exact.tension["anchor"]["mean"] == eq.tension_anchor
    for end in ("top", "anchor"):
        assert exact.tension[end]["extreme"] == pytest.approx(
            exact.tension[end]["mean"] + t.peak_factor * t.rms, rel=1e-14)
    assert t.cutoff == pytest.approx(2 * math.pi * spectrum.airspeed
                                     / system.body.reference_length)
    text = str(exact)
    assert "tension_A" in text and "anchor" in text


def test_body_only_gust_is_below_coherent_for_cable_outputs(delaurier_exact):
    system, spectrum, coherent = delaurier_exact
    body = turbulence_response(system, spectrum, outputs=["cable_angle_anchor", "theta"],
                               spatial="body")
    for plane in ("longitudinal", "lateral"):
        assert body[plane, "cable_angle_anchor"].rms < coherent[plane, "cable_angle_anchor"].rms


def test_monte_carlo_rms_of_seeded_record_within_confidence_interval():
    # A Dryden record sampled at dt: the sample mean square of n correlated Gaussian samples
    # has variance (2 sigma^4 / n^2) sum_k (n - |k|) rho_k^2, with rho the exact correlation
    # (exp(-V tau/L) for u; from the filter's covariance sequence for w). 4 sigma bound: a
    # false alarm once in 3e4 runs (the record is seeded, so the test is deterministic).
    S = Dryden((1.2, 0.9, 0.8), (100.0, 100.0, 50.0), 10.0)
    t = np.arange(60000) * 0.5
    g = S.time_series(t, seed=7)
    assert np.array_equal(g, S.time_series(t, seed=7))
    n = t.size
    F = S.shaping_filter()
    P = sl.solve_continuous_lyapunov(np.asarray(F.A), -np.asarray(F.B @ F.B.T))
    Ad = sl.expm(np.asarray(F.A) * 0.5)
    lags = np.arange(2000)
    for i, c in enumerate("uvw"):
        C = np.asarray(F.C)[i]
        cov = np.empty(lags.size)
        X = P.copy()
        for k in lags:
            cov[k] = C @ X @ C
            X = Ad @ X
        rho = cov / cov[0]
        var_ms = 2 * cov[0] ** 2 / n**2 * (n + 2 * np.sum((n - lags[1:]) * rho[1:] ** 2))
        assert abs(np.mean(g[i] ** 2) - S.variance(c)) < 4 * math.sqrt(var_ms), c


@pytest.mark.parametrize("kwargs, field", [
    (dict(spatial="partial"), "spatial"),
    (dict(exposure=-1.0), "exposure"),
    (dict(tolerance=0.5), "tolerance"),
    (dict(exposure=True), "exposure"),
    (dict(omega_max=-3.0), "omega_max"),
    (dict(outputs=["no_such_output"]), "outputs"),
    (dict(planes="vertical"), None),
])
def test_bad_response_options_are_errors(kwargs, field):
    system = tc.load_case("delaurier1972")
    with pytest.raises(tc.TethercsError) as info:
        turbulence_response(system, SPECTRA[0], **kwargs)
    if field:
        assert info.value.field == field
    with pytest.raises(tc.CaseError):
        turbulence_response(system, "dryden")


def test_plot_draws_psds_and_returns_axes(delaurier_exact):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ax = delaurier_exact[2].plot()
    assert len(ax) == 2 and ax[0].get_lines()
    plt.close("all")


def test_cli_turbulence_json_and_bad_input(capsys, tmp_path):
    import json

    from tethercs.cli import main

    png = tmp_path / "psd.png"
    assert main(["turbulence", "delaurier1972", "--intensity", "light", "--json",
                 "-o", str(png)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["spectrum"]["spectrum"] == "dryden" and png.stat().st_size > 0
    names = {(o["plane"], o["name"]) for o in data["outputs"]}
    assert ("longitudinal", "tension_A") in names and ("lateral", "psi") in names
    assert data["tension"]["anchor"]["extreme"] > data["tension"]["anchor"]["mean"]
    assert main(["turbulence", "delaurier1972", "--intensity", "light", "--exposure",
                 "-5"]) == 2
    assert main(["turbulence", "delaurier1972", "--intensity", "light", "--set",
                 "environment.wind_speed=0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all(line.startswith("tethercs: error:") for line in err)


def test_cli_simulate_with_seeded_turbulence(capsys, tmp_path):
    from tethercs.cli import main

    png = tmp_path / "sim.png"
    args = ["simulate", "delaurier1972", "--turbulence", "light", "--seed", "3", "--duration",
            "20", "--elements", "3", "-o", str(png)]
    assert main(args) == 0
    first = capsys.readouterr().out
    assert png.stat().st_size > 0 and "tension_A" in first
    assert main(args) == 0
    again = capsys.readouterr().out
    assert "(replaced the existing file)" in again
    # same seed, same record, same response
    assert again.replace(" (replaced the existing file)", "") == first


def test_unstable_system_has_no_stationary_statistics():
    # negative drag damping (C_xu > 0): the single-DOF mode grows
    system, _ = _single_dof(C_xu=0.8)
    with pytest.raises(tc.TethercsError, match="right half-plane"):
        turbulence_response(system, SPECTRA[0], planes="longitudinal")


def test_turbulence_map_over_wind_speed():
    system = tc.load_case("delaurier1972")
    m = tc.turbulence_map(system, [6.0, 9.0], "light", outputs=["tension_A", "theta"],
                          planes="longitudinal")
    windy = system.replace("environment.wind_speed", 9.0)
    direct = turbulence_response(windy, gust_spectrum(windy, "light"), outputs=["tension_A"],
                                 planes="longitudinal")
    assert m.rms("longitudinal", "tension_A")[1] == pytest.approx(direct["tension_A"].rms,
                                                                  rel=1e-12)
    assert m.extreme_tension("anchor")[1] == pytest.approx(
        direct.tension["anchor"]["extreme"], rel=1e-12)
    assert "wind [m/s]" in str(m)
    with pytest.raises(tc.CaseError):
        tc.turbulence_map(system, [0.0, 5.0])
