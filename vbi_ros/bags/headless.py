"""Headless bag writing: a whole simulation straight into a rosbag2/MCAP bag, no DDS.

Log times are the messages' sim stamps (``epoch + t``), as ``ros2 bag record --use-sim-time``
would give; publish times equal them. The bag holds the ground truth as a latched
``/vbi/ground_truth`` message and in its custom data, and the 3-D view on ``/vbi/markers`` at
``output.marker_rate`` (:class:`vbi_ros.bags.markers.MarkerStream`).
"""
from __future__ import annotations

import sys
import time

import numpy as np

from vbi_ros.bags.markers import MarkerStream
from vbi_ros.bags.streams import StreamEncoder
from vbi_ros.bags.writer import BagWriter
from vbi_ros.errors import BagError, ConfigError


def write_bag(sim, path, *, compression: str = "none", chunk_steps: int | None = None,
              progress: bool | None = None, include_clock: bool = True,
              markers: bool = True, marker_scale: float | None = None,
              **writer_options) -> dict:
    """Run ``sim`` to its end, writing every stream to a new bag at ``path``.

    ``markers``: also write ``/vbi/markers``; ``marker_scale``: its deflection exaggeration
    (None or 0: auto, :func:`vbi_ros.sim.scene.auto_scale`). ``chunk_steps``: solver steps
    per batch (None: :func:`batch_steps`; the bag's bytes do not depend on it).
    Returns ``{"path", "messages": {topic: count}, "wall_s", "sim_s"}``. If anything fails
    (or the run is interrupted) exactly what the writer created is removed (its files, the
    bag directory and parents it made; see :meth:`BagWriter.discard`), and a write error says
    so. ``progress``: a progress bar on stderr (default: when stderr is a terminal).
    """
    if sim.scenario.unbounded:
        raise ConfigError("solver.duration is unbounded: a headless run needs an end; give "
                          "one (e.g. --duration 24h, or --set solver.duration=86400)")
    if chunk_steps is None:
        chunk_steps = batch_steps(sim)
    enc = StreamEncoder(sim)
    mk = MarkerStream(sim, marker_scale) if markers else None
    gt = sim.ground_truth()
    writer = BagWriter(path, compression=compression, sim_epoch=sim.epoch, **writer_options)
    ok = False
    try:
        conns = {}
        for s in enc.streams:
            if s.key == "clock" and not include_clock:
                continue
            conns[s.key] = writer.add_topic(s.topic, s.msgtype, offered_qos_profiles=[s.qos])
        mk_conn = None if mk is None else writer.add_topic(
            mk.topic, mk.msgtype, offered_qos_profiles=[mk.qos])
        gt_conn = writer.add_topic(enc.ground_truth_topic, enc.ground_truth_type,
                                   offered_qos_profiles=[enc.ground_truth_qos])
        t0_ns = int(sim.stamp_ns(sim.time))
        writer.write(gt_conn, enc.ground_truth_cdr(gt), t0_ns, t0_ns)
        writer.set_ground_truth(gt)
        show = sys.stderr.isatty() if progress is None else progress
        wall0 = time.monotonic()
        while not sim.done:
            if mk is not None:
                mk.prepare()
            batch = sim.advance(chunk_steps)
            parts = [(conns[s.key], payload, st) for s, st, payload
                     in enc.encode(batch) if s.key in conns]
            if mk is not None:
                parts += _marker_parts(mk_conn, mk.encode_arrays(batch))
            # a damage change: the latched ground truth again, logged when it takes effect
            for t_eff, state_gt in sim.ground_truth_changes():
                ns = int(sim.stamp_ns(t_eff))
                parts.append((gt_conn, np.frombuffer(enc.ground_truth_cdr(state_gt), np.uint8)
                              [None, :], np.array([ns], np.int64)))
            writer.write_merged(parts)
            if show:
                frac = sim.step_count / max(sim.n_steps, 1)
                bar = "#" * int(30 * frac)
                print(f"\r[{bar:<30}] {100 * frac:5.1f}%  sim {sim.time:7.2f} s", end="",
                      file=sys.stderr, flush=True)
        if show:
            print(file=sys.stderr)
        counts = writer.close()
        ok = True
        return {"path": str(path), "messages": counts, "wall_s": time.monotonic() - wall0,
                "sim_s": sim.time}
    except BagError as exc:
        if writer.fail_reason is None:
            raise
        # the writer's own advice (recover the broken file) does not hold: it is removed
        raise BagError(f"{writer.fail_reason}; nothing was kept: the unfinished bag {path} "
                       "was removed") from exc
    finally:
        if not ok:  # an unfinished run is not a bag: leave nothing that could pass for one
            writer.discard()


def batch_steps(sim) -> int:
    """Solver steps per batch of a headless run: 2000, or for a monitoring scenario the
    steps of its E-ratio update period (10 s of sim time: the segments it is cut into
    anyway), so the per-batch costs (filters, encoders, the writer) are paid 5x less often
    on a long run (docs/performance.md, B5)."""
    if getattr(sim.scenario, "monitoring", False):
        from vbi_ros.sim.monitoring import TEMPERATURE_UPDATE_S
        return max(2000, int(round(TEMPERATURE_UPDATE_S / sim.dt)))
    return 2000


def _marker_parts(conn, groups) -> list:
    """write_merged items for marker frames ``[(stamps, (n, size) uint8)]`` in time order:
    one item per payload size (frames of one size in time order), sizes in order of first
    appearance."""
    by_size: dict[int, list] = {}
    for stamps, arr in groups:
        by_size.setdefault(arr.shape[1], []).append((stamps, arr))
    return [(conn, g[0][1], g[0][0]) if len(g) == 1 else
            (conn, np.vstack([a for _, a in g]), np.concatenate([st for st, _ in g]))
            for g in by_size.values()]


__all__ = ["write_bag", "batch_steps"]
