"""Bulk little-endian CDR (XCDR1, as rmw_fastrtps writes for ROS 2) encoding with numpy.

For the fixed-layout contract types (every message of a topic has the same ``frame_id``, so
the same size and field offsets) a :class:`FixedEncoder` builds all messages of a batch at once:
a template message is tiled into an ``(N, size)`` uint8 array and the varying fields are written
through a structured-dtype view. :meth:`FixedEncoder.decode` is the inverse (bag reading).

Layout rules (OMG CDR, little endian): a 4-byte encapsulation header ``00 01 00 00``; each
primitive aligned to its size relative to the end of that header; a string is a uint32 length
(including the NUL), the bytes, NUL. ``builtin_interfaces/Time`` is int32 sec + uint32 nanosec.

Field names are the message's dotted paths to its leaf groups: ``header.stamp``,
``linear_acceleration`` (3,), ``orientation`` (4,: x y z w), ``pose.covariance`` (36,) ...
Stamps are integer nanoseconds (``stamp_ns``); use :func:`to_stamp_ns` for ``epoch + t``.
"""
from __future__ import annotations

import re

import numpy as np

__all__ = ["ENCAPSULATION", "LAYOUTS", "to_stamp_ns", "FixedEncoder", "read_strings",
           "encode_string", "decode_string", "encoder_for"]

ENCAPSULATION = b"\x00\x01\x00\x00"  # CDR little endian, options 0

# (name, kind, count): kind "time" (int32 sec, uint32 nanosec), "string", "f8"
_HEADER = [("header.stamp", "time", 1), ("header.frame_id", "string", 1)]
LAYOUTS: dict[str, list[tuple[str, str, int]]] = {
    "rosgraph_msgs/msg/Clock": [("clock", "time", 1)],
    "sensor_msgs/msg/Imu": _HEADER + [
        ("orientation", "f8", 4), ("orientation_covariance", "f8", 9),
        ("angular_velocity", "f8", 3), ("angular_velocity_covariance", "f8", 9),
        ("linear_acceleration", "f8", 3), ("linear_acceleration_covariance", "f8", 9)],
    "geometry_msgs/msg/Vector3Stamped": _HEADER + [("vector", "f8", 3)],
    "geometry_msgs/msg/PointStamped": _HEADER + [("point", "f8", 3)],
    "geometry_msgs/msg/WrenchStamped": _HEADER + [("wrench.force", "f8", 3),
                                                   ("wrench.torque", "f8", 3)],
    "sensor_msgs/msg/Temperature": _HEADER + [("temperature", "f8", 1), ("variance", "f8", 1)],
    "nav_msgs/msg/Odometry": _HEADER + [
        ("child_frame_id", "string", 1),
        ("pose.pose.position", "f8", 3), ("pose.pose.orientation", "f8", 4),
        ("pose.covariance", "f8", 36),
        ("twist.twist.linear", "f8", 3), ("twist.twist.angular", "f8", 3),
        ("twist.covariance", "f8", 36)],
}
#: non-zero defaults of the .msg files (geometry_msgs/Quaternion: w = 1)
_MSG_DEFAULTS = {"orientation": (0.0, 0.0, 0.0, 1.0), "pose.pose.orientation": (0.0, 0.0, 0.0, 1.0)}
_COMPONENTS = {3: "xyz", 4: "xyzw"}


def to_stamp_ns(t, epoch: float = 1.0) -> np.ndarray:
    """Stamp (int64 ns) of sim time ``t`` (s): ``round(epoch*1e9) + round(t*1e9)``."""
    t = np.asarray(t, dtype=float)
    if not np.all(np.isfinite(t)):
        raise ValueError("sim times must be finite")
    return np.rint(t * 1e9).astype(np.int64) + np.int64(round(epoch * 1e9))


def _align(offset: int, n: int) -> int:
    """Align ``offset`` (from the message start) to ``n`` relative to the CDR body (after 4 B)."""
    body = offset - 4
    return 4 + (body + n - 1) // n * n


class FixedEncoder:
    """Encode/decode many messages of one fixed-layout type with constant frame ids.

    ``msgtype``: one of :data:`LAYOUTS`; ``strings``: values of its string fields
    (``header.frame_id``, ``child_frame_id``); ``defaults``: constant values for fields
    (group name -> array, or ``"group[i]"`` / ``"group.x"`` -> float) placed in the template.
    """

    def __init__(self, msgtype: str, strings: dict[str, str] | None = None,
                 defaults: dict | None = None):
        if msgtype not in LAYOUTS:
            raise ValueError(f"no fixed CDR layout for {msgtype!r}; known: {', '.join(LAYOUTS)}")
        self.msgtype = msgtype
        strings = dict(strings or {})
        layout = LAYOUTS[msgtype]
        string_names = [n for n, k, _ in layout if k == "string"]
        unknown = set(strings) - set(string_names)
        if unknown:
            raise ValueError(f"{msgtype} has no string field {sorted(unknown)[0]!r}; "
                             f"it has {', '.join(string_names) or 'none'}")
        self.strings = {n: strings.get(n, "") for n in string_names}
        names: list[str] = []
        formats: list[str | tuple[str, tuple[int]]] = []
        offsets: list[int] = []
        self.groups: dict[str, int] = {}  # f8 group -> count
        self.time_fields: list[str] = []
        template = bytearray(ENCAPSULATION)
        pads: list[tuple[int, int]] = []
        for name, kind, count in layout:
            if kind == "time":
                off = _align(len(template), 4)
                pads.append((len(template), off))
                template += bytes(off - len(template)) + bytes(8)
                names += [f"{name}.sec", f"{name}.nanosec"]
                formats += ["<i4", "<u4"]
                offsets += [off, off + 4]
                self.time_fields.append(name)
            elif kind == "string":
                raw = self.strings[name].encode("utf-8")
                if b"\x00" in raw:
                    raise ValueError(f"{name} must not contain NUL characters")
                off = _align(len(template), 4)
                pads.append((len(template), off))
                template += bytes(off - len(template))
                template += (len(raw) + 1).to_bytes(4, "little") + raw + b"\x00"
            else:
                off = _align(len(template), 8)
                pads.append((len(template), off))
                template += bytes(off - len(template)) + bytes(8 * count)
                names.append(name)
                formats.append(("<f8", (count,)) if count > 1 else "<f8")
                offsets.append(off)
                self.groups[name] = count
        self.size = len(template)
        #: alignment padding (start, end) byte ranges: arbitrary on the wire, zero here
        self.padding = [(a, b) for a, b in pads if b > a]
        self.dtype = np.dtype({"names": names, "formats": formats, "offsets": offsets,
                               "itemsize": self.size})
        self._template = np.frombuffer(bytes(template), dtype=np.uint8).copy()
        tmpl = self._template.view(self.dtype)
        for group, value in _MSG_DEFAULTS.items():
            if group in self.groups:
                tmpl[group] = value
        for key, value in (defaults or {}).items():
            group, index = self._resolve(key)
            if index is None:
                tmpl[group] = value
            else:
                tmpl[group][0, index] = value
        self._template = tmpl.view(np.uint8).copy()

    # -- field paths -------------------------------------------------------------------
    def _resolve(self, path: str) -> tuple[str, int | None]:
        """``'linear_acceleration.z'`` -> ('linear_acceleration', 2); ``'a[8]'`` -> ('a', 8)."""
        if path in self.groups:
            return path, None
        m = re.fullmatch(r"(.+)\[(\d+)\]", path)
        if m and m.group(1) in self.groups and int(m.group(2)) < self.groups[m.group(1)]:
            return m.group(1), int(m.group(2))
        head, _, comp = path.rpartition(".")
        if head in self.groups and comp in _COMPONENTS.get(self.groups[head], ""):
            return head, _COMPONENTS[self.groups[head]].index(comp)
        raise ValueError(f"{self.msgtype} has no float64 field {path!r}; "
                         f"groups: {', '.join(self.groups)}")

    @property
    def template(self) -> bytes:
        """One message with every varying field at its default (stamp 0)."""
        return self._template.tobytes()

    # -- encoding ----------------------------------------------------------------------
    def encode(self, stamp_ns, **fields) -> np.ndarray:
        """``(N, size)`` uint8 array of N messages.

        ``stamp_ns``: (N,) int64 header (or clock) stamps; ``fields``: group name -> (N, k),
        (k,) or scalar array, or a component path with dots/brackets replaced by ``__``
        (``linear_acceleration__z=...``) -> (N,) array.
        """
        stamp = np.asarray(stamp_ns, dtype=np.int64).reshape(-1)
        n = stamp.shape[0]
        buf = np.empty((n, self.size), dtype=np.uint8)
        buf[:] = self._template
        rec = buf.view(self.dtype)[:, 0]
        sec, nsec = np.divmod(stamp, 1_000_000_000)
        if n and (sec.min() < -2**31 or sec.max() >= 2**31):
            raise ValueError("stamps must fit int32 seconds")
        tf = self.time_fields[0]
        rec[f"{tf}.sec"] = sec
        rec[f"{tf}.nanosec"] = nsec
        for key, value in fields.items():
            path = key if key in self.groups else _unmangle(key)
            group, index = self._resolve(path)
            arr = np.asarray(value, dtype=float)
            if index is None:
                if self.groups[group] == 1 and arr.ndim == 2 and arr.shape[1] == 1:
                    arr = arr[:, 0]      # a scalar field given as (N, 1), as decode gives it
                rec[group] = arr
            else:
                rec[group][:, index] = arr
        return buf

    def encode_one(self, stamp_ns: int, **fields) -> bytes:
        """One message as bytes (same rules as :meth:`encode`, scalars per field)."""
        return self.encode([stamp_ns], **fields)[0].tobytes()

    # -- decoding ----------------------------------------------------------------------
    def matches(self, data: bytes) -> bool:
        """True if ``data`` has this encoder's layout (size, header, strings)."""
        if len(data) != self.size:
            return False
        t = self._template
        for lo, hi in self._constant_spans():
            if data[lo:hi] != t[lo:hi].tobytes():
                return False
        return True

    def _constant_spans(self) -> list[tuple[int, int]]:
        spans, pos = [], 0
        layout, names = self.dtype.fields, self.dtype.names
        assert layout is not None and names is not None   # a structured dtype
        fields = sorted((layout[n][1], layout[n][0].itemsize) for n in names)
        for off, size in fields:
            if off > pos:
                spans.append((pos, off))
            pos = off + size
        if pos < self.size:
            spans.append((pos, self.size))
        return spans

    def decode(self, buf) -> dict[str, np.ndarray]:
        """Fields of N messages: ``stamp_ns`` (N,) int64 and each float group (N, k)."""
        arr = np.asarray(buf, dtype=np.uint8)
        if arr.ndim == 1:
            arr = arr.reshape(-1, self.size)
        if arr.shape[1] != self.size:
            raise ValueError(f"{self.msgtype}: messages are {arr.shape[1]} bytes, layout has "
                             f"{self.size}")
        rec = np.ascontiguousarray(arr).view(self.dtype)[:, 0]
        tf = self.time_fields[0]
        out = {"stamp_ns": rec[f"{tf}.sec"].astype(np.int64) * 1_000_000_000
               + rec[f"{tf}.nanosec"].astype(np.int64)}
        for group, count in self.groups.items():
            out[group] = np.array(rec[group], dtype=float).reshape(-1, count)
        return out

    def component(self, decoded: dict, path: str) -> np.ndarray:
        """One field (``'linear_acceleration.z'``, ``'pose.covariance[0]'``,
        ``'temperature'``) of decoded data."""
        group, index = self._resolve(path)
        if index is None:   # a scalar field (float64 temperature) as (N,), a group as (N, k)
            return decoded[group][:, 0] if self.groups[group] == 1 else decoded[group]
        return decoded[group][:, index]


def _unmangle(key: str) -> str:
    m = re.fullmatch(r"(.+)__(\d+)", key)
    if m:
        return f"{m.group(1).replace('__', '.')}[{m.group(2)}]"
    return key.replace("__", ".")


def read_strings(data: bytes, msgtype: str) -> dict[str, str]:
    """The string fields (frame ids) of one fixed-layout message, to build its decoder."""
    pos = 4
    out = {}
    for name, kind, count in LAYOUTS[msgtype]:
        if kind == "time":
            pos = _align(pos, 4) + 8
        elif kind == "string":
            pos = _align(pos, 4)
            n = int.from_bytes(data[pos:pos + 4], "little")
            if n < 1 or pos + 4 + n > len(data):
                raise ValueError(f"{msgtype}: bad string length {n} at byte {pos}")
            out[name] = data[pos + 4:pos + 3 + n].decode("utf-8")
            pos += 4 + n
        else:
            pos = _align(pos, 8) + 8 * count
    return out


def encode_string(text: str) -> bytes:
    """``std_msgs/msg/String`` CDR bytes, zero-padded to a multiple of 4 as Fast DDS
    delivers them (so a recorded message equals the published one byte for byte)."""
    raw = text.encode("utf-8")
    out = ENCAPSULATION + (len(raw) + 1).to_bytes(4, "little") + raw + b"\x00"
    return out + bytes(-len(out) % 4)


def decode_string(data: bytes) -> str:
    """Text of a ``std_msgs/msg/String`` CDR message."""
    if len(data) < 9 or data[:2] != b"\x00\x01":
        raise ValueError("not a little-endian CDR std_msgs/msg/String")
    n = int.from_bytes(data[4:8], "little")
    if n < 1 or 8 + n > len(data):
        raise ValueError(f"std_msgs/msg/String: bad length {n}")
    return data[8:7 + n].decode("utf-8")


def encoder_for(spec, **placeholders) -> FixedEncoder:
    """A :class:`FixedEncoder` for a contract topic (``TopicSpec``): frame ids from the
    contract for these placeholders and the contract's constant fields in the template."""
    strings = {}
    frame = spec.frame_for(**placeholders)
    if frame is not None and any(n == "header.frame_id" for n, _, _ in LAYOUTS[spec.type]):
        strings["header.frame_id"] = frame
    child = spec.child_frame_for(**placeholders)
    if child is not None:
        strings["child_frame_id"] = child
    defaults = {f.path: f.const for f in spec.fields if f.const is not None}
    return FixedEncoder(spec.type, strings=strings, defaults=defaults)
