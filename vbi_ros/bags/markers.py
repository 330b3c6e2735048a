"""The 3-D view as ``visualization_msgs/msg/MarkerArray`` CDR bytes (topic ``/vbi/markers``).

:func:`marker_specs` turns a :class:`~vbi_ros.sim.scene.Scene` into plain marker descriptions
(the fields of ``visualization_msgs/Marker``); :func:`encode_scene` serializes them with
rosbags' Jazzy typestore; :class:`MarkerStream` produces the frames of a running simulation at
``output.marker_rate`` (steps that are multiples of ``1 / (marker_rate * dt)``, step 0
included), identically for the live node and the headless bag. The rclpy form of the same
markers is :func:`vbi_ros.ros.markers.to_msg`.

Markers (frame ``bridge``; ns / id): ``deck`` 0 deflected deck surface (LINE_STRIP), 1 bottom
fibre (surface minus section height, when known), ``deck_reference`` 0 undeformed deck
(LINE_STRIP), ``supports`` 0 (TRIANGLE_LIST, apex at the support), ``cracks`` k (LINE_LIST: the
cracked part of the section, from the bottom fibre up by the crack depth, or a 30 % stub when
only the flexibility is known), ``crack_labels`` k (TEXT), ``sensors`` 0 (SPHERE_LIST, one
colour per kind), ``sensor_labels`` k (TEXT), ``vehicles`` i (CUBE body), ``wheels``
i*100+j (CYLINDER, red when lifted off), ``vehicle_labels`` i (TEXT). Every frame has the same
markers (ids), so the message size is constant for a run.
"""
from __future__ import annotations

import math
from typing import cast

import numpy as np

from vbi_ros.bags.contract import load_contract
from vbi_ros.sim import kinds
from vbi_ros.sim.scene import BODY_HEIGHT, WHEEL_RADIUS, Scene

MARKER_TYPE = "visualization_msgs/msg/MarkerArray"
FRAME = "bridge"

# visualization_msgs/Marker constants
CUBE, SPHERE, CYLINDER, LINE_STRIP, LINE_LIST, SPHERE_LIST, TEXT, TRIANGLE_LIST = \
    1, 2, 3, 4, 5, 7, 9, 11
ADD = 0


def _rgba(hexstr: str, alpha: float = 1.0) -> tuple:
    h = hexstr.lstrip("#")
    return tuple(int(h[i:i + 2], 16) / 255.0 for i in (0, 2, 4)) + (float(alpha),)


#: colours (Okabe-Ito, as vbi_ros.plots.style.COLORS)
RGBA = {
    "deck": _rgba("#0072B2"),
    "bottom": _rgba("#0072B2", 0.6),
    "reference": _rgba("#888888", 0.5),
    "support": _rgba("#555555"),
    "crack": _rgba("#D55E00"),
    "vehicle": _rgba("#E69F00", 0.85),
    "wheel": _rgba("#222222"),
    "liftoff": _rgba("#FF0000"),
    "text": _rgba("#FFFFFF"),
    "sensor": _rgba("#56B4E9"),     # a SPHERE_LIST's own colour; each sphere its kind's
}


def sensor_rgba(sensor_type: str) -> tuple:
    """RGBA of a bridge sensor's sphere: its kind's colour (:mod:`vbi_ros.sim.kinds`)."""
    return _rgba(kinds.kind(sensor_type).color)
IDENTITY = (0.0, 0.0, 0.0, 1.0)
#: wheel cylinder axis along the vehicle's y: a quarter turn about x
_WHEEL_Q = (math.sin(math.pi / 4), 0.0, 0.0, math.cos(math.pi / 4))
DECK_WIDTH = 0.12       # m, line width of the deck lines
SUPPORT_SIZE = 0.8      # m, height and half-base of a support triangle
SENSOR_SIZE = 0.35      # m, sphere diameter


def _qmul(a, b) -> tuple:
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz)


_NO_POINTS = np.zeros((0, 3))
_NO_COLORS = np.zeros((0, 4))
_NO_POINTS.flags.writeable = _NO_COLORS.flags.writeable = False
_F32_COLORS: dict[tuple, tuple] = {}


def _color32(color) -> tuple:
    """``color`` rounded to float32 (as in the message; cached: the palette is small)."""
    key = tuple(color)
    out = _F32_COLORS.get(key)
    if out is None:
        out = _F32_COLORS[key] = tuple(float(v) for v in np.asarray(key, np.float32))
    return out


def _m(ns, mid, mtype, position=(0.0, 0.0, 0.0), orientation=IDENTITY, scale=(1.0, 1.0, 1.0),
       color=(1.0, 1.0, 1.0, 1.0), points=None, colors=None, text="") -> dict:
    return {"ns": ns, "id": int(mid), "type": int(mtype),
            "position": tuple(map(float, position)),
            "orientation": tuple(map(float, orientation)),
            "scale": tuple(map(float, scale)),
            # colours are float32 in the message: rounded here so every encoding agrees
            "color": _color32(color),
            "points": _NO_POINTS if points is None else np.asarray(points, float),
            "colors": (_NO_COLORS if colors is None
                       else np.asarray(colors, np.float32).astype(float)),
            "text": text}


def marker_specs(scene) -> list[dict]:
    """Plain marker descriptions of a scene (positions m in frame ``bridge``): dicts with
    ``ns, id, type, position (3), orientation (x y z w), scale (3), color (rgba 0..1),
    points (n, 3), colors (n, 4), text``.

    :func:`_batch_floats` computes the same float fields for many frames at once (what
    :class:`MarkerStream` writes): a change here needs the same change there
    (tests/plots/test_marker_bulk.py compares the two frame by frame)."""
    out = []
    deck = scene.deck
    out.append(_m("deck", 0, LINE_STRIP, scale=(DECK_WIDTH, 0, 0), color=RGBA["deck"],
                  points=deck))
    bottom = getattr(scene, "deck_bottom", None)
    if bottom is not None and len(bottom):
        out.append(_m("deck", 1, LINE_STRIP, scale=(DECK_WIDTH / 2, 0, 0),
                      color=RGBA["bottom"], points=bottom))
    ref = np.column_stack([deck[:, 0], np.zeros(len(deck)), np.zeros(len(deck))])
    out.append(_m("deck_reference", 0, LINE_STRIP, scale=(DECK_WIDTH / 3, 0, 0),
                  color=RGBA["reference"], points=ref))
    tris = []
    for p in scene.supports:
        top = p - np.array([0.0, 0.0, _bottom_offset(scene, p[0])])
        tris += [top, top + [-SUPPORT_SIZE, 0.0, -SUPPORT_SIZE],
                 top + [SUPPORT_SIZE, 0.0, -SUPPORT_SIZE]]
    out.append(_m("supports", 0, TRIANGLE_LIST, color=RGBA["support"],
                  points=np.array(tris).reshape(-1, 3)))
    for k, p in enumerate(scene.cracks):
        h = scene.section_height[k]
        a = scene.crack_depth[k]
        h_draw = h if np.isfinite(h) else 1.0
        a_draw = a if np.isfinite(a) else 0.3 * h_draw
        bot = p - np.array([0.0, 0.0, h_draw])
        seg = np.array([bot + [0.0, -1.5, 0.0], bot + [0.0, -1.5, a_draw],
                        bot + [0.0, 1.5, 0.0], bot + [0.0, 1.5, a_draw],
                        bot, bot + [0.0, 0.0, a_draw]])
        out.append(_m("cracks", k, LINE_LIST, scale=(0.15, 0, 0), color=RGBA["crack"],
                      points=seg))
        label = f"crack x={p[0]:g} m" + (f", a/h={a / h:.2f}" if np.isfinite(a) and
                                         np.isfinite(h) else "") + \
            f", lambda={scene.crack_flexibility[k]:.3g} m"
        out.append(_m("crack_labels", k, TEXT, position=bot + [0.0, 0.0, -0.6],
                      scale=(0, 0, 0.4), color=RGBA["crack"], text=label))
    if len(scene.sensors):
        out.append(_m("sensors", 0, SPHERE_LIST, scale=(SENSOR_SIZE,) * 3,
                      color=RGBA["sensor"], points=scene.sensors,
                      colors=[sensor_rgba(t) for t in scene.sensor_types]))
        for k, (sid, p) in enumerate(zip(scene.sensor_ids, scene.sensors)):
            out.append(_m("sensor_labels", k, TEXT, position=p + [0.0, 0.0, 0.6],
                          scale=(0, 0, 0.35), color=RGBA["text"], text=sid))
    for i, v in enumerate(scene.vehicles):
        out.append(_m("vehicles", i, CUBE, position=v.center, orientation=v.orientation,
                      scale=v.size, color=RGBA["vehicle"]))
        qw = _qmul(tuple(v.orientation), _WHEEL_Q)
        for j, c in enumerate(v.wheels):
            out.append(_m("wheels", i * 100 + j, CYLINDER, position=c, orientation=qw,
                          scale=(2 * v.wheel_radius, 2 * v.wheel_radius, 0.4),
                          color=RGBA["liftoff"] if v.liftoff[j] else RGBA["wheel"]))
        out.append(_m("vehicle_labels", i, TEXT,
                      position=v.center + [0.0, 0.0, v.size[2] / 2 + 0.6],
                      scale=(0, 0, 0.5), color=RGBA["text"], text=v.id))
    return out


def _bottom_offset(scene, x: float) -> float:
    """Depth (m) of the bottom fibre below the deck surface at x (0 if unknown)."""
    bottom = getattr(scene, "deck_bottom", None)
    if bottom is None or not len(bottom):
        return 0.0
    return float(np.interp(x, scene.deck[:, 0], scene.deck[:, 2] - bottom[:, 2]))


# -- rosbags serialization -----------------------------------------------------------------
def _typestore():
    from rosbags.typesys import Stores, get_typestore
    global _STORE
    if _STORE is None:
        _STORE = get_typestore(Stores.ROS2_JAZZY)
    return _STORE


_STORE = None


def encode_specs(specs: list[dict], stamp_ns: int, frame_id: str = FRAME) -> bytes:
    """CDR bytes (little endian) of a MarkerArray holding ``specs`` (see :func:`marker_specs`),
    every header stamped ``stamp_ns`` (int ns) in ``frame_id``."""
    ts = _typestore()
    T = ts.types
    Header, Time, Duration = T["std_msgs/msg/Header"], T["builtin_interfaces/msg/Time"], \
        T["builtin_interfaces/msg/Duration"]
    Pose, Point, Quat, Vec3 = T["geometry_msgs/msg/Pose"], T["geometry_msgs/msg/Point"], \
        T["geometry_msgs/msg/Quaternion"], T["geometry_msgs/msg/Vector3"]
    Color, Marker, MarkerArray = T["std_msgs/msg/ColorRGBA"], T["visualization_msgs/msg/Marker"], \
        T["visualization_msgs/msg/MarkerArray"]
    Image, Mesh = T["sensor_msgs/msg/CompressedImage"], T["visualization_msgs/msg/MeshFile"]
    sec, nsec = divmod(int(stamp_ns), 1_000_000_000)
    empty_u8 = np.zeros(0, np.uint8)
    markers = []
    for s in specs:
        header = Header(stamp=Time(sec=sec, nanosec=nsec), frame_id=frame_id)
        markers.append(Marker(
            header=header, ns=s["ns"], id=s["id"], type=s["type"], action=ADD,
            pose=Pose(position=Point(*s["position"]), orientation=Quat(*s["orientation"])),
            scale=Vec3(*s["scale"]), color=Color(*s["color"]),
            lifetime=Duration(sec=0, nanosec=0), frame_locked=False,
            points=[Point(float(p[0]), float(p[1]), float(p[2])) for p in s["points"]],
            colors=[Color(*(float(c) for c in col)) for col in s["colors"]],
            texture_resource="",
            texture=Image(header=Header(stamp=Time(sec=0, nanosec=0), frame_id=""),
                          format="", data=empty_u8),
            uv_coordinates=[], text=s["text"], mesh_resource="",
            mesh_file=Mesh(filename="", data=empty_u8), mesh_use_embedded_materials=False))
    data = bytes(ts.serialize_cdr(MarkerArray(markers=markers), MARKER_TYPE))
    # Fast DDS delivers serialized payloads zero-padded to a multiple of 4 bytes (what a live
    # subscriber, recorder or player sees); pad the same way so every path has equal bytes
    return data + bytes(-len(data) % 4)


def encode_scene(scene, stamp_ns: int) -> bytes:
    """CDR bytes of the MarkerArray of ``scene`` stamped ``stamp_ns``."""
    return encode_specs(marker_specs(scene), stamp_ns)


# -- bulk encoding (numpy) -------------------------------------------------------------------
def _structure(specs: list[dict], frame_id: str) -> tuple:
    """What fixes a MarkerArray's byte layout: frame id, and per marker ns, id, type, text and
    the numbers of points and colours (the float fields are the rest)."""
    return (frame_id,) + tuple((s["ns"], s["id"], s["type"], s["text"], len(s["points"]),
                                len(s["colors"])) for s in specs)


class _Layout:
    """Byte layout of the MarkerArrays of one :func:`_structure` (little-endian CDR, the
    rules of :mod:`vbi_ros.bags.cdr`): a template with every constant field, and the element
    indices of the varying ones (header stamps; pose, scale, points as float64; color,
    colors as float32) in views of the bytes after the 4-byte encapsulation header."""

    def __init__(self, specs: list[dict], frame_id: str):
        from vbi_ros.bags.cdr import ENCAPSULATION
        buf = bytearray(ENCAPSULATION)

        def align(n):
            buf.extend(bytes(-(len(buf) - 4) % n))

        def u32(v):
            align(4)
            buf.extend(int(v).to_bytes(4, "little", signed=v < 0))

        def string(text):
            raw = text.encode("utf-8")
            if b"\x00" in raw:
                raise ValueError(f"marker strings must not contain NUL characters: {text!r}")
            u32(len(raw) + 1)
            buf.extend(raw + b"\x00")

        def header(stamp: bool):
            align(4)
            if stamp:
                stamps.append(len(buf))
            buf.extend(bytes(8))
            string(frame_id if stamp else "")

        stamps: list[int] = []   # byte offsets
        f8: list[tuple[int, int]] = []   # (offset, count) runs
        f4: list[tuple[int, int]] = []
        u32(len(specs))
        for s in specs:
            header(True)
            string(s["ns"])
            u32(s["id"])
            u32(s["type"])
            u32(ADD)
            align(8)
            f8.append((len(buf), 10))          # pose.position (3), pose.orientation (4), scale
            buf.extend(bytes(80))
            f4.append((len(buf), 4))           # color (4-aligned after the float64s)
            buf.extend(bytes(16))
            u32(0)                              # lifetime: Duration sec, nanosec
            u32(0)
            buf.extend(b"\x00")                # frame_locked
            n = len(s["points"])
            u32(n)
            if n:
                align(8)
                f8.append((len(buf), 3 * n))
                buf.extend(bytes(24 * n))
            m = len(s["colors"])
            u32(m)
            if m:
                f4.append((len(buf), 4 * m))
                buf.extend(bytes(16 * m))
            string("")                          # texture_resource
            header(False)                       # texture: CompressedImage header, format, data
            string("")
            u32(0)
            u32(0)                              # uv_coordinates
            string(s["text"])
            string("")                          # mesh_resource
            string("")                          # mesh_file.filename, data
            u32(0)
            buf.extend(b"\x00")                # mesh_use_embedded_materials
        # Fast DDS pads payloads to a multiple of 4 (see encode_specs)
        buf.extend(bytes(-len(buf) % 4))
        self.size = len(buf)
        # the views start after the encapsulation header: float64s there are 8-aligned
        self.width = 4 + -(-(self.size - 4) // 8) * 8
        tmpl = np.zeros(self.width, np.uint8)
        tmpl[:self.size] = np.frombuffer(bytes(buf), np.uint8)
        self.template = tmpl
        self.stamp_idx = (np.array(stamps, np.int64) - 4) // 4
        self.f8_idx = np.concatenate([(o - 4) // 8 + np.arange(c) for o, c in f8])
        self.f4_idx = np.concatenate([(o - 4) // 4 + np.arange(c) for o, c in f4])
        self.f8_runs, self.f4_runs = _runs(self.f8_idx), _runs(self.f4_idx)

    def encode(self, frames: list[list[dict]], stamps_ns) -> np.ndarray:
        """``(N, size)`` uint8: the MarkerArrays of N frames of specs (this structure), every
        header of frame i stamped ``stamps_ns[i]`` (int ns)."""
        n = len(frames)
        return self.encode_floats(np.array([_floats8(f) for f in frames]).reshape(n, -1),
                                  np.array([_floats4(f) for f in frames]).reshape(n, -1),
                                  stamps_ns)

    def encode_floats(self, f8: np.ndarray, f4: np.ndarray, stamps_ns) -> np.ndarray:
        """``(N, size)`` uint8 from the float fields of N frames in layout order (``f8``
        (N, n8) float64: :func:`_floats8` of each frame; ``f4`` (N, n4): :func:`_floats4`,
        rounded to float32 here)."""
        n = f8.shape[0]
        if f8.shape != (n, len(self.f8_idx)) or f4.shape != (n, len(self.f4_idx)):
            raise ValueError(f"marker floats {f8.shape} / {f4.shape} do not fit the layout "
                             f"({len(self.f8_idx)} / {len(self.f4_idx)} per frame)")
        buf = np.empty((n, self.width), np.uint8)
        buf[:] = self.template
        body = buf[:, 4:]
        v8, v4 = body.view("<f8"), body.view("<f4")
        f4 = np.asarray(f4, np.float32)
        for view, src, runs in ((v8, f8, self.f8_runs), (v4, f4, self.f4_runs)):
            for dst, start, count in runs:      # contiguous runs: slices, not an index array
                view[:, dst:dst + count] = src[:, start:start + count]
        sec, nsec = np.divmod(np.asarray(stamps_ns, np.int64).reshape(-1), 1_000_000_000)
        if n and (sec.min() < -2**31 or sec.max() >= 2**31):
            raise ValueError("marker stamps must fit int32 seconds")
        body.view("<i4")[:, self.stamp_idx] = sec.astype(np.int32)[:, None]
        body.view("<u4")[:, self.stamp_idx + 1] = nsec.astype(np.uint32)[:, None]
        return buf[:, :self.size]


def _runs(idx: np.ndarray) -> list[tuple[int, int, int]]:
    """``idx`` as runs of consecutive values: (first value, position in idx, length)."""
    breaks = np.flatnonzero(np.diff(idx) != 1) + 1
    starts = np.concatenate(([0], breaks)).astype(int)
    ends = np.concatenate((breaks, [len(idx)])).astype(int)
    return [(int(idx[a]), int(a), int(b - a)) for a, b in zip(starts, ends) if b > a]


def _floats8(specs) -> np.ndarray:
    """The float64 fields of one frame in layout order: per marker pose, scale, points."""
    parts = []
    for s in specs:
        parts.append(s["position"] + s["orientation"] + s["scale"])
        if len(s["points"]):
            parts.append(np.asarray(s["points"], float).reshape(-1))
    return np.concatenate(parts)


def _floats4(specs) -> np.ndarray:
    """The float32 fields of one frame in layout order: per marker color, colors."""
    parts = []
    for s in specs:
        parts.append(s["color"])
        if len(s["colors"]):
            parts.append(np.asarray(s["colors"], float).reshape(-1))
    return np.concatenate(parts)


def _batch_floats(builder, sb) -> tuple[np.ndarray, np.ndarray]:
    """(f8 (k, n8), f4 (k, n4)): the :func:`_floats8` / :func:`_floats4` rows of the
    :func:`marker_specs` of k scenes given as a :class:`~vbi_ros.sim.scene.SceneBatch` of
    ``builder``, without Scene or spec objects. Every value is computed by the same
    floating-point operations as :meth:`SceneBuilder.frame` + :func:`marker_specs` (same bits,
    signed zeros included: tests/plots/test_marker_bulk.py), applied to whole columns."""
    n = len(sb.t)
    # columns in layout order: a scalar (the same in every frame), a (k,) array, or a (k, w)
    # block of w columns
    f8: list = []
    f4: list = []

    def head(position=(0.0, 0.0, 0.0), orientation=IDENTITY, scale=(1.0, 1.0, 1.0)):
        f8.extend((*position, *orientation, *scale))

    def points(*xyz):               # per point: (x, y, z) columns of (k,) or scalars
        f8.extend(xyz)

    def color(c):
        f4.extend(_color32(c))

    dx = builder.deck_x
    zd = sb.deck_z
    zero = np.zeros_like(dx)
    deck = np.stack([np.broadcast_to(dx, zd.shape), np.broadcast_to(zero, zd.shape), zd], axis=2)
    head(scale=(DECK_WIDTH, 0, 0))
    f8.append(deck.reshape(n, -1))
    color(RGBA["deck"])
    bottom = None
    if builder.deck_h is not None and len(dx):
        zb = zd - builder.deck_h
        bottom = np.stack([np.broadcast_to(dx - zero, zd.shape),
                           np.broadcast_to(zero - zero, zd.shape), zb], axis=2)
        head(scale=(DECK_WIDTH / 2, 0, 0))
        f8.append(bottom.reshape(n, -1))
        color(RGBA["bottom"])
    ref = np.stack([dx, zero, zero], axis=1).reshape(-1)
    head(scale=(DECK_WIDTH / 3, 0, 0))
    f8.append(np.broadcast_to(ref, (n, ref.size)))
    color(RGBA["reference"])
    # supports: triangles under the bottom fibre
    if bottom is not None:
        depth = zd - bottom[:, :, 2]
        off = np.array([np.interp(builder.support_x, dx, depth[i]) for i in range(n)],
                       float).reshape(n, -1)
    else:
        off = np.zeros((n, len(builder.support_x)))
    head()
    tri = []
    for j, xs in enumerate(builder.support_x):
        tx, ty, tz = xs - 0.0, 0.0 - 0.0, sb.support_z[:, j] - off[:, j]
        tri += [(tx, ty, tz), (tx + -SUPPORT_SIZE, ty + 0.0, tz + -SUPPORT_SIZE),
                (tx + SUPPORT_SIZE, ty + 0.0, tz + -SUPPORT_SIZE)]
    if tri:
        points(*(v for p in tri for v in p))
    color(RGBA["support"])
    for k, xk in enumerate(builder.crack_x):
        h, a = builder.section_height[k], builder.crack_depth[k]
        h_draw = h if np.isfinite(h) else 1.0
        a_draw = a if np.isfinite(a) else 0.3 * h_draw
        bx, by, bz = xk - 0.0, 0.0 - 0.0, sb.crack_z[:, k] - h_draw
        head(scale=(0.15, 0, 0))
        points(bx + 0.0, by + -1.5, bz + 0.0, bx + 0.0, by + -1.5, bz + a_draw,
               bx + 0.0, by + 1.5, bz + 0.0, bx + 0.0, by + 1.5, bz + a_draw,
               bx, by, bz, bx + 0.0, by + 0.0, bz + a_draw)
        color(RGBA["crack"])
        head(position=(bx + 0.0, by + 0.0, bz + -0.6), scale=(0, 0, 0.4))
        color(RGBA["crack"])
    if len(builder.sensor_ids):
        sx, sy = builder.sensor_xy[:, 0], builder.sensor_xy[:, 1]
        head(scale=(SENSOR_SIZE,) * 3)
        points(*(v for k in range(len(sx)) for v in (sx[k], sy[k], sb.sensor_z[:, k])))
        color(RGBA["sensor"])
        cs = np.asarray([sensor_rgba(t) for t in builder.sensor_types], np.float32).astype(float)
        f4.extend(cs.reshape(-1).tolist())
        for k in range(len(sx)):
            head(position=(sx[k] + 0.0, sy[k] + 0.0, sb.sensor_z[:, k] + 0.6), scale=(0, 0, 0.35))
            color(RGBA["text"])
    wheel, lifted = (np.asarray(_color32(RGBA[c]), float) for c in ("wheel", "liftoff"))
    for g, v in zip(builder.vehicles, sb.vehicles):
        c, o = v["center"], v["orientation"]
        size = np.array([g.length, g.width, BODY_HEIGHT])
        head(position=c.T, orientation=o.T, scale=size)
        color(RGBA["vehicle"])
        (ax, ay, az, aw), (bx, by, bz, bw) = o.T, _WHEEL_Q     # _qmul, column by column
        qw = (aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
              aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz)
        y = g.lane + g.direction * g.dy
        for j in range(len(g.wheel_names)):
            head(position=(v["contact_x"][:, j], y[j], v["hub"][:, j]), orientation=qw,
                 scale=(2 * WHEEL_RADIUS, 2 * WHEEL_RADIUS, 0.4))
            f4.append(np.where(v["liftoff"][:, j, None], lifted, wheel))   # (k, 4) block
        head(position=(c[:, 0] + 0.0, c[:, 1] + 0.0, c[:, 2] + (size[2] / 2 + 0.6)),
             scale=(0, 0, 0.5))
        color(RGBA["text"])
    return _columns(f8, n), _columns(f4, n)


def _columns(items: list, n: int) -> np.ndarray:
    """``(n, width)`` float64 from scalars, (n,) columns and (n, w) blocks, in order."""
    widths = [v.shape[1] if isinstance(v, np.ndarray) and v.ndim == 2 else 1 for v in items]
    out = np.empty((n, sum(widths)))
    j = 0
    run: list = []                       # consecutive scalars, written as one row slice
    for v, w in zip(items, widths):
        if not isinstance(v, np.ndarray) or v.ndim == 0:
            run.append(v)
            continue
        if run:
            out[:, j:j + len(run)] = run
            j += len(run)
            run = []
        if v.ndim == 2:
            out[:, j:j + w] = v
        else:
            out[:, j] = v
        j += w
    if run:
        out[:, j:j + len(run)] = run
    return out


class BulkEncoder:
    """MarkerArray CDR bytes of many frames at once, equal byte for byte to
    :func:`encode_specs` (tests/plots/test_marker_bulk.py). A layout is built per marker
    structure (normally one per run). ``verify``: also check each new layout against
    :func:`encode_specs` on its first frame (loads rosbags' typestore once per process:
    docs/performance.md) and encode a structure that fails (not expected) per message instead."""

    def __init__(self, frame_id: str = FRAME, verify: bool = False):
        self.frame_id = frame_id
        self.verify = bool(verify)
        self._layouts: dict[tuple, _Layout | None] = {}

    def layout(self, specs: list[dict]) -> _Layout | None:
        """The layout of ``specs``' structure (None: per-message fallback after a failed
        verification)."""
        key = _structure(specs, self.frame_id)
        if key not in self._layouts:
            lay = _Layout(specs, self.frame_id)
            probe = 1_234_567_891_234_567_891  # a stamp with every sec/nanosec byte set
            ok = not self.verify or lay.encode([specs], [probe])[0].tobytes() == \
                encode_specs(specs, probe, self.frame_id)
            self._layouts[key] = lay if ok else None
        return self._layouts[key]

    def encode(self, frames: list[list[dict]], stamps_ns) -> list[bytes]:
        """CDR bytes of each frame (a list of specs) stamped ``stamps_ns[i]`` (int ns)."""
        stamps = np.asarray(stamps_ns, np.int64).reshape(-1)
        if len(stamps) != len(frames):
            raise ValueError(f"{len(frames)} marker frames but {len(stamps)} stamps: "
                             f"must be equal")
        out: list[bytes | None] = [None] * len(frames)
        groups: dict[int, tuple[_Layout, list[int]]] = {}
        for i, specs in enumerate(frames):
            lay = self.layout(specs)
            if lay is None:
                out[i] = encode_specs(specs, int(stamps[i]), self.frame_id)
            else:
                groups.setdefault(id(lay), (lay, []))[1].append(i)
        for lay, idx in groups.values():
            arr = lay.encode([frames[i] for i in idx], stamps[idx])
            for i, row in zip(idx, arr):
                out[i] = row.tobytes()
        return cast("list[bytes]", out)   # every frame is filled in above


def decode(data: bytes):
    """A rosbags MarkerArray object from CDR bytes (for tests and tools)."""
    return _typestore().deserialize_cdr(bytes(data), MARKER_TYPE)


class MarkerStream:
    """``/vbi/markers`` frames of a :class:`~vbi_ros.sim.simulation.Simulation`.

    Call :meth:`prepare` before each ``sim.advance`` and :meth:`encode` with the batch it
    returned: frames at steps ``k`` with ``k % decimation == 0`` (step 0 from the state
    :meth:`prepare` saw), stamped ``sim.stamp_ns(k * dt)``. ``scale``: vertical exaggeration
    (None or 0: auto, see :func:`vbi_ros.sim.scene.auto_scale`)."""

    def __init__(self, sim, scale: float | None = None):
        from vbi_ros.sim.scene import SceneBuilder
        spec = load_contract().topics["markers"]
        self.topic, self.msgtype, self.qos = spec.name, spec.type, spec.qos()
        self.sim = sim
        self.rate_hz = float(sim.scenario.output.marker_rate)
        self.decimation = max(1, int(round(1.0 / (self.rate_hz * sim.dt))))
        self.builder = SceneBuilder(sim, scale)
        self.scale = self.builder.scale
        self._solver0 = None
        self._initial: Scene | None = None
        # build the bulk layout of the step-0 structure now, not in the first paced step
        self._bulk = BulkEncoder()
        self._bulk.layout(marker_specs(self.builder.current()))
        self._fast: _Layout | None | bool = None   # bulk-frame layout (False: per frame)

    def set_scale(self, scale: float | None) -> float:
        """Change the exaggeration from the next frame on (None or 0: auto)."""
        self.scale = self.builder.set_scale(scale)
        return self.scale

    def prepare(self) -> None:
        """Remember the step-0 scene when the simulation is at step 0 of a (new) run."""
        sim = self.sim
        if sim.step_count == 0 and self._solver0 is not sim.solver:
            self._solver0 = sim.solver
            self._initial = self.builder.current()

    def scenes(self, batch) -> list[tuple[int, Scene]]:
        """``[(step, Scene)]`` of the marker instants in ``batch`` (steps (step0, step1],
        plus step 0 when the batch starts the run)."""
        out: list[tuple[int, Scene]] = []
        if batch.step0 == 0 and self._initial is not None:
            out.append((0, self._initial))
            self._initial = None
        d = self.decimation
        first = (batch.step0 // d + 1) * d
        steps = np.arange(first, batch.step1 + 1, d)
        h = self.sim.solver_history if batch.step1 > batch.step0 else None
        if len(steps) and h is not None:
            rows = steps - batch.step0 - 1
            for k, sc in zip(steps, self.builder.from_history(h, rows)):
                sc.t = float(k * self.sim.dt)
                out.append((int(k), sc))
        return out

    def encode(self, batch) -> tuple[np.ndarray, list[bytes]]:
        """``(stamps_ns (n,), [CDR bytes] * n)`` of the frames in ``batch``."""
        groups = self.encode_arrays(batch)
        if not groups:
            return np.zeros(0, np.int64), []
        return (np.concatenate([st for st, _ in groups]),
                [row.tobytes() for _, arr in groups for row in arr])

    def encode_arrays(self, batch) -> list[tuple[np.ndarray, np.ndarray]]:
        """The frames in ``batch`` as ``[(stamps_ns (n,), (n, size) uint8)]``, consecutive
        runs of frames in time order (the bytes of :meth:`encode`, without a bytes object per
        frame). The frames from the solver history are computed in bulk
        (:meth:`SceneBuilder.batch` + :func:`_batch_floats`), equal bit for bit to
        :func:`marker_specs` of :meth:`scenes`; the first bulk batch is checked against that
        per-frame path on its first frame (a mismatch, not expected, switches the stream to
        the per-frame path)."""
        out = []
        dt = self.sim.dt
        if batch.step0 == 0 and self._initial is not None:
            scene, self._initial = self._initial, None
            st = self.sim.stamp_ns(np.array([0.0]) * dt)
            out.append((st, self._encode_specs([marker_specs(scene)], st)))
        d = self.decimation
        first = (batch.step0 // d + 1) * d
        steps = np.arange(first, batch.step1 + 1, d)
        h = self.sim.solver_history if batch.step1 > batch.step0 else None
        if len(steps) and h is not None:
            rows = steps - batch.step0 - 1
            st = self.sim.stamp_ns(np.asarray(steps, float) * dt)
            arr = self._bulk_frames(h, rows, st)
            if arr is None:
                specs = [marker_specs(sc) for sc in self.builder.from_history(h, rows)]
                arr = self._encode_specs(specs, st)
            out.append((st, arr))
        return out

    def _encode_specs(self, frames: list[list[dict]], stamps) -> np.ndarray:
        data = self._bulk.encode(frames, stamps)
        return np.frombuffer(b"".join(data), np.uint8).reshape(len(data), -1)

    def _bulk_frames(self, history, rows, stamps) -> np.ndarray | None:
        if self._fast is False:
            return None
        f8, f4 = _batch_floats(self.builder, self.builder.batch(history, rows))
        fast = self._fast
        if fast is None:  # once per stream: the per-frame path on the first frame
            specs = marker_specs(self.builder.from_history(history, rows[:1])[0])
            lay = self._bulk.layout(specs)
            ok = (lay is not None and f8.shape[1] == len(lay.f8_idx)
                  and f4.shape[1] == len(lay.f4_idx)
                  and f8[0].tobytes() == _floats8(specs).tobytes()
                  and np.float32(f4[0]).tobytes() == np.float32(_floats4(specs)).tobytes())
            self._fast = lay if ok else False
            if not ok or lay is None:
                return None
            fast = lay
        assert isinstance(fast, _Layout)   # False returned above
        # the structure (texts, point counts) is fixed by the builder: one layout per stream
        return fast.encode_floats(f8, f4, stamps)


__all__ = ["MarkerStream", "BulkEncoder", "marker_specs", "encode_specs", "encode_scene", "decode",
           "MARKER_TYPE", "RGBA", "ADD", "FRAME"]
