"""Atmospheric turbulence spectra: Dryden and von Karman, behind one interface.

A spectrum gives the one-sided power spectral density of each gust component against the
temporal frequency omega [rad/s] seen by a body held still in a wind of speed ``airspeed``
(Taylor's frozen turbulence: the spatial frequency is ``Omega = omega / V``), normalised so that

    integral_0^inf psd(c, omega) d omega = sigma_c^2        [(m/s)^2].

The forms are those of MIL-F-8785C, section 3.7.2 (and MIL-HDBK-1797, appendix A), written in
omega, with ``Phi(omega) = Phi(Omega)/V``:

Dryden
    ``Phi_u = sigma_u^2 (2 L_u / (pi V)) / (1 + (L_u omega/V)^2)``,
    ``Phi_v = sigma_v^2 (L_v / (pi V)) (1 + 3 (L_v omega/V)^2) / (1 + (L_v omega/V)^2)^2``,
    ``Phi_w`` as ``Phi_v`` with ``L_w``, ``sigma_w``.
von Karman
    ``Phi_u = sigma_u^2 (2 L_u / (pi V)) / (1 + (a L_u omega/V)^2)^(5/6)``,
    ``Phi_v = sigma_v^2 (L_v / (pi V)) (1 + 8/3 (a L_v omega/V)^2) / (1 + (a L_v omega/V)^2)^(11/6)``,
    with ``a = Gamma(1/3) / (sqrt(pi) Gamma(5/6)) = 1.33895...``, the constant the standard
    rounds to 1.339 (the exact value makes the variance equal sigma^2).

Scales and intensities follow MIL-F-8785C's low-altitude model below 1000 ft above ground
(``L_w = h``, ``L_u = L_v = h / (0.177 + 0.000823 h)^1.2`` with h in ft, ``sigma_w = 0.1 W20``,
``sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4``, W20 the wind at 20 ft: 15, 30,
45 kt for light, moderate, severe), its medium/high-altitude model above 2000 ft (isotropic,
``L = 1750 ft`` Dryden or ``2500 ft`` von Karman, sigma from the exceedance curves of its
figure 7: probability 1e-2 light, 1e-3 moderate, 1e-5 severe), and a linear interpolation of
sigma and L in height between 1000 and 2000 ft, as the standard prescribes.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod

import numpy as np

from .errors import CaseError
from .units import FOOT, KNOT

__all__ = ["GustSpectrum", "Dryden", "VonKarman", "mil_turbulence", "gust_spectrum",
           "INTENSITIES", "COMPONENTS"]

COMPONENTS = ("u", "v", "w")
#: Gust input of each component (u along x, v along y, w along z of the flight frame).
GUST_INPUT = {"u": "u_gust", "v": "v_gust", "w": "w_gust"}
INTENSITIES = ("light", "moderate", "severe")

FT = FOOT
_W20_KNOTS = {"light": 15.0, "moderate": 30.0, "severe": 45.0}
# MIL-F-8785C figure 7: RMS intensity [ft/s] against altitude [ft] for the exceedance
# probabilities 1e-2 (light), 1e-3 (moderate) and 1e-5 (severe).
_HIGH_ALTITUDE_FT = np.array([500, 1750, 3750, 7500, 15000, 25000, 35000, 45000, 55000, 65000,
                              75000, 80000], float)
_HIGH_SIGMA_FTS = {
    "light": np.array([6.6, 6.9, 7.4, 6.7, 4.6, 2.7, 0.4, 0, 0, 0, 0, 0]),
    "moderate": np.array([8.6, 9.6, 10.6, 10.1, 8.0, 6.6, 5.0, 4.2, 2.7, 0, 0, 0]),
    "severe": np.array([15.6, 17.6, 23.0, 23.6, 22.1, 20.0, 16.0, 15.1, 12.1, 7.9, 6.2, 5.1]),
}
_LOW_TOP_FT, _HIGH_BOTTOM_FT, _LOWEST_FT = 1000.0, 2000.0, 10.0
KARMAN_A = math.gamma(1.0 / 3.0) / (math.sqrt(math.pi) * math.gamma(5.0 / 6.0))


def _positive(field, value):
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise CaseError(field, value, "a positive number") from None
    if not math.isfinite(x) or x <= 0.0:
        raise CaseError(field, value, "a positive finite number")
    return x


def _non_negative(field, value):
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise CaseError(field, value, "a number >= 0") from None
    if not math.isfinite(x) or x < 0.0:
        raise CaseError(field, value, "a finite number >= 0")
    return x


class GustSpectrum(ABC):
    """One-sided PSDs of the three gust components, independent of each other.

    Parameters
    ----------
    sigma : sequence of 3 floats
        RMS intensities (sigma_u, sigma_v, sigma_w) [m/s], >= 0.
    scale : sequence of 3 floats
        Scale lengths (L_u, L_v, L_w) [m], > 0.
    airspeed : float
        Speed V [m/s] at which the frozen turbulence is carried past the body (the wind).
    """

    kind = "spectrum"

    def __init__(self, sigma, scale, airspeed):
        if len(sigma) != 3 or len(scale) != 3:
            raise CaseError("sigma/scale", (sigma, scale), "three values each, for u, v, w")
        self.sigma = dict(zip(COMPONENTS, (_non_negative(f"sigma_{c}", s)
                                           for c, s in zip(COMPONENTS, sigma))))
        self.scale = dict(zip(COMPONENTS, (_positive(f"scale_{c}", s)
                                           for c, s in zip(COMPONENTS, scale))))
        self.airspeed = _positive("airspeed", airspeed)

    def __repr__(self):
        s = ", ".join(f"{c}: {self.sigma[c]:.3g} m/s, {self.scale[c]:.4g} m" for c in COMPONENTS)
        return f"<{type(self).__name__} V = {self.airspeed:.4g} m/s; {s}>"

    def psd(self, component, omega):
        """One-sided PSD of a component [(m/s)^2 / (rad/s)] at ``omega`` [rad/s].

        Parameters
        ----------
        component : {"u", "v", "w"}
        omega : array_like
            Frequencies [rad/s], >= 0.

        Returns
        -------
        ndarray of the shape of ``omega``
        """
        if component not in COMPONENTS:
            raise CaseError("component", component, "one of 'u', 'v', 'w'")
        L, V = self.scale[component], self.airspeed
        x = L * np.abs(np.asarray(omega, dtype=float)) / V
        return self.sigma[component] ** 2 * (L / (math.pi * V)) * self._shape(component, x)

    def tail(self, component, omega):
        """The PSD's integral from ``omega`` to infinity [(m/s)^2], in closed form.

        Parameters
        ----------
        component : {"u", "v", "w"}
        omega : array_like
            Frequencies [rad/s], >= 0.

        Returns
        -------
        ndarray of the shape of ``omega``; ``variance(component)`` at 0.
        """
        if component not in COMPONENTS:
            raise CaseError("component", component, "one of 'u', 'v', 'w'")
        x = self.scale[component] * np.abs(np.asarray(omega, dtype=float)) / self.airspeed
        return self.sigma[component] ** 2 * self._tail_shape(component, x) / math.pi

    @abstractmethod
    def _tail_shape(self, component, x):
        """Integral of the shape from ``x`` to infinity (pi at 0)."""

    def variance(self, component):
        """sigma^2 of a component [(m/s)^2], the integral of its PSD."""
        return self.sigma[component] ** 2

    @abstractmethod
    def _shape(self, component, x):
        """Nondimensional shape in ``x = L omega / V`` (integral over x equals pi)."""

    def to_dict(self):
        """Plain data (JSON)."""
        return {"spectrum": self.kind, "airspeed": self.airspeed,
                "sigma": dict(self.sigma), "scale": dict(self.scale)}


class Dryden(GustSpectrum):
    """The Dryden spectra (rational: realisable by shaping filters)."""

    kind = "dryden"

    def _shape(self, component, x):
        x2 = x * x
        if component == "u":
            return 2.0 / (1.0 + x2)
        return (1.0 + 3.0 * x2) / (1.0 + x2) ** 2

    def _tail_shape(self, component, x):
        r = np.arctan2(1.0, x)  # atan(1/x), pi/2 at 0
        if component == "u":
            return 2.0 * r
        return 2.0 * r + x / (1.0 + x * x)  # (1+3x^2)/(1+x^2)^2 = d/dx (2 atan x - x/(1+x^2))

    def shaping_filter(self, component=None, *, name=None):
        """Rational shaping filter(s) of unit-intensity white noise.

        White noise ``n`` with ``E[n(t) n(t + tau)] = delta(tau)`` through the filter gives the
        component's spectrum: ``|G(i omega)|^2 / pi = psd(omega)``, so
        ``G_u = sigma_u sqrt(2 L_u / V) / (1 + L_u s / V)`` and
        ``G_v = sigma_v sqrt(L_v / V) (1 + sqrt(3) L_v s / V) / (1 + L_v s / V)^2``.

        Parameters
        ----------
        component : {"u", "v", "w"} or list of them, optional
            Default all three.
        name : str, optional
            System name (default ``dryden``).

        Returns
        -------
        control.StateSpace
            Inputs ``noise_u``, ``noise_v``, ``noise_w`` (white noise of unit intensity,
            [s^-1/2]), outputs ``u_gust``, ``v_gust``, ``w_gust`` [m/s]; strictly proper.
        """
        import control

        comps = COMPONENTS if component is None else (
            (component,) if isinstance(component, str) else tuple(component))
        for c in comps:
            if c not in COMPONENTS:
                raise CaseError("component", c, "one of 'u', 'v', 'w'")
        blocks = [self._filter_matrices(c) for c in comps]
        n = sum(b[0].shape[0] for b in blocks)
        A, B, C = np.zeros((n, n)), np.zeros((n, len(comps))), np.zeros((len(comps), n))
        i = 0
        states = []
        for j, (c, (a, b, cc)) in enumerate(zip(comps, blocks)):
            k = a.shape[0]
            A[i:i + k, i:i + k], B[i:i + k, j], C[j, i:i + k] = a, b, cc
            states += [f"{c}_filter_{m}" for m in range(k)]
            i += k
        return control.ss(A, B, C, np.zeros((len(comps), len(comps))),
                          inputs=[f"noise_{c}" for c in comps],
                          outputs=[GUST_INPUT[c] for c in comps], states=states,
                          name=name or "dryden")

    def _filter_matrices(self, c):
        L, V, s = self.scale[c], self.airspeed, self.sigma[c]
        a = V / L
        if c == "u":  # sigma sqrt(2 L/V) a / (s + a)
            return np.array([[-a]]), np.array([1.0]), np.array([s * math.sqrt(2.0 * L / V) * a])
        # sigma sqrt(L/V) a^2 (1 + sqrt3 s / a) / (s + a)^2, controllable canonical form
        k = s * math.sqrt(L / V)
        A = np.array([[0.0, 1.0], [-a * a, -2.0 * a]])
        return A, np.array([0.0, 1.0]), np.array([k * a * a, k * math.sqrt(3.0) * a])

    def time_series(self, timepts, component=None, *, seed=None):
        """A sampled turbulence record, exactly Dryden at the sample times.

        The filter states are advanced by the exact discretisation of the filter driven by
        white noise (``x_k+1 = Ad x_k + e_k``, ``e_k ~ N(0, P - Ad P Ad^T)`` with P the
        stationary covariance), started from the stationary distribution: the samples have
        exactly the Dryden covariance ``E[g(t) g(t + tau)]`` at any step, with no
        discretisation error and no transient.

        Parameters
        ----------
        timepts : array_like
            Equally spaced times [s], increasing.
        component : {"u", "v", "w"} or list, optional
            Default all three.
        seed : int or numpy.random.Generator, optional
            Same seed, same record.

        Returns
        -------
        ndarray, shape (ncomponents, len(timepts))
            Gust velocities [m/s], rows in the order of the filter's outputs (``u_gust``,
            ``v_gust``, ``w_gust``): use them as ``U`` in ``control.input_output_response``.
        """
        from scipy.linalg import expm, solve_continuous_lyapunov

        t = np.asarray(timepts, dtype=float)
        if t.ndim != 1 or t.size < 2 or not np.all(np.isfinite(t)):
            raise CaseError("timepts", timepts, "a 1-D array of at least 2 finite times [s]")
        dt = np.diff(t)
        if np.any(dt <= 0) or np.ptp(dt) > 1e-9 * max(dt.mean(), 1e-300) * t.size:
            raise CaseError("timepts", timepts, "equally spaced increasing times [s]")
        h = float(dt.mean())
        G = self.shaping_filter(component)
        A, B, C = (np.asarray(m) for m in (G.A, G.B, G.C))
        P = solve_continuous_lyapunov(A, -B @ B.T)
        Ad = expm(A * h)
        Q = P - Ad @ P @ Ad.T
        rng = np.random.default_rng(seed)
        n = A.shape[0]
        Lp = np.linalg.cholesky(P + 1e-300 * np.eye(n))
        Lq = np.linalg.cholesky(0.5 * (Q + Q.T) + 1e-300 * np.eye(n))
        x = np.empty((t.size, n))
        x[0] = Lp @ rng.standard_normal(n)
        e = rng.standard_normal((t.size - 1, n)) @ Lq.T
        for k in range(t.size - 1):  # a recursion in time: each sample needs the previous one
            x[k + 1] = Ad @ x[k] + e[k]
        return C @ x.T


class VonKarman(GustSpectrum):
    """The von Karman spectra (irrational; no finite shaping filter)."""

    kind = "karman"

    def _shape(self, component, x):
        y = (KARMAN_A * x) ** 2
        if component == "u":
            return 2.0 / (1.0 + y) ** (5.0 / 6.0)
        return (1.0 + 8.0 / 3.0 * y) / (1.0 + y) ** (11.0 / 6.0)

    def _tail_shape(self, component, x):
        # With z = 1/(1 + a^2 x^2): int_x^inf (1 + a^2 t^2)^-(k) dt = B(z; k - 1/2, 1/2)/(2a),
        # the incomplete beta function.
        from scipy.special import beta, betainc

        z = 1.0 / (1.0 + (KARMAN_A * x) ** 2)

        def part(k):
            return betainc(k - 0.5, 0.5, z) * beta(k - 0.5, 0.5) / (2.0 * KARMAN_A)

        if component == "u":
            return 2.0 * part(5.0 / 6.0)
        # (1 + 8/3 y)/(1 + y)^(11/6) = 8/3 (1 + y)^(-5/6) - 5/3 (1 + y)^(-11/6)
        return 8.0 / 3.0 * part(5.0 / 6.0) - 5.0 / 3.0 * part(11.0 / 6.0)


_KINDS = {"dryden": Dryden, "karman": VonKarman, "vonkarman": VonKarman,
          "von_karman": VonKarman}


def _kind(spectrum):
    if isinstance(spectrum, str) and spectrum.lower() in _KINDS:
        return _KINDS[spectrum.lower()]
    raise CaseError("spectrum", spectrum, "'dryden' or 'karman'")


def mil_turbulence(height, intensity="moderate", *, spectrum="dryden", wind_20ft=None):
    """MIL-F-8785C intensities and scale lengths at a height above ground.

    Parameters
    ----------
    height : float
        Height above ground [m], >= 10 ft (3.048 m; the low-altitude model's lower limit).
    intensity : {"light", "moderate", "severe"}
        Sets the wind at 20 ft (15, 30, 45 kt) below 2000 ft and the exceedance curve
        (1e-2, 1e-3, 1e-5) above 1000 ft.
    spectrum : {"dryden", "karman"}
        Selects the high-altitude scale (1750 or 2500 ft).
    wind_20ft : float, optional
        The wind at 20 ft [m/s] instead of the intensity's, for the low-altitude model.

    Returns
    -------
    sigma, scale : tuple of 3 floats each
        (sigma_u, sigma_v, sigma_w) [m/s] and (L_u, L_v, L_w) [m].
    """
    if intensity not in INTENSITIES:
        raise CaseError("intensity", intensity, "one of 'light', 'moderate', 'severe'")
    high_scale = {Dryden: 1750.0, VonKarman: 2500.0}[_kind(spectrum)] * FT
    h_m = _positive("height", height)
    h = h_m / FT
    if h < _LOWEST_FT:
        raise CaseError("height", height, f"at least {_LOWEST_FT * FT:.3f} m (10 ft) above "
                        "ground, the lower limit of the MIL-F-8785C low-altitude model")
    w20 = _W20_KNOTS[intensity] * KNOT if wind_20ft is None else _non_negative("wind_20ft",
                                                                               wind_20ft)

    def low(hf):
        f = 0.177 + 0.000823 * hf
        sw = 0.1 * w20
        return (sw / f ** 0.4, sw / f ** 0.4, sw), (hf * FT / f ** 1.2, hf * FT / f ** 1.2, hf * FT)

    def high(hf):
        s = float(np.interp(hf, _HIGH_ALTITUDE_FT, _HIGH_SIGMA_FTS[intensity])) * FT
        return (s, s, s), (high_scale,) * 3

    if h <= _LOW_TOP_FT:
        return low(h)
    if h >= _HIGH_BOTTOM_FT:
        return high(h)
    f = (h - _LOW_TOP_FT) / (_HIGH_BOTTOM_FT - _LOW_TOP_FT)
    (s0, L0), (s1, L1) = low(_LOW_TOP_FT), high(_HIGH_BOTTOM_FT)
    mix = lambda a, b: tuple((1 - f) * x + f * y for x, y in zip(a, b))  # noqa: E731
    return mix(s0, s1), mix(L0, L1)


def gust_spectrum(sys=None, intensity="moderate", *, spectrum="dryden", sigma=None, scale=None,
                  airspeed=None, height=None, wind_20ft=None):
    """A gust spectrum for a tethered system, from MIL-F-8785C or user-given values.

    Parameters
    ----------
    sys : TetheredSystem, optional
        Gives the height of the body above ground (the equilibrium's altitude minus the
        environment's ground altitude) and the airspeed (the wind speed) when not given.
    intensity : {"light", "moderate", "severe"}
        MIL-F-8785C intensity (ignored when both ``sigma`` and ``scale`` are given).
    spectrum : {"dryden", "karman"}
    sigma, scale : float or sequence of 3 floats, optional
        User-given RMS intensities [m/s] and scale lengths [m] (u, v, w), replacing the
        standard's.
    airspeed : float, optional
        Convection speed [m/s] (default the system's wind speed).
    height : float, optional
        Height above ground [m] (default from the system's equilibrium).
    wind_20ft : float, optional
        Wind at 20 ft [m/s] for the low-altitude model, instead of the intensity's.

    Returns
    -------
    Dryden or VonKarman
    """
    cls = _kind(spectrum)
    if airspeed is None:
        if sys is None:
            raise CaseError("airspeed", None, "a positive wind speed [m/s] (or a system)")
        airspeed = sys.environment.wind_speed
        if not airspeed > 0:
            raise CaseError("environment.wind_speed", airspeed, "a positive wind speed: "
                            "turbulence is carried past the body by the wind (Taylor)")
    if sigma is None or scale is None:
        if height is None:
            if sys is None:
                raise CaseError("height", None, "a height above ground [m] (or a system)")
            height = sys.equilibrium().altitude - sys.environment.ground_altitude
        s0, L0 = mil_turbulence(height, intensity, spectrum=spectrum, wind_20ft=wind_20ft)
        sigma = s0 if sigma is None else sigma
        scale = L0 if scale is None else scale
    sigma, scale = (tuple(np.broadcast_to(np.asarray(a, dtype=object), (3,)))
                    for a in (sigma, scale))
    return cls(sigma, scale, airspeed)
