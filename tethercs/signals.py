"""Signals: the named inputs and outputs of every model, and the rules for names.

This module owns the catalogue of signals: :class:`Signal` (a name, its SI unit, its meaning
and sign), the inputs and outputs of each plane of the linear models (:data:`INPUT_SIGNALS`,
:data:`OUTPUT_SIGNALS`), those of the nonlinear model (:data:`NONLINEAR_INPUTS`,
:data:`NONLINEAR_OUTPUTS`), the choice of signals by name with its errors, python-control
system names (no dots), and the signals of the bodies along the cable (:func:`body_signals`).
The linear maps from the signals to the equations stay with the linear model
(:func:`tethercs.linear.plane_signals`). The names stay importable from
:mod:`tethercs.linear`, :mod:`tethercs.nonlinear` and :mod:`tethercs.frequency`.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from .errors import CaseError

__all__ = ["Signal", "INPUT_SIGNALS", "OUTPUT_SIGNALS", "NONLINEAR_INPUTS",
           "NONLINEAR_OUTPUTS", "BODY_INPUTS",
           "BODY_OUTPUTS", "body_signals", "kink_bisector"]


@dataclass(frozen=True)
class Signal:
    """A named input or output of a plane.

    Attributes
    ----------
    name : str
        Signal name as python-control shows it (no dots).
    unit : str
        SI unit.
    description : str
        Meaning and sign.
    """

    name: str
    unit: str
    description: str


_ANCHOR_TEXT = ("anchor displacement along the cable's normal at the anchor, "
                "n(0) = (sin phi_0, 0, -cos phi_0) in F (upwind and up)")

_WINCH_TEXT = ("cable length paid out by a winch at the anchor (longer positive); the cable "
               "leaves the anchor along its tangent. The reel-out speed is its rate, "
               "s winch_l")

INPUT_SIGNALS = {
    "longitudinal": (
        Signal("u_gust", "m/s", "gust: the air's velocity perturbation along x (forward, "
               "upwind); the body and the cable see the air-relative velocity change by "
               "-u_gust, so a wind-speed increase dU is u_gust = -dU"),
        Signal("w_gust", "m/s", "gust: the air's velocity perturbation along z (down)"),
        Signal("F_x", "N", "external force on the body at the mass centre along x (forward)"),
        Signal("F_z", "N", "external force on the body at the mass centre along z (down)"),
        Signal("M_y", "N m", "external moment on the body about the mass centre, about y "
               "(nose up positive)"),
        Signal("x_anchor", "m", _ANCHOR_TEXT),
        Signal("delta_e", "rad", "elevator deflection: loads q S (C_x_delta, C_z_delta, "
               "b C_m_delta) per radian (body.derivatives)"),
        Signal("winch_l", "m", _WINCH_TEXT),
    ),
    "lateral": (
        Signal("v_gust", "m/s", "gust: the air's velocity perturbation along y (starboard)"),
        Signal("F_y", "N", "external force on the body at the mass centre along y (starboard)"),
        Signal("M_x", "N m", "external moment on the body about the mass centre, about x "
               "(roll, starboard side down positive)"),
        Signal("M_z", "N m", "external moment on the body about the mass centre, about z "
               "(yaw, nose to starboard positive)"),
        Signal("y_anchor", "m", "anchor displacement along y (starboard)"),
        Signal("delta_r", "rad", "rudder deflection: loads q S (C_Y_delta, b C_l_delta, "
               "b C_n_delta) per radian (body.derivatives)"),
    ),
}

_SLOPE_TEXT = {
    "longitudinal": "change of the cable's elevation angle {where} (steeper positive): the "
                    "slope dzeta/ds of the normal displacement",
    "lateral": "angle of the cable's tangent {where} toward starboard: the slope dy/ds of the "
               "lateral displacement",
}


def _slope_signals(plane):
    text = _SLOPE_TEXT[plane]
    return (Signal("cable_angle_anchor", "rad", text.format(where="at the anchor")),
            Signal("cable_angle_top", "rad", text.format(where="at the attachment point")))


OUTPUT_SIGNALS = {
    "longitudinal": (
        Signal("x_cm", "m", "displacement of the body's mass centre along x (forward)"),
        Signal("z_cm", "m", "displacement of the body's mass centre along z (down)"),
        Signal("theta", "rad", "pitch angle (nose up positive)"),
        Signal("q", "rad/s", "pitch rate"),
        Signal("zeta_A", "m", "displacement of the attachment point A along the cable's "
               "normal at the top, n0 = (sin phi_t, 0, -cos phi_t) in F (upwind and up)"),
        *_slope_signals("longitudinal"),
        Signal("tension_A", "N", "tension perturbation of the cable at A (more tension "
               "positive): the constraint reaction of the force balance along the cable"),
        Signal("tension_anchor", "N", "tension perturbation of the cable at the anchor (at "
               "the winch; more tension positive)"),
    ),
    "lateral": (
        Signal("y_cm", "m", "displacement of the body's mass centre along y (starboard)"),
        Signal("phi", "rad", "roll angle (starboard side down positive)"),
        Signal("psi", "rad", "yaw angle (nose to starboard positive)"),
        Signal("p", "rad/s", "roll rate"),
        Signal("r", "rad/s", "yaw rate"),
        Signal("y_A", "m", "displacement of the attachment point A along y (starboard)"),
        *_slope_signals("lateral"),
    ),
}


BODY_INPUTS = {"longitudinal": ("F_x", "F_z", "M_y"), "lateral": ("F_y", "M_x", "M_z")}
"""A body's generalised loads along the cable, rows of its junction's load vector: a point
body has the plane's forces (the first two; laterally the first), a rigid body all three."""
BODY_OUTPUTS = {"longitudinal": ("x_cm", "z_cm", "theta"), "lateral": ("y_cm", "phi", "psi")}
"""A body's displacement (mass centre, then rotations), counted as :data:`BODY_INPUTS`."""

_UNITS = {"F": "N", "M": "N m"}
_AXES = {"x": "x (forward)", "y": "y (starboard)", "z": "z (down)"}
_ROTATIONS = {"theta": "pitch (nose up)", "phi": "roll (starboard down)",
              "psi": "yaw (nose to starboard)"}


def kink_bisector(state):
    """The elevation angle of the bisector of a point body's kink [rad]: its normal
    ``(-sin, cos)`` in the cable frame (X, Z) is the one the paper's theory moves it along."""
    return 0.5 * (state.angle_below + state.angle_above)


def body_signals(system, states, plane):
    """The inputs and outputs of the bodies along the cable in one plane: the one definition
    the exact responses, the lumped models and the docs use.

    Names are the body's name, an underscore and the top body's name of the same quantity
    (``payload_F_x``, ``payload_z_cm``; python-control refuses dots). A point body has the
    plane's forces (``F_x``, ``F_z``; ``F_y``) and its displacements (``x_cm``, ``z_cm`` and
    ``zeta``, along the bisector normal of its kink; ``y_cm``); a rigid body also the plane's
    moments about its mass centre (``M_y``; ``M_x``, ``M_z``) and rotations (``theta``;
    ``phi``, ``psi``). In the paper's theory a point body moves along the bisector normal
    only, and a force on it enters by its component along that normal.

    Parameters
    ----------
    system : TetheredSystem
    states : sequence
        The bodies' equilibrium states (``Equilibrium.bodies``).
    plane : {"longitudinal", "lateral"}

    Returns
    -------
    inputs : list of (Signal, body index, load row)
        The row of the body's generalised load (:data:`BODY_INPUTS`).
    outputs : list of (Signal, body index, ndarray (3,))
        Weights on the body's displacement (:data:`BODY_OUTPUTS`).
    """
    ins, outs = [], []
    for k, (body, state) in enumerate(zip(system.cable.bodies, states)):
        count = 3 if body.is_rigid else (2 if plane == "longitudinal" else 1)
        where = f"the body {body.name!r} along the cable"
        for row, name in enumerate(BODY_INPUTS[plane][:count]):
            kind = ("external force on " + where + " along " + _AXES[name[-1]]
                    if name[0] == "F" else f"external moment on {where} about its mass "
                    f"centre, about {name[-1]}")
            ins.append((Signal(f"{body.name}_{name}", _UNITS[name[0]], kind), k, row))
        for row, name in enumerate(BODY_OUTPUTS[plane][:count]):
            kind = (f"displacement of {where} along {_AXES[name[0]]}" if name.endswith("_cm")
                    else f"{_ROTATIONS[name]} of {where}")
            outs.append((Signal(f"{body.name}_{name}", "m" if name.endswith("_cm") else "rad",
                                kind), k, np.eye(3)[row]))
        if plane == "longitudinal" and not body.is_rigid:
            angle = kink_bisector(state)
            outs.append((Signal(f"{body.name}_zeta", "m", f"displacement of {where} along the "
                                "bisector of its kink's normals (upwind and up)"), k,
                         np.array([math.sin(angle), -math.cos(angle), 0.0])))
    return ins, outs


def _signal_indices(names, allowed, field_name, plane):
    """Indices of ``names`` in ``allowed`` (all when None), with a clear error otherwise."""
    if names is None:
        return list(range(len(allowed)))
    if isinstance(names, str):
        names = [names]
    try:
        names = list(names)
    except TypeError:
        raise CaseError(field_name, names, f"a signal name or a list of them: "
                        f"{', '.join(allowed)}") from None
    if not names:
        raise CaseError(field_name, names, f"at least one of {', '.join(allowed)}")
    out = []
    for name in names:
        if not isinstance(name, str) or name not in allowed:
            raise CaseError(field_name, name, f"the {plane} {field_name} "
                            f"{', '.join(allowed)}")
        out.append(allowed.index(name))
    if len(set(out)) != len(out):
        raise CaseError(field_name, names, "each signal at most once")
    return out


def _system_name(text):
    """A python-control system name: no dots (they address subsystem signals)."""
    name = re.sub(r"[^0-9A-Za-z_]", "_", str(text)).strip("_")
    return name or "tethercs"


NONLINEAR_INPUTS = ("u_gust", "v_gust", "w_gust", "F_x", "F_y", "F_z", "M_x", "M_y", "M_z",
                    "x_anchor", "y_anchor", "delta_e", "delta_r", "winch_l")
"""Input names: gusts (the air's velocity perturbation in F) [m/s]; force on the body at the mass
centre along F's axes [N] and moment about it [N m]; anchor displacement along the cable's normal
at the anchor ``n(0) = (sin phi_0, 0, -cos phi_0)`` and along y [m]; elevator and rudder
deflections [rad], loading the body in its own axes by the control derivatives (scaled with the
density, as the other derivatives); cable length paid out at the anchor [m] (the first link's
unstretched length grows by it) (as the linear models)."""

NONLINEAR_OUTPUTS = ("x_cm", "y_cm", "z_cm", "phi", "theta", "psi", "p", "q", "r", "zeta_A",
                     "y_A", "cable_angle_anchor", "cable_angle_top", "cable_side_angle_anchor",
                     "cable_side_angle_top", "tension_A", "tension_anchor")
"""Output names, all perturbations from the lumped equilibrium: mass-centre displacement in F
[m]; Euler angles of the body relative to its trim attitude [rad] and rates in S [rad/s];
attachment displacement along the top normal ``n0`` and along y [m]; change of the elevation of
the first and last links (``cable_angle_*``, steeper positive) and the sine of their angle toward
starboard (``cable_side_angle_*``) [rad]; tension change at the attachment point [N]. The
cable's angles and tension at its ends are extrapolated linearly from the two links next to
each end (their midpoints lie h/2 and 3h/2 from it), so they converge at second order in the
link length as the other outputs do; the extrapolated tension is not allowed below zero (when
the end link goes slack, ``tension_A`` is minus the static tension, not less); the tension at the
anchor, ``tension_anchor``, is extrapolated to the winch, past the paid-out cable."""

_OUTPUT_UNITS = dict(x_cm="m", y_cm="m", z_cm="m", phi="rad", theta="rad", psi="rad",
                     p="rad/s", q="rad/s", r="rad/s", zeta_A="m", y_A="m",
                     cable_angle_anchor="rad", cable_angle_top="rad",
                     cable_side_angle_anchor="rad", cable_side_angle_top="rad", tension_A="N",
                     tension_anchor="N")
