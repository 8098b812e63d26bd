"""The entry points that choose a cable theory, above the theories.

:func:`characteristic`, :func:`refined_function`, :func:`accurate_function`,
:func:`coupled_characteristic`, :func:`transfer` and :func:`frequency_response` choose a theory
through :mod:`tethercs.theories` (:func:`~tethercs.theories.theory_for`) and hand it to the
numerics of :mod:`tethercs.exact`, :mod:`tethercs.coupled` and :mod:`tethercs.frequency`, which
never import the registry. The old paths (``tethercs.exact.characteristic``,
``tethercs.frequency.transfer``, ``tethercs.coupled.coupled_characteristic``, ...) re-export
these names.
"""

from __future__ import annotations

import numpy as np

from .coupled import CoupledCharacteristicFunction, _check_plane_model
from .errors import CaseError
from .exact import (Convergence, _state_change, accuracy_loop, default_probes,
                    plane_function)
from .free_response import free_frequency_response
from .frequency import ExactTransfer, _check_omega, _linear_model, _omega_and_plane
from .signals import _system_name
from .theories import PAPER, theory_for, theory_named, theory_of
from .validation import check_order, check_plane, check_segments, check_tolerance

__all__ = ["characteristic", "refined_function", "accurate_function", "coupled_characteristic",
           "transfer", "frequency_response"]


def characteristic(sys, plane, *, tolerance=None, segments=None, order=None, probes=None,
                   in_plane=None):
    """The exact characteristic function of one plane.

    Parameters
    ----------
    sys : TetheredSystem or LinearModel
        The system (its equilibrium is solved and linearised) or an existing linear model.
    plane : {"longitudinal", "lateral"}
    tolerance : float, optional
        Relative accuracy of the roots; default ``sys.analysis.tolerance``. The number of
        sections is doubled until halving them moves the Newton correction chi/chi' at the
        probe frequencies (the distance to the roots near them) by less than this.
    segments : int, optional
        Fixed number of cable sections instead (default ``sys.analysis.segments``).
    order : {2, 4}, optional
        Magnus order (default ``sys.analysis.order``); 2 with fixed ``segments`` is DeLaurier's
        piecewise-constant method.
    probes : complex array_like, optional
        Frequencies [rad/s] at which accuracy is measured; default: the physical scales of the
        system (pendulum frequency, first cable modes, body modes).
    in_plane : {"delaurier", "coupled"}, optional
        In-plane cable model of the longitudinal plane (default ``sys.analysis.in_plane``):
        the paper's first-order theory or the curvature-coupled model
        (:mod:`tethercs.coupled`). The lateral plane has no such coupling.

    Returns
    -------
    CharacteristicFunction
        Callable on complex arrays; ``.convergence`` says what accuracy was achieved.

    Examples
    --------
    >>> import numpy as np, tethercs as tc
    >>> f = tc.characteristic(tc.load_case("delaurier1972"), "lateral")
    >>> f(np.array([0.02j, -0.01 + 0.3j])).shape
    (2,)
    """
    check_plane(plane)
    from .linear import LinearModel, linearize

    lin = sys if isinstance(sys, LinearModel) else linearize(sys)
    analysis = lin.equilibrium.system.analysis
    tolerance = check_tolerance(analysis.tolerance if tolerance is None else tolerance)
    order = check_order(analysis.order if order is None else order)
    segments = analysis.segments if segments is None else segments
    theory = theory_for(lin, plane, in_plane)
    return plane_function(lin, plane, theory, tolerance, segments, order, probes)


def refined_function(f, tolerance):
    """A function of the same model as ``f`` with sections chosen for ``tolerance``."""
    probes = f.convergence.probes if f.convergence is not None else default_probes(f.model)
    return accurate_function(f.model, tolerance, f.order, probes, f.time_scale, theory_of(f))


def accurate_function(plane_model, tolerance, order, probes, time_scale=None, theory=PAPER):
    """The characteristic function of ``theory`` with sections increased (by the theory's
    rule) until the probes meet the tolerance: the one accuracy loop of every theory."""
    return accuracy_loop(plane_model, tolerance, order, probes, time_scale, theory)


def coupled_characteristic(lin, *, tolerance, segments=None, order=4, probes=None):
    """The curvature-coupled characteristic function of the longitudinal plane.

    Parameters
    ----------
    lin : LinearModel or PlaneModel
        A linear model (its longitudinal plane is used) or its longitudinal plane.
    tolerance : float
        Relative accuracy of the roots: the sections are increased (see
        :func:`_more_segments`) until doubling them moves the Newton correction chi/chi' at the
        probes by less than this.
    segments : int, optional
        A fixed number of sections instead.
    order : {2, 4}
        Magnus order of the sections.
    probes : complex array_like, optional
        Frequencies [rad/s] where the accuracy is measured; default
        :func:`tethercs.exact.default_probes` of the plane.

    Returns
    -------
    CoupledCharacteristicFunction
        ``.convergence`` says what accuracy was achieved.

    Examples
    --------
    >>> import tethercs as tc
    >>> from tethercs.coupled import coupled_characteristic
    >>> lin = tc.linearize(tc.load_case("delaurier1972"))
    >>> f = coupled_characteristic(lin, tolerance=1e-6)
    >>> f.plane
    'longitudinal'
    """
    pm = lin.plane("longitudinal") if hasattr(lin, "plane") and callable(lin.plane) else lin
    _check_plane_model(pm)
    time_scale = getattr(lin, "time_scale", None)
    tolerance = check_tolerance(tolerance)
    order = check_order(order)
    probes = default_probes(pm) if probes is None else np.atleast_1d(
        np.asarray(probes, dtype=complex))
    theory = theory_named("coupled")
    if segments is not None:
        segments = check_segments(segments)
        error = _state_change(pm, segments, order, probes, theory)
        conv = Convergence(segments, order, tolerance, error, probes, fixed=True)
        return CoupledCharacteristicFunction(pm, segments, order, conv, time_scale)
    return accurate_function(pm, tolerance, order, probes, time_scale, theory)


def transfer(sys, plane, *, inputs=None, outputs=None, tolerance=None, segments=None,
             order=None, name=None, in_plane=None):
    """The exact transfer matrix of one plane, as a callable on complex s.

    Parameters
    ----------
    sys : TetheredSystem or LinearModel
    plane : {"longitudinal", "lateral"}
    inputs, outputs : str or list of str, optional
        Signal names (default all; see :data:`tethercs.linear.INPUT_SIGNALS` and
        :data:`tethercs.linear.OUTPUT_SIGNALS`).
    tolerance : float, optional
        Relative accuracy of the cable integration (default ``sys.analysis.tolerance``).
    segments : int, optional
        Fixed number of cable sections instead of choosing them per band of |s|.
    order : {2, 4}, optional
        Magnus order of the sections (default ``sys.analysis.order``).
    name : str, optional
        System name (default ``<case name>_<plane>``).
    in_plane : {"delaurier", "coupled"}, optional
        In-plane cable theory of the longitudinal plane (default ``sys.analysis.in_plane``);
        see :func:`tethercs.characteristic`.

    Returns
    -------
    ExactTransfer

    Raises
    ------
    CaseError
        For an unknown plane or signal name (the message lists the allowed names).

    Examples
    --------
    >>> import tethercs as tc
    >>> G = tc.transfer(tc.load_case("delaurier1972"), "lateral", inputs="F_y",
    ...                 outputs="y_A")
    >>> G(0.02j).shape
    ()
    """
    check_plane(plane)
    model = _linear_model(sys)
    analysis = model.equilibrium.system.analysis
    if name is None:
        name = f"{model.equilibrium.system.name or 'tethercs'}_{plane}"
    return theory_for(model, plane, in_plane).transfer(
        model, plane, inputs, outputs, analysis.tolerance if tolerance is None else tolerance,
        analysis.segments if segments is None else segments,
        analysis.order if order is None else order, _system_name(name))


def frequency_response(sys, omega, plane=None, inputs=None, outputs=None, *, tolerance=None,
                       segments=None, order=None, name=None, in_plane=None):
    """The exact frequency response of one plane as a ``control.FrequencyResponseData``.

    The transfer matrix is the transcendental one of the cable-body system: the only
    approximation is the cable integration, to ``tolerance``. The result is a plain
    python-control object with the signal names; it works with ``control.bode_plot``,
    ``control.nyquist_plot``, ``control.stability_margins`` and with ``series``/``feedback``
    against python-control controllers (evaluated on the same frequencies).

    Parameters
    ----------
    sys : TetheredSystem, LinearModel or ExactTransfer
        An ExactTransfer reuses its caches (then ``plane`` may be omitted). A free system
        (``lower_end.kind = "free"``) gives both bodies' signals
        (:func:`tethercs.free_response.free_frequency_response`).
    omega : array_like
        Frequencies [rad/s], finite and >= 0.
    plane : {"longitudinal", "lateral"}
        The plane may also come first, ``frequency_response(sys, plane, omega)``, in the
        order of :func:`transfer` and :func:`tethercs.lumped_ss`.
    inputs, outputs : str or list of str, optional
        Signal names (default all).
    tolerance, segments, order, name, in_plane
        As in :func:`transfer`.

    Returns
    -------
    control.FrequencyResponseData

    Examples
    --------
    >>> import numpy as np, tethercs as tc
    >>> H = tc.frequency_response(tc.load_case("delaurier1972"), np.logspace(-3, 0, 200),
    ...                           "longitudinal", inputs=["u_gust"], outputs=["x_cm"])
    >>> H.input_labels, H.output_labels
    (['u_gust'], ['x_cm'])
    """
    omega, plane = _omega_and_plane(omega, plane)
    if getattr(sys, "is_free", False):  # both bodies' signals; the line is straight, so
        # the two theories agree in its horizontal planes (in_plane changes nothing)
        return free_frequency_response(sys, omega, plane, inputs, outputs,
                                       tolerance=tolerance, segments=segments, order=order,
                                       name=name)
    if isinstance(sys, ExactTransfer):
        if plane is not None and plane != sys.plane:
            raise CaseError("plane", plane, f"{sys.plane!r}, the plane of the transfer given")
        given = {k: v for k, v in dict(tolerance=tolerance, segments=segments, order=order,
                                       in_plane=in_plane).items() if v is not None}
        if given:
            raise TypeError(f"{', '.join(given)} cannot change an existing ExactTransfer; "
                            "build a new one with tc.transfer")
        G = sys if inputs is None and outputs is None else sys.select(inputs, outputs)
        return G.frequency_response(omega, name=name)
    if plane is None:
        raise CaseError("plane", None, "one of 'longitudinal', 'lateral'")
    omega = _check_omega(omega)
    G = transfer(sys, plane, inputs=inputs, outputs=outputs, tolerance=tolerance,
                 segments=segments, order=order, name=name, in_plane=in_plane)
    return G.frequency_response(omega)
