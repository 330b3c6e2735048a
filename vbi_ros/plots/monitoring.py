"""The long-term monitoring figure of a bag (issue 15): structure temperature, the first
natural frequency from the ground truth (its damage state times sqrt(E(T)/E_ref)), traffic
count per hour and an accelerometer's RMS per 10 min, against clock time, damage onset marked.

Everything comes from the bag alone: ``/vbi/ground_truth/state`` (damage state, T, E ratio),
the re-published ``/vbi/ground_truth`` (each state's frequencies), ``/vbi/ground_truth/traffic``
and a bridge accelerometer (``/vbi/bridge/accel/<id>``).
"""
from __future__ import annotations

import json

import numpy as np

from vbi_ros.errors import ConfigError
from vbi_ros.plots.style import new_figure, save, style

STATE = "/vbi/ground_truth/state"
TRUTH = "/vbi/ground_truth"
TRAFFIC = "/vbi/ground_truth/traffic"


def has_monitoring(bag) -> bool:
    """True if the bag holds the monitoring ground-truth state stream."""
    return STATE in bag.topics and len(bag.topics[STATE]) > 0


def _pick_accel(path, accels: dict, accel_id: str | None) -> str:
    """The accelerometer id of the RMS panel: ``accel_id``, default the middle one by id.

    Raises:
        ConfigError: no bridge accelerometer, or ``accel_id`` not among them.
    """
    if not accels:
        raise ConfigError(f"{path}: no bridge accelerometer topic")
    aid = accel_id if accel_id is not None else sorted(accels)[len(accels) // 2]
    if aid not in accels:
        raise ConfigError(f"accelerometer {aid!r} not in the bag ({', '.join(sorted(accels))})")
    return aid


def monitoring_series(bag, accel_id: str | None = None, rms_window: float = 600.0) -> dict:
    """The figure's data (clock hours; SI): ``state_h``, ``temperature``, ``f1_hz``,
    ``traffic_h`` (hour bin starts), ``traffic_count``, ``rms_h``, ``rms`` (m/s^2),
    ``onset_h`` (first damaged state, or None), ``accel_id``."""
    if not has_monitoring(bag):
        raise ConfigError(f"{bag.path}: no {STATE} (not a monitoring run: it needs an "
                          "environment or damage section)")
    gts = [json.loads(m) for m in bag.topics[TRUTH].messages]
    f1 = {int(g.get("damage_state", 0)): float(g["frequencies_damaged_hz"][0]) for g in gts}
    start_h = float(gts[0].get("start_hour", 0.0))
    st = bag.topics[STATE]
    v = st.fields["vector"]
    idx = np.rint(v[:, 0]).astype(int)
    out = {"state_h": start_h + st.t / 3600.0, "temperature": v[:, 1],
           "f1_hz": np.array([f1.get(int(k), np.nan) for k in idx]) * np.sqrt(v[:, 2])}
    onset = next((g["t_effective_s"] for g in gts if g.get("damaged")), None)
    out["onset_h"] = None if onset is None else start_h + float(onset) / 3600.0
    t_end = float(st.t[-1]) if len(st) else 0.0
    edges = np.arange(0.0, t_end, 3600.0)
    edges = np.append(edges, t_end) if t_end > edges[-1] else edges
    if TRAFFIC in bag.topics:
        t_in = np.array([json.loads(m)["t_entry_s"] for m in bag.topics[TRAFFIC].messages])
        count = np.histogram(t_in, bins=edges)[0]
    else:
        count = np.zeros(len(edges) - 1, int)
    # vehicles per hour of each bin (the last one may be shorter than an hour)
    out["traffic_count"] = count / (np.diff(edges) / 3600.0)
    out["traffic_h"] = start_h + edges[:-1] / 3600.0
    out["traffic_width_h"] = np.diff(edges) / 3600.0
    accels = bag.sensors("bridge_accel")
    aid = _pick_accel(bag.path, accels, accel_id)
    a = accels[aid]
    k = np.floor(a.t / rms_window).astype(int)
    n = np.bincount(k)
    s2 = np.bincount(k, a.value ** 2)
    s1 = np.bincount(k, a.value)
    ok = n > 1
    out["rms_h"] = start_h + (np.flatnonzero(ok) + 0.5) * rms_window / 3600.0
    out["rms"] = np.sqrt(np.maximum(s2[ok] / n[ok] - (s1[ok] / n[ok]) ** 2, 0.0))
    out["accel_id"] = aid
    return out


def plot_monitoring(bag, path=None, accel_id: str | None = None):
    """The four-panel figure (written to ``path`` if given); returns the figure."""
    d = monitoring_series(bag, accel_id)
    with style():
        fig, ax = new_figure(4, 1, sharex=True, squeeze=True)
        ax[0].plot(d["state_h"], d["temperature"], color="#D55E00")
        ax[0].set_ylabel("T (°C)")
        ax[1].plot(d["state_h"], d["f1_hz"], color="#0072B2")
        ax[1].set_ylabel("f1 (Hz), truth")
        ax[2].bar(d["traffic_h"], d["traffic_count"], width=0.9 * d["traffic_width_h"],
                  align="edge", color="#999999")
        ax[2].set_ylabel("vehicles / h")
        ax[3].plot(d["rms_h"], d["rms"] * 1e3 / 9.81, marker=".", color="#009E73")
        ax[3].set_ylabel(f"{d['accel_id']} RMS\n10 min (mg)")
        ax[3].set_xlabel("clock time (h)")
        if d["onset_h"] is not None:
            for a in ax:
                a.axvline(d["onset_h"], color="#CC79A7", ls="--", lw=1)
            ax[0].annotate("damage onset", (d["onset_h"], 1), xycoords=("data", "axes fraction"),
                           ha="left", va="top", fontsize="small", color="#CC79A7")
        if path is not None:
            save(fig, path)
    return fig


__all__ = ["has_monitoring", "monitoring_series", "plot_monitoring", "stream_monitoring_bag"]


def stream_monitoring_bag(bag_dir, accel_id: str | None = None):
    """The part of a monitoring bag :func:`monitoring_series` reads, streamed chunk by chunk
    (:mod:`vbi_ros.bags.bagstream`): the ground-truth state, truth and traffic topics and ONE
    bridge accelerometer (``accel_id``, default the middle one by id), as a
    :class:`~vbi_ros.bags.reader.BagData` whose series hold what :func:`monitoring_series`
    reads (times, the state's ``vector``, the accelerometer's main value, the texts), equal
    to what :func:`~vbi_ros.bags.reader.load` gives for them. Memory follows those topics (a whole ``monitoring-day`` bag, 35.5 M
    messages, does not fit :func:`load`).

    Raises:
        BagError: an unreadable bag.
        ConfigError: no bridge accelerometer, or ``accel_id`` not in the bag.
    """
    from vbi_ros.bags.bagstream import index_bag, iter_chunks, read_strings_topic
    from vbi_ros.bags.contract import load_contract
    from vbi_ros.bags.reader import BagData, Series

    idx = index_bag(bag_dir)
    accels = idx.sensors("bridge_accel")
    aid = _pick_accel(idx.path, accels, accel_id)
    primary = load_contract().topics["bridge_accel"].primary.path
    numeric = [t for t in (STATE, accels[aid].name) if t in idx.topics and idx.topics[t].count]
    # the traffic log is in every chunk: read in the same pass (the ground truth's few
    # messages are in few chunks: read_strings_topic below reads only those)
    traffic = [TRAFFIC] if TRAFFIC in idx.topics and idx.topics[TRAFFIC].count else []
    parts: dict[str, list] = {t: [] for t in numeric}
    texts: dict[str, list] = {t: [] for t in traffic}     # (log time ns, text)
    decoders: dict = {}
    for piece in iter_chunks(idx, numeric + traffic) if numeric or traffic else ():
        for name, (dec, f) in piece.items():
            if dec is None:   # a std_msgs/String topic
                texts[name] += zip(f["log_time"].tolist(), f["text"])
                continue
            decoders[name] = dec
            parts[name].append((f["log_time"], f["stamp_ns"],
                                f["vector"] if name == STATE else dec.component(f, primary)))
    topics: dict = {}
    for name, rows in parts.items():
        info = idx.topics[name]
        log, stamp_ns, val = (np.concatenate([r[i] for r in rows]) for i in range(3))
        stamp = stamp_ns / 1e9
        fields = {"vector": val} if name == STATE else {}
        topics[name] = Series(name, info.type, info.key, info.ids, log, stamp,
                              stamp - idx.sim_epoch, fields, None if name == STATE else val,
                              None, decoders[name] if name == STATE else None)
    for name in (TRUTH, TRAFFIC):
        if name in idx.topics:
            info = idx.topics[name]
            rows = texts[name] if name in texts else read_strings_topic(idx, name)
            log = np.array([lt for lt, _ in rows], dtype=np.int64)
            topics[name] = Series(name, info.type, info.key, info.ids, log, np.zeros(0),
                                  np.zeros(0), {}, None, [s for _, s in rows], None)
    return BagData(idx.path, topics, idx.ground_truth, {}, idx.custom_data, idx.metadata,
                   idx.sim_epoch)
