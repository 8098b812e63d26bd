"""The axial (vertical) motion of a free system: the whole train moving along the stream.

With an inextensible line the bodies and the line move along the stream as one rigid body of
mass ``M = m_top + m_lower + a_lower + m' L`` (the lower point body's isotropic added mass
``a_lower``; a cable moving along its own axis carries no added fluid, and the top body's
model has no added mass). A change ``w`` of the climb (descent) speed changes the relative
stream to ``U + w``; the loads depend only on that relative speed, so the drags change by
their speed derivative ``dD/dV`` and nothing else (weight and buoyancy are fixed in the moving
frame at the flight's altitude):

    M w_t = -c w,     c = d(D_top + D_lower + F_line)/dV = 2 (D_top + D_lower + F_line)/U,

every drag being ``q C_D A`` (``F_line`` the line's skin friction), and the drags balancing
the net static force ``N`` in steady flight: ``c = 2 |N| / U``. The axial motion has two
roots: the position along the path, exactly 0 (the rigid-body root, a free system sits at any
height in its frame), and the drag-damped heave ``-c/M``, always stable. Drag-only bodies with
their loads on the vertical through their mass centres do not couple it to the pitch or the
horizontal planes.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .display import Table, rich_display
from .free_glide import refuse_glide
from .free_statics import FreeEquilibrium, _cable_nodes, free_equilibrium

__all__ = ["AxialMotion", "free_axial_motion"]


@rich_display
@dataclass(frozen=True, eq=False)
class AxialMotion:
    """The free system's rigid translation along the stream (:func:`free_axial_motion`).

    Attributes
    ----------
    mass : float
        Mass moving with the heave [kg]: both bodies, the lower body's added mass, the line.
    damping : float
        ``c = d(sum of drags)/dV`` at the terminal speed [N s/m].
    equilibrium : FreeEquilibrium
    """

    mass: float
    damping: float
    equilibrium: FreeEquilibrium = field(repr=False)

    @property
    def heave_root(self):
        """The drag-damped heave root ``-c/M`` [1/s]."""
        return -self.damping / self.mass

    @property
    def roots(self):
        """(0, -c/M) [1/s]: the position (rigid-body) root and the heave."""
        return np.array([0.0, self.heave_root], dtype=complex)

    @property
    def rigid_body_roots(self):
        """The position along the path, exactly 0 [1/s]."""
        return self.roots[:1]

    @property
    def time_constant(self):
        """``M/c`` [s]: how fast the climb (descent) speed returns to the terminal speed
        (inf without drag damping)."""
        return self.mass / self.damping if self.damping > 0 else np.inf

    @property
    def stability(self):
        """"stable": the heave root is left of the axis (every drag grows with the speed)."""
        return "stable" if self.heave_root < 0 else "neutral"

    def ss(self):
        """The axial motion as a python-control StateSpace.

        States ``z`` (displacement along the flight, up positive) [m] and ``w`` its rate
        [m/s]; input ``F_z`` (a force on the system, up positive) [N]; outputs ``z`` and
        ``w``.

        Returns
        -------
        control.StateSpace
        """
        import control

        A = np.array([[0.0, 1.0], [0.0, self.heave_root]])
        B = np.array([[0.0], [1.0 / self.mass]])
        return control.ss(A, B, np.eye(2), np.zeros((2, 1)), states=["z", "w"],
                          inputs=["F_z"], outputs=["z", "w"], name="axial")

    def to_dict(self):
        """Plain numbers (SI) for JSON."""
        return dict(mass=self.mass, damping=self.damping, heave_root=self.heave_root,
                    time_constant=self.time_constant, rigid_body_roots=[0.0],
                    stability=self.stability,
                    units=dict(mass="kg", damping="N s/m", heave_root="1/s",
                               time_constant="s"))

    def _summary(self):
        return (f"axial: heave root {self.heave_root:.6g} 1/s (time constant "
                f"{self.time_constant:.4g} s), position root 0 (rigid-body), {self.stability}")

    def _table(self):
        rows = [("0", "position (rigid-body)"),
                (f"{self.heave_root:.6g}", f"heave, time constant {self.time_constant:.4g} s")]
        return Table("Axial motion (" + self._summary() + ")", ("root [1/s]", "motion"), rows,
                     notes=(f"moving mass {self.mass:.6g} kg, drag damping "
                            f"{self.damping:.6g} N s/m",))

    def __str__(self):
        return self._table().text()


def free_axial_motion(sys_or_equilibrium):
    """The free system's motion along the stream: its position and drag-damped heave roots.

    Parameters
    ----------
    sys_or_equilibrium : TetheredSystem or FreeEquilibrium
        With ``lower_end.kind = "free"``.

    Returns
    -------
    AxialMotion

    Examples
    --------
    >>> import tethercs as tc
    >>> ax = tc.free_axial_motion(tc.load_case("balloon_flight_train"))
    >>> ax.heave_root < 0
    True
    """
    eq = sys_or_equilibrium
    refuse_glide(getattr(eq, "system", eq), "the axial motion")
    if not isinstance(eq, FreeEquilibrium):
        eq = free_equilibrium(eq)
    system = eq.system
    low = system.lower_end.body
    mass = (system.body.mass + low.mass + getattr(low, "added_mass", 0.0)
            + system.cable.mass_per_length * system.cable.length)
    drags = sum(b.drag for b in eq.bodies) + _line_friction(eq)
    # q C_D A: dD/dV = 2 D/V (no stream, no drag: a hovering system's heave is undamped)
    damping = 2.0 * drags / eq.stream_speed if eq.stream_speed > 0 else 0.0
    return AxialMotion(float(mass), float(damping), eq)


def _line_friction(eq):
    """The line's whole skin friction [N], ``int q d_t C_a0 ds``."""
    cable = eq.system.cable
    s, w = _cable_nodes(eq.length)
    return float(np.sum(w * eq.density_at(s))) * 0.5 * eq.stream_speed**2 \
        * cable.friction_length * cable.tangential_drag_coefficient
