"""Complex numbers carried as a pair of real parts.

CasADi has no complex type. The cable recurrence and the body determinants are written once with
``+``, ``-`` and ``*``; evaluated on numpy complex arrays they give the analysis, evaluated on
:class:`RealPair` objects whose parts are CasADi expressions they give the same function to the
optimiser, with its exact derivatives.

Other operands may be real (Python, numpy or CasADi scalars) or complex Python numbers. The pair
must be the left operand when the other one is a CasADi expression (CasADi does not defer to
unknown types); with numpy and Python numbers either side works.
"""

from __future__ import annotations

__all__ = ["RealPair"]


class RealPair:
    """``re + i im`` with real parts of any array or expression type.

    Parameters
    ----------
    re, im : real scalars, arrays or CasADi expressions
    """

    __slots__ = ("re", "im")
    __array_ufunc__ = None  # numpy scalars and arrays defer to the reflected operators

    def __init__(self, re, im=0.0):
        self.re = re
        self.im = im

    @staticmethod
    def _parts(other):
        if isinstance(other, RealPair):
            return other.re, other.im
        if isinstance(other, complex):
            return other.real, other.imag
        return other, None  # a real operand

    def __add__(self, other):
        re, im = self._parts(other)
        return RealPair(self.re + re, self.im if im is None else self.im + im)

    __radd__ = __add__

    def __neg__(self):
        return RealPair(-self.re, -self.im)

    def __sub__(self, other):
        re, im = self._parts(other)
        return RealPair(self.re - re, self.im if im is None else self.im - im)

    def __rsub__(self, other):
        return (-self) + other

    def __mul__(self, other):
        re, im = self._parts(other)
        if im is None:
            return RealPair(self.re * re, self.im * re)
        return RealPair(self.re * re - self.im * im, self.re * im + self.im * re)

    __rmul__ = __mul__

    def __repr__(self):
        return f"RealPair({self.re!r}, {self.im!r})"
