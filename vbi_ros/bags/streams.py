"""A simulation's sensors as contract topics, and their samples as CDR messages.

:class:`StreamEncoder` maps every sensor of a :class:`~vbi_ros.sim.simulation.Simulation` to
its topic(s) in ``msg_schemas/contract.yaml`` and encodes a :class:`~vbi_ros.sim.simulation.Batch`
with the bulk encoders of :mod:`vbi_ros.bags.cdr`. The live sim node publishes these bytes and
the headless path writes them, so both carry identical message data.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vbi_ros.bags.cdr import FixedEncoder, encode_string
from vbi_ros.bags.contract import load_contract
from vbi_ros.errors import ConfigError

#: scenario sensor type -> contract topic key
SENSOR_TOPIC = {
    "accelerometer": "bridge_accel",
    "strain_gauge": "bridge_strain",
    "displacement": "bridge_displacement",
    "body_accelerometer": "vehicle_imu",
    "axle_accelerometer": "axle_imu",
    "contact_force": "contact",
    "odometry": "vehicle_odom",
}


@dataclass
class Stream:
    """One concrete topic fed by (one channel group of) a sensor."""

    key: str              # unique: sensor id, "sensor_id/wheel", or "clock"
    topic: str
    msgtype: str
    qos: dict             # rosbag2 offered-QoS dict (string enums)
    rate_hz: float
    encoder: FixedEncoder
    sensor_id: str | None = None
    sensor_type: str | None = None
    wheel_index: int | None = None


def quaternion_rpy(roll, pitch, yaw) -> np.ndarray:
    """(N, 4) quaternions x y z w of ``Rz(yaw) Ry(pitch) Rx(roll)`` (rad; REP 103)."""
    cr, sr = np.cos(np.asarray(roll) / 2), np.sin(np.asarray(roll) / 2)
    cp, sp = np.cos(np.asarray(pitch) / 2), np.sin(np.asarray(pitch) / 2)
    cy, sy = np.cos(np.asarray(yaw) / 2), np.sin(np.asarray(yaw) / 2)
    return np.column_stack([sr * cp * cy - cr * sp * sy,
                            cr * sp * cy + sr * cp * sy,
                            cr * cp * sy - sr * sp * cy,
                            cr * cp * cy + sr * sp * sy])


def _diag(var, n: int, first: int = 0) -> np.ndarray:
    """A row-major n x n covariance with ``var`` on the diagonal from index ``first``."""
    cov = np.zeros((n, n))
    for i, v in enumerate(np.atleast_1d(var)):
        cov[first + i, first + i] = float(v)
    return cov.reshape(-1)


class StreamEncoder:
    """Topics of a simulation and the encoding of its batches."""

    def __init__(self, sim):
        self.contract = load_contract()
        self.sim = sim
        self.epoch = sim.epoch
        self.streams: list[Stream] = []
        topics = self.contract.topics
        self.clock_topic = topics["clock"].name
        clk = topics["clock"]
        self.streams.append(Stream("clock", clk.name, clk.type, clk.qos(),
                         sim.scenario.output.clock_rate, FixedEncoder(clk.type)))
        for info in sim.sensors:
            self._add_sensor(info)
        if getattr(sim, "_has_truth_stream", False) and sim.scenario.monitoring:
            ts = topics["ground_truth_state"]
            rate = float(sim.scenario.truth_rate)
            self.streams.append(Stream("ground_truth_state", ts.name, ts.type, ts.qos(rate),
                                       rate, _encoder(ts, {}, {})))
        gt = topics["ground_truth"]
        self.ground_truth_topic, self.ground_truth_type, self.ground_truth_qos = \
            gt.name, gt.type, gt.qos()
        diag = topics["diagnostics"]
        self.diagnostics_topic, self.diagnostics_type, self.diagnostics_qos = \
            diag.name, diag.type, diag.qos()
        seen: dict[str, str] = {}
        for s in self.streams:
            if s.topic in seen:
                raise ConfigError(f"sensors {seen[s.topic]} and {s.key} would both publish "
                                  f"{s.topic}; one sensor of that kind per vehicle (or axle)")
            seen[s.topic] = s.key
        self.by_key = {s.key: s for s in self.streams}

    def _add_sensor(self, info) -> None:
        spec = self.contract.topics[SENSOR_TOPIC[info.type]]
        var = info.noise_variance
        if info.type in ("accelerometer", "strain_gauge", "displacement"):
            ph = {"sensor_id": info.id}
            defaults = {}
            if info.type == "accelerometer":
                defaults["linear_acceleration_covariance"] = _diag([var[0]] * 3, 3)
        elif info.type == "contact_force":
            for j, wheel in enumerate(info.wheel_names):
                ph = {"vehicle_id": info.vehicle, "wheel": wheel}
                enc = _encoder(spec, ph, {})
                self.streams.append(Stream(f"{info.id}/{wheel}", spec.name_for(**ph), spec.type,
                                 spec.qos(info.rate), info.rate, enc, info.id, info.type, j))
            return
        elif info.type == "body_accelerometer":
            ph = {"vehicle_id": info.vehicle}
            defaults = {"linear_acceleration_covariance": _diag([var[0]] * 3, 3),
                        "angular_velocity_covariance": _diag(var[1:3], 3)}
        elif info.type == "axle_accelerometer":
            ph = {"vehicle_id": info.vehicle, "k": int(info.spec.axle) + 1}
            defaults = {"linear_acceleration_covariance": _diag([0, 0, var[0]], 3)}
        elif info.type == "odometry":
            ph = {"vehicle_id": info.vehicle}
            defaults = {"pose.covariance": _diag(var[:3], 6)}
        else:  # pragma: no cover
            raise ConfigError(f"sensor {info.id}: no topic for type {info.type}")
        enc = _encoder(spec, ph, defaults)
        self.streams.append(Stream(info.id, spec.name_for(**ph), spec.type, spec.qos(info.rate),
                         info.rate, enc, info.id, info.type))

    # -- encoding ------------------------------------------------------------------------
    def encode(self, batch) -> list[tuple[Stream, np.ndarray, np.ndarray]]:
        """``[(stream, stamps_ns (N,), payloads (N, size) uint8), ...]`` for one batch."""
        out = []
        clk = self.by_key["clock"]
        if len(batch.clock_t):
            st = self.sim.stamp_ns(batch.clock_t)
            out.append((clk, st, clk.encoder.encode(st)))
        truth = getattr(batch, "truth", None)
        if truth is not None and len(truth.t) and "ground_truth_state" in self.by_key:
            s = self.by_key["ground_truth_state"]
            st = self.sim.stamp_ns(truth.t)
            out.append((s, st, s.encoder.encode(st, **{"vector.x": truth.measured[:, 0],
                                                       "vector.y": truth.measured[:, 1],
                                                       "vector.z": truth.measured[:, 2]})))
        for s in self.streams:
            if s.sensor_id is None:
                continue
            samples = batch.sensors[s.sensor_id]
            if not len(samples.t):
                continue
            st = self.sim.stamp_ns(samples.t)
            out.append((s, st, self._payloads(s, st, samples.measured)))
        return out

    def _payloads(self, s: Stream, st, m) -> np.ndarray:
        enc = s.encoder
        kind = s.sensor_type
        if kind == "accelerometer":
            return enc.encode(st, **{"linear_acceleration.z": m[:, 0]})
        if kind == "strain_gauge":
            return enc.encode(st, **{"vector.x": m[:, 0]})
        if kind == "displacement":
            return enc.encode(st, **{"point.z": m[:, 0]})
        if kind == "body_accelerometer":
            return enc.encode(st, **{"linear_acceleration.z": m[:, 0],
                                     "angular_velocity.x": m[:, 1],
                                     "angular_velocity.y": m[:, 2]})
        if kind == "axle_accelerometer":
            return enc.encode(st, **{"linear_acceleration.z": m[:, 0]})
        if kind == "contact_force":
            return enc.encode(st, **{"wrench.force.z": m[:, s.wheel_index]})
        if kind == "odometry":
            zeros = np.zeros(len(st))
            return enc.encode(st, **{
                "pose.pose.position": m[:, 0:3],
                "pose.pose.orientation": quaternion_rpy(m[:, 3], m[:, 4], m[:, 5]),
                "twist.twist.linear": np.column_stack([m[:, 6], zeros, m[:, 7]]),
                "twist.twist.angular": np.column_stack([m[:, 8], m[:, 9], zeros])})
        raise ConfigError(f"stream {s.key}: cannot encode sensor type {kind}")  # pragma: no cover

    def encode_merged(self, batch):
        """Yield ``(stream key, bytes)`` for every message of ``batch`` in stamp order; at
        equal stamps /clock comes first, then streams in topic order (stable)."""
        parts = self.encode(batch)
        if not parts:
            return
        stamps = np.concatenate([st for _, st, _ in parts])
        which = np.concatenate([np.full(len(st), i) for i, (_, st, _) in enumerate(parts)])
        row = np.concatenate([np.arange(len(st)) for _, st, _ in parts])
        for k in np.argsort(stamps, kind="stable"):
            s, _, payload = parts[which[k]]
            yield s.key, payload[row[k]].tobytes()

    def ground_truth_cdr(self, ground_truth: dict) -> bytes:
        import json
        return encode_string(json.dumps(ground_truth))


def _encoder(spec, placeholders: dict, defaults: dict) -> FixedEncoder:
    strings = {}
    frame = spec.frame_for(**placeholders)
    if frame is not None:
        strings["header.frame_id"] = frame
    child = spec.child_frame_for(**placeholders)
    if child is not None:
        strings["child_frame_id"] = child
    consts = {f.path: f.const for f in spec.fields if f.const is not None}
    consts.update(defaults)
    return FixedEncoder(spec.type, strings=strings, defaults=consts)


__all__ = ["StreamEncoder", "Stream", "SENSOR_TOPIC", "quaternion_rpy"]
