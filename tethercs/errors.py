"""Exception hierarchy of tethercs.

Every error the library raises on purpose derives from :class:`TethercsError`, so a caller (and
the command line) can tell bad input and physically impossible cases from programming errors.
"""

__all__ = ["TethercsError", "CaseError", "EquilibriumError", "RootFindingError", "DesignError"]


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
        super().__init__(f"{field} = {value!r}: {allowed}")


class EquilibriumError(TethercsError):
    """No static equilibrium exists; the message says why (net lift, ground, slack, trim)."""


class RootFindingError(TethercsError, ValueError):
    """Bad root-finding input (region, plane, tolerance) or a search that could not complete."""


class DesignError(TethercsError):
    """A design problem that cannot be solved: infeasible limits, or an operating point without
    an equilibrium at a design the optimiser needs."""
