"""Controller files: a python-control controller as data (TOML), for ``tethercs feedback``.

A controller file has one ``[controller]`` table::

    [controller]
    inputs = ["theta"]        # the plant outputs it measures
    outputs = ["M_y"]         # the plant inputs it drives
    plane = "longitudinal"    # optional: found from the signal names
    sign = -1                 # optional: negative feedback (as control.feedback)
    # one of three forms:
    num = [2e6, 1e6]          # a SISO transfer function, descending powers of s
    den = [0.5, 1.0]
    # kp = 1e6, ki = 0.0, kd = 2e6, derivative_filter = 0.5   (a PID, tf = filter [s])
    # A = [[...]], B = [[...]], C = [[...]], D = [[...]]         (state space, MIMO)

Like case files, it is data, never code: numbers and names only, every entry checked.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .errors import CaseError

__all__ = ["load_controller", "controller_from_dict", "pid"]

_FORMS = {"transfer function": ("num", "den"), "PID": ("kp", "ki", "kd", "derivative_filter"),
          "state space": ("A", "B", "C", "D")}
_KEYS = {"inputs", "outputs", "plane", "sign", "name"} | {k for v in _FORMS.values() for k in v}
_MAX_GAIN = 1e15  # |entry| of a controller file (a finite bound, as for case quantities)


def pid(kp=0.0, ki=0.0, kd=0.0, derivative_filter=None, *, inputs, outputs, name="pid"):
    """A PID controller ``kp + ki/s + kd s/(1 + tf s)`` as a ``control.TransferFunction``.

    Parameters
    ----------
    kp, ki, kd : float
        Gains (in the units of the driven input per unit of the measured output).
    derivative_filter : float
        ``tf`` [s] > 0; required with ``kd`` (a pure derivative is not proper).
    inputs, outputs : str
        The measured output and the driven input.
    """
    import control

    values = {"kp": kp, "ki": ki, "kd": kd}
    for key, value in values.items():
        _number(f"controller.{key}", value)
    if kd and (derivative_filter is None or not _number("controller.derivative_filter",
                                                        derivative_filter) > 0):
        raise CaseError("controller.derivative_filter", derivative_filter,
                        "a time constant > 0 [s] with kd (a pure derivative is not proper)")
    tf_ = float(derivative_filter or 0.0)
    # (kp + ki/s)(1 + tf s) + kd s over s (1 + tf s), or without the integrator
    if ki:
        num = np.polyadd(np.polymul([kp, ki], [tf_, 1.0]), [kd, 0.0, 0.0])
        den = np.polymul([1.0, 0.0], [tf_, 1.0])
    else:
        num = np.polyadd(np.polymul([kp], [tf_, 1.0]), [kd, 0.0])
        den = [tf_, 1.0]
    den = np.trim_zeros(np.asarray(den, float), "f")
    return control.tf(np.trim_zeros(np.asarray(num, float), "f") if np.any(num) else [0.0],
                      den, inputs=inputs, outputs=outputs, name=name)


def _number(path, value):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(
            value) or abs(value) > _MAX_GAIN:
        raise CaseError(path, value, f"a finite number of magnitude at most {_MAX_GAIN:g}")
    return float(value)


def _matrix(path, value, rows=None):
    try:
        array = np.array(value, dtype=float, ndmin=2)
    except (TypeError, ValueError):
        raise CaseError(path, value, "a matrix: a list of rows of numbers") from None
    if array.ndim != 2 or not np.all(np.isfinite(array)) or np.abs(array).max(
            initial=0.0) > _MAX_GAIN:
        raise CaseError(path, value, f"a matrix of finite numbers at most {_MAX_GAIN:g}")
    return array


def _names(path, value):
    names = [value] if isinstance(value, str) else value
    if not isinstance(names, list) or not names or not all(isinstance(n, str) for n in names):
        raise CaseError(path, value, "a signal name or a list of them")
    return names


def controller_from_dict(data, source="controller"):
    """The controller of a ``[controller]`` table, and the keywords of :func:`tethercs.feedback`.

    Returns
    -------
    controller : control.TransferFunction or control.StateSpace
    options : dict
        ``plane`` and ``sign`` when given.
    """
    import control

    if not isinstance(data, dict) or not isinstance(data.get("controller"), dict):
        raise CaseError("controller", None, f"a [controller] table in {source}")
    table = data["controller"]
    unknown = sorted(set(table) - _KEYS)
    if unknown:
        raise CaseError(f"controller.{unknown[0]}", table[unknown[0]],
                        "one of " + ", ".join(sorted(_KEYS)))
    for key in ("inputs", "outputs"):
        if key not in table:
            raise CaseError(f"controller.{key}", None, "the signal names (required)")
    ins, outs = _names("controller.inputs", table["inputs"]), _names("controller.outputs",
                                                                     table["outputs"])
    forms = [form for form, keys in _FORMS.items() if any(k in table for k in keys)]
    if len(forms) != 1:
        raise CaseError("controller", ", ".join(forms) or "no gains",
                        "exactly one form: num and den, or kp/ki/kd, or A, B, C, D")
    name = str(table.get("name", "controller"))
    if forms[0] == "transfer function":
        num = [_number("controller.num", v) for v in _list(table, "num")]
        den = [_number("controller.den", v) for v in _list(table, "den")]
        if not any(den):
            raise CaseError("controller.den", den, "a denominator that is not zero")
        K = control.tf(num, den, inputs=ins, outputs=outs, name=name)
    elif forms[0] == "PID":
        K = pid(*(table.get(k, 0.0) for k in ("kp", "ki", "kd")),
                table.get("derivative_filter"), inputs=ins, outputs=outs, name=name)
    else:
        A, B, C, D = (_matrix(f"controller.{k}", table.get(k, [])) for k in "ABCD")
        n = A.shape[0] if A.size else 0
        A = A.reshape(n, n) if n else np.zeros((0, 0))
        B = B.reshape(n, len(ins)) if n else np.zeros((0, len(ins)))
        C = C.reshape(len(outs), n) if n else np.zeros((len(outs), 0))
        try:
            K = control.ss(A, B, C, D.reshape(len(outs), len(ins)), inputs=ins,
                           outputs=outs, name=name)
        except (ValueError, TypeError) as exc:
            raise CaseError("controller.A, B, C, D", str(exc),
                            "matrices of sizes n x n, n x inputs, outputs x n, outputs x "
                            "inputs") from None
    options = {k: table[k] for k in ("plane", "sign") if k in table}
    return K, options


def _list(table, key):
    value = table.get(key)
    if not isinstance(value, list) or not value:
        raise CaseError(f"controller.{key}", value, "a list of coefficients, descending "
                        "powers of s")
    return value


def load_controller(path):
    """Read a controller file (TOML); see the module's documentation.

    Returns
    -------
    controller : control.TransferFunction or control.StateSpace
    options : dict
    """
    import tomllib

    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise CaseError("controller file", str(path), f"valid TOML ({exc})") from None
    return controller_from_dict(data, source=path.name)


def feedback_summary(loop, root_set, margins):
    """The text and the JSON-ready data of ``tethercs feedback``: closed-loop roots, then the
    margins of the exact loop (gain, phase, stability for one channel; disk margins always)."""
    rows = [str(root_set)]
    data = {"plane": loop.plane, "inputs": loop.inputs, "outputs": loop.outputs,
            "sign": loop.sign, "roots": root_set.to_dict()}
    classic, disk = margins
    if classic is not None:
        rows.append("margins of the exact loop: " + str(classic))
        data["margins"] = {k: getattr(classic, k) for k in ("gm", "pm", "sm", "wpc", "wgc",
                                                             "wms")}
    rows.append(f"disk margin {disk.DM:.6g} (gain {disk.DGM:.4g} dB, phase {disk.DPM:.4g} deg) "
                f"at {disk.omega:.6g} rad/s; loop at a time "
                + ", ".join(f"{n} {a:.4g}" for n, a in zip(loop.inputs, disk.loop_at_a_time)))
    data["disk_margins"] = {"DM": disk.DM, "DGM": disk.DGM, "DPM": disk.DPM,
                            "omega": disk.omega,
                            "loop_at_a_time": dict(zip(loop.inputs,
                                                       map(float, disk.loop_at_a_time)))}
    return "\n".join(rows), data
