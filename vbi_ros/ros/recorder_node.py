"""``vbi_recorder``: records topics to a rosbag2 (MCAP) bag (``ros2 run vbi_ros recorder_node``).

Raw (serialized) subscriptions on an EventsExecutor; QoS adapted to the publishers as rosbag2
does (reliable only if every publisher is reliable, transient-local only if every publisher
is; a reliable subscription keeps all samples, so nothing the publisher delivered is dropped
on this side); messages go straight to :class:`vbi_ros.bags.writer.BagWriter`. SIGINT/SIGTERM
first write everything already delivered (until nothing arrived for 0.5 s, at most 60 s: a
slow recorder may hold a backlog the publisher has long been told was received), then
finalize the bag (metadata.yaml). After a SIGKILL, ``vbi-ros bag recover DIR`` rebuilds it.

Losses are never silent: DDS's "message lost" events are counted per topic, and the sim
node's ``/diagnostics`` status ``vbi_sim: published`` (messages sent per topic) is compared
with what was written. Both go to the bag (custom data ``vbi_ros.recording``: JSON with
``lost``, ``published``, ``recorded``), to ``vbi-ros bag info`` and to the closing report.

Parameters: ``output`` (bag directory to create, required), ``topics`` (list; default: the
contract's topics), ``regex`` (record topics matching it, in addition), ``all`` (record every
topic), ``compression`` (none | zstd_fast | zstd_small), ``max_bag_size`` (bytes, 0 = no
split), ``max_bag_duration`` (s, 0 = no split), ``discovery_period`` (s), and the standard
``use_sim_time`` (log times then follow /clock, as ``ros2 bag record --use-sim-time``).
"""
from __future__ import annotations

import argparse
import json
import re
import sys
import threading
from typing import Any

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.clock import Clock, ClockType
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rclpy.subscription import Subscription

from vbi_ros.bags.contract import load_contract
from vbi_ros.bags.integrity import RECORDING_KEY
from vbi_ros.bags.writer import BagWriter
from vbi_ros.errors import VbiError
from vbi_ros.ros.interfaces import declare_number, get_message, string_list_parameter
from vbi_ros.ros.process import report_failure, run_node
from vbi_ros.ros.qos import qos_to_dict

NODE_NAME = "vbi_recorder"
#: on SIGINT/SIGTERM, keep writing what already arrived until nothing came for this long (s)
DRAIN_QUIET_S = 0.5
#: ... but at most this long (s) (a second signal does not shorten it; SIGKILL does)
DRAIN_MAX_S = 60.0
#: ... or this long (s) while publishers are still running (stopping mid-run)
DRAIN_LIVE_S = 2.0
DIAGNOSTICS_TOPIC = "/diagnostics"
#: the sim node's status of per-topic published counts (vbi_ros.ros.sim_node.PUBLISHED_STATUS)
PUBLISHED_STATUS = "vbi_sim: published"


def adapted_qos(offered: list[QoSProfile], depth: int = 1000) -> QoSProfile:
    """rosbag2's rule: reliable iff all publishers are, transient-local iff all are.

    A reliable subscription keeps all samples (KEEP_ALL): a sample the publisher delivered is
    then never replaced in this reader's queue before the recorder took it, and the reader
    acknowledges only what it stored, so the publisher's flow control covers the whole path.
    Best effort keeps the last ``depth``."""
    reliable = bool(offered) and all(q.reliability == ReliabilityPolicy.RELIABLE for q in offered)
    latched = bool(offered) and all(q.durability == DurabilityPolicy.TRANSIENT_LOCAL
                                    for q in offered)
    return QoSProfile(
        history=HistoryPolicy.KEEP_ALL if reliable else HistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


class RecorderNode(Node):
    """Subscribes (raw) to the selected topics as they appear and writes every message."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(NODE_NAME, **kwargs)
        self.declare_parameter("output", "")
        self.declare_parameter("topics", Parameter.Type.STRING_ARRAY)
        self.declare_parameter("regex", "")
        self.declare_parameter("all", False)
        self.declare_parameter("compression", "none")
        self.declare_parameter("max_bag_size", 0)
        max_bag_duration = declare_number(self, "max_bag_duration", 0.0,
                                          "s of messages per file before a split (0 = none)")
        self.discovery_period = declare_number(self, "discovery_period", 0.1,
                                               "s between looks for new topics")
        if not self.discovery_period > 0:
            raise VbiError(f"parameter 'discovery_period' must be > 0 s, got "
                           f"{self.discovery_period:g}")
        p = self.get_parameter
        output = str(p("output").value)
        if not output:
            raise VbiError("parameter 'output' (the bag directory to create) is required")
        contract = load_contract()
        self.topics = set(string_list_parameter(self, "topics"))
        self.patterns = [contract.topic_regex()] if not self.topics else []
        if p("regex").value:
            try:
                self.patterns.append(re.compile(str(p("regex").value)))
            except re.error as exc:
                raise VbiError(f"parameter 'regex': {exc}") from None
        self.record_all = bool(p("all").value)
        self.writer = BagWriter(output, compression=str(p("compression").value),
                                max_bag_size=int(p("max_bag_size").value),
                                max_bag_duration=max_bag_duration)
        self.counts: dict[str, int] = {}
        self.dds_lost: dict[str, int] = {}        # "message lost" events per topic
        self.published: dict[str, int] = {}       # the sim node's own counts (/diagnostics)
        self.published_final = False              # its counts at the end of its run came
        self._reliable: set[str] = set()
        self._pending: list = []  # (conn, topic, data) received before the first /clock
        self._subs: dict[str, Subscription | None] = {}   # None: seen, not recorded
        self._lock = threading.Lock()
        self.failed: Exception | None = None
        # discovery runs on the steady clock: with use_sim_time, ROS time stands still until
        # /clock arrives, and the sim may wait for this recorder before it publishes /clock
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(self.discovery_period, self._discover, clock=steady)
        # hand the open chunk to the OS every second: after a SIGKILL, `vbi-ros bag recover`
        # then keeps all but the last second even of a low-rate recording
        self.create_timer(1.0, self._flush, clock=steady)
        self._discover()
        self.get_logger().info(f"recording to {output}")

    def _flush(self) -> None:
        try:
            self.writer.flush()
        except Exception as exc:  # noqa: BLE001 - reported once; node exits non-zero
            if self.failed is None:
                self.failed = exc

    def _wanted(self, topic: str) -> bool:
        if topic in self.topics or self.record_all:
            return True
        return any(pat.fullmatch(topic) for pat in self.patterns)

    def _discover(self) -> None:
        for topic, types in self.get_topic_names_and_types():
            if topic in self._subs or not self._wanted(topic) or len(types) != 1:
                continue
            infos = self.get_publishers_info_by_topic(topic)
            if not infos:
                continue
            offered = [i.qos_profile for i in infos]
            msgtype = types[0]
            try:
                conn = self.writer.add_topic(topic, msgtype,
                                             offered_qos_profiles=[qos_to_dict(q) for q in offered])
            except VbiError as exc:
                self.get_logger().error(f"{topic}: cannot record: {exc}")
                self._subs[topic] = None
                continue
            msg_class = _msg_class(msgtype)
            self.counts[topic] = 0
            qos = adapted_qos(offered)
            if qos.reliability == ReliabilityPolicy.RELIABLE:
                self._reliable.add(topic)
            self._subs[topic] = self.create_subscription(
                msg_class, topic, self._make_callback(topic, conn), qos,
                raw=True, event_callbacks=SubscriptionEventCallbacks(
                    message_lost=self._make_lost_callback(topic)))
            self.get_logger().info(f"subscribed to {topic} [{msgtype}]")

    def _make_lost_callback(self, topic: str):
        def on_lost(event) -> None:
            n = int(event.total_count_change)
            if n > 0:
                self.dds_lost[topic] = self.dds_lost.get(topic, 0) + n
                self.get_logger().error(f"{topic}: {n} message(s) lost in transport "
                                        f"({self.dds_lost[topic]} so far)")
        return on_lost

    def _on_diagnostics(self, data: bytes) -> None:
        """Keep the sim node's per-topic published counts (largest seen per topic)."""
        try:
            msg = deserialize_message(data, DiagnosticArray)
        except Exception:  # noqa: BLE001 - a foreign /diagnostics message: not ours to check
            return
        for st in msg.status:
            if st.name == PUBLISHED_STATUS:
                if st.message == "final":
                    self.published_final = True
                for kv in st.values:
                    try:
                        n = int(kv.value)
                    except ValueError:
                        continue
                    self.published[kv.key] = max(n, self.published.get(kv.key, 0))

    def loss_report(self) -> dict:
        """``{"lost": {topic: n}, "published": {...}, "recorded": {...}, "dds_lost": {...},
        "verified": bool}`` for the topics the sim node reported or DDS flagged (``lost``
        only where > 0). ``verified``: the sim's counts at the end of its run arrived, so
        ``lost`` is complete; otherwise losses after its last report cannot be seen.
        Best-effort topics (/clock) lose by contract: their DDS losses are in ``dds_lost``
        only."""
        lost = {}
        for topic, n in self.published.items():
            if topic in self.counts or self._wanted(topic):
                missing = n - self.counts.get(topic, 0)
                if missing > 0:
                    lost[topic] = missing
        for topic, n in self.dds_lost.items():
            if topic in self._reliable:
                lost[topic] = max(lost.get(topic, 0), n)
        return {"lost": lost, "verified": self.published_final,
                "published": {t: n for t, n in self.published.items()
                              if t in self.counts or self._wanted(t)},
                "recorded": dict(self.counts), "dds_lost": dict(self.dds_lost)}

    def _make_callback(self, topic: str, conn):
        clock = self.get_clock()
        counts = self.counts
        write = self.writer.write
        diagnostics = topic == DIAGNOSTICS_TOPIC

        pending = self._pending

        def callback(data: bytes) -> None:
            if diagnostics:
                self._on_diagnostics(data)
            # EventsExecutor passes no MessageInfo, so publish time = receive time here.
            recv = clock.now().nanoseconds
            if recv == 0:
                # use_sim_time before the first /clock (e.g. the latched ground truth): keep it
                # and write it at the first valid time, so the bag does not start at 0
                pending.append((conn, topic, data))
                return
            try:
                while pending:
                    c, tp, d = pending.pop(0)
                    write(c, d, recv, recv)
                    counts[tp] += 1
                write(conn, data, recv, recv)
            except Exception as exc:  # noqa: BLE001 - reported once; node exits non-zero
                if self.failed is None:
                    self.failed = exc
                return
            counts[topic] += 1

        return callback

    def close(self) -> dict[str, int]:
        for conn, topic, data in self._pending:  # no /clock ever came: write them at 0
            self.writer.write(conn, data, 0, 0)
            self.counts[topic] += 1
        self._pending.clear()
        report = self.loss_report()
        if report["published"] or report["lost"]:
            self.writer.set_custom_data(RECORDING_KEY, json.dumps(report, sort_keys=True))
        self.writer.close()
        return dict(self.counts)


def _msg_class(msgtype: str):
    return get_message(msgtype)


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    argparse.ArgumentParser(
        prog="recorder_node",
        description="vbi_ros recorder: topics to a rosbag2 MCAP bag. ROS parameters: "
                    "--ros-args -p output:=DIR [-p \"topics:=['/a','/b']\"] [-p regex:=RE] "
                    "[-p all:=true] [-p compression:=zstd_fast] [-p max_bag_size:=BYTES] "
                    "[-p max_bag_duration:=S] [-p use_sim_time:=true]",
    ).parse_known_args(rclpy.utilities.remove_ros_args(args=argv))
    return run_node("recorder_node", argv, RecorderNode, _run)


def _drain(node: RecorderNode, executor, quiet_s: float = DRAIN_QUIET_S,
           max_s: float = DRAIN_MAX_S, live_s: float = DRAIN_LIVE_S) -> None:
    """After a stop request, write what DDS already delivered (and acknowledged: the
    publisher may have moved on) until nothing arrived for ``quiet_s``, at most ``max_s``
    -- or ``live_s`` while publishers are still there (a running sim never goes quiet)."""
    import time
    t0 = time.monotonic()
    last_total, last_change = -1, t0
    while rclpy.ok() and node.failed is None:
        executor.spin_once(timeout_sec=0.05)
        now = time.monotonic()
        total = sum(node.counts.values()) + len(node._pending)
        if total != last_total:
            last_total, last_change = total, now
        if now - last_change >= quiet_s:
            return
        live = any(sub is not None and sub.get_publisher_count() > 0
                   for sub in node._subs.values())
        if live and now - t0 >= live_s:
            return
        if now - t0 >= max_s:
            print(f"recorder_node: warning: still receiving {max_s:g} s after the stop "
                  "request; closing the bag (the loss check below says what is missing)",
                  file=sys.stderr)
            return


def _run(node: RecorderNode, stopped) -> int:
    from rclpy.experimental import EventsExecutor
    executor = EventsExecutor()
    executor.add_node(node)
    while rclpy.ok() and node.failed is None and not stopped():
        executor.spin_once(timeout_sec=0.1)
    if node.failed is None:
        _drain(node, executor)
    counts = node.close()
    total = sum(counts.values())
    print(f"recorder_node: wrote {total} messages on {len(counts)} topics to "
          f"{node.writer.path}", file=sys.stderr)
    for topic in sorted(counts):
        print(f"  {counts[topic]:>8d}  {topic}", file=sys.stderr)
    report = node.loss_report()
    lost = report["lost"]
    if lost:
        print(f"recorder_node: warning: {sum(lost.values())} messages LOST on {len(lost)} "
              f"topic(s) (published by the sim or flagged by DDS but not recorded): "
              + ", ".join(f"{t} {n}" for t, n in sorted(lost.items())), file=sys.stderr)
    elif report["published"] and report["verified"]:
        print("recorder_node: complete: every message the sim node published on the recorded "
              "topics is in the bag", file=sys.stderr)
    elif report["published"]:
        print("recorder_node: warning: the sim node's final message counts did not arrive; "
              "completeness not verified", file=sys.stderr)
    if node.failed is not None:   # a full disk is the user's; anything else a bug
        return report_failure("recorder_node", node.failed)
    return 0


if __name__ == "__main__":
    sys.exit(main())
