"""Plain geometry of the 3-D view of a simulation (no ROS): the deflected deck line, supports,
cracks, bridge sensors and vehicle boxes, in frame ``bridge`` (REP 103: x along the bridge from
its left end, y left, z up; m).

Vertical exaggeration: the deck deflection w(x, t) (and spring-support settlement) is drawn
multiplied by ``scale``; horizontal positions are true. Vehicles ride the drawn deck: each
wheel sits on the exaggerated deck at its contact point (on the road level 0 off the deck) and
the body box lies on the least-squares plane through its wheel hubs (so it pitches and rolls
with the deck). The vehicles' own suspension motion and the road roughness (millimetres: at
the deck's exaggeration they would swamp the view) are not drawn; they are in the odometry,
IMU and contact topics.

    builder = SceneBuilder(sim)              # scale=None: auto (see auto_scale)
    scene = builder.current()                # the state now
    scenes = builder.from_history(sim.solver_history, rows=[9, 19])
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from vbi_ros.errors import InputError
from vbi_ros.sim import kinds

#: drawing sizes (m): wheel radius, body height and clearance above the axles, overhang of the
#: body past the outermost axles, width margin past the outermost wheels
WHEEL_RADIUS = 0.5
BODY_HEIGHT = 2.0
BODY_CLEARANCE = 0.3
BODY_OVERHANG = 1.0
MIN_BODY_LENGTH = 2.0
MIN_BODY_WIDTH = 1.8
#: auto scale: the largest static deflection under the vehicles' total weight is drawn as
#: this fraction of the bridge length (then rounded down to 1, 2 or 5 x 10^k)
AUTO_FRACTION = 0.02
#: deck line spacing (m) and point-count limits
DECK_SPACING = 0.5
DECK_POINTS = (101, 401)


def quaternion_rpy(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Quaternion (x, y, z, w) of ``Rz(yaw) Ry(pitch) Rx(roll)`` (rad; REP 103)."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return np.array([sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
                     cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy])


def rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate vectors ``v`` (..., 3) by the unit quaternion ``q`` (x, y, z, w)."""
    u, w = np.asarray(q[:3], float), float(q[3])
    v = np.asarray(v, float)
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


@dataclass
class VehicleBox:
    """One vehicle: body box (centre m, size m as length/width/height, orientation quaternion
    x y z w), wheels (centres (nw, 3) m), contact forces (N, compression +), lift-off flags."""

    id: str
    center: np.ndarray
    size: np.ndarray
    orientation: np.ndarray
    wheel_names: tuple
    wheels: np.ndarray
    wheel_radius: float
    contact_force: np.ndarray
    liftoff: np.ndarray
    active: bool
    on_bridge: bool


@dataclass
class Scene:
    """The view at sim time ``t`` (s). Positions in frame ``bridge`` (m), vertical
    displacements multiplied by ``scale``."""

    t: float
    scale: float
    length: float
    deck: np.ndarray                    # (n, 3) deflected deck line (surface)
    supports: np.ndarray                # (ns, 3)
    support_kinds: tuple
    cracks: np.ndarray                  # (nc, 3) on the deflected deck surface
    crack_depth: np.ndarray             # (nc,) m (nan if given by flexibility only)
    crack_flexibility: np.ndarray       # (nc,) m
    section_height: np.ndarray          # (nc,) m at each crack (nan if unknown)
    sensor_ids: tuple
    sensor_types: tuple
    sensors: np.ndarray                 # (nsens, 3) bridge sensors on the deflected deck
    vehicles: list = field(default_factory=list)
    deck_bottom: np.ndarray | None = None  # (n, 3) bottom fibre (surface - section height)


def _nice_floor(v: float) -> float:
    """Largest 1, 2 or 5 x 10^k not above ``v`` (> 0)."""
    k = math.floor(math.log10(v))
    for m in (5.0, 2.0, 1.0):
        if m * 10.0**k <= v * (1 + 1e-12):
            return m * 10.0**k
    return 10.0**k  # pragma: no cover


def static_reference_deflection(modes, weight: float, n_points: int = 401) -> float:
    """Largest |static deflection| (m) of the modal bridge under a point load ``weight`` (N)
    placed anywhere: max over x, xi of ``weight * |sum_i phi_i(x) phi_i(xi) / omega_i^2|``
    (mass-normalised modes: the static solution of ``q_i'' + omega_i^2 q_i = phi_i(xi) P``)."""
    x = np.linspace(0.0, modes.length, n_points)
    phi = modes.shape(x)
    g = (phi / np.asarray(modes.omega, float)[:, None] ** 2).T @ phi
    return float(abs(weight) * np.abs(g).max())


def auto_scale(sim) -> float:
    """Default exaggeration: the static deflection under the total vehicle weight (all
    vehicles as one point load at the worst place) drawn as ``AUTO_FRACTION`` of the bridge
    length, rounded down to 1/2/5 x 10^k; 1 when there is no load."""
    weight = sum(r.model.weight for r in sim.runs)
    w_ref = static_reference_deflection(sim.modes, weight) if weight > 0 else 0.0
    if not w_ref > 0:
        return 1.0
    return _nice_floor(AUTO_FRACTION * sim.beam.length / w_ref)


def _dot_rows(row, M):
    """``M @ row`` for M (F, k), term by term in order (the same bits for any F)."""
    out = M[:, 0] * row[0]
    for j in range(1, len(row)):
        out = out + M[:, j] * row[j]
    return out


def _dot_rows_t(Q, phi):
    """``Q @ phi`` for Q (F, n) and phi (n, k), term by term over n in order (the same bits
    for any F); (F, k)."""
    if phi.shape[1] == 0 or phi.shape[0] == 0:
        return np.zeros((Q.shape[0], phi.shape[1]))
    out = Q[:, 0:1] * phi[0]
    for m in range(1, phi.shape[0]):
        out = out + Q[:, m:m + 1] * phi[m]
    return out


class _VehicleGeometry:
    """Fixed drawing data of one vehicle run."""

    def __init__(self, vid: str, run, lane: float):
        m = run.model
        self.id, self.run, self.model = vid, run, m
        self.direction = int(run.direction)
        self.lane = float(lane)
        dx = np.array([w.dx for w in m.wheels], float)
        dy = np.array([w.dy for w in m.wheels], float)
        self.dx, self.dy = dx, dy
        self.wheel_names = tuple(w.name for w in m.wheels)
        self.dx_mid = 0.5 * (dx.max() + dx.min())
        self.length = max(MIN_BODY_LENGTH, dx.max() - dx.min() + 2 * BODY_OVERHANG)
        self.width = max(MIN_BODY_WIDTH, 2 * np.abs(dy).max() + 0.3)
        self.z_body = 2 * WHEEL_RADIUS + BODY_CLEARANCE + BODY_HEIGHT / 2
        self.yaw = 0.0 if self.direction == 1 else math.pi
        # body plane fit z = a + b*u + c*v through the hubs: u ahead of the body middle, v
        # left (a term only where the wheels spread along it)
        u, v = dx - self.dx_mid, dy
        self.fit_u, self.fit_v = bool(np.ptp(u) > 0), bool(np.ptp(v) > 0)
        self.design = np.column_stack([np.ones_like(u)] + ([u] if self.fit_u else [])
                                      + ([v] if self.fit_v else []))
        self.pinv = np.linalg.pinv(self.design)   # least-squares coefficients = pinv @ hubs


class SceneBuilder:
    """Scenes of one :class:`~vbi_ros.sim.simulation.Simulation` (its beam, modes, runs,
    sensors). ``scale``: vertical exaggeration (> 0), None = :func:`auto_scale`."""

    def __init__(self, sim, scale: float | None = None):
        self.sim = sim
        self.set_scale(scale)
        beam, modes = sim.beam, sim.modes
        self.length = L = float(beam.length)
        n = int(np.clip(math.ceil(L / DECK_SPACING) + 1, *DECK_POINTS))
        xs = np.linspace(0.0, L, n)
        self.cracks = list(beam.cracks)
        xc = np.array([c.x for c in self.cracks], float)
        xsup = np.array(beam.supports, float)
        # deck points include supports and cracks, so kinks and support points show exactly
        self.deck_x = np.unique(np.concatenate([xs, xc, xsup]))
        self._phi_deck = modes.shape(self.deck_x)
        self.deck_h: np.ndarray | None   # None: a piece's section height is unknown
        try:
            self.deck_h = np.asarray(beam.height(self.deck_x), float)
        except (TypeError, ValueError):   # a piece without a known section height
            self.deck_h = None
        self._phi_sup = modes.shape(xsup)
        self._phi_crack = modes.shape(xc) if len(xc) else np.zeros((modes.n_modes, 0))
        self.support_x = xsup
        self.support_kinds = tuple(s.kind for s in beam.support_specs)
        self.crack_x = xc
        self.crack_depth = np.array([np.nan if c.depth is None else c.depth
                                     for c in self.cracks], float)
        self.crack_flex = np.array([c.flexibility for c in self.cracks], float)
        heights = []
        for c in self.cracks:
            try:
                heights.append(float(beam.height(c.x)))
            except (TypeError, ValueError):
                heights.append(np.nan)
        self.section_height = np.array(heights, float)
        bridge_sensors = [s for s in sim.sensors if kinds.is_bridge(s.type)]
        self.sensor_ids = tuple(s.id for s in bridge_sensors)
        self.sensor_types = tuple(s.type for s in bridge_sensors)
        sx = np.array([float(s.spec.x) for s in bridge_sensors], float)
        self.sensor_xy = np.column_stack([sx, [float(getattr(s.spec, "y", 0.0))
                                               for s in bridge_sensors]]) \
            if bridge_sensors else np.zeros((0, 2))
        self._phi_sens = modes.shape(sx) if len(sx) else np.zeros((modes.n_modes, 0))
        self._modes = modes
        self.vehicles = [_VehicleGeometry(vid, run, v.lane_offset) for vid, run, v in
                         zip(sim.vehicle_ids, sim.runs, sim.scenario.vehicles)]

    def set_scale(self, scale: float | None) -> float:
        """Set the vertical exaggeration (> 0; None or 0: :func:`auto_scale`); returns it."""
        try:
            value = auto_scale(self.sim) if scale is None or scale == 0 else float(scale)
        except (TypeError, ValueError):
            value = float("nan")
        if not (math.isfinite(value) and value > 0):
            raise InputError(f"marker_scale must be a finite number > 0 (0 = auto), "
                             f"got {scale!r}")
        self.scale = value
        return value

    # -- building ------------------------------------------------------------------------
    def deflection(self, q, x) -> np.ndarray:
        """True (unscaled) deflection w(x) (m, up +) for modal coordinates ``q``."""
        return np.asarray(q, float) @ self._modes.shape(np.atleast_1d(np.asarray(x, float)))

    def _heights(self, q):
        """Drawn heights (m, exaggerated) of the deck points, supports, cracks and bridge
        sensors for modal coordinates ``q`` (n_modes,)."""
        s = self.scale
        sens = s * (q @ self._phi_sens) if len(self.sensor_ids) else None
        return (s * (q @ self._phi_deck), s * (q @ self._phi_sup), s * (q @ self._phi_crack),
                sens)

    def frame(self, t: float, q, vehicle_states) -> Scene:
        """The scene for modal coordinates ``q`` (n_modes,) and per-vehicle states (objects
        with ``y``, ``x``, ``contact_x``, ``contact_force``, ``liftoff``, ``active``,
        ``on_bridge``: one instant, as :class:`~vbi_ros.physics.solver.VehicleState`)."""
        s = self.scale
        q = np.asarray(q, float)
        zd, zs, zc, ze = self._heights(q)
        deck = np.column_stack([self.deck_x, np.zeros_like(self.deck_x), zd])
        sup = np.column_stack([self.support_x, np.zeros_like(self.support_x), zs])
        crk = np.column_stack([self.crack_x, np.zeros_like(self.crack_x), zc])
        sens = np.column_stack([self.sensor_xy, ze]) if ze is not None else np.zeros((0, 3))
        boxes = [self._vehicle(g, q, st) for g, st in zip(self.vehicles, vehicle_states)]
        bottom = None if self.deck_h is None else deck - np.column_stack(
            [np.zeros_like(zd), np.zeros_like(zd), self.deck_h])
        return Scene(float(t), s, self.length, deck, sup, self.support_kinds, crk,
                     self.crack_depth.copy(), self.crack_flex.copy(), self.section_height.copy(),
                     self.sensor_ids, self.sensor_types, sens, boxes, bottom)

    def _pose(self, g: _VehicleGeometry, q, x: float, xc):
        """A vehicle's drawn wheel hub heights (nw,), body orientation (x y z w) and body
        centre (3,) for modal coordinates ``q``, reference position ``x`` and wheel contact
        positions ``xc`` (nw,)."""
        hub, orient, center = self._poses(g, np.asarray(q, float)[None], np.array([float(x)]),
                                          np.asarray(xc, float)[None])
        return hub[0], orient[0], center[0]

    def _poses(self, g: _VehicleGeometry, Q, X, XC):
        """:meth:`_pose` for F frames at once: ``Q`` (F, n_modes), ``X`` (F,), ``XC`` (F, nw)
        -> hub (F, nw), orientation (F, 4), centre (F, 3); the same bits per frame as alone
        (element-wise arithmetic in a fixed order; the angles per frame with math)."""
        s = self.scale
        F = len(X)
        # wheels ride the (exaggerated) deflected deck; 0 off the deck (modes vanish outside)
        if hasattr(self._modes, "combine"):
            w = self._modes.combine(XC, Q)
        else:
            w = np.array([Q[f] @ self._modes.shape(XC[f]) for f in range(F)]).reshape(XC.shape)
        hub = WHEEL_RADIUS + s * w
        # body: least-squares plane z = a + b*u + c*v through the hubs (u ahead of the body
        # middle, v left, in the vehicle's own frame), coefficients = pinv(design) @ hub
        # summed wheel by wheel; pitch nose-down +, roll left-up +
        coef = [_dot_rows(row, hub) for row in g.pinv]
        a = coef[0]
        b = coef[1] if g.fit_u else np.zeros(F)
        c = coef[-1] if g.fit_v else np.zeros(F)
        orient = np.array([quaternion_rpy(math.atan(float(ci)), math.atan(-float(bi)), g.yaw)
                           for bi, ci in zip(b, c)]).reshape(F, 4)
        # above the mid-axle (base point + (0, 0, z_body - WHEEL_RADIUS), element by element)
        center = np.column_stack([(np.asarray(X, float) + g.direction * g.dx_mid) + 0.0,
                                  np.full(F, g.lane + 0.0), a + (g.z_body - WHEEL_RADIUS)])
        return hub, orient, center

    def _vehicle(self, g: _VehicleGeometry, q, st) -> VehicleBox:
        xc = np.asarray(st.contact_x, float)
        hub, orient, center = self._pose(g, q, st.x, xc)
        wheels = np.column_stack([xc, g.lane + g.direction * g.dy, hub])
        return VehicleBox(g.id, center, np.array([g.length, g.width, BODY_HEIGHT]), orient,
                          g.wheel_names, wheels, WHEEL_RADIUS,
                          np.asarray(st.contact_force, float).copy(),
                          np.asarray(st.liftoff, bool).copy(), bool(st.active),
                          bool(st.on_bridge))

    def current(self) -> Scene:
        """The scene of the simulation's state now (time ``sim.time``)."""
        sv = self.sim.solver
        return self.frame(self.sim.time, sv.q, sv.vehicle_states)

    def from_history(self, history, rows) -> list[Scene]:
        """Scenes at the given row indices of a solver :class:`History`."""
        out = []
        for k in rows:
            k = int(k)
            states = [_Row(vh, k) for vh in history.vehicles]
            out.append(self.frame(float(history.t[k]), history.q[k], states))
        return out

    def batch(self, history, rows) -> SceneBatch:
        """The varying numbers of the scenes at ``rows`` of a solver History, stacked (for
        bulk encoders: no Scene objects)."""
        return _batch(self, history, rows)


@dataclass
class SceneBatch:
    """The varying numbers of several scenes of one :class:`SceneBuilder`, stacked (k
    frames): equal bit for bit to what :meth:`SceneBuilder.from_history` puts in its Scenes
    (the rest is the builder's constant geometry). Heights are drawn (exaggerated), m."""

    t: np.ndarray                       # (k,) s
    deck_z: np.ndarray                  # (k, n) deck line surface heights
    support_z: np.ndarray               # (k, ns)
    crack_z: np.ndarray                 # (k, nc)
    sensor_z: np.ndarray                # (k, nsens)
    #: per vehicle: dict of ``contact_x`` (k, nw), ``hub`` (k, nw), ``orientation`` (k, 4),
    #: ``center`` (k, 3), ``liftoff`` (k, nw) bool
    vehicles: list = field(default_factory=list)


def _batch(builder: SceneBuilder, history, rows) -> SceneBatch:
    rows = [int(k) for k in rows]
    n = len(rows)
    qs = [history.q[k] for k in rows]
    hs = [builder._heights(q) for q in qs]

    def stack(i, width):
        return np.array([h[i] for h in hs], float).reshape(n, width)

    vehicles = []
    for g, vh in zip(builder.vehicles, history.vehicles):
        nw = len(g.wheel_names)
        hub, orient, center = builder._poses(
            g, np.asarray(history.q[rows], float).reshape(n, -1),
            np.asarray(vh.x[rows], float).reshape(n),
            np.asarray(vh.contact_x[rows], float).reshape(n, nw))
        vehicles.append({"contact_x": np.asarray(vh.contact_x[rows], float).reshape(n, nw),
                         "hub": hub, "orientation": orient, "center": center,
                         "liftoff": np.asarray(vh.liftoff[rows], bool).reshape(n, nw)})
    return SceneBatch(np.asarray(history.t[rows], float).reshape(n),
                      stack(0, len(builder.deck_x)), stack(1, len(builder.support_x)),
                      stack(2, len(builder.crack_x)),
                      stack(3, len(builder.sensor_ids)) if builder.sensor_ids
                      else np.zeros((n, 0)), vehicles)


class _Row:
    """One row of a VehicleHistory, with VehicleState's attribute names."""

    def __init__(self, vh, k: int):
        self.y, self.x = vh.y[k], vh.x[k]
        self.contact_x, self.contact_force = vh.contact_x[k], vh.contact_force[k]
        self.liftoff, self.active, self.on_bridge = vh.liftoff[k], vh.active[k], vh.on_bridge[k]


__all__ = ["Scene", "SceneBatch", "SceneBuilder", "VehicleBox", "auto_scale",
           "static_reference_deflection", "quaternion_rpy", "rotate", "BODY_HEIGHT",
           "WHEEL_RADIUS"]
