"""The lower end of the cable: a fixed anchor, or a free body (a system in free flight).

* ``kind = "anchor"`` (the default): the cable's foot is a point of the stream's frame. With
  the anchor-motion inputs (``x_anchor``, ``y_anchor``) it is a prescribed-motion point: a
  winch, a ship or a towing vehicle.
* ``kind = "free"``: the foot carries a body (``[lower_end.body]``, the keys of a body along
  the cable without ``position``: a point body, or a rigid body with ``inertia`` and
  ``attachment``). Nothing holds the system: a balloon flight train in ascent, a capsule
  towing a drogue in descent. The relative stream is not given (no ``wind_speed``): the force
  balance finds it (:mod:`tethercs.free_statics`).

In a case file::

    [lower_end]
    kind = "free"
    altitude = "10 km"         # of the lower body (the ambient fluid there)

    [lower_end.body]
    name = "payload"
    mass = "1800 kg"
    drag_area = "4 m^2"
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

from .bodies import _check_name
from .errors import CaseError
from .model import (MAX_BODY_SIZE, MAX_BUOYANCY, MAX_MASS, MAX_VOLUME, Derivatives, Inertia,
                    Point, StaticAerodynamics, _Validated, choice, quantity, section)

__all__ = ["LowerEnd", "FreePointBody", "FreeRigidBody", "read_lower_end", "refuse_free",
           "is_free", "LOWER_END_KINDS"]

LOWER_END_KINDS = ("anchor", "free")


class _FreeBody(_Validated):
    """What both kinds of free lower body share: the name and the named error paths."""

    _section: ClassVar[str] = "lower_end.body"
    is_rigid: ClassVar[bool] = False

    def __post_init__(self):
        _check_name(self.name, "lower_end.body.name")
        super().__post_init__()
        if self.buoyancy is not None and self.volume is not None:
            raise CaseError("lower_end.body.volume", self.volume,
                            "give either buoyancy or volume, not both")

    def buoyancy_force(self, density, gravity):
        """Buoyancy [N] in a fluid of ``density`` [kg/m^3]."""
        if self.volume is not None:
            return density * self.volume * gravity
        return self.buoyancy or 0.0


@dataclass(frozen=True)
class FreePointBody(_FreeBody):
    """A free lower body small against the cable: mass, buoyancy, drag area, added mass.

    Its drag is ``q C_D A`` along the relative stream; its added mass is isotropic. Without
    mass nothing would follow the force balance (``mass`` is required and positive).
    """

    mass: float = quantity("kg", "mass (required: a free body must have mass)", minimum=0,
                           exclusive=True, maximum=MAX_MASS)
    buoyancy: float | None = quantity("N", "buoyancy force (instead of volume)", None, minimum=0,
                                      maximum=MAX_BUOYANCY, optional=True)
    volume: float | None = quantity("m^3", "displaced volume (instead of buoyancy)", None,
                                    minimum=0, maximum=MAX_VOLUME, optional=True)
    drag_area: float = quantity("m^2", "drag area C_D A (drag = q C_D A along the relative "
                                "stream)", 0.0, minimum=0, maximum=MAX_BODY_SIZE**2)
    added_mass: float = quantity("kg", "added mass of the fluid (isotropic)", 0.0, minimum=0,
                                 maximum=MAX_MASS)
    name: str = "payload"


@dataclass(frozen=True)
class FreeRigidBody(_FreeBody):
    """A free rigid lower body: the top body's keys (inertia, attachment, centre of buoyancy,
    static curves, derivatives), attached to the cable at ``attachment``."""

    is_rigid: ClassVar[bool] = True

    mass: float = quantity("kg", "total mass (required: a free body must have mass)", minimum=0,
                           exclusive=True, maximum=MAX_MASS)
    inertia: Inertia = section("moments of inertia about the mass centre, body axes")
    attachment: Point = section("the cable's attachment, from the mass centre")
    center_of_buoyancy: Point = section("centre of buoyancy, from the mass centre",
                                        default_factory=Point)
    buoyancy: float | None = quantity("N", "buoyancy force (instead of volume)", None, minimum=0,
                                      maximum=MAX_BUOYANCY, optional=True)
    volume: float | None = quantity("m^3", "displaced volume (instead of buoyancy)", None,
                                    minimum=0, maximum=MAX_VOLUME, optional=True)
    reference_length: float | None = quantity(
        "m", "reference length b of the coefficients", None, minimum=0, exclusive=True,
        maximum=MAX_BODY_SIZE, optional=True)
    reference_area: float | None = quantity(
        "m^2", "reference area S of the coefficients", None, minimum=0, exclusive=True,
        maximum=MAX_BODY_SIZE**2, optional=True)
    aerodynamics: StaticAerodynamics | None = section("static coefficient curves", None,
                                                      optional=True)
    derivatives: Derivatives | None = section("stability derivatives", None, optional=True)
    name: str = "payload"

    def _check(self):
        if self.aerodynamics is not None or self.derivatives is not None:
            for name in ("reference_length", "reference_area"):
                if getattr(self, name) is None:
                    raise CaseError(self._path(name), None,
                                    "required when aerodynamics or derivatives are given")


@dataclass(frozen=True)
class LowerEnd(_Validated):
    """The cable's lower end: ``kind = "anchor"`` (default) or ``"free"`` with a ``body``.

    ``altitude`` places a free system in the ambient fluid (the lower body's altitude above
    sea level; with ``environment.fluid = "isa"`` the density follows the altitude of each
    part of the system).
    """

    _section: ClassVar[str] = "lower_end"

    kind: str = choice(LOWER_END_KINDS, "the lower end: a fixed anchor (with the anchor-motion "
                       "inputs a prescribed-motion point) or a free body", "anchor")
    altitude: float = quantity("m", "altitude of the free lower body above sea level "
                               "(kind = 'free')", 0.0, minimum=-500, maximum=20000)
    body: Any = field(default=None, metadata=dict(
        kind="free_body", doc="the free lower body ([lower_end.body], kind = 'free'): a point "
        "body, or a rigid one with inertia and attachment"))

    def _check(self):
        if self.kind == "free" and self.body is None:
            raise CaseError("lower_end.body", None, "required when lower_end.kind = 'free': "
                            "the free lower body (mass, and buoyancy, volume, drag_area ...)")
        if self.kind == "free" and not isinstance(self.body, _FreeBody):
            raise CaseError("lower_end.body", type(self.body).__name__,
                            "a tethercs.FreePointBody or tethercs.FreeRigidBody")
        if self.kind == "anchor" and self.body is not None:
            raise CaseError("lower_end.body", self.body.name,
                            "only with lower_end.kind = 'free' (an anchor carries no body)")
        if self.kind == "anchor" and self.altitude != 0.0:
            raise CaseError("lower_end.altitude", self.altitude,
                            "only with lower_end.kind = 'free' (an anchored system stands on "
                            "environment.ground_altitude)")

    @property
    def is_free(self):
        return self.kind == "free"


def free_body_kind(table):
    """The class a ``[lower_end.body]`` table describes: rigid with ``inertia``, else point."""
    return FreeRigidBody if isinstance(table, dict) and "inertia" in table else FreePointBody


def read_lower_end(value, path, read_table):
    """The :class:`LowerEnd` of a ``[lower_end]`` table (``read_table(cls, table, path)`` is
    the case reader's own)."""
    if not isinstance(value, dict):
        raise CaseError(path, value, "a table with kind, altitude and a [lower_end.body] table")
    return read_table(LowerEnd, value, path)


def is_free(system):
    """Whether a system has a free lower end (no anchor)."""
    end = getattr(system, "lower_end", None)
    return bool(end is not None and end.is_free)


def refuse_free(system, what):
    """A clear error where an analysis needs an anchored system."""
    if is_free(system):
        raise CaseError("lower_end.kind", "free",
                        f"an anchored system: {what} does not support a free lower end yet "
                        "(a free system has its own: sys.equilibrium(), tc.roots, "
                        "tc.free_axial_motion, tc.frequency_response, tc.lumped_ss, "
                        "tc.free_nonlinear_system, tc.sweep for maps over its fields and "
                        "tc.design.optimize)")
