"""Vehicle models for vehicle-bridge interaction: moving forces, moving masses, sprung masses
and the 7-DOF two-axle truck.

Conventions (docs/DESIGN.md, docs/vehicles.md): SI units; z up; every vertical DOF is the
absolute displacement (m, up +) from the configuration in which all springs are unstretched on
a flat, undeflected road, so a vehicle at rest sags (negative ``y``) under ``gravity``.
Rotations follow the right-hand rule about vehicle axes x forward, y left (REP 103): pitch
``theta > 0`` lowers the nose (a point ``dx`` ahead moves by ``-dx*theta``), roll ``phi > 0``
lifts the left side (a point ``dy`` to the left moves by ``+dy*phi``).

Each model exposes the ``VehicleModel`` interface used by :mod:`vbi_ros.physics.solver`:
``ndof``, ``dof_names``, ``M``, ``C``, ``K`` (internal matrices, tyres excluded), ``gravity``
(N), ``wheels`` (list of :class:`Wheel`), ``static_state(road, x, direction)``.

A wheel's contact force (N, the road/deck pushing up on the wheel, compression +) is

    F = force + mass_rigid*(g + u'') + k_tyre*(u - L@y) + c_tyre*(u' - L@y')

where ``u`` is the surface elevation at the contact point (deck deflection + roughness) and
``'`` the total time derivative along the moving contact.  Terms with ``k_tyre = inf`` (no
spring, used for rigid contacts of moving forces/masses) or zero coefficients drop out.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from vbi_ros.errors import InputError
from vbi_ros.physics._numeric import positive as _pos

__all__ = ["G", "TRACKS", "Wheel", "VehicleModel", "SprungMassParams", "Truck7DOFParams",
           "SPRUNG_MASS_DEFAULTS", "TRUCK7DOF_DEFAULTS", "AXLE_ROLL_FACTOR", "axle_roll_inertia",
           "MovingForce", "MovingMass", "SprungMass", "Truck7DOF", "PAPER_EX2_SPEED",
           "PAPER_EX3_SPEED", "paper_ex2_sdof"]


#: standard gravity, m/s^2 (acts along -z)
G = 9.80665

TRACKS = ("left", "right", "center")


@dataclass(frozen=True)
class Wheel:
    """One contact point of a vehicle.

    name : label (e.g. "front_left")
    dx : m, ahead of the vehicle reference point along the direction of travel
    dy : m, lateral offset, + to the left of the direction of travel
    track : road track the wheel runs on, "left" | "right" | "center"
    L : (ndof,) so that the wheel-hub vertical displacement is ``L @ y`` (m)
    k_tyre : N/m (``np.inf`` -> no spring: rigid contact of a moving force / moving mass)
    c_tyre : N s/m
    mass_rigid : kg that rides the surface exactly (moving mass, rigid unsprung mass)
    force : N, constant contact force (moving force; compression +, i.e. a downward load)
    """

    name: str
    dx: float
    dy: float
    track: str
    L: np.ndarray
    k_tyre: float = np.inf
    c_tyre: float = 0.0
    mass_rigid: float = 0.0
    force: float = 0.0

    def __post_init__(self):
        if self.track not in TRACKS:
            raise InputError(f"wheel {self.name!r}: track must be one of {TRACKS}, got {self.track!r}")
        for nm in ("dx", "dy", "c_tyre", "mass_rigid", "force"):
            if not np.isfinite(getattr(self, nm)):
                raise InputError(f"wheel {self.name!r}: {nm} must be finite, got {getattr(self, nm)}")
        if not self.k_tyre > 0:
            raise InputError(f"wheel {self.name!r}: k_tyre must be > 0 (np.inf = rigid), got {self.k_tyre}")
        if self.c_tyre < 0 or self.mass_rigid < 0:
            raise InputError(f"wheel {self.name!r}: c_tyre and mass_rigid must be >= 0")
        L = np.asarray(self.L, dtype=float).reshape(-1)
        object.__setattr__(self, "L", L)
        if not np.isfinite(self.k_tyre):
            if np.any(L != 0.0) or self.c_tyre != 0.0:
                raise InputError(f"wheel {self.name!r}: a rigid contact (k_tyre=inf) cannot attach to "
                                 "vehicle DOFs or carry tyre damping; give a finite k_tyre")

    @property
    def has_spring(self) -> bool:
        """True if a tyre spring/damper connects the surface to the vehicle DOFs."""
        return bool(np.isfinite(self.k_tyre))

    @property
    def static_force(self) -> float:
        """Part of the contact force that does not depend on the motion: force + m g (N)."""
        return self.force + self.mass_rigid * G


class VehicleModel:
    """Base class: a linear vehicle ``M y'' + C y' + K y = gravity + sum_j L_j S_j``.

    ``S_j`` is the tyre spring + damper force of wheel j (compression +).  Subclasses set
    ``dof_names``, ``M``, ``C``, ``K``, ``gravity``, ``wheels`` in ``__init__``.
    """

    dof_names: list[str]
    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    gravity: np.ndarray
    wheels: list[Wheel]

    @property
    def ndof(self) -> int:
        return len(self.dof_names)

    @property
    def total_mass(self) -> float:
        """Total mass (kg): DOF masses from -gravity/g, plus rigid masses, plus moving forces / g."""
        return float(-self.gravity.sum() / G
                     + sum(w.mass_rigid + w.force / G for w in self.wheels))

    @property
    def weight(self) -> float:
        """Total static load on the road (N) = sum of static contact forces."""
        return float(-self.gravity.sum() + sum(w.static_force for w in self.wheels))

    def _check(self):
        n = self.ndof
        for nm in ("M", "C", "K"):
            a = getattr(self, nm)
            if a.shape != (n, n):
                raise InputError(f"{type(self).__name__}.{nm} must be ({n}, {n}), got {a.shape}")
        if self.gravity.shape != (n,):
            raise InputError(f"{type(self).__name__}.gravity must be ({n},)")
        for w in self.wheels:
            if w.L.shape != (n,):
                raise InputError(f"wheel {w.name!r}: L must have {n} entries, got {w.L.shape}")
        if not self.wheels:
            raise InputError(f"{type(self).__name__} needs at least one wheel")

    @property
    def wheel_dx(self) -> np.ndarray:
        return np.array([w.dx for w in self.wheels])

    def tyre_stiffness_matrix(self) -> np.ndarray:
        """sum_j k_j L_j L_j^T over sprung wheels (N/m): the tyres' part of the stiffness."""
        Kt = np.zeros((self.ndof, self.ndof))
        for w in self.wheels:
            if w.has_spring:
                Kt += w.k_tyre * np.outer(w.L, w.L)
        return Kt

    def static_state(self, road=None, x: float = 0.0, direction: int = 1) -> np.ndarray:
        """Static equilibrium DOFs (ndof,) on a rigid road with the reference point at ``x`` (m).

        Solves ``(K + sum k_j L_j L_j^T) y = gravity + sum_j k_j L_j r_j`` with ``r_j`` the road
        elevation under wheel j (0 for ``road=None``); ``direction`` = +1 or -1 is the travel
        direction, which decides where the wheels are (``x + direction*dx``) and which side is left.
        """
        if direction not in (1, -1):
            raise InputError(f"direction must be +1 or -1, got {direction}")
        if self.ndof == 0:
            return np.zeros(0)
        rhs = self.gravity.copy()
        for w in self.wheels:
            if w.has_spring:
                r = 0.0 if road is None else float(
                    np.asarray(road.elevation(np.array([x + direction * w.dx]), w.track)).reshape(-1)[0])
                rhs += w.k_tyre * r * w.L
        A = self.K + self.tyre_stiffness_matrix()
        try:
            return np.linalg.solve(A, rhs)
        except np.linalg.LinAlgError:
            raise InputError(f"{type(self).__name__}: stiffness with tyres is singular; every DOF "
                             "must be held by a spring") from None

    def static_contact_forces(self, road=None, x: float = 0.0, direction: int = 1) -> np.ndarray:
        """Static contact forces (nw,) N (compression +) on a rigid road, from :meth:`static_state`."""
        y = self.static_state(road, x, direction)
        F = np.empty(len(self.wheels))
        for j, w in enumerate(self.wheels):
            F[j] = w.static_force
            if w.has_spring:
                r = 0.0 if road is None else float(
                    np.asarray(road.elevation(np.array([x + direction * w.dx]), w.track)).reshape(-1)[0])
                F[j] += w.k_tyre * (r - w.L @ y)
        return F


@dataclass(frozen=True)
class SprungMassParams:
    """:class:`SprungMass` parameters and their defaults (Yang & Yau's 1997 benchmark): the one
    home of those defaults (the constructor and the scenario's ``sdof`` vehicle read them)."""

    m_body: float = 5750.0          # kg
    k_s: float = 1.595e6            # N/m
    c_s: float = 0.0                # N s/m
    m_unsprung: float = 0.0         # kg
    k_tyre: float | None = None     # N/m (None: no tyre spring)
    c_tyre: float = 0.0             # N s/m


@dataclass(frozen=True)
class Truck7DOFParams:
    """:class:`Truck7DOF` parameters and their defaults (the seed's Table 3 plus the choices in
    the class docstring): the one home of those defaults (the constructor and the scenario's
    ``truck7dof`` vehicle read them). None: derived (axle roll inertias, ``s_rear``)."""

    m_body: float = 24808.0              # kg
    I_pitch: float = 172160.0            # kg m^2
    I_roll: float = 31496.0              # kg m^2
    m_axle_front: float = 724.0          # kg
    m_axle_rear: float = 800.0           # kg
    I_roll_axle_front: float | None = None   # kg m^2 (None: axle_roll_inertia)
    I_roll_axle_rear: float | None = None    # kg m^2 (None: axle_roll_inertia)
    k_susp_front: float = 242604.0       # N/m per spring
    c_susp_front: float = 2190.0         # N s/m per damper
    k_susp_rear: float = 1903172.0       # N/m per spring
    c_susp_rear: float = 7982.0          # N s/m per damper
    k_tyre_front: float = 1972900.0      # N/m (per axle or per tyre: tyre_stiffness_per)
    k_tyre_rear: float = 4735000.0       # N/m
    c_tyre_front: float = 0.0            # N s/m per tyre
    c_tyre_rear: float = 0.0             # N s/m per tyre
    tyre_stiffness_per: Literal["axle", "wheel"] = "axle"
    l_front: float = 3.73                # m, front axle ahead of the body centre
    l_rear: float = 1.12                 # m, rear axle behind it
    s_front: float = 2.40                # m, front track
    s_rear: float | None = None          # m (None: s_front)


SPRUNG_MASS_DEFAULTS = SprungMassParams()
TRUCK7DOF_DEFAULTS = Truck7DOFParams()

#: axle roll inertia / (m_axle s^2) when not given: 60 % of the axle mass at the wheel
#: stations (+-s/2) and 40 % as a uniform bar of length s (the track)
AXLE_ROLL_FACTOR = 0.6 / 4 + 0.4 / 12


def axle_roll_inertia(m_axle: float, track: float) -> float:
    """Default roll inertia (kg m^2) of an axle of mass ``m_axle`` (kg) and ``track`` (m)."""
    return m_axle * track**2 * AXLE_ROLL_FACTOR


class MovingForce(VehicleModel):
    """Constant vertical load(s) moving along the deck (no inertia).

    P : N, downward load (> 0 pushes the deck down), a scalar or one per axle
    dx : m, positions of the loads ahead of the reference point (default all 0)
    """

    def __init__(self, P: float | list[float] = 1.0, dx: float | list[float] | None = None):
        loads = np.atleast_1d(np.asarray(P, dtype=float))
        ahead = np.zeros_like(loads) if dx is None else np.atleast_1d(np.asarray(dx, dtype=float))
        if loads.shape != ahead.shape or loads.ndim != 1 or len(loads) == 0:
            raise InputError(f"MovingForce: P and dx must be equal-length 1-D, got {loads.shape} and {ahead.shape}")
        if not np.all(np.isfinite(loads)):
            raise InputError("MovingForce: P must be finite (N)")
        self.P = loads
        self.dof_names = []
        self.M = self.C = self.K = np.zeros((0, 0))
        self.gravity = np.zeros(0)
        self.wheels = [Wheel(f"axle{i}", float(d), 0.0, "center", np.zeros(0), force=float(p))
                       for i, (p, d) in enumerate(zip(loads, ahead))]
        self._check()


class MovingMass(VehicleModel):
    """A point mass (kg) that rides the surface: its acceleration is the surface's
    ``u'' = w_tt + 2 v w_xt + v^2 w_xx + v^2 r''`` at the contact point (convective terms included)."""

    def __init__(self, mass: float):
        self.mass = _pos("MovingMass mass (kg)", mass)
        self.dof_names = []
        self.M = self.C = self.K = np.zeros((0, 0))
        self.gravity = np.zeros(0)
        self.wheels = [Wheel("mass", 0.0, 0.0, "center", np.zeros(0), mass_rigid=self.mass)]
        self._check()


class SprungMass(VehicleModel):
    """Quarter-car: a body mass on a suspension spring/damper, optionally with an unsprung mass.

    m_body : kg; k_s : N/m; c_s : N s/m (suspension)
    m_unsprung : kg (0 = none).  With ``k_tyre`` given it is a DOF on a tyre spring (2 DOF);
        without, it rides the surface rigidly (1 DOF + rigid mass at the contact).
    k_tyre : N/m or None; c_tyre : N s/m

    Defaults: Yang & Yau's sprung-mass benchmark (Yang & Yau 1997, J. Struct. Eng. 123(11),
    1512-1518; Yang, Yau & Wu 2004, "Vehicle-Bridge Interaction Dynamics", Sec. 2):
    m_v = 5750 kg, k_v = 1595 kN/m, undamped (2.65 Hz).
    """

    def __init__(self, m_body: float = SPRUNG_MASS_DEFAULTS.m_body,
                 k_s: float = SPRUNG_MASS_DEFAULTS.k_s, c_s: float = SPRUNG_MASS_DEFAULTS.c_s,
                 m_unsprung: float = SPRUNG_MASS_DEFAULTS.m_unsprung,
                 k_tyre: float | None = SPRUNG_MASS_DEFAULTS.k_tyre,
                 c_tyre: float = SPRUNG_MASS_DEFAULTS.c_tyre):
        self.m_body = _pos("SprungMass m_body (kg)", m_body)
        self.k_s = _pos("SprungMass k_s (N/m)", k_s)
        self.c_s = _pos("SprungMass c_s (N s/m)", c_s, allow_zero=True)
        self.m_unsprung = _pos("SprungMass m_unsprung (kg)", m_unsprung, allow_zero=True)
        c_tyre = _pos("SprungMass c_tyre (N s/m)", c_tyre, allow_zero=True)
        if k_tyre is None:
            if c_tyre:
                raise InputError("SprungMass: c_tyre needs k_tyre (a tyre spring)")
            self.dof_names = ["body_bounce"]
            self.M = np.array([[self.m_body]])
            self.C = np.zeros((1, 1))
            self.K = np.zeros((1, 1))
            self.gravity = np.array([-self.m_body * G])
            self.wheels = [Wheel("wheel", 0.0, 0.0, "center", np.array([1.0]), k_tyre=self.k_s,
                                 c_tyre=self.c_s, mass_rigid=self.m_unsprung)]
        else:
            k_tyre = _pos("SprungMass k_tyre (N/m)", k_tyre)
            if self.m_unsprung == 0:
                raise InputError("SprungMass: k_tyre needs m_unsprung > 0 (springs in series "
                                 "through a massless node are not supported)")
            self.dof_names = ["body_bounce", "axle_bounce"]
            self.M = np.diag([self.m_body, self.m_unsprung])
            B = np.array([[1.0, -1.0], [-1.0, 1.0]])
            self.K = self.k_s * B
            self.C = self.c_s * B
            self.gravity = -G * np.array([self.m_body, self.m_unsprung])
            self.wheels = [Wheel("wheel", 0.0, 0.0, "center", np.array([0.0, 1.0]), k_tyre=k_tyre,
                                 c_tyre=c_tyre)]
        self._check()

    @property
    def frequency_hz(self) -> float:
        """Body bounce frequency on a rigid road (Hz), from the undamped eigenproblem."""
        Kt = self.K + self.tyre_stiffness_matrix()
        w2 = np.linalg.eigvals(np.linalg.solve(self.M, Kt)).real
        return float(np.sqrt(w2.min()) / (2 * np.pi))


_T = TRUCK7DOF_DEFAULTS


class Truck7DOF(VehicleModel):
    """Two-axle truck, 7 DOF: body bounce/pitch/roll, each axle bounce/roll (Lagrange, docs/vehicles.md).

    DOFs ``y = [y_t, theta_t, phi_t, y_a1, phi_a1, y_a2, phi_a2]`` (m, rad); the reference point
    is the body's centre of mass; axle 1 (front) is ``l_front`` ahead of it, axle 2 (rear)
    ``l_rear`` behind.  Suspension springs and tyres of axle i sit at ``+-s_i/2`` (left +).

    Defaults are the seed's Table 3 (slips noted in docs/vehicles.md) plus documented choices:
    ``s_rear = s_front`` (2.40 m); axle roll inertias ``I = m_a s^2 (0.6/4 + 0.4/12)`` (60 % of
    the axle mass at the wheel stations, 40 % as a uniform bar); tyre damping 0; the tyre
    stiffness of Table 3 read as per axle (``tyre_stiffness_per="axle"``: each of its two tyre
    stations gets half) -- ~0.99 MN/m per front tyre and ~2.37 MN/m per rear dual set, in the
    usual range of truck tyres; ``"wheel"`` reads it per tyre station instead.
    """

    def __init__(self,
                 m_body: float = _T.m_body,
                 I_pitch: float = _T.I_pitch,
                 I_roll: float = _T.I_roll,
                 m_axle_front: float = _T.m_axle_front,
                 m_axle_rear: float = _T.m_axle_rear,
                 I_roll_axle_front: float | None = _T.I_roll_axle_front,
                 I_roll_axle_rear: float | None = _T.I_roll_axle_rear,
                 k_susp_front: float = _T.k_susp_front,
                 c_susp_front: float = _T.c_susp_front,
                 k_susp_rear: float = _T.k_susp_rear,
                 c_susp_rear: float = _T.c_susp_rear,
                 k_tyre_front: float = _T.k_tyre_front,
                 k_tyre_rear: float = _T.k_tyre_rear,
                 c_tyre_front: float = _T.c_tyre_front,
                 c_tyre_rear: float = _T.c_tyre_rear,
                 tyre_stiffness_per: str = _T.tyre_stiffness_per,
                 l_front: float = _T.l_front,
                 l_rear: float = _T.l_rear,
                 s_front: float = _T.s_front,
                 s_rear: float | None = _T.s_rear):
        p: dict[str, Any] = {}   # floats, and tyre_stiffness_per (a str)
        for nm, v in [("m_body", m_body), ("I_pitch", I_pitch), ("I_roll", I_roll),
                      ("m_axle_front", m_axle_front), ("m_axle_rear", m_axle_rear),
                      ("k_susp_front", k_susp_front), ("k_susp_rear", k_susp_rear),
                      ("k_tyre_front", k_tyre_front), ("k_tyre_rear", k_tyre_rear),
                      ("l_front", l_front), ("l_rear", l_rear), ("s_front", s_front)]:
            p[nm] = _pos(f"Truck7DOF {nm}", v)
        for nm, v in [("c_susp_front", c_susp_front), ("c_susp_rear", c_susp_rear),
                      ("c_tyre_front", c_tyre_front), ("c_tyre_rear", c_tyre_rear)]:
            p[nm] = _pos(f"Truck7DOF {nm}", v, allow_zero=True)
        p["s_rear"] = p["s_front"] if s_rear is None else _pos("Truck7DOF s_rear", s_rear)
        if tyre_stiffness_per not in ("axle", "wheel"):
            raise InputError(f"Truck7DOF tyre_stiffness_per must be 'axle' or 'wheel', got {tyre_stiffness_per!r}")
        p["tyre_stiffness_per"] = tyre_stiffness_per
        for i, (nm, given) in enumerate([("I_roll_axle_front", I_roll_axle_front),
                                         ("I_roll_axle_rear", I_roll_axle_rear)]):
            if given is None:
                m_a = p["m_axle_front" if i == 0 else "m_axle_rear"]
                s = p["s_front" if i == 0 else "s_rear"]
                given = axle_roll_inertia(m_a, s)
            p[nm] = _pos(f"Truck7DOF {nm}", given)
        self.params = p

        self.dof_names = ["body_bounce", "body_pitch", "body_roll", "front_axle_bounce",
                          "front_axle_roll", "rear_axle_bounce", "rear_axle_roll"]
        self.M = np.diag([p["m_body"], p["I_pitch"], p["I_roll"], p["m_axle_front"],
                          p["I_roll_axle_front"], p["m_axle_rear"], p["I_roll_axle_rear"]])
        self.gravity = -G * np.array([p["m_body"], 0, 0, p["m_axle_front"], 0, p["m_axle_rear"], 0])

        dx_ax = (p["l_front"], -p["l_rear"])
        s_ax = (p["s_front"], p["s_rear"])
        ks = (p["k_susp_front"], p["k_susp_rear"])
        cs = (p["c_susp_front"], p["c_susp_rear"])
        share = 0.5 if tyre_stiffness_per == "axle" else 1.0
        kt = (share * p["k_tyre_front"], share * p["k_tyre_rear"])
        ct = (p["c_tyre_front"], p["c_tyre_rear"])
        self.K = np.zeros((7, 7))
        self.C = np.zeros((7, 7))
        self.wheels = []
        rows_B: list[np.ndarray] = []
        for axle, axle_name in ((0, "front"), (1, "rear")):
            iy, iphi = 3 + 2 * axle, 4 + 2 * axle
            for side, side_name in ((1, "left"), (-1, "right")):
                dy = side * s_ax[axle] / 2
                # body point above the suspension: y_t - dx*theta + dy*phi; axle point: y_a + dy*phi_a
                B = np.zeros(7)
                B[0], B[1], B[2] = 1.0, -dx_ax[axle], dy
                B[iy], B[iphi] = -1.0, -dy
                rows_B.append(B)
                # Lagrange: V = 1/2 k (B y)^2, D = 1/2 c (B y')^2 -> K += k B B^T, C += c B B^T
                self.K += ks[axle] * np.outer(B, B)
                self.C += cs[axle] * np.outer(B, B)
                L = np.zeros(7)
                L[iy], L[iphi] = 1.0, dy
                self.wheels.append(Wheel(f"{axle_name}_{side_name}", dx_ax[axle], dy, side_name, L,
                                         k_tyre=kt[axle], c_tyre=ct[axle]))
        self.suspension_B = np.array(rows_B)
        self._check()

    def suspension_forces(self, y: np.ndarray, yd: np.ndarray | None = None) -> np.ndarray:
        """Suspension forces (4,) N, compression +, order FL, FR, RL, RR: ``-(k B y + c B y')``."""
        ks = np.repeat([self.params["k_susp_front"], self.params["k_susp_rear"]], 2)
        cs = np.repeat([self.params["c_susp_front"], self.params["c_susp_rear"]], 2)
        f = -ks * (self.suspension_B @ y)
        if yd is not None:
            f -= cs * (self.suspension_B @ yd)
        return f


#: Speed chosen for the seed's Examples 2 and 3 (m/s), which give none: 20 m/s = 72 km/h, the
#: upper of the seed's own Example 1 speeds and a typical highway-bridge crossing speed.
PAPER_EX2_SPEED = 20.0
PAPER_EX3_SPEED = 20.0


def paper_ex2_sdof() -> SprungMass:
    """SDOF vehicle for the seed's Example 2 (it gives no parameters): Yang & Yau's sprung mass
    (5750 kg, 1595 kN/m, undamped) -- the standard published SDOF benchmark."""
    return SprungMass()
