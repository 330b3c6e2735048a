"""The whole-day monitoring figure (docs/figures/monitoring_day.png) of a day bag, streamed.

``vbi-ros plot BAG --monitoring`` loads the whole bag (``vbi_ros.bags.reader.load``): a
``monitoring-day`` bag is 35.5 M messages, 10.8 GB, too much for memory. This draws the same
figure with the same function (``vbi_ros.plots.monitoring.plot_monitoring``) from the four
topics it needs, read chunk by chunk from the MCAP index with ``vbi_ros.shm.bagstream``
(branch issue16-alarm; it belongs in ``vbi_ros.bags``, and ``plot --monitoring`` should use it:
then this script goes). 2026-12-17: 178 s for the day bag under load ~7.

Run: ``.venv/bin/python scripts/monitoring_day_figure.py /tmp/day/damaged docs/figures/monitoring_day.png``
"""
import sys
import time

import numpy as np

from vbi_ros.plots.monitoring import STATE, TRAFFIC, TRUTH, plot_monitoring
from vbi_ros.shm.bagstream import index_bag, iter_chunks

bag_dir, out = sys.argv[1], sys.argv[2]
t0 = time.time()
idx = index_bag(bag_dir)
epoch = idx.sim_epoch
accels = idx.sensors("bridge_accel")
aid = sorted(accels)[len(accels) // 2]
atopic = accels[aid].name
print("index", time.time() - t0, "accel", aid, atopic, {k: v.count for k, v in idx.topics.items()}, flush=True)
parts = {STATE: [], atopic: []}
for piece in iter_chunks(idx, [STATE, atopic]):
    for name, (dec, f) in piece.items():
        keep = ("stamp_ns", "vector") if name == STATE else ("stamp_ns",)
        g = {k: f[k] for k in keep}
        if name != STATE:
            g["linear_acceleration"] = np.ascontiguousarray(f["linear_acceleration"][:, 2:3])
        parts[name].append(g)
print("chunks", time.time() - t0, flush=True)
def cat(name, key):
    return np.concatenate([p[key] for p in parts[name]])
from vbi_ros.bags.cdr import decode_string
from vbi_ros.shm.bagstream import _MSG_HEAD, _chunk_records, _message_index, _reader

strings = {TRUTH: [], TRAFFIC: []}
for p in idx.files:
    with open(p, "rb") as fh:
        _, summary = _reader(fh, p)
        cids = {cid: ch.topic for cid, ch in summary.channels.items() if ch.topic in strings}
        for ci in summary.chunk_indexes:
            cs = [c for c in cids if c in ci.message_index_offsets]
            if not cs:
                continue
            recs = _chunk_records(fh, ci)
            for c in cs:
                log, off = _message_index(fh, ci.message_index_offsets[c])
                for lt, o in zip(log.tolist(), off.tolist()):
                    n = int.from_bytes(recs[o + 1:o + 9], "little")
                    strings[cids[c]].append((lt, decode_string(recs[o + _MSG_HEAD:o + 9 + n])))
for k in strings:
    strings[k].sort(key=lambda x: x[0])
print("strings", time.time() - t0, {k: len(v) for k, v in strings.items()}, flush=True)
class S:   # a Series as plot_monitoring reads it
    def __init__(self, t, fields=None, value=None, messages=None):
        self.t, self.fields, self.value, self.messages = t, fields or {}, value, messages
    def __len__(self):
        return len(self.t) if self.t is not None else len(self.messages)
class Bag:
    path = bag_dir
    def __init__(self):
        st_t = cat(STATE, "stamp_ns") * 1e-9 - epoch
        self.topics = {STATE: S(st_t, {"vector": cat(STATE, "vector")}),
                       TRUTH: S(None, messages=[s for _, s in strings[TRUTH]]),
                       TRAFFIC: S(None, messages=[s for _, s in strings[TRAFFIC]])}
        self._acc = {aid: S(cat(atopic, "stamp_ns") * 1e-9 - epoch, value=cat(atopic, "linear_acceleration")[:, 0])}
    def sensors(self, key):
        return self._acc if key == "bridge_accel" else {}
plot_monitoring(Bag(), out)
print("done", time.time() - t0, out, flush=True)
