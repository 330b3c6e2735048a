"""``vbi_player``: republish a bag (``ros2 run vbi_ros play DIR`` / ``vbi-ros play DIR``).

Every message goes out with its recorded QoS at its recorded timing scaled by ``--rate``.
With ``--clock HZ`` it publishes /clock at HZ (bag time, as ``ros2 bag play --clock``) and
skips a recorded /clock. It waits for every reliable subscriber to acknowledge before exit.

Before the first message (unless ``--delay S`` says how long to wait instead) it waits until
discovery has settled: every subscriber the ROS graph shows on the bag's topics is matched by
the player's publishers and nothing changed for ``SETTLE_S``, at least ``SETTLE_MIN_S`` after
the start (at most ``SETTLE_MAX_S``), so a subscriber that is already running gets the bag from
its first message. Reliable publishers
never overwrite a sample a subscriber has not acknowledged: the player waits instead
(:mod:`vbi_ros.ros.flow`).
"""
from __future__ import annotations

import argparse
import sys
import time

import rclpy
from rclpy.node import Node
from rosgraph_msgs.msg import Clock

from vbi_ros.bags.playback import CLOCK_TOPIC, add_play_arguments, plan
from vbi_ros.errors import VbiError
from vbi_ros.ros.flow import FlowGate, all_acked, use_fast_heartbeats
from vbi_ros.ros.interfaces import get_message
from vbi_ros.ros.process import report_failure, run_node
from vbi_ros.ros.qos import qos_from_dict

__all__ = ["NODE_NAME", "SETTLE_S", "SETTLE_MIN_S", "SETTLE_MAX_S", "PlayerNode", "play", "main",
           "run"]

NODE_NAME = "vbi_player"
#: discovery has settled when the matched subscribers stayed the same this long (s) ...
SETTLE_S = 1.5
#: ... and at least this long (s) after the player's start: the subscribers already running
#: need a moment to discover it (their side of the match lagged the player's by over 1 s on a
#: loaded machine; a volatile reader drops what was published before its side matched)
SETTLE_MIN_S = 3.0
#: and at most this long (s) is waited for that
SETTLE_MAX_S = 10.0


class PlayerNode(Node):
    def __init__(self, playback, clock_hz: float | None):
        super().__init__(NODE_NAME)
        self.playback = playback
        self.pubs = {name: self.create_publisher(get_message(t.type), name, qos_from_dict(t.qos))
                     for name, t in playback.topics.items()}
        self.gate = FlowGate()
        for name, t in playback.topics.items():
            if str(t.qos.get("reliability")) == "reliable":
                self.gate.add(name, self.pubs[name], int(t.qos.get("depth") or 10))
        self.clock_pub = None
        if clock_hz:
            from rclpy.qos import QoSProfile, ReliabilityPolicy
            self.clock_pub = self.create_publisher(
                Clock, CLOCK_TOPIC, QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT))
        self.clock_period = 1.0 / clock_hz if clock_hz else 0.0   # 0: no clock published

    def publish_clock(self, ns: int) -> None:
        msg = Clock()
        msg.clock.sec, msg.clock.nanosec = divmod(int(ns), 1_000_000_000)
        if self.clock_pub is not None:
            self.clock_pub.publish(msg)

    def subscribers_ready(self, n: int) -> bool:
        return all(p.get_subscription_count() >= n for p in self.pubs.values())

    def matching_state(self) -> tuple:
        """Per topic: (subscriptions the ROS graph shows, subscriptions matched)."""
        return tuple((self.count_subscribers(name), p.get_subscription_count())
                     for name, p in self.pubs.items())

    def settle(self, stopped, settle_s: float = SETTLE_S, min_s: float = SETTLE_MIN_S,
               max_s: float = SETTLE_MAX_S) -> bool:
        """Wait until every subscriber in the graph is matched and the matching stayed the
        same for ``settle_s``, at least ``min_s`` after the start (at most ``max_s``); True
        if it settled."""
        t0 = time.monotonic()
        last, since = None, t0
        while not stopped():
            now = time.monotonic()
            state = (self.matching_state(), len(self.get_node_names_and_namespaces()))
            if state != last:
                last, since = state, now
            matched = all(graph <= have for graph, have in state[0])
            if matched and now - since >= settle_s and now - t0 >= min_s:
                return True
            if now - t0 >= max_s:
                return matched
            time.sleep(0.02)
        return False

    def drained(self, timeout_s: float = 10.0) -> bool:
        """Every subscriber acknowledged what was played (waits at most ``timeout_s`` in all)."""
        return all_acked(self.pubs.values(), timeout_s)


def play(node: PlayerNode, rate: float, stop) -> int:
    """Publish the plan once; returns the number of messages sent."""
    pb = node.playback
    wall0 = time.monotonic()
    next_clock = 0.0
    sent = 0
    for log_ns, topic, data in pb.messages:
        due = pb.wall_offset(log_ns, rate)
        while True:
            if stop():
                return sent
            now = time.monotonic() - wall0
            if node.clock_pub is not None and now >= next_clock:
                node.publish_clock(pb.bag_time(now, rate))
                next_clock += node.clock_period
            if now >= due:
                break
            wait = due - now
            if node.clock_pub is not None:
                wait = min(wait, max(0.0, next_clock - now))
            time.sleep(min(wait, 0.05))
        while node.gate.full(topic) and not node.gate.wait_key(topic, 0.05):
            if stop():   # flow control: a subscriber has not acknowledged: hold, do not drop
                return sent
        node.pubs[topic].publish(data)
        node.gate.sent(topic)
        sent += 1
    if node.clock_pub is not None:
        node.publish_clock(pb.end_ns)
    return sent


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = argparse.ArgumentParser(prog="play", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    add_play_arguments(parser)
    args = parser.parse_args(rclpy.utilities.remove_ros_args(args=argv))
    return run(args, ros_args=argv, prog="play")


def run(args, ros_args=(), prog: str = "play") -> int:
    """Play with parsed arguments (see :func:`vbi_ros.bags.playback.add_play_arguments`)."""
    if not (args.rate > 0):
        print(f"{prog}: error: --rate must be > 0, got {args.rate:g}", file=sys.stderr)
        return 2
    if args.delay is not None and not (0 <= args.delay <= 1e6):
        print(f"{prog}: error: --delay must be between 0 and 1e6 s, got {args.delay:g}",
              file=sys.stderr)
        return 2
    if args.clock is not None and not args.clock > 0:
        print(f"{prog}: error: --clock must be > 0 Hz, got {args.clock:g}", file=sys.stderr)
        return 2
    try:
        playback = plan(args.bag, skip_clock=args.clock is not None, topics=args.topics)
    except (VbiError, OSError) as exc:   # anything else is a bug: it propagates
        return report_failure(prog, exc)

    def body(node: PlayerNode, stopped) -> int:
        if args.wait_for_subscribers > 0:
            end = time.monotonic() + 30.0
            while not node.subscribers_ready(args.wait_for_subscribers) and not stopped():
                if time.monotonic() > end:
                    print(f"{prog}: error: fewer than {args.wait_for_subscribers} subscribers "
                          "after 30 s", file=sys.stderr)
                    return 3
                time.sleep(0.05)
        if args.delay is None:
            node.settle(stopped)
        else:
            time.sleep(max(0.0, args.delay))
        total = 0
        while not stopped():
            total += play(node, args.rate, stopped)
            if not args.loop:
                break
        node.drained()
        print(f"{prog}: published {total} messages from {args.bag}", file=sys.stderr)
        return 0

    use_fast_heartbeats()
    return run_node(prog, ros_args, lambda: PlayerNode(playback, args.clock), body)


if __name__ == "__main__":
    sys.exit(main())
