"""One binding per sensor kind: how a kind of :mod:`vbi_ros.sim.kinds` is published.

A :class:`Binding` names the kind's contract topic (a key of ``msg_schemas/contract.yaml``),
the topic placeholders of one sensor, which message field carries which channel (the
contract's ``primary`` field unless the binding names another field of that topic), and the
constant covariance fields made from the sensor's noise variance. :class:`StreamEncoder
<vbi_ros.bags.streams.StreamEncoder>` writes with it and :func:`read_values` reads with it,
so the writer and every reader follow the contract's fields alike. ``tests/sim/test_kinds.py``
checks that the kinds, the bindings, the scenario's sensor types and the contract agree.

>>> b = binding("strain_gauge")
>>> b.topic, b.paths(load_contract().topics[b.topic])
('bridge_strain', ('vector.x',))
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from vbi_ros.bags.contract import TopicSpec, load_contract
from vbi_ros.sim import kinds

#: a field path that stands for the topic's ``primary`` field in the contract
PRIMARY = None


def quaternion_rpy(roll, pitch, yaw) -> np.ndarray:
    """(N, 4) quaternions x y z w of ``Rz(yaw) Ry(pitch) Rx(roll)`` (rad; REP 103)."""
    cr, sr = np.cos(np.asarray(roll) / 2), np.sin(np.asarray(roll) / 2)
    cp, sp = np.cos(np.asarray(pitch) / 2), np.sin(np.asarray(pitch) / 2)
    cy, sy = np.cos(np.asarray(yaw) / 2), np.sin(np.asarray(yaw) / 2)
    return np.column_stack([sr * cp * cy - cr * sp * sy,
                            cr * sp * cy + sr * cp * sy,
                            cr * cp * sy - sr * sp * cy,
                            cr * cp * cy + sr * sp * sy])


def rpy_quaternion(q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """roll, pitch, yaw (rad) of quaternions (N, 4) x y z w: the inverse of
    :func:`quaternion_rpy` (pitch in [-pi/2, pi/2])."""
    x, y, z, w = np.asarray(q, float).T
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return roll, pitch, yaw


def _diag(var, n: int, first: int = 0) -> np.ndarray:
    """A row-major n x n covariance with ``var`` on the diagonal from index ``first``."""
    cov = np.zeros((n, n))
    for i, v in enumerate(np.atleast_1d(var)):
        cov[first + i, first + i] = float(v)
    return cov.reshape(-1)


def _get(spec: Any, name: str, default=None):
    """A field of a sensor's scenario model or of its resolved-scenario mapping."""
    return spec.get(name, default) if isinstance(spec, dict) else getattr(spec, name, default)


def _axle_number(spec) -> int:
    """Topic number of an axle accelerometer's axle: 1 front, 2 rear (scenario axle + 1)."""
    axle = _get(spec, "axle", 0)
    return (axle if isinstance(axle, int) and not isinstance(axle, bool) else 0) + 1


@dataclass(frozen=True)
class Binding:
    """How sensors of one kind are published.

    Attributes:
        kind: the scenario sensor type (a key of :data:`vbi_ros.sim.kinds.KINDS`).
        topic: the contract topic key.
        placeholders: ``placeholders(sensor_id, vehicle, spec) -> {name: value}`` of the
            topic name (``spec``: the sensor's scenario model, or its resolved mapping).
        fields: per channel of the kind, in order, the message field path carrying it
            (:data:`PRIMARY`: the contract's primary field of the topic); ignored with
            ``encode``.
        covariance: ``covariance(noise_variance (dims,)) -> {field: constant}`` written in
            every message.
        per_channel: one topic per channel (``placeholders`` gets ``channel=``), each
            channel on the primary field (contact forces: one topic per wheel).
        encode: ``encode(measured (N, dims)) -> {field: values}`` when the channels are not
            fields one to one (odometry: a quaternion from roll, pitch, yaw).
        decode: ``decode(series) -> (N, dims)``, the inverse of ``encode``.
        writes: the field paths ``encode`` writes (checked against the contract).
    """

    kind: str
    topic: str
    placeholders: Callable[..., dict]
    fields: tuple = (PRIMARY,)
    covariance: Callable[[np.ndarray], dict] = lambda var: {}
    per_channel: bool = False
    encode: Callable[[np.ndarray], dict] | None = None
    decode: Callable[[Any], np.ndarray] | None = None
    writes: tuple[str, ...] = ()

    def paths(self, spec: TopicSpec) -> tuple[str, ...]:
        """The field path of each channel (``self.fields``, the primary one from the
        contract's topic ``spec``)."""
        out = []
        for path in self.fields:
            if path is PRIMARY:
                if spec.primary is None:
                    raise ValueError(f"contract topic {spec.key} has no primary field")
                path = spec.primary.path
            out.append(path)
        return tuple(out)

    def streams(self, sensor_id: str, vehicle, spec, channels) -> list[tuple[str, dict, int | None]]:
        """``[(stream key, topic placeholders, channel column or None), ...]`` of one sensor:
        one stream, or one per channel (key ``sensor_id/channel``)."""
        if self.per_channel:
            return [(f"{sensor_id}/{c}", self.placeholders(sensor_id, vehicle, spec, channel=c), j)
                    for j, c in enumerate(channels)]
        return [(sensor_id, self.placeholders(sensor_id, vehicle, spec), None)]

    def values(self, spec: TopicSpec, measured: np.ndarray, column: int | None) -> dict:
        """``{field path: values (N,) or (N, n)}`` of one stream's messages."""
        if self.per_channel:
            return {self.paths(spec)[0]: measured[:, column]}
        if self.encode is not None:
            return self.encode(measured)
        return {path: measured[:, i] for i, path in enumerate(self.paths(spec))}


def _bridge(sensor_id, vehicle, spec) -> dict:
    return {"sensor_id": sensor_id}


def _vehicle(sensor_id, vehicle, spec) -> dict:
    return {"vehicle_id": vehicle}


def _axle(sensor_id, vehicle, spec) -> dict:
    return {"vehicle_id": vehicle, "k": _axle_number(spec)}


def _wheel(sensor_id, vehicle, spec, channel) -> dict:
    return {"vehicle_id": vehicle, "wheel": channel}


def _odom_encode(m: np.ndarray) -> dict:
    zeros = np.zeros(len(m))
    return {"pose.pose.position": m[:, 0:3],
            "pose.pose.orientation": quaternion_rpy(m[:, 3], m[:, 4], m[:, 5]),
            "twist.twist.linear": np.column_stack([m[:, 6], zeros, m[:, 7]]),
            "twist.twist.angular": np.column_stack([m[:, 8], m[:, 9], zeros])}


def _odom_decode(ser) -> np.ndarray:
    roll, pitch, yaw = rpy_quaternion(ser["pose.pose.orientation"])
    return np.column_stack([ser["pose.pose.position.x"], ser["pose.pose.position.y"],
                            ser["pose.pose.position.z"], roll, pitch, yaw,
                            ser["twist.twist.linear.x"], ser["twist.twist.linear.z"],
                            ser["twist.twist.angular.x"], ser["twist.twist.angular.y"]])


#: scenario sensor type -> binding (every kind of :data:`vbi_ros.sim.kinds.KINDS`)
BINDINGS: dict[str, Binding] = {b.kind: b for b in (
    # only z is measured: x and y are exactly 0 by definition, so their variance is 0
    Binding("accelerometer", "bridge_accel", _bridge,
            covariance=lambda var: {"linear_acceleration_covariance": _diag([0, 0, var[0]], 3)}),
    Binding("strain_gauge", "bridge_strain", _bridge),
    Binding("displacement", "bridge_displacement", _bridge),
    Binding("temperature", "bridge_temperature", _bridge,
            covariance=lambda var: {"variance": float(var[0])}),
    Binding("body_accelerometer", "vehicle_imu", _vehicle,
            fields=(PRIMARY, "angular_velocity.x", "angular_velocity.y"),
            covariance=lambda var: {"linear_acceleration_covariance": _diag([var[0]] * 3, 3),
                                    "angular_velocity_covariance": _diag(var[1:3], 3)}),
    Binding("axle_accelerometer", "axle_imu", _axle,
            covariance=lambda var: {"linear_acceleration_covariance": _diag([0, 0, var[0]], 3)}),
    Binding("contact_force", "contact", _wheel, per_channel=True),
    Binding("odometry", "vehicle_odom", _vehicle,
            covariance=lambda var: {"pose.covariance": _diag(var[:3], 6)},
            encode=_odom_encode, decode=_odom_decode,
            writes=("pose.pose.position", "pose.pose.orientation", "twist.twist.linear",
                    "twist.twist.angular")),
)}


_unbound = [t for t in kinds.KINDS if t not in BINDINGS]
if _unbound or len(BINDINGS) != len(kinds.KINDS):   # a kind added without its binding
    raise RuntimeError(f"bags/bindings.py: sensor kinds without a binding: {_unbound}; "
                       f"bindings without a kind: {sorted(set(BINDINGS) - set(kinds.KINDS))} "
                       "(docs/DESIGN.md, 'Adding a sensor kind')")


def binding(sensor_type: str) -> Binding:
    """The binding of a scenario sensor type; ValueError naming the known ones."""
    try:
        return BINDINGS[sensor_type]
    except KeyError:
        raise ValueError(f"no binding for sensor type {sensor_type!r}; known: "
                         f"{', '.join(BINDINGS)}") from None


def read_values(data, sensor: dict, spec: dict | None = None):
    """``(t (N,) sim s, values (N, dims), channels)`` of one sensor in a loaded bag
    (:class:`~vbi_ros.bags.reader.BagData`), or None when its topic(s) are not in the bag.

    ``sensor``: its ground-truth entry (``id``, ``type``, ``vehicle``, ``channels``);
    ``spec``: its resolved scenario entry (an axle accelerometer's ``axle``). A type
    without a binding (a newer writer's) gives None."""
    b = BINDINGS.get(str(sensor.get("type")))
    if b is None:
        return None
    topic = load_contract().topics[b.topic]
    fam = data.sensors(b.topic)
    channels = tuple(sensor.get("channels") or ())
    found = []
    for _, ph, _ in b.streams(sensor["id"], sensor.get("vehicle"), spec or {}, channels):
        ser = fam.get("/".join(str(ph[p]) for p in topic.placeholders))
        if ser is None:
            return None
        found.append(ser)
    if not found:
        return None
    ser = found[0]
    if b.per_channel:
        values = np.column_stack([s[b.paths(topic)[0]] for s in found])
    elif b.decode is not None:
        values = b.decode(ser)
        channels = kinds.kind(b.kind).channels or channels
    else:
        values = np.column_stack([ser[p] for p in b.paths(topic)])
    return np.asarray(ser.t, float), np.asarray(values, float), channels


__all__ = ["Binding", "BINDINGS", "PRIMARY", "binding", "read_values", "quaternion_rpy",
           "rpy_quaternion"]
