"""``vbi_monitor``: the reference SHM monitoring node (``ros2 run vbi_ros monitor_node``).

Thin by design: it subscribes (raw) to bridge accelerometers, decodes their samples with the
same CDR decoder the bag reader uses, and feeds :class:`vbi_ros.shm.pipeline.MonitorPipeline`
(the same object ``vbi-ros monitor`` runs over a bag, so the results are the same); each
window's result is published on the harness topics as the bytes ``vbi-ros monitor`` writes.

Windows follow the samples' stamps (sim time: stamp - epoch), not the node's clock, so they
are the same at any real-time factor, from a live sim or a replayed bag, with or without
/clock; ``use_sim_time`` (standard) only stamps /diagnostics.

Parameters: ``sensors`` (accelerometer ids or topic names; default: every
``/vbi/bridge/accel/<id>`` seen within ``discovery_s`` s of the first sample, then fixed),
``temperature_topic`` (a ``sensor_msgs/msg/Temperature`` topic, default none),
``sim_epoch`` (s; -1: the ground truth's, else the contract's 1.0), and every pipeline
parameter of :class:`vbi_ros.shm.config.MonitorConfig` (``window_s``, ``step_s``, ``decimate``,
``br``, ``ordmax``, ``fmin_hz``, ``fmax_hz``, ``freq_tol``, ``mac_min``, ``training_windows``,
``min_presence``, ``false_alarm_rate``, ``alarm_after``, ``clear_after``).

Publishes ``/vbi/shm/modes``, ``/vbi/shm/damage_indicator``, ``/vbi/shm/alarm`` (latched) and
``/diagnostics`` (~1 Hz). Needs the ``[shm]`` extra (pyOMA2).
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile

from vbi_ros.bags.bindings import binding
from vbi_ros.bags.cdr import FixedEncoder, read_strings
from vbi_ros.bags.contract import load_contract
from vbi_ros.ros.interfaces import declare_number, get_message, string_list_parameter
from vbi_ros.ros.process import report_failure, run_node
from vbi_ros.ros.qos import qos_from_dict
from vbi_ros.shm.config import MonitorConfig
from vbi_ros.shm.identify import require_pyoma2
from vbi_ros.shm.messages import Encoder, topics
from vbi_ros.shm.pipeline import MonitorPipeline

NODE_NAME = "vbi_monitor"
ACCEL = binding("accelerometer").topic   # the bridge accelerometers' contract topic
IMU = "sensor_msgs/msg/Imu"
TICK_S = 0.2      # wall s between handing the received samples to the pipeline's worker


class MonitorNode(Node):
    """Accelerometer streams in, harness topics out."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(NODE_NAME, **kwargs)
        require_pyoma2()
        values: dict[str, Any] = {}   # int or float, as the field is
        for f in dataclasses.fields(MonitorConfig):
            default = f.default
            assert isinstance(default, (int, float))   # every setting has a number default
            if f.type == "int":
                self.declare_parameter(f.name, int(default))
                values[f.name] = int(self.get_parameter(f.name).value)
            else:
                values[f.name] = declare_number(self, f.name, float(default))
        self.config = MonitorConfig(**values)
        self.declare_parameter("sensors", Parameter.Type.STRING_ARRAY)
        self.declare_parameter("temperature_topic", "")
        self.discovery_s = declare_number(self, "discovery_s", 2.0,
                                          "wall s after the first sample to find accelerometers")
        self.epoch_param = declare_number(self, "sim_epoch", -1.0,
                                          "s; -1 = the ground truth's, else the contract's")
        contract = load_contract()
        self.spec = contract.topics[ACCEL]
        self.epoch = contract.sim_epoch_default if self.epoch_param < 0 else self.epoch_param
        self.fixed = []
        for name in string_list_parameter(self, "sensors"):
            found = self.spec.match(name)
            sid = found["sensor_id"] if found else name
            self.spec.name_for(sensor_id=sid)      # ConfigError on a bad id
            self.fixed.append(sid)
        self.temperature_topic = str(self.get_parameter("temperature_topic").value)
        self._raw: dict[str, list] = {}            # sensor id -> raw CDR messages
        self._decoders: dict[str, FixedEncoder] = {}
        self._held: dict[str, list] = {}           # decoded (t, v) before the pipeline exists
        self._temps: list = []
        self._subs: dict = {}
        self._first_sample_wall: float | None = None
        self.pipeline: MonitorPipeline | None = None
        self.sensors: list[str] = []
        self.results = 0
        self.last = None
        self.failed: Exception | None = None
        self._last_diag: tuple | None = None
        self.enc: Encoder | None = None           # made with the pipeline
        # identification takes ~1 s a window: it runs on one worker thread, in order, so the
        # executor keeps taking samples off the DDS queues meanwhile
        self._worker = ThreadPoolExecutor(max_workers=1, thread_name_prefix="vbi_monitor")
        outs = topics()
        self.pubs = {k: self.create_publisher(get_message(s.type), s.name,
                                              qos_from_dict(s.qos()))
                     for k, s in outs.items()}
        diag = contract.topics["diagnostics"]
        self.diag_pub = self.create_publisher(DiagnosticArray, diag.name,
                                              qos_from_dict(diag.qos()))
        gt = contract.topics["ground_truth"]
        self.create_subscription(get_message(gt.type), gt.name, self._on_truth,
                                 qos_from_dict(gt.qos()))
        if self.temperature_topic:
            self.create_subscription(get_message("sensor_msgs/msg/Temperature"),
                                     self.temperature_topic, self._on_temperature,
                                     QoSProfile(depth=100))
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(0.5, self._discover, clock=steady)
        self.create_timer(TICK_S, self._tick, clock=steady)
        self.create_timer(1.0, self._diagnostics, clock=steady)
        for sid in self.fixed:
            self._subscribe(sid)
        self._discover()
        self.get_logger().info(
            f"monitoring {', '.join(self.fixed) if self.fixed else 'the bridge accelerometers'}:"
            f" windows of {self.config.window_s:g} s every {self.config.step_s:g} s, training "
            f"{self.config.training_windows} windows")

    # -- input --------------------------------------------------------------------------
    def _subscribe(self, sid: str) -> None:
        topic = self.spec.name_for(sensor_id=sid)
        self._raw[sid] = []
        raw = self._raw[sid]
        self._subs[sid] = self.create_subscription(
            get_message(IMU), topic, raw.append, qos_from_dict(self.spec.qos()), raw=True)

    def _discover(self) -> None:
        if self.fixed or self.pipeline is not None:
            return
        for topic, types in self.get_topic_names_and_types():
            found = self.spec.match(topic)
            if found and types == [IMU] and found["sensor_id"] not in self._subs:
                self._subscribe(found["sensor_id"])
                self.get_logger().info(f"subscribed to {topic}")

    def _on_truth(self, msg) -> None:
        if self.epoch_param >= 0 or self.pipeline is not None:
            return
        try:
            ep = json.loads(msg.data).get("sim_epoch")
            if isinstance(ep, (int, float)):
                self.epoch = float(ep)
        except ValueError:
            pass

    def _on_temperature(self, msg) -> None:
        st = msg.header.stamp
        self._temps.append(((st.sec * 1_000_000_000 + st.nanosec) / 1e9 - self.epoch,
                            float(msg.temperature)))

    def _decode(self, sid: str, datas: list) -> tuple[np.ndarray, np.ndarray]:
        dec = self._decoders.get(sid)
        if dec is None:
            dec = self._decoders[sid] = FixedEncoder(IMU, strings=read_strings(datas[0], IMU))
        fields = dec.decode(np.frombuffer(b"".join(datas), dtype=np.uint8))
        stamp = fields.pop("stamp_ns") / 1e9          # as vbi_ros.bags.reader does
        return stamp - self.epoch, dec.component(fields, "linear_acceleration.z")

    # -- processing ----------------------------------------------------------------------
    def _tick(self) -> None:
        if self.failed is not None:
            return
        batch = {}
        for sid, raw in list(self._raw.items()):
            if raw:
                n = len(raw)               # the executor appends; take what is there now
                batch[sid], raw[:n] = raw[:n], []
        temps, self._temps = self._temps, []
        self._worker.submit(self._work, batch, temps)

    def _work(self, batch: dict, temps: list) -> None:
        if self.failed is not None:
            return
        try:
            self._drain(batch, temps)
        except Exception as exc:  # noqa: BLE001 - reported once; the node exits non-zero
            self.failed = exc

    def close(self) -> None:
        """Let the worker finish what it was given."""
        self._worker.shutdown(wait=True)

    def _drain(self, batch: dict, temps: list) -> None:
        decoded = {sid: self._decode(sid, datas) for sid, datas in batch.items()}
        if self.pipeline is None:
            for sid, d in decoded.items():
                self._held.setdefault(sid, []).append(d)
            if not self._held:
                return
            now = time.monotonic()
            if self._first_sample_wall is None:
                self._first_sample_wall = now
            ready = set(self.fixed) <= set(self._held) if self.fixed else \
                now - self._first_sample_wall >= self.discovery_s
            if not ready:
                return
            self.sensors = list(self.fixed) or sorted(self._held)
            self.pipeline = MonitorPipeline(self.sensors, self.config,
                                            temperature=bool(self.temperature_topic))
            self.enc = Encoder(self.epoch)
            self.get_logger().info(f"pipeline on {', '.join(self.sensors)} "
                                   f"(sim epoch {self.epoch:g} s)")
            decoded = {sid: (np.concatenate([t for t, _ in parts]),
                             np.concatenate([v for _, v in parts]))
                       for sid, parts in self._held.items()}
            self._held = {}
        if temps:
            t, v = zip(*temps)
            self._publish(self.pipeline.push_temperature(np.array(t), np.array(v)))
        for sid in self.sensors:
            if sid in decoded:
                self._publish(self.pipeline.push(sid, *decoded[sid]))

    def _publish(self, results) -> None:
        if not results:
            return
        enc = self.enc
        assert enc is not None   # results come from the pipeline, made with the encoder
        for r in results:
            self.pubs["shm_modes"].publish(enc.modes(r, self.sensors))
            self.pubs["shm_indicator"].publish(enc.indicator(r))
            self.pubs["shm_alarm"].publish(enc.alarm(r))
            self.results += 1
            self.last = r
            self.get_logger().info(
                f"window [{r.t_start:g}, {r.t_end:g}) s: {len(r.modes)} modes, {r.state}, "
                f"T2 {r.indicator:.3g} / {r.threshold:.3g} ({r.wall_s:.2f} s)")

    def _diagnostics(self) -> None:
        p, r = self.pipeline, self.last
        st = DiagnosticStatus(name=f"{NODE_NAME}: pipeline", hardware_id="bridge")
        if self.failed is not None:
            st.level, st.message = DiagnosticStatus.ERROR, f"failed: {self.failed}"
        elif p is None:
            st.level, st.message = DiagnosticStatus.STALE, "waiting for accelerometer samples"
        elif p.problem:
            st.level, st.message = DiagnosticStatus.WARN, p.problem
        elif not p.trained:
            st.level, st.message = DiagnosticStatus.OK, (
                f"training {p.processed}/{self.config.training_windows}")
        else:
            st.level, st.message = DiagnosticStatus.OK, r.state if r else "monitoring"
        vals = {"sensors": ",".join(self.sensors), "windows": str(self.results),
                "skipped_windows": str(len(p.buffer.skipped) if p else 0),
                "tracks_hz": ",".join(f"{t.f_ref:.4f}" for t in p.tracks) if p else "",
                "last_window_end_s": repr(r.t_end) if r else "",
                "identification_s": f"{r.wall_s:.3f}" if r else "",
                "state": r.state if r else ""}
        st.values = [KeyValue(key=k, value=v) for k, v in vals.items()]
        msg = DiagnosticArray(status=[st])
        msg.header.stamp = self.get_clock().now().to_msg()
        # with sim time standing still (before the sim starts, after it ends) the same
        # report would go out again with the same stamp: a recorder logging at sim time
        # would then hold a doubled message, which bag readers reject; send it once
        key = (msg.header.stamp.sec, msg.header.stamp.nanosec, st.level, st.message,
               tuple(vals.items()))
        if key == self._last_diag:
            return
        self._last_diag = key
        self.diag_pub.publish(msg)


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    argparse.ArgumentParser(
        prog="monitor_node",
        description="vbi_ros reference SHM monitor: bridge accelerometers -> modes, damage "
                    "indicator, alarm (docs/shm.md). ROS parameters: --ros-args "
                    "[-p \"sensors:=['span1_accel','span2_accel']\"] [-p window_s:=600] "
                    "[-p step_s:=60] [-p training_windows:=60] [-p false_alarm_rate:=0.01] "
                    "[-p temperature_topic:=/T] ... (every vbi-ros monitor option)",
    ).parse_known_args(rclpy.utilities.remove_ros_args(args=argv))
    return run_node("monitor_node", argv, MonitorNode, _run)


def _run(node: MonitorNode, stopped) -> int:
    from rclpy.experimental import EventsExecutor
    executor = EventsExecutor()
    executor.add_node(node)
    while rclpy.ok() and node.failed is None and not stopped():
        executor.spin_once(timeout_sec=0.1)
    node.close()
    if node.failed is not None:
        return report_failure("monitor_node", node.failed)
    print(f"monitor_node: published {node.results} window results", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
