"""The coupled model's exact longitudinal transfer for every signal of the paper's theory: gusts
loading the cable, anchor motion, cable angles. Checked against the paper's theory on straight
cables (where the two theories coincide) and against the linearised nonlinear lumped-mass model
on the curved 300 m cable."""

import numpy as np
import pytest

import tethercs as tc
from systems import straight_current_cable, taut_string_system
from tethercs.coupled_response import COUPLED_INPUTS, COUPLED_OUTPUTS
from tethercs.linear import INPUT_SIGNALS, OUTPUT_SIGNALS
from tethercs.nonlinear import NonlinearModel


def both_theories(sys, **kwargs):
    coupled = tc.transfer(sys.replace("analysis.in_plane", "coupled"), "longitudinal", **kwargs)
    paper = tc.transfer(sys.replace("analysis.in_plane", "delaurier"), "longitudinal", **kwargs)
    return coupled, paper


def relative_error(a, b):
    """Entry-wise error relative to the largest entry of each output row (an entry can be
    exactly zero in one theory and rounding in the other, e.g. a pitch from a gust)."""
    scale = np.abs(b).max(axis=(1, 2), keepdims=True)
    return np.abs(a - b) / scale


def test_all_signal_names_are_accepted():
    G = tc.transfer(tc.load_case("windy300").replace("analysis.in_plane", "coupled"),
                    "longitudinal")
    names = [s.name for s in INPUT_SIGNALS["longitudinal"]], \
        [s.name for s in OUTPUT_SIGNALS["longitudinal"]]
    assert (G.input_labels, G.output_labels) == names
    assert (list(COUPLED_INPUTS), list(COUPLED_OUTPUTS)) == names
    assert G(0.1j).shape == (9, 8)
    H = G.select("w_gust", "cable_angle_anchor").frequency_response([0.0, 0.1])
    assert H.input_labels == ["w_gust"] and H.output_labels == ["cable_angle_anchor"]
    assert np.all(np.isfinite(H.complex))


@pytest.mark.parametrize("kind, name", [("inputs", "v_gust"), ("outputs", "y_A"),
                                        ("inputs", "u_gusts")])
def test_a_bad_signal_name_is_a_case_error_naming_it(kind, name):
    sys = tc.load_case("windy300").replace("analysis.in_plane", "coupled")
    with pytest.raises(tc.CaseError) as info:
        tc.frequency_response(sys, [0.1], "longitudinal", **{kind: name})
    assert info.value.field == kind and name in str(info.value)


def test_straight_cable_in_a_current_equals_the_paper_theory():
    """The buoyant cable straight at 72.6 deg with all drag terms (test_coupled): the coupled
    sections are block triangular with the paper's, the tangential motion stays zero and the
    gust's tangential load only changes the tension, so every pair is the paper's transfer.
    Both integrated to 1e-10 (the coupled sections take a sixth-order step, the paper's a
    fourth-order one, so equal section counts would differ by their truncation): they agree
    to 1e-9 (measured 4e-11)."""
    coupled, paper = both_theories(straight_current_cable(), tolerance=1e-10)
    s = np.concatenate([1j * np.array([0.0, 0.01, 0.1, 0.5, 1.0]), [-0.05 + 0.3j, 0.02 - 1j]])
    # not the tension at the anchor: there the coupled theory's tension varies along the cable
    # (the tangent's rotation changes the friction), the paper's does not
    rows = [k for k, name in enumerate(COUPLED_OUTPUTS) if name != "tension_anchor"]
    error = relative_error(coupled(s)[rows], paper(s)[rows])
    assert error.max() < 1e-9, error.max()


def test_heavy_vertical_cable_in_vacuum_equals_the_paper_theory():
    """A hanging cable in vacuum (no drag, tension varying by half): no damping, so evaluated
    off the imaginary axis; gusts load nothing (zero in both theories)."""
    sys = taut_string_system(length=100.0, tension=1000.0, mass=10.0, mass_per_length=0.5,
                             center_of_buoyancy=tc.Point(0.1, -0.3))
    coupled, paper = both_theories(sys, tolerance=1e-10)  # measured 8e-12
    s = np.array([-0.02 + 0.05j, -0.1 + 1.0j, -0.3 + 3.0j])
    error = relative_error(coupled(s), paper(s))
    assert error.max() < 1e-9, error.max()


@pytest.fixture(scope="module")
def windy_responses():
    """The packaged curved case (a 4.9 deg turn): both theories and the linearised nonlinear
    model with 16, 32 and 64 links, at frequencies from the pendulum to the first cable
    modes."""
    import control as ct

    sys = tc.load_case("windy300")
    omega = np.array([0.05, 0.3, 1.0, 2.0])
    inputs = ["u_gust", "w_gust", "x_anchor"]
    outputs = ["x_cm", "z_cm", "theta", "zeta_A", "tension_A", "cable_angle_anchor",
               "cable_angle_top"]
    coupled, paper = (G.frequency_response(omega).complex for G in both_theories(
        sys, inputs=inputs, outputs=outputs))
    lumped = {}
    for n in (16, 32, 64):
        model = NonlinearModel(sys, n).linearize()
        lumped[n] = np.array([[ct.frequency_response(model[y, u], omega).complex.ravel()
                               for u in inputs] for y in outputs])
    return coupled, paper, lumped, outputs


def test_gust_and_anchor_responses_agree_with_the_nonlinear_model(windy_responses):
    """Body motion, the tension at A and the cable's end angles per gust and anchor motion.
    The links' error is second order in 1/N (the nonlinear model extrapolates its end angles
    and tension from the two links next to each end): Richardson on 32 and 64 links. The
    anchor angle per anchor motion is the exception: there the nonlinear model converges at
    first order, and slowly above 1 rad/s (at 1 rad/s, 16 to 128 links: 3.2e-2, 1.9e-2,
    1.0e-2, 5.4e-3 from the coupled value), so its reference is the first-order extrapolation,
    good to about 1e-2 at 2 rad/s; both theories are within 1e-2 of it there, so that pair
    does not tell them apart.

    Measured: body motion 2e-7 .. 3.7e-4, tension 1.4e-6 .. 4e-4, angles 4e-5 .. 3.4e-4, the
    anchor angle per anchor motion 4.5e-5 .. 6.9e-3. z_cm per w_gust and F_z (motion along the steep
    cable) reach 1.1e-3 and 2.4e-3 at 2 rad/s: the links' stretch (1e-6 under the top
    tension), which the inextensible theory leaves out, is not small against the attachment's
    small sliding compliance there; links ten times stiffer bring it to 1e-4 and 2e-4. The
    paper's theory misses by 7e-3 .. 2.8."""
    coupled, paper, lumped, outputs = windy_responses
    reference = (4 * lumped[64] - lumped[32]) / 3
    anchor_angle, anchor = outputs.index("cable_angle_anchor"), 2  # inputs: u, w gust, anchor
    reference[anchor_angle, anchor] = 2 * lumped[64][anchor_angle, anchor] \
        - lumped[32][anchor_angle, anchor]
    error = (np.abs(np.asarray(coupled) - reference) / np.abs(reference)).max(axis=-1)
    paper_error = (np.abs(np.asarray(paper) - reference) / np.abs(reference)).max(axis=-1)
    slow = np.zeros(error.shape, bool)
    slow[anchor_angle, anchor] = True
    assert error[~slow].max() < 3e-3, error
    assert error[slow].max() < 1e-2, error
    # per pair, the paper's theory is measurably worse (the coupling matters)
    assert np.all(paper_error[~slow] > 3 * error[~slow]), paper_error / error


def test_a_thousand_frequencies_run_fast():
    """An FRD of 1000 frequencies over the packaged case's band, with all signals."""
    import time

    G = tc.transfer(tc.load_case("windy300").replace("analysis.in_plane", "coupled"),
                    "longitudinal")
    omega = np.logspace(-3, 0.5, 1000)
    G.frequency_response(omega[::50])  # sections of every band chosen
    start = time.process_time()
    H = G.frequency_response(omega)
    assert time.process_time() - start < 2.0
    assert H.complex.shape == (9, 8, 1000) and np.all(np.isfinite(H.complex))
