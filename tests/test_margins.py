"""Margins of loops closed on the exact plant (tethercs.margins).

References: a dense uniform grid of the exact loop transfer (crossings by interpolation,
minima by sampling); python-control's ``stability_margins`` and ``disk_margins`` on the
hand-derived rational loop of a rigid body on a light string; python-control's
``stability_margins`` on a dense exact frequency response.
"""

import control
import numpy as np
import pytest
from systems import hand_loop, hanging_body, pd

import tethercs as tc


@pytest.fixture(scope="module")
def hanging_loop():
    return tc.feedback(hanging_body(), pd(), in_plane="delaurier", tolerance=1e-12)


def test_margins_of_the_hand_loop(hanging_loop):
    m = tc.loop_margins(hanging_loop, omega_limits=(1e-3, 1e3))
    gm, pm, sm, wpc, wgc, wms = control.stability_margins(hand_loop())
    # python-control on a 4th-order rational loop is exact to rounding; the light string
    # differs from it by 1e-10 (test_feedback)
    np.testing.assert_allclose((m.pm, m.sm, m.wgc, m.wms), (pm, sm, wgc, wms), rtol=1e-7)
    # in vacuum the open-loop modes are undamped: python-control reports a gain margin of ~0
    # at the pendulum's pole on the axis, which the exact loop names as such (with the pitch
    # mode's pole and the antiresonance of x_cm)
    assert gm < 1e-5 and m.gm == np.inf
    assert len(m.axis_jumps) == 3 and np.min(np.abs(m.axis_jumps - wpc)) < 1e-8 * wpc
    disk = tc.disk_margins(hanging_loop, omega_limits=(1e-3, 1e3))
    # the worst case sits between the lightly damped closed-loop pitch mode (damping 3e-4)
    # and the gain crossover: python-control's grid is made dense there to see its peak
    omega = np.sort(np.concatenate([np.logspace(-3, 3, 2001), np.linspace(5.03, 5.04, 20001)]))
    theirs = control.disk_margins(hand_loop(), omega)
    assert disk.DM <= theirs[0] * (1 + 1e-9)  # the true peak lies between their samples
    np.testing.assert_allclose(tuple(disk), theirs, rtol=1e-6)


@pytest.fixture(scope="module")
def pitch_loops():
    sys = tc.load_case("delaurier1972")
    stiff = control.tf([2e6, 1e6], [0.5, 1.0], inputs="theta", outputs="M_y")
    # a lagging loop, so that the phase crosses -180 deg: a finite gain margin
    lag = control.tf([4e5], [4.0, 4.0, 1.0], inputs="theta", outputs="M_y")
    return tc.feedback(sys, stiff), tc.feedback(sys, lag)


def _dense_grid(loop, limits, points, coarse=10):
    """The loop on the log grid of ``points`` points, evaluated where it matters: a grid
    ``coarse`` times coarser brackets every gain and phase crossing and the near-minima of
    |1 + L|, and only the coarse intervals beside those take the fine points."""
    x = np.linspace(np.log(limits[0]), np.log(limits[1]), points)
    rough = x[::coarse]
    L = loop.loop_transfer(1j * np.exp(rough))[:, 0, 0]
    d = np.abs(1 + L)
    marked = (np.flatnonzero(np.diff(np.sign(np.abs(L) - 1.0)))
              .tolist() + np.flatnonzero(np.diff(np.sign(L.imag))).tolist()
              + np.flatnonzero(d < 1.1 * d.min()).tolist())
    fine = np.zeros(x.size, bool)
    for k in marked:  # two coarse intervals either side, at full density
        fine[max(coarse * (k - 2), 0):coarse * (k + 3) + 1] = True
    fine[::coarse] = False
    values = np.empty(x.size, complex)
    values[::coarse] = L
    values[fine] = loop.loop_transfer(1j * np.exp(x[fine]))[:, 0, 0]
    keep = fine.copy()
    keep[::coarse] = True
    return np.exp(x[keep]), values[keep]


def _dense_reference(loop, limits, points=40001):
    """Margins from a log grid as dense as ``points`` uniform points around every crossing
    and the minimum of |1 + L|: crossings by linear interpolation in log omega."""
    w, L = _dense_grid(loop, limits, points)
    x, g = np.log(w), np.log(np.abs(L))
    k = np.flatnonzero(np.sign(g[:-1]) != np.sign(g[1:]))
    wgc = np.exp(x[k] - g[k] * (x[k + 1] - x[k]) / (g[k + 1] - g[k]))
    phase = np.unwrap(np.angle(L))
    pm = np.remainder(np.degrees(np.interp(np.log(wgc), x, phase)), 360) - 180
    im = L.imag
    k = np.flatnonzero((np.sign(im[:-1]) != np.sign(im[1:])) & (L.real[:-1] < 0))
    wpc = np.exp(x[k] - im[k] * (x[k + 1] - x[k]) / (im[k + 1] - im[k]))
    gm = 1 / np.exp(np.interp(np.log(wpc), x, g))
    d = np.abs(1 + L)
    return gm, pm, d.min(), wpc, wgc, w[np.argmin(d)]


@pytest.mark.parametrize("which", [0, 1])
def test_margins_against_a_dense_grid_of_the_exact_loop(pitch_loops, which):
    loop = pitch_loops[which]
    m = tc.loop_margins(loop)
    gm, pm, sm, wpc, wgc, wms = _dense_reference(loop, m.omega_limits)
    assert len(m.gain_crossovers) == len(wgc) and len(m.phase_crossovers) == len(wpc)
    np.testing.assert_allclose(m.gain_crossovers, wgc, rtol=1e-6)
    np.testing.assert_allclose(m.phase_margins, pm, rtol=1e-6)
    np.testing.assert_allclose(m.phase_crossovers, wpc, rtol=1e-6)
    np.testing.assert_allclose(m.gain_margins, gm, rtol=1e-6)
    assert m.sm <= sm and m.sm == pytest.approx(sm, rel=1e-6)
    if which:
        assert np.isfinite(m.gm) and m.gm > 1 and np.isfinite(m.pm)
    else:
        assert m.gm == np.inf and np.isnan(m.wpc) and np.isfinite(m.pm)


def test_margins_agree_with_python_control_on_the_exact_frequency_response(pitch_loops):
    # the exact response as dense as 20000 uniform log points beside the crossings and the
    # minimum of |1 + L| (elsewhere 10x coarser): python-control's margins from it agree
    # with those from the uniform grid to 2e-11 (measured)
    loop = pitch_loops[1]
    m = tc.loop_margins(loop)
    w, L = _dense_grid(loop, m.omega_limits, 20000)
    theirs = control.stability_margins(control.frd(L, w))
    np.testing.assert_allclose(tuple(m), theirs, rtol=1e-6)


def test_mimo_disk_margin_is_a_lower_bound_close_to_the_optimally_scaled_one():
    # two loops on the packaged case: pitch through M_y and surge through F_x
    K = control.tf([[[2e6, 1e6], [1e3]], [[2e3], [400.0, 40.0]]],
                   [[[0.5, 1.0], [1.0, 1.0]], [[1.0, 1.0], [1.0, 1.0]]],
                   inputs=["theta", "x_cm"], outputs=["M_y", "F_x"])
    loop = tc.feedback(tc.load_case("delaurier1972"), K)
    disk = tc.disk_margins(loop)
    assert len(disk.loop_at_a_time) == 2
    # reference: the optimal diagonal scaling (one parameter, exact mu for two blocks) on a
    # dense grid; our bound is never larger than mu, so our margin never exceeds the true one
    w = np.logspace(-4, 1.5, 3000)
    S = np.linalg.inv(np.eye(2) + loop.loop_transfer(1j * w))
    X = S - 0.5 * np.eye(2)
    d = np.exp(np.linspace(-9, 9, 451))[:, None]  # steps of 4 % in the scaling
    # the largest singular value of [[X11, d X12], [X21 / d, X22]] in closed form (2 x 2):
    # sigma^2 = (F^2 + sqrt(F^4 - 4 |det|^2)) / 2, F the Frobenius norm; det is d's free
    frobenius = (np.abs(X[:, 0, 0])**2 + np.abs(X[:, 1, 1])**2 + d**2 * np.abs(X[:, 0, 1])**2
                 + np.abs(X[:, 1, 0])**2 / d**2)
    det = np.abs(X[:, 0, 0] * X[:, 1, 1] - X[:, 0, 1] * X[:, 1, 0])**2
    sigma = np.sqrt(0.5 * (frobenius + np.sqrt(np.maximum(frobenius**2 - 4 * det, 0.0))))
    mu = sigma.min(axis=0)
    alpha_ref = 1 / mu.max()
    assert disk.DM <= alpha_ref * (1 + 1e-3)
    assert disk.DM > 0.9 * alpha_ref
    # loop at a time: each channel's S_ii on the dense grid
    single = 1 / np.abs(np.einsum("pii->pi", X)).max(axis=0)
    np.testing.assert_allclose(disk.loop_at_a_time, single, rtol=1e-3)


def test_margins_refuse_a_mimo_loop_and_bad_limits(hanging_loop):
    K = control.ss([], [], [], np.eye(2), inputs=["theta", "x_cm"], outputs=["M_y", "F_x"])
    loop = tc.feedback(tc.load_case("delaurier1972"), K)
    with pytest.raises(tc.CaseError, match="disk_margins"):
        tc.loop_margins(loop)
    with pytest.raises(tc.CaseError, match="omega_limits"):
        tc.loop_margins(hanging_loop, omega_limits=(1.0, 0.1))
