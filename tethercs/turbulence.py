"""Response statistics in turbulence from the exact frequency response.

Each output's one-sided PSD is ``S_y(omega) = sum_c |H_yc(i omega)|^2 Phi_c(omega)``, the sum over
the independent gust components c (u, w in the plane; v laterally) of the exact transfer
function (:func:`tethercs.transfer`, no modal truncation) times the gust spectrum
(:mod:`tethercs.spectra`). Its spectral moments ``m_k = int_0^inf omega^k S_y d omega`` give

* the RMS ``sigma_y = sqrt(m_0)``;
* the mean rate of upcrossings of the mean, ``nu_0 = sqrt(m_2 / m_0) / (2 pi)`` [1/s] (Rice);
* Davenport's peak factor for the expected largest value in an exposure time T,
  ``g = sqrt(2 ln(nu_0 T)) + 0.5772 / sqrt(2 ln(nu_0 T))`` (Davenport 1964, for a Gaussian
  narrow-band-or-not process; taken as ``g = sqrt(2 ln(e))`` form at ``nu_0 T <= e``, where the
  asymptotic formula does not apply), so the expected extreme is ``mean + g sigma``.

The integrals use an adaptive Gauss-Kronrod (7-15) quadrature on panels whose initial breaks
sit at every characteristic root's resonance ``Im(lambda) +- k |Re(lambda)|`` (from
:func:`tethercs.roots`, certified), so a lightly damped peak is resolved from the start; panels
whose Kronrod-Gauss difference is too large are halved, all of them evaluated together in
one call of the exact transfer. Above the last panel the PSD is extended by the power law of
its last two nodes. The reported ``error`` is the sum of the panels' |K15 - G7| estimates
(conservative for converged panels), plus the tail's extrapolation and the cable
integration's relative error.

Spatial models of the gust (``spatial``):

``"coherent"``
    The model's gust inputs: one uniform gust over the body and the whole cable (the
    long-wavelength limit). Adequate for wavelengths ``2 pi V / omega`` much longer than the
    cable; at shorter wavelengths the loads along the cable partly cancel, so this over-states
    the cable's share at the cable resonances (conservative for sizing).
``"body"``
    The gust loads the body only (through its velocity derivatives), the cable sees still air.
    The lower bound of the cable's share. The two bracket the partially coherent answer.

A partially coherent model along the cable (a coherence decaying with separation) is not
offered: the exact model carries only loads uniform along each section, and a cross-spectral
double integral over the cable would need the transfer from a load at each station, a new
response engine for both cable theories.
"""

from __future__ import annotations

import math

import numpy as np

from .errors import CaseError, TethercsError
from .spectra import GUST_INPUT, GustSpectrum

__all__ = ["turbulence_response", "TurbulenceResponse", "OutputStatistics",
           "davenport_peak_factor", "turbulence_map", "TurbulenceMap"]

_COMPONENTS = {"longitudinal": ("u", "w"), "lateral": ("v",)}
_SPATIAL = ("coherent", "body")
_EULER = 0.5772156649015329
_MAX_ROUNDS = 12
_MAX_PANELS = 4000

# Gauss-Kronrod 7-15 (QUADPACK qk15): Kronrod nodes on [-1, 1], weights; Gauss 7-point weights
# on the odd-indexed nodes.
_XK = np.array([0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
                0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
                0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
                0.207784955007898467600689403773245, 0.0])
_WK = np.array([0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
                0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
                0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
                0.204432940075298892414161999234649, 0.209482141084727828012999174891714])
_WG = np.array([0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
                0.381830050505118944950369775488975, 0.417959183673469387755102040816327])
NODES = np.concatenate([-_XK[:-1], _XK[::-1]])  # 15 nodes, increasing
KRONROD = np.concatenate([_WK[:-1], _WK[::-1]])
GAUSS = np.zeros(15)
GAUSS[[1, 3, 5, 7, 9, 11, 13]] = np.concatenate([_WG[:-1], _WG[::-1]])


def davenport_peak_factor(nu0, exposure):
    """Davenport's expected peak factor ``g`` for ``nu0 exposure`` mean upcrossings.

    Parameters
    ----------
    nu0 : float or ndarray
        Mean upcrossing rate [1/s].
    exposure : float
        Exposure time [s].

    Returns
    -------
    float or ndarray
        ``sqrt(2 ln n) + 0.5772 / sqrt(2 ln n)`` with ``n = max(nu0 exposure, e)``.
    """
    n = np.maximum(np.asarray(nu0, dtype=float) * exposure, math.e)
    r = np.sqrt(2.0 * np.log(n))
    return r + _EULER / r


class OutputStatistics:
    """Statistics of one output in turbulence.

    Attributes
    ----------
    plane, name, unit : str
    rms : float
        Standard deviation [unit].
    error : float
        Estimated absolute error of ``rms`` [unit].
    upcrossing_rate : float
        Mean upcrossing rate of the mean [1/s] (``inf`` when the second moment diverges).
    peak_factor : float
        Davenport's expected peak factor in the exposure time.
    peak : float
        ``peak_factor rms``: the expected largest excursion from the mean [unit].
    cutoff : float or None
        Where the second spectral moment diverges (an output that follows the gust at once,
        such as the tension, in a Dryden or von Karman gust), the frequency [rad/s] up to
        which it is integrated: a gust wavelength equal to the body's length, below which the
        quasi-steady point-gust model does not hold. None when it converges.
    """

    def __init__(self, plane, name, unit, m0, m2, error, exposure, cutoff=None):
        self.plane, self.name, self.unit = plane, name, unit
        self.cutoff = cutoff
        self.rms = math.sqrt(max(m0, 0.0))
        self.error = error / (2.0 * self.rms) if self.rms > 0 else math.sqrt(error)
        self.upcrossing_rate = (math.sqrt(m2 / m0) / (2.0 * math.pi) if m0 > 0 else 0.0)
        self.peak_factor = float(davenport_peak_factor(self.upcrossing_rate, exposure))
        self.peak = self.peak_factor * self.rms

    def __repr__(self):
        return f"<OutputStatistics {self.plane} {self.name}: rms {self.rms:.4g} {self.unit}>"

    def to_dict(self):
        return {"plane": self.plane, "name": self.name, "unit": self.unit, "rms": self.rms,
                "error": self.error, "upcrossing_rate": self.upcrossing_rate,
                "peak_factor": self.peak_factor, "peak": self.peak, "cutoff": self.cutoff}


class TurbulenceResponse:
    """Output spectra and statistics of a tethered system in turbulence.

    Attributes
    ----------
    spectrum : GustSpectrum
    spatial : str
    exposure : float
        Exposure time of the extremes [s].
    statistics : list of OutputStatistics
    psd : dict
        ``plane -> (omega, S)``: the quadrature nodes [rad/s], increasing, and the outputs'
        PSDs there, shape (noutputs, len(omega)) [unit^2 / (rad/s)].
    tension : dict or None
        ``"top"`` and ``"anchor"`` (with bodies along the cable ``"top"`` only): mean
        (equilibrium) tension, RMS, expected extreme [N].
    """

    def __init__(self, spectrum, spatial, exposure, statistics, psd, tension, nevaluations):
        self.spectrum, self.spatial, self.exposure = spectrum, spatial, exposure
        self.statistics, self.psd, self.tension = statistics, psd, tension
        self.nevaluations = nevaluations

    def __getitem__(self, key):
        """``result["longitudinal", "tension_A"]`` or ``result["y_A"]`` (unique names)."""
        plane, name = key if isinstance(key, tuple) else (None, key)
        found = [s for s in self.statistics if s.name == name and plane in (None, s.plane)]
        if len(found) != 1:
            names = sorted({f"{s.plane}:{s.name}" for s in self.statistics})
            raise KeyError(f"{key!r}: {'ambiguous, give (plane, name)' if found else 'unknown'}"
                           f"; outputs are {', '.join(names)}")
        return found[0]

    def __repr__(self):
        return (f"<TurbulenceResponse {self.spectrum.kind} {self.spatial}: "
                f"{len(self.statistics)} outputs>")

    def __str__(self):
        head = (f"Turbulence response ({self.spectrum.kind}, {self.spatial} gust, V = "
                f"{self.spectrum.airspeed:.3g} m/s; sigma u/v/w = "
                + "/".join(f"{self.spectrum.sigma[c]:.3g}" for c in "uvw") + " m/s, L u/v/w = "
                + "/".join(f"{self.spectrum.scale[c]:.4g}" for c in "uvw")
                + f" m; exposure {self.exposure:g} s)")
        rows = [("plane", "output", "unit", "rms", "error", "nu0 [1/s]", "peak factor", "peak")]
        for s in self.statistics:
            rows.append((s.plane, s.name, s.unit, f"{s.rms:.5g}", f"{s.error:.1e}",
                         f"{s.upcrossing_rate:.4g}" + ("*" if s.cutoff else ""),
                         f"{s.peak_factor:.3f}", f"{s.peak:.5g}"))
        lines = [head, _table(rows)]
        if self.tension:
            rows = [("cable end", "mean [N]", "rms [N]", "expected extreme [N]")]
            for end in ("top", "anchor"):
                t = self.tension[end]
                rows.append((end, f"{t['mean']:.6g}", f"{t['rms']:.5g}", f"{t['extreme']:.6g}"))
            lines += ["", _table(rows)]
        cut = [s.cutoff for s in self.statistics if s.cutoff]
        if cut:
            lines += ["", f"* second moment diverges: upcrossing rate from omega <= {cut[0]:.4g} "
                          "rad/s (gust wavelength = body length)"]
        return "\n".join(lines)

    def to_dict(self):
        """Plain data (JSON)."""
        return {"spectrum": self.spectrum.to_dict(), "spatial": self.spatial,
                "exposure": self.exposure, "outputs": [s.to_dict() for s in self.statistics],
                "tension": self.tension}

    def plot(self, ax=None):
        """The outputs' PSDs on log axes, one axes per plane.

        Parameters
        ----------
        ax : matplotlib Axes or sequence of them, optional
            One per plane; new pyplot figure otherwise.

        Returns
        -------
        ndarray of Axes
        """
        from .studyplot import plot_turbulence_psd

        return plot_turbulence_psd(self, ax=ax)


def _table(rows):
    widths = [max(len(str(r[i])) for r in rows) for i in range(len(rows[0]))]
    return "\n".join("  ".join(str(c).rjust(w) for c, w in zip(r, widths)) for r in rows)


# --------------------------------------------------------------------------------------------
# The integrand: output PSDs from the exact transfer
# --------------------------------------------------------------------------------------------

def _plane_psd(sys, model, plane, spectrum, outputs, spatial):
    """(callable omega -> S (n_out, P), output signals, cable integration error callable)."""
    from .entry_points import transfer
    from .linear import body_gust_loads

    comps = _COMPONENTS[plane]
    gusts = [GUST_INPUT[c] for c in comps]
    if spatial == "coherent":
        G = transfer(model, plane, inputs=gusts, outputs=outputs)
        mix = np.eye(len(comps))
    else:
        # The body's share of each gust input, as its load inputs (the LinearModel's own map).
        forces, _, mix = body_gust_loads(plane, model.aerodynamics)
        G = transfer(model, plane, inputs=forces, outputs=outputs)

    def psd(omega, gains=False):
        """S (n_out, P); with ``gains`` the |H_c|^2 (n_out, n_c, P) instead."""
        H = G(1j * omega, squeeze=False)  # (n_out, n_in, P)
        Hc = np.einsum("oip,ic->ocp", H, mix)
        H2 = (Hc * Hc.conj()).real
        if gains:
            return H2
        phi = np.stack([spectrum.psd(c, omega) for c in comps])  # (n_c, P)
        return np.einsum("ocp,cp->op", H2, phi)

    return psd, G


def _breaks(spectrum, roots, comps, omega_top):
    """Initial panel breaks: log grid, spectrum corners and each resonance's neighbourhood."""
    corners = np.array([spectrum.airspeed / spectrum.scale[c] for c in comps])
    lam = roots[roots.imag > 0]
    low = min(corners.min(), np.abs(roots).min() if roots.size else corners.min())
    omega_lo = 1e-2 * low
    grid = np.geomspace(omega_lo, omega_top, int(6 * math.log10(omega_top / omega_lo)) + 2)
    width = np.maximum(np.abs(lam.real), 1e-6 * lam.imag)
    near = (lam.imag[:, None] + width[:, None] * np.array([-4, -1, 0, 1, 4])).ravel()
    # Above the roots found, the cable's modes go on with about the spacing of the highest
    # ones: panels no wider than half of it, so no panel holds a resonance unseen.
    peaks = np.sort(lam.imag)
    chain = np.array([])
    if peaks.size >= 2 and peaks[-1] < omega_top:
        step = 0.5 * np.diff(peaks[-3:]).min()
        chain = np.arange(peaks[-1] + step, omega_top, step)
    b = np.concatenate([[0.0], grid, near[(near > omega_lo) & (near < omega_top)], corners,
                        chain])
    return np.unique(b)


def _gauss_kronrod(func, a, b):
    """Kronrod and Gauss sums of ``func`` (values (k, P)) on panels [a, b]: (K, G, x, f)."""
    half = 0.5 * (b - a)
    x = (0.5 * (a + b))[:, None] + half[:, None] * NODES[None, :]
    f = func(x.ravel()).reshape(-1, a.size, NODES.size)  # (k, panels, 15)
    K = (f @ KRONROD) * half
    G = (f @ GAUSS) * half
    return K, G, x, f


def _moments(psd, breaks, tolerance):
    """Adaptive Gauss-Kronrod integrals of S and omega^2 S over the panels of ``breaks``.

    Returns
    -------
    a, b : ndarray
        Final panels.
    K, E : ndarray, shape (2 n_out, panels)
        Kronrod sums and |K - G| of (S, omega^2 S) per panel.
    omega, S : ndarray
        Nodes (increasing) and the PSDs there (n_out, nodes).
    evaluations : int
    """
    a, b = breaks[:-1], breaks[1:]

    def both(x):  # PSD and omega^2 PSD
        S = psd(x)
        return np.concatenate([S, S * x ** 2])

    K, G, x, f = _gauss_kronrod(both, a, b)
    done = []
    evaluations = x.size
    for _ in range(_MAX_ROUNDS):
        err = np.abs(K - G)
        n = K.shape[0] // 2
        total = np.abs(K).sum(axis=1) + sum(np.abs(d[2]).sum(axis=1) for d in done)
        npanels = a.size + sum(d[0].size for d in done)
        # m0 to the tolerance; m2 (only for upcrossing rates) to 1e-3 of it
        tol = np.concatenate([np.full(n, tolerance), np.full(n, 1e3 * tolerance)])
        bad = np.any(err > tol[:, None] * total[:, None] / npanels, axis=0)
        if not np.any(bad) or npanels + bad.sum() > _MAX_PANELS:
            break
        done.append((a[~bad], b[~bad], K[:, ~bad], err[:, ~bad], x[~bad], f[:, ~bad]))
        mid = 0.5 * (a[bad] + b[bad])
        a, b = np.concatenate([a[bad], mid]), np.concatenate([mid, b[bad]])
        K, G, x, f = _gauss_kronrod(both, a, b)
        evaluations += x.size
    done.append((a, b, K, np.abs(K - G), x, f))
    a, b, K, E = (np.concatenate([d[i] for d in done], axis=-1) for i in range(4))
    X = np.concatenate([d[4] for d in done]).ravel()
    F = np.concatenate([d[5] for d in done], axis=1).reshape(K.shape[0], -1)
    order = np.argsort(X)
    return a, b, K, E, X[order], F[:K.shape[0] // 2, order], evaluations


def _moment2_tail(omega, S):
    """Integral of omega^2 S beyond the last node, by the power law that joins the PSD at a
    quarter of the last node's frequency to it; ``inf`` where it does not converge."""
    w2 = omega[-1]
    i1 = min(int(np.searchsorted(omega, 0.25 * w2)), omega.size - 2)
    w1, s1, s2 = omega[i1], S[:, i1], S[:, -1]
    with np.errstate(divide="ignore", invalid="ignore"):
        p = np.where((s1 > 0) & (s2 > 0), -np.log(s2 / s1) / math.log(w2 / w1), np.nan)
        t2 = np.where(p > 3.05, s2 * w2 ** 3 / (p - 3), np.inf)
    return np.where(s2 == 0, 0.0, t2)


def _variance_tail(psd, spectrum, comps, top):
    """Integral of S beyond ``top`` and its uncertainty.

    The gains |H_c|^2 are sampled over [top/2, top] (finely enough to average over the cable's
    resonance ripple) and their means over its two halves give their local power law
    ``omega^-q``. A gain that levels off (q < 0.1: an output that follows the gust at once,
    such as the tension) is taken as its mean times the spectrum's exact tail integral
    (:meth:`GustSpectrum.tail`); a falling one as the power law times the spectrum's own
    local power law, integrated in closed form. The uncertainty is the gains' spread times the
    spectrum's tail for the first; for the second, half its tail plus the change with q taken
    from the quarters instead of the halves.
    """
    w = np.linspace(0.5 * top, top, 65)
    H2 = psd(w, gains=True)  # (n_out, n_c, 65)
    tails = np.array([spectrum.tail(c, top) for c in comps])  # (n_c,)
    phi = np.array([spectrum.psd(c, [top, 2.0 * top]) for c in comps])  # (n_c, 2)
    with np.errstate(divide="ignore", invalid="ignore"):
        p_phi = np.log(phi[:, 0] / phi[:, 1]) / math.log(2.0)  # Phi ~ omega^-p_phi at top

        def falling(lo, hi, w_lo, w_hi):
            """Power-law tail from the gains' means over two parts of the octave."""
            g_lo, g_hi = H2[..., lo].mean(-1), H2[..., hi].mean(-1)
            q = np.log(g_lo / g_hi) / np.log(w_hi / w_lo)
            g_top = g_hi * (top / w_hi) ** -q
            return q, g_top * phi[:, 0] * top / (q + p_phi - 1.0)

        half = w.size // 2
        q, fall = falling(slice(0, half), slice(half, None), w[:half].mean(), w[half:].mean())
        quarter = w.size // 4
        _, fall2 = falling(slice(0, quarter), slice(-quarter, None), w[:quarter].mean(),
                           w[-quarter:].mean())
    flat = H2.mean(axis=-1) * tails
    use_fall = np.isfinite(fall) & (q > 0.1) & (q + p_phi > 1.1) & (fall <= flat)
    mean = np.where(use_fall, fall, flat).sum(axis=1)
    # a falling gain's power law is a local fit: half of its tail is counted as uncertain
    spread = np.where(use_fall, np.abs(fall - np.where(np.isfinite(fall2), fall2, flat))
                      + 0.5 * fall, np.ptp(H2, axis=-1) * tails).sum(axis=1)
    return mean, spread, w.size


def _check_stable(rs, plane):
    """No stationary response with a growing mode: an error naming the root.

    A neutral root (on the imaginary axis, e.g. an undamped mode in vacuum) is let through:
    the gust may not excite it; if it does, the variance is infinite and the quadrature's
    stated error says so.
    """
    scale = np.abs(rs.roots).max(initial=1.0)
    bad = rs.roots[rs.roots.real > 1e-9 * scale]
    if bad.size:
        raise TethercsError(
            f"the {plane} plane has a characteristic root at {bad[0]:.6g} rad/s in the right "
            "half-plane: the response to turbulence has no stationary statistics (an "
            "unstable mode grows without bound)")


def _cutoff(model, spectrum):
    """Frequency [rad/s] of a gust wavelength equal to the body's reference length."""
    b = model.equilibrium.system.body.reference_length
    return 2.0 * math.pi * spectrum.airspeed / b


def _plane_moments(psd, spectrum, roots, plane, tolerance, omega_max, cut):
    """m0, m2, error of m0, m2 up to ``cut``, nodes, PSDs, evaluations for one plane.

    The panels reach ``omega_max`` (default: 200 times the spectrum's highest corner, or 4
    times the largest root found if higher, up to 2000 corners); the rest is
    :func:`_variance_tail`.
    """
    comps = _COMPONENTS[plane]
    corners = max(spectrum.airspeed / spectrum.scale[c] for c in comps)
    highest = float(np.abs(roots).max(initial=0.0))
    top = omega_max or max(200.0 * corners, min(4.0 * highest, 2000.0 * corners))
    breaks = _breaks(spectrum, roots, comps, top)
    breaks = np.unique(np.append(breaks, cut)) if cut < top else breaks
    a, b, K, E, omega, S, evaluations = _moments(psd, breaks, tolerance)
    k = K.shape[0] // 2
    m0, m2, err = K[:k].sum(1), K[k:].sum(1), E[:k].sum(1)
    cut_m2 = K[k:, b <= cut * (1 + 1e-12)].sum(1)
    t0, dt0, n = _variance_tail(psd, spectrum, comps, breaks[-1])
    m0, m2 = m0 + t0, m2 + _moment2_tail(omega, S)
    return m0, m2, err + dt0, cut_m2, omega, S, evaluations + n


def _check(spectrum, spatial, exposure, tolerance, omega_max):
    if not isinstance(spectrum, GustSpectrum):
        raise CaseError("spectrum", spectrum, "a tethercs.spectra.GustSpectrum (Dryden or "
                        "VonKarman; see tc.gust_spectrum)")
    if spatial not in _SPATIAL:
        raise CaseError("spatial", spatial, "'coherent' (body and whole cable) or 'body'")
    if not (_number(exposure) and math.isfinite(exposure) and exposure > 0):
        raise CaseError("exposure", exposure, "a positive exposure time [s]")
    if not (_number(tolerance) and 1e-12 <= tolerance <= 1e-2):
        raise CaseError("tolerance", tolerance, "a relative tolerance from 1e-12 to 1e-2")
    if omega_max is not None and not (_number(omega_max) and math.isfinite(omega_max)
                                      and omega_max > 0):
        raise CaseError("omega_max", omega_max, "a positive frequency [rad/s] or None")


def _number(x):
    return isinstance(x, (int, float, np.integer, np.floating)) and not isinstance(x, bool)


def turbulence_response(sys, spectrum, outputs=None, planes=None, *, spatial="coherent",
                        exposure=3600.0, tolerance=1e-6, omega_max=None):
    """Output PSDs, RMS, upcrossing rates and expected extremes in turbulence.

    Parameters
    ----------
    sys : TetheredSystem or LinearModel
    spectrum : GustSpectrum
        E.g. ``tc.gust_spectrum(sys, "moderate")``; its components are independent.
    outputs : str or list of str, optional
        Output names (default every output of each plane); a name is taken in every plane
        that has it.
    planes : str or list of str, optional
        ``"longitudinal"``, ``"lateral"`` (default both).
    spatial : {"coherent", "body"}
        Spatial model of the gust (module docstring).
    exposure : float
        Exposure time [s] of the expected extremes (default one hour).
    tolerance : float
        Relative accuracy of each variance (quadrature), default 1e-6.
    omega_max : float, optional
        Upper limit of the quadrature panels [rad/s] (default: well above the spectrum's
        corners and the roots found); beyond it a power-law tail is added.

    Returns
    -------
    TurbulenceResponse

    Examples
    --------
    >>> import tethercs as tc
    >>> sys = tc.load_case("delaurier1972")
    >>> r = tc.turbulence_response(sys, tc.gust_spectrum(sys, "moderate"),
    ...                            outputs=["tension_A", "psi"])
    >>> r.tension["anchor"]["extreme"] > r.tension["anchor"]["mean"]
    True
    """
    from .exact import check_plane
    from .frequency import _linear_model
    from .roots import roots as find_roots

    _check(spectrum, spatial, exposure, tolerance, omega_max)
    planes = ["longitudinal", "lateral"] if planes is None else (
        [planes] if isinstance(planes, str) else list(planes))
    for p in planes:
        check_plane(p)
    model = _linear_model(sys)
    wanted = None if outputs is None else ([outputs] if isinstance(outputs, str)
                                           else list(outputs))
    stats, psds, evaluations = [], {}, 0
    found = set()
    for plane in planes:
        names = list(model.signals(plane).output_names)
        names = names if wanted is None else [n for n in wanted if n in names]
        found.update(names)
        if not names:
            continue
        psd, G = _plane_psd(sys, model, plane, spectrum, names, spatial)
        rs = find_roots(model, plane)
        _check_stable(rs, plane)
        cut = _cutoff(model, spectrum)
        m0, m2, err, cut_m2, omega, S, n = _plane_moments(psd, spectrum, rs.roots, plane,
                                                           tolerance, omega_max, cut)
        evaluations += n
        err = err + 2.0 * max(G.estimated_error or 0.0, 0.0) * m0
        signals = {s.name: s for s in G.outputs}
        for i, name in enumerate(names):
            truncated = not np.isfinite(m2[i])
            stats.append(OutputStatistics(plane, name, signals[name].unit, m0[i],
                                          cut_m2[i] if truncated else m2[i], err[i], exposure,
                                          cut if truncated else None))
        psds[plane] = (omega, S)
    if wanted is not None and set(wanted) - found:
        raise CaseError("outputs", sorted(set(wanted) - found),
                        "output names of the planes asked for (see tc.transfer(...).outputs)")
    return TurbulenceResponse(spectrum, spatial, float(exposure), stats, psds,
                              _tensions(model, stats, exposure), evaluations)


def _tensions(model, stats, exposure):
    """Mean and expected extreme tension at both cable ends, from ``tension_A``.

    The fluctuating tension at the anchor is taken as the one at the top: in the inextensible
    first-order cable the tension perturbation is carried along the cable unchanged except by
    the cable's tangential inertia and drag perturbations, both small against the body's. A
    body along the cable changes it by its own loads along the cable: with bodies the top's
    only.
    """
    t = [s for s in stats if s.name == "tension_A"]
    if not t:
        return None
    t = t[0]
    eq = model.equilibrium
    ends = [("top", eq.tension_top)]
    if not eq.system.cable.bodies:
        ends.append(("anchor", eq.tension_anchor))
    return {end: {"mean": float(mean), "rms": t.rms, "peak_factor": t.peak_factor,
                  "extreme": float(mean + t.peak)} for end, mean in ends}


class TurbulenceMap:
    """RMS values and expected extremes over wind speed (:func:`turbulence_map`).

    Attributes
    ----------
    wind_speed : ndarray
        Wind speeds [m/s].
    responses : list of TurbulenceResponse
        One per wind speed.
    """

    def __init__(self, wind_speed, responses):
        self.wind_speed, self.responses = wind_speed, responses

    def rms(self, plane, name):
        """RMS of one output at every wind speed [its unit]."""
        return np.array([r[plane, name].rms for r in self.responses])

    def extreme_tension(self, end="anchor"):
        """Mean plus expected extreme tension at ``end`` ("top" or "anchor"; with bodies
        along the cable "top" only) [N]."""
        if any(r.tension and end not in r.tension for r in self.responses):
            raise CaseError("end", end, "'top' (with bodies along the cable the anchor's "
                            "fluctuating tension is not the top's)")
        return np.array([r.tension[end]["extreme"] if r.tension else np.nan
                         for r in self.responses])

    def __repr__(self):
        return f"<TurbulenceMap {self.wind_speed.size} wind speeds>"

    def __str__(self):
        stats = self.responses[0].statistics
        rows = [("wind [m/s]",) + tuple(f"{s.plane[:3]}:{s.name} [{s.unit}]" for s in stats)]
        for U, r in zip(self.wind_speed, self.responses):
            rows.append((f"{U:.4g}",) + tuple(f"{r[s.plane, s.name].rms:.4g}" for s in stats))
        return "RMS in turbulence over wind speed\n" + _table(rows)

    def plot(self, ax=None):
        """RMS of every output against wind speed, one axes per output.

        Returns
        -------
        ndarray of Axes
        """
        from .studyplot import plot_turbulence_map

        return plot_turbulence_map(self, ax=ax)


def turbulence_map(sys, wind_speed, intensity="moderate", *, spectrum="dryden", outputs=None,
                   planes=None, **options):
    """RMS values and extremes in MIL-F-8785C turbulence over a range of wind speeds.

    At each wind speed the equilibrium, the linear model, the spectrum (height above ground and
    V from that equilibrium) and :func:`turbulence_response` are computed afresh.

    Parameters
    ----------
    sys : TetheredSystem
    wind_speed : array_like
        Wind speeds [m/s], positive.
    intensity : {"light", "moderate", "severe"}
    spectrum : {"dryden", "karman"}
    outputs, planes, **options
        As in :func:`turbulence_response`.

    Returns
    -------
    TurbulenceMap
    """
    from .spectra import gust_spectrum

    speeds = np.atleast_1d(np.asarray(wind_speed, dtype=float))
    if speeds.ndim != 1 or not np.all(np.isfinite(speeds)) or np.any(speeds <= 0):
        raise CaseError("wind_speed", wind_speed, "a 1-D array of positive wind speeds [m/s]")
    responses = []
    for U in speeds:  # one equilibrium and linear model per wind speed
        windy = sys.replace("environment.wind_speed", float(U))
        responses.append(turbulence_response(
            windy, gust_spectrum(windy, intensity, spectrum=spectrum), outputs=outputs,
            planes=planes, **options))
    return TurbulenceMap(speeds, responses)
