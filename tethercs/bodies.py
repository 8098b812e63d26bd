"""Bodies along the cable: point bodies and rigid bodies clamped to the tether.

The paper's segmented model "readily lends itself" to a finite body midway along the cable: its
equations of motion give the end conditions of the two adjacent cable pieces. A body along the
cable sits at an arc length ``position`` from the anchor; the cable below it ends there and the
cable above starts there (the cable's total length is unchanged).

* :class:`PointBody`: mass, buoyancy (a force, or a displaced volume at the fluid's density
  where it is), a drag area ``C_D A`` and an added mass. A sensor or a weight clamped to the
  tether, a depressor, a small lifter of a kite train.
* :class:`RigidBody`: everything the top body has (inertia, centre of buoyancy, static curves,
  stability derivatives) and two attachment points, the lower and the upper cable's, from its
  mass centre in body axes (x forward, z down). A second balloon of a tandem.

In a case file they are ``[[cable.bodies]]`` tables; a table with ``inertia`` is a rigid body,
one without a point body. Errors name the body: ``cable.bodies.payload.position``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import ClassVar

from .errors import CaseError
from .model import (MAX_BODIES_ALONG, MAX_BODY_SIZE, MAX_BUOYANCY, MAX_CABLE_LENGTH, MAX_MASS,
                    MAX_VOLUME, Body,
                    Derivatives, Inertia, Point, StaticAerodynamics, _Validated, quantity,
                    section)

__all__ = ["PointBody", "RigidBody", "MAX_BODIES", "read_bodies", "body_kind"]

MAX_BODIES = MAX_BODIES_ALONG
_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]{0,39}$")
RESERVED_NAMES = ("body", "cable", "anchor")  # the top body's and the cable's signal names


def _check_name(name, where):
    if not isinstance(name, str) or not _NAME.match(name) or name in RESERVED_NAMES:
        raise CaseError(where, name, "a name of letters, digits and '_' starting with a letter "
                        "(at most 40 characters; not " + ", ".join(map(repr, RESERVED_NAMES))
                        + "): it names the body in errors and field paths, e.g. "
                        "cable.bodies.payload.mass")


class _AlongCable(_Validated):
    """What both kinds share: the name, the position and the named error paths."""

    _section: ClassVar[str] = ""
    is_rigid: ClassVar[bool] = False
    along_cable: ClassVar[bool] = True  # what Cable checks (it cannot import this module)

    def _path(self, name):
        label = self.name if isinstance(self.name, str) and _NAME.match(self.name) else "?"
        return f"cable.bodies.{label}.{name}"

    def __post_init__(self):
        _check_name(self.name, "cable.bodies.name")
        super().__post_init__()

    def _check_buoyancy(self):
        if self.buoyancy is not None and self.volume is not None:
            raise CaseError(self._path("volume"), self.volume,
                            "give either buoyancy or volume, not both")

    buoyancy_force = Body.buoyancy_force  # the same keys (buoyancy or volume) as the top body


@dataclass(frozen=True)
class PointBody(_AlongCable):
    """A body along the cable small against the cable's length: a node with its own loads.

    Its drag is ``q C_D A`` along the relative wind; its added mass is isotropic.
    """

    name: str
    position: float = quantity("m", "arc length of the body from the anchor", minimum=0,
                               exclusive=True, maximum=MAX_CABLE_LENGTH)
    mass: float = quantity("kg", "mass (0 allowed: a float or a drag element)", 0.0,
                           minimum=0, maximum=MAX_MASS)
    buoyancy: float | None = quantity("N", "buoyancy force (instead of volume)", None, minimum=0,
                                      maximum=MAX_BUOYANCY, optional=True)
    volume: float | None = quantity("m^3", "displaced volume (instead of buoyancy)", None,
                                    minimum=0, maximum=MAX_VOLUME, optional=True)
    drag_area: float = quantity("m^2", "drag area C_D A (drag = q C_D A along the relative "
                                "wind)", 0.0, minimum=0, maximum=MAX_BODY_SIZE**2)
    added_mass: float = quantity("kg", "added mass of the fluid (isotropic)", 0.0, minimum=0,
                                 maximum=MAX_MASS)

    def _check(self):
        self._check_buoyancy()


@dataclass(frozen=True)
class RigidBody(_AlongCable):
    """A rigid body along the cable, between the lower cable (to the anchor) and the upper one.

    Its keys are the top body's (:class:`tethercs.Body`; no lifting-gas model or derivative
    tables yet) with ``lower_attachment`` and ``upper_attachment`` instead of ``attachment``.
    """

    is_rigid: ClassVar[bool] = True

    name: str
    position: float = quantity("m", "arc length of the lower attachment from the anchor",
                               minimum=0, exclusive=True, maximum=MAX_CABLE_LENGTH)
    mass: float = quantity("kg", "total mass including enclosed gases", minimum=0,
                           exclusive=True, maximum=MAX_MASS)
    inertia: Inertia = section("moments of inertia about the mass centre, body axes")
    lower_attachment: Point = section("the lower cable's attachment, from the mass centre")
    upper_attachment: Point = section("the upper cable's attachment, from the mass centre")
    center_of_buoyancy: Point = section("centre of buoyancy, from the mass centre",
                                        default_factory=Point)
    buoyancy: float | None = quantity("N", "buoyancy force (instead of volume)", None, minimum=0,
                                      maximum=MAX_BUOYANCY, optional=True)
    volume: float | None = quantity("m^3", "displaced volume (instead of buoyancy)", None,
                                    minimum=0, exclusive=True, maximum=MAX_VOLUME, optional=True)
    reference_length: float | None = quantity(
        "m", "reference length b of the coefficients", None, minimum=0, exclusive=True,
        maximum=MAX_BODY_SIZE, optional=True)
    reference_area: float | None = quantity(
        "m^2", "reference area S of the coefficients", None, minimum=0, exclusive=True,
        maximum=MAX_BODY_SIZE**2, optional=True)
    aerodynamics: StaticAerodynamics | None = section("static coefficient curves", None,
                                                      optional=True)
    derivatives: Derivatives | None = section("stability derivatives", None, optional=True)

    def _check(self):
        self._check_buoyancy()
        if self.aerodynamics is not None or self.derivatives is not None:
            for name in ("reference_length", "reference_area"):
                if getattr(self, name) is None:
                    raise CaseError(self._path(name), None,
                                    "required when aerodynamics or derivatives are given")

    def as_body(self, attachment="lower"):
        """The same body as a :class:`tethercs.Body` attached at one of its points (for the
        trim and the Newton-Euler matrices the top body already has)."""
        point = self.lower_attachment if attachment == "lower" else self.upper_attachment
        cache = self.__dict__.setdefault("_as_body", {})
        if attachment not in cache:
            cache[attachment] = Body(
                mass=self.mass, inertia=self.inertia, attachment=point,
                center_of_buoyancy=self.center_of_buoyancy, buoyancy=self.buoyancy,
                volume=self.volume, reference_length=self.reference_length,
                reference_area=self.reference_area, aerodynamics=self.aerodynamics,
                derivatives=self.derivatives)
        return cache[attachment]

    def points(self):
        """Lower attachment, upper attachment and centre of buoyancy in body axes (3-vectors)."""
        return (self.lower_attachment.vector(), self.upper_attachment.vector(),
                self.center_of_buoyancy.vector())


def body_kind(table):
    """The class a ``[[cable.bodies]]`` table describes: rigid with ``inertia``, else point."""
    return RigidBody if isinstance(table, dict) and "inertia" in table else PointBody


def read_bodies(value, path, read_table):
    """The bodies of a ``[[cable.bodies]]`` array of tables.

    ``read_table(cls, table, path)`` reads one table (the case reader's own, so that units,
    unknown keys and missing keys are reported as everywhere else).
    """
    if not isinstance(value, list) or not all(isinstance(t, dict) for t in value):
        raise CaseError(path, value, "an array of tables ([[cable.bodies]]), each with name, "
                        "position and the body's keys")
    if len(value) > MAX_BODIES:
        raise CaseError(path, f"{len(value)} bodies", f"at most {MAX_BODIES} bodies")
    bodies = []
    for k, table in enumerate(value):
        name = table.get("name")
        label = name if isinstance(name, str) and _NAME.match(name) else f"[{k}]"
        if "name" not in table:
            raise CaseError(f"{path}[{k}].name", None, "required: a name for the body")
        _check_name(name, f"{path}[{k}].name")
        bodies.append(read_table(body_kind(table), table, f"{path}.{label}"))
    return tuple(bodies)
