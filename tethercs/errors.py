"""Exception hierarchy of tethercs.

Every error the library raises on purpose derives from :class:`TethercsError`, so a caller (and
the command line) can tell bad input and physically impossible cases from programming errors.
"""

import reprlib

__all__ = ["TethercsError", "CaseError", "EquilibriumError", "RootFindingError", "DesignError",
           "WorkLimitError", "short_repr"]

# A rejected value is shown, never echoed in full: a 100 KB string or a deeply nested table
# would bury the one line the user needs.
_REPR = reprlib.Repr()
_REPR.maxstring = _REPR.maxother = 80
_REPR.maxlong = 40
_REPR.maxlist = _REPR.maxtuple = 10
_REPR.maxdict = 6
_REPR.maxlevel = 3


def short_repr(value):
    """``repr(value)`` shortened to about 80 characters (long strings, lists, nested tables)."""
    return _REPR.repr(value)


class TethercsError(Exception):
    """Base class of the errors tethercs raises on purpose."""


class CaseError(TethercsError, ValueError):
    """A field of a case (file or Python object) has a value that is not allowed.

    Parameters
    ----------
    field : str
        Dotted path of the field, e.g. ``"cable.length"``.
    value : object
        The rejected value.
    allowed : str
        What would have been accepted.
    """

    def __init__(self, field, value, allowed):
        self.field = field
        self.value = value
        self.allowed = allowed
        super().__init__(f"{short_repr(field) if not isinstance(field, str) else field[:200]} "
                         f"= {short_repr(value)}: {allowed}")


class EquilibriumError(TethercsError):
    """No static equilibrium exists; the message says why (net lift, ground, slack, trim)."""


class RootFindingError(TethercsError, ValueError):
    """Bad root-finding input (region, plane, tolerance) or a search that could not complete."""


class DesignError(TethercsError):
    """A design problem that cannot be solved: infeasible limits, or an operating point without
    an equilibrium at a design the optimiser needs."""


class WorkLimitError(TethercsError):
    """A computation would exceed its work bound (sections, iterations); the message names
    what to change (a field of the case, an option) to bring it within the bound."""
