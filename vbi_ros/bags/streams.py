"""A simulation's sensors as contract topics, and their samples as CDR messages.

:class:`StreamEncoder` maps every sensor of a :class:`~vbi_ros.sim.simulation.Simulation` to
its topic(s) in ``msg_schemas/contract.yaml``, as its kind's binding says
(:mod:`vbi_ros.bags.bindings`: topic, fields, covariance), and encodes a
:class:`~vbi_ros.sim.simulation.Batch` with the bulk encoders of :mod:`vbi_ros.bags.cdr`. The live sim node publishes these bytes and
the headless path writes them, so both carry identical message data.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vbi_ros.bags.bindings import Binding, binding, quaternion_rpy
from vbi_ros.bags.cdr import FixedEncoder, encode_string
from vbi_ros.bags.contract import TopicSpec, load_contract
from vbi_ros.errors import ConfigError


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
    wheel_index: int | None = None      # the sensor's channel of a per-channel stream
    binding: Binding | None = None      # how the sensor's channels become message fields
    spec: TopicSpec | None = None       # the contract topic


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
        if getattr(sim, "streaming", False):
            tt = topics["ground_truth_traffic"]
            self.streams.append(Stream("ground_truth_traffic", tt.name, tt.type, tt.qos(),
                                       tt.rate_hz, None))   # JSON text: encode_string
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
        b = binding(info.type)
        spec = self.contract.topics[b.topic]
        defaults = b.covariance(info.noise_variance)
        for key, ph, column in b.streams(info.id, info.vehicle, info.spec, info.channels):
            self.streams.append(Stream(key, spec.name_for(**ph), spec.type, spec.qos(info.rate),
                                       info.rate, _encoder(spec, ph, defaults), info.id,
                                       info.type, column, b, spec))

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
        traffic = getattr(batch, "traffic", None)
        if traffic and "ground_truth_traffic" in self.by_key:
            import json
            s = self.by_key["ground_truth_traffic"]
            st = self.sim.stamp_ns(np.array([r["t_entry_s"] for r in traffic]))
            texts = [encode_string(json.dumps(r)) for r in traffic]
            width = max(len(x) for x in texts)
            if all(len(x) == width for x in texts):
                out.append((s, st, np.frombuffer(b"".join(texts), np.uint8).reshape(len(texts), -1)))
            else:       # payloads of different sizes: one item each
                for k, x in enumerate(texts):
                    out.append((s, st[k:k + 1], np.frombuffer(x, np.uint8)[None, :]))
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
        assert s.binding is not None and s.spec is not None   # a sensor stream has both
        return s.encoder.encode(st, **s.binding.values(s.spec, m, s.wheel_index))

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


__all__ = ["StreamEncoder", "Stream", "quaternion_rpy"]
